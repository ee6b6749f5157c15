#include "sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

// Background names as written in the YAML, one table for parsing and printing.
constexpr std::array<std::pair<Background, const char*>, 3> kBackgroundNames = {{
    {Background::kNone, "none"},
    {Background::kSemiCluttered, "semi-cluttered"},
    {Background::kCluttered, "cluttered"},
}};

using Range = FieldRange;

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
    throw ScenarioError(*file_ + ": " + (path_.empty() ? "(root)" : path_) + ": " + problem);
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

  double Number(const Range& range) const {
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
  Eigen::Matrix<double, N, 1> Numbers(const std::array<Range, N>& ranges) const {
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
  Eigen::Matrix<double, N, 1> Numbers(const Range& range) const {
    std::array<Range, N> ranges;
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

// A file named in the YAML: relative paths start at the scenario file's folder.
std::string ExistingFile(const Field& f) {
  namespace fs = std::filesystem;
  const fs::path scenario_dir = fs::absolute(fs::path(f.file())).parent_path();
  fs::path p(f.String());
  if (p.is_relative()) p = scenario_dir / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!fs::exists(p, ec)) f.Fail("file not found: " + p.string());
  if (!fs::is_regular_file(p, ec)) f.Fail("not a regular file: " + p.string());
  return p.string();
}

// {xyz_<unit>: [3], rpy_deg: [3]} as a pose in metres and radians.
Eigen::Isometry3d ReadPose(const Field& f, const std::string& xyz_key, double metre_per_unit,
                           const std::array<Range, 3>& xyz_ranges, const Range& rpy_range,
                           bool required) {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
  f.ReadMap([&](MapReader& m) {
    const std::optional<Field> fx = required ? m.Required(xyz_key) : m.Optional(xyz_key);
    if (fx) xyz = fx->Numbers<3>(xyz_ranges);
    const std::optional<Field> fr = required ? m.Required("rpy_deg") : m.Optional("rpy_deg");
    if (fr) rpy_deg = fr->Numbers<3>(rpy_range);
  });
  return PoseFromXyzRpy(metre_per_unit * xyz, kRadPerDeg * rpy_deg);
}

void ReadModel(const Field& f, Scenario& s) {
  f.ReadMap([&](MapReader& m) {
    s.mjcf_path = ExistingFile(m.Required("mjcf"));
    s.urdf_path = ExistingFile(m.Required("urdf"));
  });
}

// The YAML side of the field lists next to the settings structs (their VisitFields, see
// core/math/field_range.hpp): each call looks its key up in the map being read and checks
// it; every key no call asked for is rejected when the map is done.
class YamlFields {
 public:
  YamlFields(const Field& map, MapReader& reader) : map_(map), m_(reader) {}

  bool Number(const char* key, double& v, const Range& range, double scale = 1.0) {
    const std::optional<Field> f = m_.Optional(key);
    if (f) v = scale * f->Number(range);
    return f.has_value();
  }
  template <int N>
  bool Numbers(const char* key, Eigen::Matrix<double, N, 1>& v, const Range& range,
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
  bool Interval(const char* key, double& lo, double& hi, const Range& range, double scale,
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
            const std::array<Range, 3>& xyz_ranges, const Range& rpy_range, bool required) {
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

PoseConfig ReadPoseConfig(const Field& f) {
  PoseConfig pose;
  const Range arm_deg = AbsAtMost(210);
  f.ReadMap([&](MapReader& m) {
    // Pan in [-90, 90] deg, tilt in [-20, 40] deg.
    pose.head = kRadPerDeg * m.Required("head_deg").Numbers<2>({Closed(-90, 90), Closed(-20, 40)});
    const std::optional<Field> arm = m.Optional("arm_deg");
    const std::optional<Field> tcp = m.Optional("tcp_in_sensor");
    const std::optional<Field> preferred = m.Optional("ik_preferred_deg");
    if (arm.has_value() == tcp.has_value()) f.Fail("give exactly one of arm_deg or tcp_in_sensor");
    if (arm) pose.arm = kRadPerDeg * arm->Numbers<kArmDof>(arm_deg);
    if (tcp) {
      // The target must lie in front of the sensor (z along the line of sight).
      pose.T_sensor_tcp = ReadPose(*tcp, "xyz_m", 1.0, {AnyFinite(), AnyFinite(), Closed(0.1, 1.5)},
                                   Closed(-180, 180), true);
    }
    if (preferred) {
      if (!tcp) preferred->Fail("only allowed together with tcp_in_sensor");
      pose.ik_preferred = kRadPerDeg * preferred->Numbers<kArmDof>(arm_deg);
    }
  });
  return pose;
}

// The whole file, one document, or a ScenarioError naming the file (and line, if malformed).
YAML::Node LoadDocument(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ScenarioError(path + ": cannot open: no such file");
  if (!fs::is_regular_file(path, ec)) {
    throw ScenarioError(path + ": cannot open: not a regular file");
  }
  std::ifstream in(path);
  if (!in) throw ScenarioError(path + ": cannot open: file is not readable");
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(in);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(path + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                        std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  }
  if (documents.size() > 1) {
    throw ScenarioError(path + ": expected one YAML document, got " +
                        std::to_string(documents.size()));
  }
  return documents.empty() ? YAML::Node() : documents.front();
}

// `over` laid onto a copy of `base`: maps merge key by key, anything else replaces.
YAML::Node Overlay(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return YAML::Clone(over);
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over) {
    const std::string key = kv.first.as<std::string>();
    out[key] = out[key] ? Overlay(out[key], kv.second) : YAML::Clone(kv.second);
  }
  return out;
}

// The document with its `extends: <file>` chain resolved: the base scenario (a file in
// the same folder, so that its relative paths mean the same) overlaid with this one.
YAML::Node LoadResolved(const std::string& path, int depth) {
  YAML::Node doc = LoadDocument(path);
  if (!doc.IsMap() || !doc["extends"]) return doc;
  const Field f(path, doc["extends"], "extends");
  const std::string name = f.String();
  if (name.find('/') != std::string::npos) {
    f.Fail("expected the name of a scenario in the same folder, got '" + name + "'");
  }
  if (depth >= 8) f.Fail("more than 8 levels of extends (a cycle?)");
  const std::string base = (std::filesystem::path(path).parent_path() / name).string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(base, ec)) f.Fail("no such scenario: " + base);
  doc.remove("extends");
  return Overlay(LoadResolved(base, depth + 1), doc);
}

}  // namespace

Scenario LoadScenario(const std::string& path) {
  Scenario s;
  s.path = path;
  const Field root(s.path, LoadResolved(path, 0), "");
  root.ReadMap([&](MapReader& m) {
    if (auto v = m.Optional("seed")) s.seed = v->Unsigned();
    ReadModel(m.Required("model"), s);
    // Each block's keys are listed next to the struct it fills (its VisitFields).
    YamlFields fields(root, m);
    s.VisitBlocks(fields);
    const Field poses = m.Required("poses");
    const std::vector<Field> list = poses.List();
    if (list.empty()) poses.Fail("expected at least one pose, got an empty list");
    for (const Field& p : list) s.poses.push_back(ReadPoseConfig(p));
  });
  return s;
}

std::string ResolvedScenarioYaml(const std::string& path, bool without_identification) {
  YAML::Node doc = LoadResolved(path, 0);
  if (without_identification && doc.IsMap()) doc.remove("identification");
  YAML::Emitter e;
  e << doc;
  return e.c_str();
}

const char* RegistrationTargetName(RegistrationTarget t) {
  return t == RegistrationTarget::kModel ? "model" : "design";
}

const char* BoundEstimatorName(BoundEstimator e) {
  return e == BoundEstimator::kModel ? "model" : "max";
}

const char* MeasurementSourceName(MeasurementSource s) {
  switch (s) {
    case MeasurementSource::kRegistration:
      return "registration";
    case MeasurementSource::kTracker:
      return "tracker";
    case MeasurementSource::kTruth:
      return "truth";
  }
  return "unknown";
}

const char* BackgroundName(Background b) {
  for (const auto& [background, text] : kBackgroundNames) {
    if (background == b) return text;
  }
  return "unknown";
}

}  // namespace twinbench
