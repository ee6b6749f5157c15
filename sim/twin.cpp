#include "sim/twin.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/kinematics/ik.hpp"
#include "sim/random_streams.hpp"
#include "sim/urdf_kinematics.hpp"

namespace twinbench {

namespace {

Eigen::Isometry3d BodyLocalPose(const mjModel* m, int body) {
  const mjtNum* q = m->body_quat + 4 * body;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  T.translation() =
      Eigen::Vector3d(m->body_pos[3 * body], m->body_pos[3 * body + 1], m->body_pos[3 * body + 2]);
  return T;
}

void WritePose(const Eigen::Isometry3d& T, mjtNum* pos, mjtNum* quat) {
  const Eigen::Quaterniond q(T.linear());
  for (int k = 0; k < 3; ++k) pos[k] = T.translation()[k];
  quat[0] = q.w();
  quat[1] = q.x();
  quat[2] = q.y();
  quat[3] = q.z();
}

// MuJoCo cameras look along their -z with +y up; the sensor's optical frame has z ahead
// and y down: the two differ by a half turn about x.
Eigen::Isometry3d OpticalToMujocoCamera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  return T;
}

bool Near(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tol) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < tol;
}

}  // namespace

Twin::Twin(const std::string& mjcf_path, const RobotKinematics& nominal,
           const KinematicErrors& errors, const JointStiffness& stiffness,
           const SensorNoiseConfig& sensor_noise, const EquilibriumSettings& settings)
    : nominal_(nominal),
      true_(ApplyKinematicErrors(nominal, errors)),
      stiffness_(stiffness),
      sensor_noise_(sensor_noise),
      settings_(settings),
      model_(LoadMjcf(mjcf_path)),
      data_(MakeData(model_.get())) {
  mjModel* m = model_.get();
  for (int i = 0; i < kArmDof; ++i) {
    if (!(stiffness_.k_nominal[i] > 0.0) || !(stiffness_.k_true[i] > 0.0) ||
        !(stiffness_.k_lateral[i] >= 0.0)) {
      throw std::invalid_argument("Twin: stiffness of joint " + std::to_string(i + 1) +
                                  " must be > 0 (gear) and >= 0 (lateral)");
    }
  }
  const int torso = RequireId(m, mjOBJ_JOINT, "torso_yaw");
  torso_qpos_ = m->jnt_qposadr[torso];
  torso_dof_ = m->jnt_dofadr[torso];
  head_qpos_[0] = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "head_pan")];
  head_qpos_[1] = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "head_tilt")];
  for (int i = 0; i < kArmDof; ++i) {
    arm_joint_[i] = RequireId(m, mjOBJ_JOINT, "arm" + std::to_string(i + 1));
    arm_qpos_[i] = m->jnt_qposadr[arm_joint_[i]];
    arm_dof_[i] = m->jnt_dofadr[arm_joint_[i]];
    arm_body_[i] = RequireId(m, mjOBJ_BODY, "link" + std::to_string(i + 1));
    if (m->jnt_bodyid[arm_joint_[i]] != arm_body_[i]) {
      throw std::runtime_error(mjcf_path + ": joint arm" + std::to_string(i + 1) +
                               " is not on body link" + std::to_string(i + 1));
    }
  }
  tcp_site_ = RequireId(m, mjOBJ_SITE, "tcp");
  sensor_site_ = RequireId(m, mjOBJ_SITE, "sensor");
  const int arm_base = RequireId(m, mjOBJ_BODY, "arm_base");
  const int head_base = RequireId(m, mjOBJ_BODY, "head_base");
  const int head = RequireId(m, mjOBJ_BODY, "head");
  const int cam_left = RequireId(m, mjOBJ_CAMERA, "left");
  const int cam_right = RequireId(m, mjOBJ_CAMERA, "right");

  // The MJCF must describe the nominal robot before the truth is written into it.
  auto check = [&](bool ok, const std::string& what) {
    if (!ok) {
      throw std::runtime_error(mjcf_path + ": " + what +
                               " does not match the nominal kinematics (URDF / Table 4.1)");
    }
  };
  for (int i = 0; i < kArmDof; ++i) {
    check(Near(BodyLocalPose(m, arm_body_[i]), DhFixedPart(nominal_.arm_dh[i]), 1e-9),
          "body link" + std::to_string(i + 1));
  }
  check(Near(BodyLocalPose(m, arm_base), nominal_.T_torso_armbase, 1e-9), "body arm_base");
  check(Near(BodyLocalPose(m, head_base), nominal_.T_torso_headbase, 1e-9), "body head_base");
  check(m->cam_bodyid[cam_left] == head && m->cam_bodyid[cam_right] == head,
        "the cameras' parent body");
  check(m->site_bodyid[tcp_site_] == arm_body_[kArmDof - 1], "the tcp site's body");
  hand_mass_ = m->body_mass[arm_body_[kArmDof - 1]];
  hand_com_ = Eigen::Map<const Eigen::Vector3d>(m->body_ipos + 3 * arm_body_[kArmDof - 1]);
  frames_.push_back(m->body_sameframe[arm_body_[kArmDof - 1]]);
  for (int g = 0; g < m->ngeom; ++g) frames_.push_back(m->geom_sameframe[g]);
  for (int s = 0; s < m->nsite; ++s) frames_.push_back(m->site_sameframe[s]);

  // Write the true rigid geometry: links (offsets, d and a errors), docking, extrinsics.
  for (int i = 0; i < kArmDof; ++i) {
    WritePose(DhFixedPart(true_.arm_dh[i]), m->body_pos + 3 * arm_body_[i],
              m->body_quat + 4 * arm_body_[i]);
  }
  WritePose(true_.T_torso_armbase, m->body_pos + 3 * arm_base, m->body_quat + 4 * arm_base);
  const Eigen::Isometry3d T_head_left = true_.T_head_sensor * OpticalToMujocoCamera();
  const Eigen::Isometry3d T_head_right = true_.T_head_sensor *
                                         Eigen::Translation3d(true_.baseline, 0.0, 0.0) *
                                         OpticalToMujocoCamera();
  WritePose(T_head_left, m->cam_pos + 3 * cam_left, m->cam_quat + 4 * cam_left);
  WritePose(T_head_right, m->cam_pos + 3 * cam_right, m->cam_quat + 4 * cam_right);
  WritePose(true_.T_head_sensor, m->site_pos + 3 * sensor_site_, m->site_quat + 4 * sensor_site_);
  WritePose(true_.T_flange_tcp, m->site_pos + 3 * tcp_site_, m->site_quat + 4 * tcp_site_);
  // Statics only: no contacts, no velocities.
  m->opt.disableflags |= mjDSBL_CONTACT;
}

