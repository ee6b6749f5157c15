#include "tools/campaign_data.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

template <int N>
Eigen::Matrix<double, N, 1> Vec(const nlohmann::json& j, double scale) {
  Eigen::Matrix<double, N, 1> v;
  if (j.size() != N) throw std::runtime_error("expected " + std::to_string(N) + " numbers");
  for (int k = 0; k < N; ++k) v[k] = j.at(k).get<double>() * scale;
  return v;
}

}  // namespace

std::map<int, nlohmann::json> ReadPoseRecords(const std::filesystem::path& jsonl,
                                              bool skip_unreadable) {
  std::map<int, nlohmann::json> records;
  std::ifstream in(jsonl);
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty()) continue;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      records[j.at("pose").get<int>()] = j;
    } catch (const std::exception& e) {
      if (!skip_unreadable) {
        throw std::runtime_error(jsonl.string() + ": line " + std::to_string(line_no) +
                                 " unreadable (" + e.what() + "); rerun the campaign");
      }
      std::printf("  %s: line %d unreadable, its pose is redone (%s)\n", jsonl.string().c_str(),
                  line_no, e.what());
    }
  }
  return records;
}

Eigen::Isometry3d PoseFromJson(const nlohmann::json& j) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const nlohmann::json& m = j.at("matrix");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m.at(4 * r + c).get<double>();
  }
  return T;
}

IdentificationSample SampleOf(const nlohmann::json& pose, const Eigen::Isometry3d& T) {
  const nlohmann::json& q = pose.at("joints");
  IdentificationSample s;
  s.torso_yaw = q.at("torso_deg").get<double>() * kDeg;
  s.head = Vec<2>(q.at("head_deg"), kDeg);
  s.motor_angles = Vec<7>(q.at("motor_deg"), kDeg);
  s.torques = Vec<7>(q.at("torque_nm"), 1.0);
  s.T_sensor_tcp = T;
  return s;
}

double ParameterTolerance(const IdentificationConfig& c, const std::string& name,
                          double stiffness) {
  if (name.rfind("joint_offset_", 0) == 0) return c.tolerance_offset / kDeg;
  if (name.rfind("stiffness_", 0) == 0) return c.tolerance_stiffness * std::abs(stiffness);
  if (name.find("_r") != std::string::npos && name.rfind("link_", 0) != 0) {
    return c.tolerance_rot / kDeg;
  }
  return c.tolerance_t * 1e3;
}

IdentificationSettings SettingsOf(const IdentificationConfig& c) {
  IdentificationSettings s;
  s.choice = {c.joint_offsets, c.stiffness, c.docking, c.extrinsics, c.link_lengths, c.tcp};
  s.sigma_t = c.sigma_t;
  s.sigma_rot = c.sigma_rot;
  s.estimate_noise = c.noise == "estimated";
  s.outlier_sigmas = c.outlier_sigmas;
  return s;
}

KinematicParameters RobotPart(const KinematicParameters& estimate) {
  KinematicParameters robot = estimate;
  robot.tcp = Eigen::Isometry3d::Identity();
  return robot;
}

std::vector<PoseError> ModelErrors(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                   const KinematicParameters& robot,
                                   const std::vector<nlohmann::json>& poses) {
  const KinematicParameters start = NominalParameters(k_nominal);
  std::vector<PoseError> errors;
  for (const auto& j : poses) {
    const IdentificationSample q = SampleOf(j, Eigen::Isometry3d::Identity());
    errors.push_back(
        ComputePoseError(PredictSensorTcp(nominal, robot, q), PredictSensorTcp(nominal, start, q)));
  }
  return errors;
}

ErrorBounds ModelBounds(const RobotKinematics& nominal, const ArmVector& k_nominal,
                        const KinematicParameters& robot,
                        const std::vector<nlohmann::json>& poses) {
  return BoundsOf(ModelErrors(nominal, k_nominal, robot, poses));
}

}  // namespace twinbench
