#pragma once
// The golden records of tests/data/golden (tools/make_golden.sh; the first set, of 395d517,
// was schema 1): reading them as schema 2, and comparing JSON with the timing fields, paths and
// the keys schema 2 added left out.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_paths.hpp"
#include "tools/engine/pose_record.hpp"
#include "tools/engine/schema.hpp"

namespace twinbench::test {

inline std::string GoldenFile(const std::string& scenario, const std::string& file) {
  return SourcePath("tests/data/golden/" + scenario + "/" + file);
}

/// A schema-1 record as schema 2 reads it: the version, and the keys schema 2 added that a
/// reader needs (pose_design.unreachable_draws, unknown before: 0).
inline nlohmann::json AsSchema2(nlohmann::json j) {
  j["schema_version"] = kSchemaVersion;
  if (j.contains("pose_design") && j["pose_design"].is_object() &&
      !j["pose_design"].contains("unreachable_draws")) {
    j["pose_design"]["unreachable_draws"] = 0;
  }
  return j;
}

/// The golden poses.jsonl, each line as schema 2, in file order.
inline std::vector<nlohmann::json> GoldenLines(const std::string& scenario) {
  std::ifstream in(GoldenFile(scenario, "poses.jsonl"));
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(AsSchema2(nlohmann::json::parse(line)));
  }
  return out;
}

/// The golden records by pose index.
inline std::vector<PoseRecord> GoldenRecords(const std::string& scenario) {
  std::map<int, PoseRecord> by_pose;
  for (const nlohmann::json& j : GoldenLines(scenario)) {
    PoseRecord r = PoseRecordFromJson(j, GoldenFile(scenario, "poses.jsonl"));
    by_pose.emplace(r.pose, std::move(r));
  }
  std::vector<PoseRecord> out;
  for (auto& [i, r] : by_pose) out.push_back(std::move(r));
  return out;
}

inline nlohmann::json GoldenJson(const std::string& scenario, const std::string& file) {
  std::ifstream in(GoldenFile(scenario, file));
  return AsSchema2(nlohmann::json::parse(in));
}

inline std::vector<std::string> Segments(const std::string& path) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t dot; (dot = path.find('.', start)) != std::string::npos; start = dot + 1) {
    out.push_back(path.substr(start, dot - start));
  }
  out.push_back(path.substr(start));
  return out;
}

/// A dotted key path against a pattern whose * stands for any one key.
inline bool MatchesPath(const std::string& pattern, const std::string& path) {
  const std::vector<std::string> a = Segments(pattern), b = Segments(path);
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != "*" && a[i] != b[i]) return false;
  }
  return true;
}

/// `j` without what may differ between two runs that give the same results: wall times (keys
/// ending in ms, wall_s), how the run went (processed_now, threads), paths (scenario,
/// campaign, model), the version, and the keys schema 2 added (dotted paths, * for any key).
inline nlohmann::json Comparable(const nlohmann::json& j, const std::string& path = "") {
  static const std::vector<std::string> kAdded = {
      "tracker.calibration",      "pose_design.unreachable_draws", "sources.*.iterations",
      "attribution.*.offset_deg", "sources.*.vs_tracker_mm",       "sources.*.vs_tracker_per_pose"};
  auto added = [&](const std::string& p) {
    for (const std::string& a : kAdded) {
      if (MatchesPath(a, p)) return true;
    }
    return false;
  };
  if (j.is_array()) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& e : j) out.push_back(Comparable(e, path));
    return out;
  }
  if (!j.is_object()) return j;
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : j.items()) {
    const std::string p = path.empty() ? k : path + "." + k;
    const bool timing = (k.size() >= 2 && k.compare(k.size() - 2, 2, "ms") == 0) || k == "wall_s";
    if (timing || k == "processed_now" || k == "threads" || k == "scenario" || k == "campaign" ||
        k == "model" || k == "schema_version" || added(p)) {
      continue;
    }
    out[k] = Comparable(v, p);
  }
  return out;
}

/// The first place where two JSON values differ ("" when equal); numbers compare exactly
/// unless `relative` > 0.
inline std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b,
                                   double relative = 0.0, const std::string& path = "") {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    const bool same =
        relative > 0.0 ? std::abs(x - y) <= relative * std::max(std::abs(x), std::abs(y)) : x == y;
    return same ? "" : path + ": " + a.dump() + " vs " + b.dump();
  }
  if (a.type() != b.type()) return path + ": " + a.dump() + " vs " + b.dump();
  if (a.is_object()) {
    for (const auto& [k, v] : a.items()) {
      if (!b.contains(k)) return path + "." + k + ": only in the first";
      const std::string d = FirstDifference(v, b[k], relative, path + "." + k);
      if (!d.empty()) return d;
    }
    for (const auto& [k, v] : b.items()) {
      if (!a.contains(k)) return path + "." + k + ": only in the second";
    }
    return "";
  }
  if (a.is_array()) {
    if (a.size() != b.size())
      return path + ": " + std::to_string(a.size()) + " vs " + std::to_string(b.size()) +
             " elements";
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string d =
          FirstDifference(a[i], b[i], relative, path + "[" + std::to_string(i) + "]");
      if (!d.empty()) return d;
    }
    return "";
  }
  return a == b ? "" : path + ": " + a.dump() + " vs " + b.dump();
}

}  // namespace twinbench::test
