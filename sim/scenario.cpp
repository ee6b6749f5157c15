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
#include "sim/yaml_reader.hpp"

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
  YAML::Node doc = LoadYamlDocument(path);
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
