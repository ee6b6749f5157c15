#pragma once
// Strict YAML reading for the bench's files (scenarios, identification configs, ...): a
// node with where it is (file and key path) so that every check can say so, maps whose
// unknown keys are rejected listing the known ones, numbers in ranges, quoted numbers
// being strings, files relative to the YAML's folder.

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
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

}  // namespace twinbench
