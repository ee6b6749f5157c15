#include "sim/target_calibration.hpp"

#include <cstdio>
#include <stdexcept>

#include "core/kinematics/ik.hpp"
#include "core/math/draws.hpp"
#include "sim/mujoco_handles.hpp"

namespace twinbench {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

std::vector<double> Linspace(double lo, double hi, int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = n == 1 ? lo : lo + (hi - lo) * i / (n - 1);
  return v;
}

// The mean of `frames` tracker frames of one target, or false when a frame is not valid.
bool MeasureAveraged(const TrackerSim& tracker, const mjData* data, TrackerTarget target,
                     int frames, std::mt19937& rng, long* frame_counter, Eigen::Isometry3d* mean,
                     int* cameras) {
  std::vector<Eigen::Isometry3d> poses;
  bool ok = true;
  for (int k = 0; k < frames; ++k) {
    const TrackerMeasurement m = tracker.Measure(data, target, (*frame_counter)++, rng);
    if (k == 0 && cameras) *cameras = m.cameras_seeing;
    ok = ok && m.valid;
    poses.push_back(m.T_tracker_target);
  }
  if (ok) *mean = AveragePoses(poses);
  return ok;
}

void CheckSettings(const TargetCalibrationSettings& s) {
  if (s.z_count < 3 || s.inner_count < 3) {
    throw std::invalid_argument("target calibration: z_count and inner_count must be >= 3");
  }
  if (s.frames_per_pose < 1) {
    throw std::invalid_argument("target calibration: frames_per_pose must be >= 1");
  }
  if (!(s.hand_z_range > 0.0) || !(s.hand_x_range > 0.0) || !(s.head_pan_range > 0.0) ||
      !(s.head_tilt_max > s.head_tilt_min)) {
    throw std::invalid_argument("target calibration: every angle range must be > 0");
  }
}

// Alg. 6 on a complete grid, then the comparison with the true mounting.
void Finish(TargetCalibration& c, const TargetCalibrationSettings& settings) {
  try {
    c.frame = EstimateJointFrame(c.grid, settings.frame);
  } catch (const std::invalid_argument& e) {
    c.failure = std::string("frame estimation: ") + e.what();
    c.failure_kind = CalibrationFailure::kFit;
    return;
  }
  const Eigen::Isometry3d& est = c.frame.mounting.T_target_joint;
  c.error = ComputePoseError(est, c.T_target_joint_true);
  c.ok = c.frame.converged;
  if (!c.ok) {
    c.failure = "frame estimation: a fit did not converge";
    c.failure_kind = CalibrationFailure::kFit;
  }
}

std::string GridPoint(const char* a, double x, const char* b, double y) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%s %.1f deg, %s %.1f deg", a, x * kDegPerRad, b, y * kDegPerRad);
  return buf;
}

// Holds q, measures `target` and appends the mean to the grid; false (with the failure
// named after `where`) when the target is not seen.
bool MeasureGridPose(TargetCalibration& c, Twin& twin, const TrackerSim& tracker,
                     const RobotConfiguration& q, TrackerTarget target,
                     const TargetCalibrationSettings& settings, std::mt19937& rng,
                     long* frame_counter, const std::string& where) {
  twin.Hold(q, rng);
  Eigen::Isometry3d mean;
  int cameras = 0;
  if (!MeasureAveraged(tracker, twin.data(), target, settings.frames_per_pose, rng, frame_counter,
                       &mean, &cameras)) {
    c.failure = std::string("the ") + (target == TrackerTarget::kHand ? "hand" : "head") +
                " target is not seen at " + where + " (" + std::to_string(cameras) + " cameras)";
    c.failure_kind = CalibrationFailure::kNotSeen;
    return false;
  }
  c.grid.T_art_target.push_back(mean);
  return true;
}

}  // namespace

Eigen::Isometry3d HeadFrameToJointFrame() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI_2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}

std::optional<RobotConfiguration> RandomConfigurationNear(const RobotKinematics& nominal,
                                                          const RobotConfiguration& base,
                                                          const Eigen::Isometry3d& T_sensor_tcp0,
                                                          double dx, double drot,
                                                          std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Isometry3d T = T_sensor_tcp0;
  T.translation() += dx * DrawVector3([&] { return u(rng); });
  T.linear() =
      T.linear() *
      PoseFromXyzRpy(Eigen::Vector3d::Zero(), drot * DrawVector3([&] { return u(rng); })).linear();
  const RobotFrames f = ComputeFrames(nominal, base);
  const Eigen::Isometry3d target = f.T_world_armbase.inverse() * f.T_world_sensor * T;
  const IkResult ik = SolveArmIk(nominal, target, rng, IkSettings{}, base.arm);
  if (!ik.converged) return std::nullopt;
  RobotConfiguration c = base;
  c.arm = ik.q;
  return c;
}

