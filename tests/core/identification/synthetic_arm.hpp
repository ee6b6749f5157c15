#pragma once
// A synthetic arm for the identification tests: the Justin DH rows with made-up mounting
// frames, its nominal stiffness, a truth with every kind of error, and samples at random
// configurations measured as the truth predicts plus Gaussian noise in the TCP frame.
#include <random>
#include <vector>

#include "core/identification/kinematic_identification.hpp"
#include "core/kinematics/ik.hpp"
#include "core/math/draws.hpp"
#include "core/math/pose.hpp"

namespace twinbench::test {

constexpr double kDeg = M_PI / 180.0;

inline RobotKinematics TestRobot() {
  RobotKinematics kin;
  kin.arm_dh = JustinRightArmDh();
  kin.head_dh = JustinHeadDh();
  kin.T_flange_tcp = PoseFromXyzRpy({-0.016, 0.0, 0.125}, {0, 0, 0});
  kin.T_torso_armbase = PoseFromXyzRpy({0.1, -0.2, 0.3}, {0.3, -0.2, 0.4});
  kin.T_torso_headbase = PoseFromXyzRpy({0.0, 0.0, 0.5}, {0.0, 0.0, 0.0});
  kin.T_head_sensor = PoseFromXyzRpy({0.05, 0.02, 0.1}, {-1.5, 0.1, 0.2});
  kin.arm_lower << -170 * kDeg, -120 * kDeg, -170 * kDeg, -120 * kDeg, -170 * kDeg, -30 * kDeg,
      -170 * kDeg;
  kin.arm_upper << 170 * kDeg, 120 * kDeg, 170 * kDeg, 120 * kDeg, 170 * kDeg, 210 * kDeg,
      170 * kDeg;
  return kin;
}

inline ArmVector NominalStiffness() {
  ArmVector k;
  k << 20000, 20000, 12000, 12000, 6000, 5000, 5000;
  return k;
}

inline KinematicParameters Truth() {
  KinematicParameters p = NominalParameters(NominalStiffness());
  p.errors.joint_offsets << 0.15, -0.1, 0.2, 1.0, -0.15, 0.1, 0.05;
  p.errors.joint_offsets *= kDeg;
  ArmVector k_true;
  k_true << 22000, 17000, 13800, 10200, 7200, 4500, 5600;
  p.compliance = k_true.cwiseInverse();
  p.errors.docking = PoseFromXyzRpy({1e-3, -0.8e-3, 0.6e-3}, {0.1 * kDeg, -0.08 * kDeg, 0.0});
  p.errors.extrinsics =
      PoseFromXyzRpy({0.5e-3, -0.4e-3, 0.3e-3}, {0.05 * kDeg, -0.04 * kDeg, 0.05 * kDeg});
  return p;
}

// Random arm and head angles and torques of gravity-like size; the measured TCP as `truth`
// predicts it, plus Gaussian noise (m, rad per axis).
inline std::vector<IdentificationSample> Samples(const RobotKinematics& kin,
                                                 const KinematicParameters& truth, int n,
                                                 double noise_t, double noise_rot, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<IdentificationSample> out;
  for (int i = 0; i < n; ++i) {
    IdentificationSample s;
    const double tilt = 10 * kDeg + 20 * kDeg * u(rng);  // gcc's order of the arguments
    s.head = Eigen::Vector2d(40 * kDeg * u(rng), tilt);
    s.motor_angles = RandomArmConfiguration(kin, rng);
    ArmVector torque_scale;
    torque_scale << 60, 60, 30, 30, 10, 5, 5;
    for (int k = 0; k < kArmDof; ++k) s.torques[k] = torque_scale[k] * u(rng);
    const Eigen::Isometry3d T = PredictSensorTcp(kin, truth, s);
    Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
    noise.translation() = DrawVector3([&] { return double(g(rng)); }) * noise_t;
    const Eigen::Vector3d w = DrawVector3([&] { return double(g(rng)); }) * noise_rot;
    if (w.norm() > 0) noise.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
    s.T_sensor_tcp = T * noise;
    out.push_back(s);
  }
  return out;
}

}  // namespace twinbench::test
