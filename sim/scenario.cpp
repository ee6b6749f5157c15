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

// `over` laid onto a copy of `base`: maps merge key by key, anything else replaces. A key
// that is not a name (`? [a, b]: 1`) is an error naming the file and the map.
YAML::Node Overlay(const YAML::Node& base, const Field& over) {
  if (!base.IsMap() || !over.node().IsMap()) return YAML::Clone(over.node());
  YAML::Node out = YAML::Clone(base);
  for (const auto& kv : over.node()) {
    if (!kv.first.IsScalar()) {
      over.Fail("expected names as keys, got a key that is " +
                Field(over.file(), kv.first, "").Describe());
    }
    const std::string key = kv.first.Scalar();
    out[key] = out[key] ? Overlay(out[key], over.Child(key, kv.second)) : YAML::Clone(kv.second);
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
  return Overlay(LoadResolved(base, depth + 1), Field(path, doc, ""));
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

CoreSettings LoadCoreSettings(const std::string& path) {
  CoreSettings c;
  const YAML::Node doc = LoadResolved(path, 0);
  if (doc.IsMap() && doc["model"]) {
    const Scenario s = LoadScenario(path);
    c.registration = s.registration;
    c.perception = s.perception;
    c.calibration = s.calibration;
    return c;
  }
  const Field root(path, doc, "");
  root.ReadMap([&](MapReader& m) {
    YamlFields fields(root, m);
    fields.Map("registration", c.registration);
    fields.Map("perception", c.perception);
    fields.Map("calibration", c.calibration);
  });
  return c;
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