ArmVector ParkedArm() {
  ArmVector q;
  q << M_PI_2, M_PI_2, 0.0, 0.0, 0.0, M_PI_2, 0.0;
  return q;
}

std::optional<RobotConfiguration> HandCalibrationReference(const RobotKinematics& nominal,
                                                           const TrackerSim& tracker,
                                                           const RobotConfiguration& base,
                                                           double jitter_m, double jitter_rad,
                                                           std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const RobotFrames f = ComputeFrames(nominal, base);
  const Eigen::Vector3d p = f.T_world_torso * Eigen::Vector3d(0.5, -0.25, 1.25) +
                            jitter_m * DrawVector3([&] { return u(rng); });
  Eigen::Vector3d toward = Eigen::Vector3d::Zero();
  for (int c = 0; c < kTrackerCameras; ++c) {
    if (tracker.config().camera_enabled[c]) {
      toward += (tracker.camera_positions()[c] - p).normalized();
    }
  }
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d x = toward - toward.dot(z) * z;
  if (x.norm() < 1e-6) x = f.T_world_torso.linear().col(0);
  x.normalize();
  Eigen::Isometry3d T_world_tcp = Eigen::Isometry3d::Identity();
  T_world_tcp.linear() << x, z.cross(x), z;
  T_world_tcp.linear() =
      T_world_tcp.linear() *
      PoseFromXyzRpy(Eigen::Vector3d::Zero(), jitter_rad * DrawVector3([&] { return u(rng); }))
          .linear();
  T_world_tcp.translation() = p;
  const IkResult ik =
      SolveArmIk(nominal, f.T_world_armbase.inverse() * T_world_tcp, rng, IkSettings{}, base.arm);
  if (!ik.converged) return std::nullopt;
  RobotConfiguration c = base;
  c.arm = ik.q;
  return c;
}

TargetCalibration CalibrateHandTarget(Twin& twin, const TrackerSim& tracker,
                                      const RobotConfiguration& reference,
                                      const TargetCalibrationSettings& settings, std::mt19937& rng,
                                      long* frame_counter) {
  CheckSettings(settings);
  TargetCalibration c;
  c.T_target_joint_true = tracker.config().T_tcp_target.inverse();
  c.grid.inner_axis = InnerAxis::kX;
  c.grid.z_angles =
      Linspace(-settings.hand_z_range / 2, settings.hand_z_range / 2, settings.z_count);
  c.grid.inner_angles =
      Linspace(-settings.hand_x_range / 2, settings.hand_x_range / 2, settings.inner_count);
  const RobotKinematics& nominal = twin.nominal();
  const RobotFrames f = ComputeFrames(nominal, reference);
  const Eigen::Isometry3d T_armbase_ref = f.T_world_armbase.inverse() * f.T_world_tcp;
  ArmVector seed = reference.arm;
  for (const double z : c.grid.z_angles) {
    for (const double x : c.grid.inner_angles) {
      Eigen::Isometry3d target = T_armbase_ref;
      target.linear() = T_armbase_ref.linear() * SphereJointRotation(z, x, InnerAxis::kX);
      const IkResult ik = SolveArmIk(nominal, target, rng, IkSettings{}, seed);
      if (!ik.converged) {
        ++c.ik_failures;
        c.failure = "the arm cannot reach the grid pose " + GridPoint("z", z, "x", x);
        c.failure_kind = CalibrationFailure::kUnreachable;
        return c;
      }
      seed = ik.q;
      RobotConfiguration q = reference;
      q.arm = ik.q;
      if (!MeasureGridPose(c, twin, tracker, q, TrackerTarget::kHand, settings, rng, frame_counter,
                           GridPoint("z", z, "x", x))) {
        return c;
      }
    }
  }
  Finish(c, settings);
  return c;
}

TargetCalibration CalibrateHeadTarget(Twin& twin, const TrackerSim& tracker,
                                      const RobotConfiguration& reference,
                                      const TargetCalibrationSettings& settings, std::mt19937& rng,
                                      long* frame_counter) {
  CheckSettings(settings);
  TargetCalibration c;
  c.T_target_joint_true = tracker.config().T_head_target.inverse() * HeadFrameToJointFrame();
  c.grid.inner_axis = InnerAxis::kY;
  c.grid.z_angles =
      Linspace(-settings.head_pan_range / 2, settings.head_pan_range / 2, settings.z_count);
  c.grid.inner_angles =
      Linspace(settings.head_tilt_min, settings.head_tilt_max, settings.inner_count);
  for (const double pan : c.grid.z_angles) {
    for (const double tilt : c.grid.inner_angles) {
      RobotConfiguration q = reference;
      q.head = Eigen::Vector2d(pan, tilt);
      if (!MeasureGridPose(c, twin, tracker, q, TrackerTarget::kHead, settings, rng, frame_counter,
                           GridPoint("pan", pan, "tilt", tilt))) {
        return c;
      }
    }
  }
  Finish(c, settings);
  return c;
}

