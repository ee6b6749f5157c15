#include "sim/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/math/draws.hpp"
#include "core/math/pose.hpp"
#include "sim/mujoco_handles.hpp"

namespace twinbench {

TrackerConfig TrackerConfig::Default() {
  TrackerConfig c;
  // Head frame: x forward, y down, z left. On a 3 cm post on top of the head shell, facing
  // up (-y): the post keeps the shell from hiding the markers from cameras near the horizon.
  c.T_head_target = PoseFromXyzRpy({-0.02, -0.16, 0.01}, {M_PI_2, 0.0, 0.1});
  // TCP frame: z along the fingers, -x out of the palm. On the back of the hand, facing +x.
  c.T_tcp_target = PoseFromXyzRpy({0.048, 0.004, -0.045}, {0.05, M_PI_2, 0.0});
  c.T_world_tracker = PoseFromXyzRpy({0.4, -0.3, 0.05}, {0.0, 0.0, 0.5});
  return c;
}

TrackerSim::TrackerSim(const mjModel* model, const TrackerConfig& config)
    : model_(model), config_(config) {
  if (!(config.translation_sigma >= 0.0) || !(config.rotation_sigma >= 0.0)) {
    throw std::invalid_argument("TrackerSim: noise sigmas must be >= 0");
  }
  if (!(config.rate_hz > 0.0)) throw std::invalid_argument("TrackerSim: rate_hz must be > 0");
  if (config.min_cameras < 1 || config.min_markers < 1) {
    throw std::invalid_argument("TrackerSim: min_cameras and min_markers must be >= 1");
  }
  head_body_ = RequireId(model, mjOBJ_BODY, "head");
  tcp_site_ = RequireId(model, mjOBJ_SITE, "tcp");
  // Six cameras on the room's walls aimed at the robot's workspace: three in front (two
  // under the 3 m ceiling, one at head height), one to the robot's left, two behind it.
  // The default working four (c1, c2, c4, c6) surround the robot on every side but its back
  // left.
  cameras_room_ = {Eigen::Vector3d(2.6, 2.2, 2.8),  Eigen::Vector3d(2.6, -2.2, 2.8),
                   Eigen::Vector3d(2.9, 0.0, 1.6),  Eigen::Vector3d(0.5, 2.9, 2.8),
                   Eigen::Vector3d(-2.4, 2.6, 2.8), Eigen::Vector3d(-2.4, -2.6, 2.8)};
  SetRobotPlacement(Eigen::Isometry3d::Identity());
  // A rigid body of five retro-reflective spheres, 1 cm off the mounting surface.
  markers_target_ = {{0.03, 0.0, 0.01},
                     {-0.03, 0.02, 0.01},
                     {-0.02, -0.03, 0.01},
                     {0.01, 0.035, 0.02},
                     {0.0, 0.0, 0.035}};
}

void TrackerSim::SetRobotPlacement(const Eigen::Isometry3d& T_room_world) {
  if (!T_room_world.matrix().allFinite()) {
    throw std::invalid_argument("TrackerSim::SetRobotPlacement: the placement is not finite");
  }
  const Eigen::Isometry3d T_world_room = T_room_world.inverse();
  for (int c = 0; c < kTrackerCameras; ++c) cameras_[c] = T_world_room * cameras_room_[c];
  T_world_tracker_ = T_world_room * config_.T_world_tracker;
}

Eigen::Isometry3d TrackerSim::TargetInWorld(const mjData* d, TrackerTarget target) const {
  if (target == TrackerTarget::kHead) {
    return PoseFromMj(d->xpos + 3 * head_body_, d->xmat + 9 * head_body_) * config_.T_head_target;
  }
  return PoseFromMj(d->site_xpos + 3 * tcp_site_, d->site_xmat + 9 * tcp_site_) *
         config_.T_tcp_target;
}

Eigen::Isometry3d TrackerSim::TrueTargetPose(const mjData* d, TrackerTarget target) const {
  return T_world_tracker_.inverse() * TargetInWorld(d, target);
}

int TrackerSim::CamerasSeeing(const mjData* d, const Eigen::Isometry3d& T_world_target,
                              int exclude_body) const {
  // Only the robot's own geometry (group 0) occludes.
  const mjtByte robot_only[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  const Eigen::Vector3d normal = T_world_target.linear().col(2);
  int seeing = 0;
  for (int c = 0; c < kTrackerCameras; ++c) {
    if (!config_.camera_enabled[c]) continue;
    int markers = 0;
    for (const auto& m : markers_target_) {
      const Eigen::Vector3d p = T_world_target * m;
      const Eigen::Vector3d to_cam = cameras_[c] - p;
      const double dist = to_cam.norm();
      const Eigen::Vector3d dir = to_cam / dist;
      if (std::acos(std::clamp(normal.dot(dir), -1.0, 1.0)) > config_.max_view_angle) continue;
      int geom = -1;
      const mjtNum hit =
          mj_ray(model_, d, p.data(), dir.data(), robot_only, 1, exclude_body, &geom);
      if (hit >= 0.0 && hit < dist) continue;  // blocked before reaching the camera
      ++markers;
    }
    if (markers >= config_.min_markers) ++seeing;
  }
  return seeing;
}

TrackerMeasurement TrackerSim::Measure(const mjData* d, TrackerTarget target, long frame,
                                       std::mt19937& rng) const {
  TrackerMeasurement m;
  m.timestamp = static_cast<double>(frame) / config_.rate_hz;
  const Eigen::Isometry3d T_world_target = TargetInWorld(d, target);
  // The markers sit on the mounting surface, so rays start outside the body they are on;
  // they may still be blocked by that body's other geoms (e.g. fingers), so no exclusion.
  m.cameras_seeing = CamerasSeeing(d, T_world_target, -1);
  // Noise is drawn for every frame, seen or not, so the streams stay aligned.
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d dt = DrawVector3([&] { return n(rng); });
  const Eigen::Vector3d dr = DrawVector3([&] { return n(rng); });
  m.valid = m.cameras_seeing >= config_.min_cameras;
  Eigen::Isometry3d noise = Eigen::Isometry3d::Identity();
  noise.linear() = RotationExp(config_.rotation_sigma * dr);
  noise.translation() = config_.translation_sigma * dt;
  m.T_tracker_target = T_world_tracker_.inverse() * T_world_target * noise;
  return m;
}

}  // namespace twinbench
