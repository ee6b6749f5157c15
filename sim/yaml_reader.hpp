#pragma once
// Strict YAML reading for the bench's files (scenarios, identification configs, ...): a
// node with where it is (file and key path) so that every check can say so, maps whose
// unknown keys are rejected listing the known ones, numbers in ranges, quoted numbers
// being strings, files relative to the YAML's folder.

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/math/field_range.hpp"

namespace twinbench {

/// Any problem with a YAML file the bench reads: the message names the file, the key path
/// (e.g. "errors.joint_offsets_deg[3]") and the problem.
class YamlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MapReader;

// A YAML node and where it is (file and key path), so that every check can say so.
class Field {
 public:
  Field(const std::string& file, YAML::Node node, std::string path)
      : file_(&file), node_(std::move(node)), path_(std::move(path)) {}

  const std::string& file() const { return *file_; }
  const YAML::Node& node() const { return node_; }

  Field Child(const std::string& key, YAML::Node child) const {
    return Field(*file_, std::move(child), path_.empty() ? key : path_ + "." + key);
  }
  Field Element(std::size_t i, YAML::Node child) const {
    return Field(*file_, std::move(child), path_ + "[" + std::to_string(i) + "]");
  }

  /// Throws "<file>: <key.path>: <problem>".
  [[noreturn]] void Fail(const std::string& problem) const {
    throw YamlError(*file_ + ": " + (path_.empty() ? "(root)" : path_) + ": " + problem);
  }

  /// What the node holds, for "expected ..., got <this>".
  std::string Describe() const {
    switch (node_.Type()) {
      case YAML::NodeType::Null:
        return "nothing (null)";
      case YAML::NodeType::Sequence:
        return "a list";
      case YAML::NodeType::Map:
        return "a map";
      case YAML::NodeType::Scalar:
        return "'" + node_.Scalar() + "'" + (IsQuoted() ? " (a quoted string)" : "");
      default:
        return "an undefined node";
    }
  }

  double Number(const FieldRange& range) const {
    double x = 0.0;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<double>::decode(node_, x)) {
      Fail("expected a number, got " + Describe());
    }
    if (!range.Contains(x)) Fail("expected " + range.Text() + ", got " + Describe());
    return x;
  }

  unsigned Unsigned() const {
    long long x = 0;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<long long>::decode(node_, x)) {
      Fail("expected an unsigned integer, got " + Describe());
    }
    constexpr long long kMax = std::numeric_limits<unsigned>::max();
    if (x < 0 || x > kMax) {
      Fail("expected an unsigned integer in [0, " + std::to_string(kMax) + "], got " + Describe());
    }
    return static_cast<unsigned>(x);
  }

  int Int(int lo, int hi) const {
    long long x = 0;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<long long>::decode(node_, x)) {
      Fail("expected an integer, got " + Describe());
    }
    if (x < lo || x > hi) {
      Fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
           Describe());
    }
    return static_cast<int>(x);
  }

  bool Bool() const {
    bool b = false;
    if (!node_.IsScalar() || IsQuoted() || !YAML::convert<bool>::decode(node_, b)) {
      Fail("expected true or false, got " + Describe());
    }
    return b;
  }

  std::string String() const {
    if (!node_.IsScalar() || node_.Scalar().empty()) {
      Fail("expected a non-empty string, got " + Describe());
    }
    return node_.Scalar();
  }

  /// A list of exactly N numbers, element i in ranges[i].
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const std::array<FieldRange, N>& ranges) const {
    if (!node_.IsSequence()) {
      Fail("expected a list of " + std::to_string(N) + " numbers, got " + Describe());
    }
    if (node_.size() != static_cast<std::size_t>(N)) {
      Fail("expected a list of " + std::to_string(N) + " numbers, got " +
           std::to_string(node_.size()));
    }
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = Element(i, node_[i]).Number(ranges[i]);
    return v;
  }

  /// A list of exactly N numbers, each in range.
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const FieldRange& range) const {
    std::array<FieldRange, N> ranges;
    ranges.fill(range);
    return Numbers<N>(ranges);
  }

  /// The elements of a list, each with its index in the path.
  std::vector<Field> List() const {
    if (!node_.IsSequence()) Fail("expected a list, got " + Describe());
    std::vector<Field> elements;
    for (std::size_t i = 0; i < node_.size(); ++i) elements.push_back(Element(i, node_[i]));
    return elements;
  }

  /// Reads a map: body(MapReader&) looks up the keys it knows, then every other key is
  /// rejected as unknown, listing the keys that body looked up.
  template <typename Body>
  void ReadMap(Body&& body) const;

 private:
  // A quoted scalar ('5' or "true") is a string, never a number or a bool.
  bool IsQuoted() const { return node_.IsScalar() && node_.Tag() == "!"; }

  const std::string* file_;
  YAML::Node node_;
  std::string path_;
};