void Twin::SetState(const RobotConfiguration& q,
                    const std::array<Eigen::Vector2d, kArmDof>& lateral) {
  mjModel* m = model_.get();
  mjData* d = data_.get();
  d->qpos[torso_qpos_] = q.torso_yaw;
  for (int i = 0; i < kHeadDof; ++i) d->qpos[head_qpos_[i]] = q.head[i];
  for (int i = 0; i < kArmDof; ++i) {
    d->qpos[arm_qpos_[i]] = q.arm[i];
    // Lateral compliance: rotate the link about its joint frame's x and y before the joint.
    const Eigen::Isometry3d T_fixed = DhFixedPart(true_.arm_dh[i]);
    Eigen::Isometry3d T = T_fixed;
    T.linear() = T_fixed.linear() * RotationExp({lateral[i].x(), lateral[i].y(), 0.0});
    WritePose(T, m->body_pos + 3 * arm_body_[i], m->body_quat + 4 * arm_body_[i]);
  }
  mju_zero(d->qvel, m->nv);
  mju_zero(d->ctrl, m->nu);
  mj_forward(m, d);
}

void Twin::SetPayload(double kg, const Eigen::Vector3d& offset_tcp) {
  if (!std::isfinite(kg) || kg < 0.0) {
    throw std::invalid_argument("Twin::SetPayload: the mass must be >= 0 kg, got " +
                                std::to_string(kg));
  }
  if (!offset_tcp.allFinite()) {
    throw std::invalid_argument("Twin::SetPayload: the offset must be finite");
  }
  mjModel* m = model_.get();
  const int body = arm_body_[kArmDof - 1];
  // The mass's position in the link's frame: the TCP site's pose applied to the offset.
  const Eigen::Quaterniond q(m->site_quat[4 * tcp_site_], m->site_quat[4 * tcp_site_ + 1],
                             m->site_quat[4 * tcp_site_ + 2], m->site_quat[4 * tcp_site_ + 3]);
  const Eigen::Vector3d at =
      Eigen::Vector3d(m->site_pos[3 * tcp_site_], m->site_pos[3 * tcp_site_ + 1],
                      m->site_pos[3 * tcp_site_ + 2]) +
      q.normalized() * offset_tcp;
  const double mass = hand_mass_ + kg;
  // kg = 0 restores the link exactly.
  const Eigen::Vector3d com = kg == 0.0 ? hand_com_ : (hand_mass_ * hand_com_ + kg * at) / mass;
  const double delta = mass - m->body_mass[body];
  m->body_mass[body] = mass;
  for (int k = 0; k < 3; ++k) m->body_ipos[3 * body + k] = com[k];
  // The compiler marks geoms and sites that sit at the link's inertial frame (sameframe 2)
  // and places them at its centre of mass: with a payload they keep their own pose.
  auto unmark = [&](mjtByte flag, int owner) -> mjtByte {
    return kg != 0.0 && owner == body && flag == 2 ? 0 : flag;
  };
  m->body_sameframe[body] = kg == 0.0 ? frames_[0] : 0;
  for (int g = 0; g < m->ngeom; ++g) {
    m->geom_sameframe[g] = unmark(frames_[1 + g], m->geom_bodyid[g]);
  }
  for (int s = 0; s < m->nsite; ++s) {
    m->site_sameframe[s] = unmark(frames_[1 + m->ngeom + s], m->site_bodyid[s]);
  }
  // The subtree masses (mj_setConst's) of the link and every body above it.
  for (int b = body; b > 0; b = m->body_parentid[b]) m->body_subtreemass[b] += delta;
  m->body_subtreemass[0] += delta;
  payload_ = kg;
}

