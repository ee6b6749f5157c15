#include "tools/engine/schema_parts.hpp"

#include "tools/outputs.hpp"

namespace twinbench::schema {

nlohmann::json Pose(const Eigen::Isometry3d& T) { return PoseJson(T); }

Eigen::Isometry3d Pose(const JsonIn& j) {
  j.OnlyKeys({"matrix", "xyz_m", "rpy_deg"});
  j.At("xyz_m").Numbers<3>();
  j.At("rpy_deg").Numbers<3>();
  const std::vector<JsonIn> m = j.At("matrix").Array(16);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[4 * r + c].Number();
  }
  if (!T.matrix().allFinite()) j.At("matrix").Fail("not finite");
  return T;
}

nlohmann::json Bounds(const ErrorBounds& b) {
  return {{"count", b.count},
          {"max_e_t_mm", b.max_e_t * 1e3},
          {"mean_e_t_mm", b.mean_e_t * 1e3},
          {"std_e_t_mm", b.std_e_t * 1e3},
          {"max_e_theta_deg", b.max_e_theta / kDeg},
          {"mean_e_theta_deg", b.mean_e_theta / kDeg},
          {"std_e_theta_deg", b.std_e_theta / kDeg}};
}

ErrorBounds Bounds(const JsonIn& j) {
  j.OnlyKeys({"count", "max_e_t_mm", "mean_e_t_mm", "std_e_t_mm", "max_e_theta_deg",
              "mean_e_theta_deg", "std_e_theta_deg"});
  ErrorBounds b;
  b.count = j.At("count").Int();
  b.max_e_t = j.At("max_e_t_mm").Number() * 1e-3;
  b.mean_e_t = j.At("mean_e_t_mm").Number() * 1e-3;
  b.std_e_t = j.At("std_e_t_mm").Number() * 1e-3;
  b.max_e_theta = j.At("max_e_theta_deg").Number() * kDeg;
  b.mean_e_theta = j.At("mean_e_theta_deg").Number() * kDeg;
  b.std_e_theta = j.At("std_e_theta_deg").Number() * kDeg;
  return b;
}

nlohmann::json Scaled(const Eigen::VectorXd& v, double scale) {
  nlohmann::json out = nlohmann::json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(v[k] * scale);
  return out;
}

nlohmann::json Array(const std::vector<double>& v) { return v; }

std::vector<double> Doubles(const JsonIn& j) {
  std::vector<double> out;
  for (const JsonIn& e : j.Array()) out.push_back(e.Number());
  return out;
}

std::vector<std::string> Strings(const JsonIn& j) {
  std::vector<std::string> out;
  for (const JsonIn& e : j.Array()) out.push_back(e.String());
  return out;
}

}  // namespace twinbench::schema