TrackerErrorSample TcpErrorFromTargets(const TrackerTargets& t,
                                       const Eigen::Isometry3d& T_headtarget_J,
                                       const Eigen::Isometry3d& T_handtarget_tcp,
                                       const RobotKinematics& nominal,
                                       const RobotConfiguration& nominal_estimate,
                                       const std::optional<Eigen::Isometry3d>& T_J_tcp_true) {
  TrackerErrorSample s;
  s.targets = t;
  s.head_cameras = t.head_cameras;
  s.hand_cameras = t.hand_cameras;
  s.T_J_tcp_true = T_J_tcp_true;
  s.ok = t.ok;
  if (!s.ok) return s;
  // Eq. 5.45: TCP_art = (T_art^heT T_heT^J)^-1 (T_art^haT T_haT^tcp).
  const Eigen::Isometry3d tcp_art =
      (t.T_art_headtarget * T_headtarget_J).inverse() * (t.T_art_handtarget * T_handtarget_tcp);
  // Eq. 5.46: TCP_fk = T_J_tcp from the robot's own FK (measured joints, nominal model).
  const RobotFrames fk = ComputeFrames(nominal, nominal_estimate);
  const Eigen::Isometry3d tcp_fk =
      (fk.T_world_head * HeadFrameToJointFrame()).inverse() * fk.T_world_tcp;
  s.T_J_tcp_tracker = tcp_art;
  s.tracker_error = ComputePoseError(tcp_art, tcp_fk);
  if (T_J_tcp_true) {
    s.has_truth = true;
    s.true_error = ComputePoseError(*T_J_tcp_true, tcp_fk);
    s.tracker_vs_truth = ComputePoseError(tcp_art, *T_J_tcp_true);
  }
  return s;
}

TrackerErrorSample MeasureTrackerAtPose(Twin& twin, const TrackerSim& tracker,
                                        const RobotConfiguration& commanded, int frames_per_pose,
                                        std::mt19937& rng, long* frame_counter) {
  TrackerErrorSample s;
  s.held = twin.Hold(commanded, rng);
  TrackerTargets& t = s.targets;
  const bool head_ok = MeasureAveraged(tracker, twin.data(), TrackerTarget::kHead, frames_per_pose,
                                       rng, frame_counter, &t.T_art_headtarget, &t.head_cameras);
  const bool hand_ok = MeasureAveraged(tracker, twin.data(), TrackerTarget::kHand, frames_per_pose,
                                       rng, frame_counter, &t.T_art_handtarget, &t.hand_cameras);
  t.ok = head_ok && hand_ok;
  // The truth: the twin's head body and TCP site.
  const int head = RequireId(twin.model(), mjOBJ_BODY, "head");
  const mjData* d = twin.data();
  const Eigen::Isometry3d T_world_head_true = PoseFromMj(d->xpos + 3 * head, d->xmat + 9 * head);
  s.T_J_tcp_true =
      (T_world_head_true * HeadFrameToJointFrame()).inverse() * s.held.T_world_tcp_true;
  return s;
}

TrackerErrorSample TcpErrorOfMeasured(const TrackerErrorSample& measured,
                                      const Eigen::Isometry3d& T_headtarget_J,
                                      const Eigen::Isometry3d& T_handtarget_tcp,
                                      const RobotKinematics& nominal) {
  TrackerErrorSample s =
      TcpErrorFromTargets(measured.targets, T_headtarget_J, T_handtarget_tcp, nominal,
                          measured.held.nominal_estimate, measured.T_J_tcp_true);
  s.held = measured.held;
  return s;
}

TrackerErrorSample IdentifyTcpError(Twin& twin, const TrackerSim& tracker,
                                    const RobotConfiguration& commanded,
                                    const Eigen::Isometry3d& T_headtarget_J,
                                    const Eigen::Isometry3d& T_handtarget_tcp, int frames_per_pose,
                                    std::mt19937& rng, long* frame_counter) {
  return TcpErrorOfMeasured(
      MeasureTrackerAtPose(twin, tracker, commanded, frames_per_pose, rng, frame_counter),
      T_headtarget_J, T_handtarget_tcp, twin.nominal());
}

}  // namespace twinbench