// The keys of one YAML map, and which of them the parser has looked up.
class MapReader {
 public:
  explicit MapReader(const Field& map) : map_(map) {
    if (!map.node().IsMap()) map.Fail("expected a map, got " + map.Describe());
    for (const auto& kv : map.node()) {
      if (!kv.first.IsScalar()) {
        map.Fail("expected names as keys, got a key that is " +
                 Field(map.file(), kv.first, "").Describe());
      }
      const std::string key = kv.first.Scalar();
      for (const auto& entry : entries_) {
        if (entry.first == key) map.Child(key, kv.second).Fail("duplicate key");
      }
      entries_.emplace_back(key, kv.second);
    }
  }

  std::optional<Field> Optional(const std::string& key) {
    known_.push_back(key);
    for (const auto& entry : entries_) {
      if (entry.first == key) return map_.Child(key, entry.second);
    }
    return std::nullopt;
  }

  Field Required(const std::string& key) {
    std::optional<Field> f = Optional(key);
    if (!f) map_.Child(key, YAML::Node()).Fail("missing required key");
    return *f;
  }

  // The first key, in file order, that no lookup asked for.
  void RejectUnknownKeys() const {
    for (const auto& entry : entries_) {
      if (std::find(known_.begin(), known_.end(), entry.first) != known_.end()) continue;
      std::string allowed;
      for (const std::string& k : known_) allowed += (allowed.empty() ? "" : ", ") + k;
      map_.Child(entry.first, entry.second).Fail("unknown key; allowed keys: " + allowed);
    }
  }

 private:
  Field map_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;  ///< in file order
  std::vector<std::string> known_;                           ///< keys looked up
};

template <typename Body>
void Field::ReadMap(Body&& body) const {
  MapReader reader(*this);
  body(reader);
  reader.RejectUnknownKeys();
}

/// A file named in the YAML: a relative path starts at the YAML file's folder. Fails
/// when it does not exist or is not a regular file.
std::string ExistingFile(const Field& f);

/// {<xyz_key>: [3], rpy_deg: [3]} as a pose in metres and radians (xyz times
/// metre_per_unit); with `required` both keys must be there, else a missing one is 0.
Eigen::Isometry3d ReadPose(const Field& f, const std::string& xyz_key, double metre_per_unit,
                           const std::array<FieldRange, 3>& xyz_ranges, const FieldRange& rpy_range,
                           bool required);

/// The whole file, one document; YamlError naming the file (and line and column, if
/// malformed) otherwise.
YAML::Node LoadYamlDocument(const std::string& path);

// The YAML side of the field lists next to the settings structs (their VisitFields, see
// core/math/field_range.hpp): each call looks its key up in the map being read and checks
// it; every key no call asked for is rejected when the map is done.
class YamlFields {
 public:
  YamlFields(const Field& map, MapReader& reader) : map_(map), m_(reader) {}