ArmVector Twin::GravityTorques() const {
  // At rest qfrc_bias is the generalized force that cancels gravity; the link's load on
  // the gear in the sign of Eq. 4.6 (theta = delta + tau / K) is its negative.
  ArmVector tau;
  for (int i = 0; i < kArmDof; ++i) tau[i] = -data_->qfrc_bias[arm_dof_[i]];
  return tau;
}

std::array<Eigen::Vector2d, kArmDof> Twin::LateralDeflections() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  std::array<Eigen::Vector2d, kArmDof> out{};
  const Eigen::Vector3d g(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
  for (int i = 0; i < kArmDof; ++i) {
    if (stiffness_.k_lateral[i] <= 0.0) {
      out[i].setZero();
      continue;
    }
    const int b = arm_body_[i];
    const int parent = m->body_parentid[b];
    // Gravity moment of everything distal to joint i about its anchor (world frame).
    const Eigen::Vector3d com(d->subtree_com + 3 * b);
    const Eigen::Vector3d anchor(d->xanchor + 3 * arm_joint_[i]);
    const Eigen::Vector3d moment = (com - anchor).cross(m->body_subtreemass[b] * g);
    // In the undeflected joint frame (parent frame * fixed DH part): x, y are lateral.
    const Eigen::Matrix3d R_parent =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * parent);
    const Eigen::Matrix3d R_joint = R_parent * DhFixedPart(true_.arm_dh[i]).linear();
    const Eigen::Vector3d local = R_joint.transpose() * moment;
    out[i] = local.head<2>() / stiffness_.k_lateral[i];
  }
  return out;
}