  bool Number(const char* key, double& v, const FieldRange& range, double scale = 1.0) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) v = scale * f->Number(range);
    return f.has_value();
  }
  template <int N>
  bool Numbers(const char* key, Eigen::Matrix<double, N, 1>& v, const FieldRange& range,
               double scale = 1.0) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) v = scale * f->Numbers<N>(range);
    return f.has_value();
  }
  bool Int(const char* key, int& v, int lo, int hi) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) v = f->Int(lo, hi);
    return f.has_value();
  }
  bool OddInt(const char* key, int& v, int lo, int hi) {
    const std::optional<Field> f = m_.Optional(key);
    if (!f) return false;
    v = f->Int(lo, hi);
    if (v % 2 == 0) f->Fail("expected an odd integer, got " + f->Describe());
    return true;
  }
  bool Bool(const char* key, bool& v) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) v = f->Bool();
    return f.has_value();
  }
  template <std::size_t N>
  bool Bools(const char* key, std::array<bool, N>& v) {
    const std::optional<Field> f = m_.Optional(key);
    if (!f) return false;
    const std::vector<Field> list = f->List();
    if (list.size() != N) {
      f->Fail("expected a list of " + std::to_string(N) + " booleans, got " +
              std::to_string(list.size()));
    }
    for (std::size_t i = 0; i < N; ++i) v[i] = list[i].Bool();
    return true;
  }
  /// A two-word boolean: `yes` is true, `no` false.
  bool Flag(const char* key, bool& v, const char* yes, const char* no) {
    const std::optional<Field> f = m_.Optional(key);
    if (!f) return false;
    const std::string word = f->String();
    if (word != yes && word != no) {
      f->Fail(std::string("expected ") + yes + " or " + no + ", got " + f->Describe());
    }
    v = word == yes;
    return true;
  }
  template <typename E, typename Values>
  bool Name(const char* key, E& v, const Values& values, const char* (*name)(E)) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) v = OneOf(*f, values, name);
    return f.has_value();
  }
  /// A non-empty list of names.
  template <typename E, typename Values>
  bool Names(const char* key, std::vector<E>& v, const Values& values, const char* (*name)(E),
             const char* noun) {
    const std::optional<Field> f = m_.Optional(key);
    if (!f) return false;
    v.clear();
    for (const Field& e : f->List()) v.push_back(OneOf(e, values, name));
    if (v.empty()) f->Fail(std::string("expected at least one ") + noun + ", got an empty list");
    return true;
  }
  /// [min, max]: min < max (`strict`) or min <= max.
  bool Interval(const char* key, double& lo, double& hi, const FieldRange& range, double scale,
                bool strict) {
    const std::optional<Field> f = m_.Optional(key);
    if (!f) return false;
    const Eigen::Vector2d r = f->Numbers<2>(range);
    if (strict ? !(r[0] < r[1]) : r[0] > r[1]) {
      f->Fail(strict ? "expected [min, max] with min < max"
                     : "expected [min, max] with min <= max");
    }
    lo = scale * r[0];
    hi = scale * r[1];
    return true;
  }
  /// {<xyz_key>: [3], rpy_deg: [3]} as a pose in metres and radians.
  bool Pose(const char* key, Eigen::Isometry3d& T, const char* xyz_key, double metre_per_unit,
            const std::array<FieldRange, 3>& xyz_ranges, const FieldRange& rpy_range,
            bool required) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) T = ReadPose(*f, xyz_key, metre_per_unit, xyz_ranges, rpy_range, required);
    return f.has_value();
  }
  /// Another scenario, named relative to this one's folder.
  bool Scenario(const char* key, std::string& path) {
    const std::optional<Field> f = m_.Optional(key);
    if (!f) return false;
    const std::string p = (std::filesystem::path(map_.file()).parent_path() / f->String()).string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(p, ec)) f->Fail("no such scenario: " + p);
    path = p;
    return true;
  }
  /// A map of its own: a struct with VisitFields, or a callable taking the sub-visitor.
  template <typename T>
  bool Map(const char* key, T&& child) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) Read(*f, std::forward<T>(child));
    return f.has_value();
  }
  /// The key's node itself, for what the typed readers do not cover (lists of maps).
  std::optional<Field> Raw(const char* key) { return m_.Optional(key); }
  const Field& map() const { return map_; }
  void Check(bool ok, const std::string& problem) const {
    if (!ok) map_.Fail(problem);
  }
  /// A problem of one given key's value.
  void CheckKey(const char* key, bool ok, const std::string& problem) {
    if (ok) return;
    const std::optional<Field> f = m_.Optional(key);
    if (f) f->Fail(problem + ", got " + f->Describe());
    map_.Fail(problem);
  }

  /// Reads the map `f` into `child`, rejecting its unknown keys.
  template <typename T>
  static void Read(const Field& f, T&& child) {
    f.ReadMap([&](MapReader& sub) {
      YamlFields fields(f, sub);
      if constexpr (std::is_invocable_v<T&, YamlFields&>) {
        child(fields);
      } else {
        child.VisitFields(fields);
      }
    });
  }

 private:
  template <typename E, typename Values>
  static E OneOf(const Field& f, const Values& values, const char* (*name)(E)) {
    const std::string given = f.String();
    std::string allowed;
    for (const E v : values) {
      if (given == name(v)) return v;
      allowed += (allowed.empty() ? "" : ", ") + std::string(name(v));
    }
    f.Fail("expected one of " + allowed + ", got " + f.Describe());
  }

  const Field& map_;
  MapReader& m_;
};

}  // namespace twinbench