HeldPose Twin::Hold(const RobotConfiguration& commanded, std::mt19937& rng) {
  for (int i = 0; i < kArmDof; ++i) {
    const double q = commanded.arm[i];
    if (!std::isfinite(q) || q < nominal_.arm_lower[i] - 1e-9 || q > nominal_.arm_upper[i] + 1e-9) {
      std::ostringstream msg;
      msg << "Twin::Hold: arm joint " << i + 1 << " commanded to " << q * 180.0 / M_PI
          << " deg, outside its limits [" << nominal_.arm_lower[i] * 180.0 / M_PI << ", "
          << nominal_.arm_upper[i] * 180.0 / M_PI << "] deg";
      throw std::invalid_argument(msg.str());
    }
  }
  for (int i = 0; i < kHeadDof; ++i) {
    const double q = commanded.head[i];
    if (!std::isfinite(q) || q < nominal_.head_lower[i] - 1e-9 ||
        q > nominal_.head_upper[i] + 1e-9) {
      throw std::invalid_argument("Twin::Hold: head joint " + std::to_string(i + 1) +
                                  " commanded outside its limits");
    }
  }
  if (!std::isfinite(commanded.torso_yaw)) {
    throw std::invalid_argument("Twin::Hold: torso yaw is not finite");
  }

  HeldPose h;
  h.commanded = commanded;
  const ArmVector compliance_gap =
      stiffness_.k_true.cwiseInverse() - stiffness_.k_nominal.cwiseInverse();

  // Static equilibrium by fixed-point iteration on the true link angles:
  // theta = q_cmd + tau(theta) (1/K_true - 1/K_nom), lateral = moment(theta) / K_lateral.
  RobotConfiguration theta = commanded;
  std::array<Eigen::Vector2d, kArmDof> lateral{};
  for (auto& l : lateral) l.setZero();
  for (int it = 0; it < settings_.max_iterations; ++it) {
    SetState(theta, lateral);
    const ArmVector tau = GravityTorques();
    const auto lateral_new = LateralDeflections();
    const ArmVector arm_new = commanded.arm + tau.cwiseProduct(compliance_gap);
    double change = (arm_new - theta.arm).cwiseAbs().maxCoeff();
    for (int i = 0; i < kArmDof; ++i) {
      change = std::max(change, (lateral_new[i] - lateral[i]).cwiseAbs().maxCoeff());
    }
    theta.arm = arm_new;
    lateral = lateral_new;
    h.equilibrium_iterations = it + 1;
    if (change < settings_.tolerance) {
      h.equilibrium_converged = true;
      break;
    }
  }
  SetState(theta, lateral);
  h.truth = theta;
  h.lateral = lateral;
  h.torques = GravityTorques();
  h.motor_angles = commanded.arm - h.torques.cwiseQuotient(stiffness_.k_nominal);

  // What the robot measures, and what the nominal model makes of it (Eq. 4.6).
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < kArmDof; ++i) {
    h.measured_motor_angles[i] = h.motor_angles[i] + sensor_noise_.motor_angle_sigma * n(rng);
    h.measured_torques[i] = h.torques[i] + sensor_noise_.torque_sigma * n(rng);
  }
  h.nominal_estimate = commanded;
  h.nominal_estimate.arm =
      FlexibleJointLinkAngles(h.measured_motor_angles, h.measured_torques, stiffness_.k_nominal);

  const mjData* d = data_.get();
  h.T_world_tcp_true = PoseFromMj(d->site_xpos + 3 * tcp_site_, d->site_xmat + 9 * tcp_site_);
  h.T_world_sensor_true =
      PoseFromMj(d->site_xpos + 3 * sensor_site_, d->site_xmat + 9 * sensor_site_);
  h.T_sensor_tcp_true = h.T_world_sensor_true.inverse() * h.T_world_tcp_true;
  const RobotFrames fk = ComputeFrames(nominal_, h.nominal_estimate);
  h.T_world_tcp_fk = fk.T_world_tcp;
  h.T_world_sensor_fk = fk.T_world_sensor;
  h.T_sensor_tcp_fk = fk.T_sensor_tcp;
  h.tcp_error_world = ComputePoseError(h.T_world_tcp_true, h.T_world_tcp_fk);
  h.tcp_error_sensor = ComputePoseError(h.T_sensor_tcp_true, h.T_sensor_tcp_fk);
  return h;
}

Twin MakeTwin(const Scenario& scenario) {
  const UrdfKinematics urdf = UrdfKinematics::Load(scenario.urdf_path);
  return Twin(scenario.mjcf_path, NominalKinematicsFromUrdf(urdf), scenario.errors,
              scenario.stiffness, scenario.sensor_noise);
}

RobotConfiguration CommandedConfiguration(const Scenario& scenario, int pose_index,
                                          const RobotKinematics& nominal) {
  if (pose_index < 0 || pose_index >= static_cast<int>(scenario.poses.size())) {
    throw std::out_of_range(scenario.path + ": no pose " + std::to_string(pose_index) +
                            " (the scenario has " + std::to_string(scenario.poses.size()) + ")");
  }
  const PoseConfig& p = scenario.poses[pose_index];
  RobotConfiguration c;
  c.torso_yaw = scenario.environment.torso_yaw;
  c.head = p.head;
  if (p.arm) {
    c.arm = *p.arm;
    return c;
  }
  // IK on the nominal model for the TCP target in the nominal sensor frame; the random
  // null-space preference comes from a stream of its own for (seed, pose).
  const RobotFrames f = ComputeFrames(nominal, c);
  const Eigen::Isometry3d target = f.T_world_armbase.inverse() * f.T_world_sensor * *p.T_sensor_tcp;
  std::mt19937 rng =
      PoseStreamRng(scenario.seed, static_cast<unsigned>(pose_index), PoseStream::kIk);
  const IkResult ik = SolveArmIk(nominal, target, rng, IkSettings{}, p.ik_preferred);
  if (!ik.converged) {
    std::ostringstream msg;
    msg << scenario.path << ": poses[" << pose_index
        << "].tcp_in_sensor: the arm cannot reach this TCP pose (IK left "
        << ik.position_error * 1e3 << " mm / " << ik.rotation_error * 180.0 / M_PI << " deg after "
        << ik.starts << " starts)";
    throw std::runtime_error(msg.str());
  }
  c.arm = ik.q;
  return c;
}

}  // namespace twinbench
