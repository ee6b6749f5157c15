#pragma once
// Any robot's calibration model (issue 15): a KinematicTree measured by an external tracker
// at some frames fixed in its links (a marker's position, or a target's 6-D pose), given
// the joint positions of every sample. The parameters come in groups:
//   base           the tracker-to-root frame T_tracker_root = T0 * D(x)            (6)
//   frames         each measured frame's offset in its link: T_link_frame = T0 * D(x)
//                  (6, a point 3: p = p0 + x)
//   joint_offsets  theta_j = q_j + x                                               (1)
//   dh             modified DH corrections of a joint whose origin is a modified DH row
//                  (kinematics/dh.hpp, Eq. 4.3-4.4): alpha, a and d for a revolute joint
//                  (its theta correction is its joint offset), alpha, a, theta for a
//                  prismatic one (its d is)                                          (3)
//   origins        a joint origin's correction: origin = origin0 * D(x)            (6)
//   compliance     theta_j = q_j + c_j tau_j (Eq. 4.6 with c = 1/K), tau the gravity
//                  load of the tree's inertials (plus a payload) at the logged
//                  configuration, or the logged effort                              (1)
// with D(x) = [R(w), t] for x = [t; w] (w a rotation vector). A mimic joint follows its
// master's deflected position. Residuals: a pose target's [t; w] of T_pred^-1 T_meas (in
// the predicted target frame), a point's p_meas - p_pred (tracker frame); one channel per
// measured frame. It is a ResidualModel (least_squares.hpp), so that the one solver fits
// it.

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/identification/least_squares.hpp"
#include "core/kinematics/dh.hpp"
#include "core/kinematics/kinematic_tree.hpp"

namespace twinbench {

enum class TreeGroup { kBase, kFrames, kJointOffsets, kDh, kOrigins, kCompliance };
inline constexpr TreeGroup kTreeGroups[] = {TreeGroup::kBase,         TreeGroup::kFrames,
                                            TreeGroup::kJointOffsets, TreeGroup::kDh,
                                            TreeGroup::kOrigins,      TreeGroup::kCompliance};
/// base, frames, joint_offsets, dh, origins, compliance.
const char* TreeGroupName(TreeGroup g);
std::optional<TreeGroup> TreeGroupFromName(const std::string& name);
/// Whether the group's parameters belong to joints (a selection may name them).
bool IsJointGroup(TreeGroup g);

/// A frame the tracker measures, fixed in a link.
struct MeasuredFrame {
  std::string name;
  int link = -1;
  bool pose = false;  ///< a 6-D target; else a 3-D point (offset's translation only)
  Eigen::Isometry3d offset = Eigen::Isometry3d::Identity();  ///< T_link_frame, the start
};

struct TreeSample {
  Eigen::VectorXd q;  ///< the tree's variables (rad, m)
  /// Measured effort per variable (Nm, N), NaN where not logged; empty when none is.
  Eigen::VectorXd effort;
  /// Per measured frame, in the tracker frame; nullopt where not seen. A point's
  /// measurement is the translation.
  std::vector<std::optional<Eigen::Isometry3d>> measured;
};

enum class TorqueSource { kGravity, kMeasured };

/// What loads the joints for the compliance group.
struct TreeLoad {
  TorqueSource source = TorqueSource::kGravity;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< root frame, m/s^2
  int payload_link = -1;                                       ///< -1: none
  double payload_mass = 0.0;                                   ///< kg
  Eigen::Vector3d payload_com = Eigen::Vector3d::Zero();       ///< in payload_link (m)
};

/// A group and, for a joint group, the joints it covers (empty: every joint it applies to
/// on the measured frames' chains, root first).
struct GroupSelection {
  TreeGroup group = TreeGroup::kBase;
  std::vector<int> joints;
};

/// Gaussian priors (standard deviations, SI) per group, by quantity; 0: none.
struct GroupPrior {
  double length = 0.0;      ///< m
  double angle = 0.0;       ///< rad
  double compliance = 0.0;  ///< rad/Nm (m/N)
};

struct TreeParameter {
  TreeGroup group = TreeGroup::kBase;
  int joint = -1;  ///< joint groups
  int frame = -1;  ///< frames
  /// base / frames / origins: tx ty tz rx ry rz (0-5); dh: 0 alpha, 1 a, 2 d or theta.
  int component = 0;
  /// base.tx, frame.hand.rz, offset.arm2, dh.alpha.arm3, origin.tz.arm_base, compliance.arm2.
  std::string name;
  std::string unit;          ///< m, rad, rad/Nm, m/N
  double scale = 1.0;        ///< the typical size (SI): 1 mm, 1 mrad, 1 mrad per rms load
  double prior_sigma = 0.0;  ///< SI; 0: none
};

/// The problem without its parameters: the tree, its measured frames, the start of the base
/// frame, the load, the samples.
struct TreeProblem {
  const KinematicTree* tree = nullptr;
  std::vector<MeasuredFrame> frames;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< T_tracker_root, the start
  TreeLoad load;
  std::vector<TreeSample> samples;
};

/// The joints a joint group applies to: offsets and dh movable joints (dh: those whose
/// origin is a modified DH row and whose axis is +z), origins every joint, compliance the
/// variables' revolute and prismatic joints; on the chains of the measured frames' links,
/// root first.
std::vector<int> GroupJoints(const TreeProblem& problem, TreeGroup group);

/// The parameters of the selections, in their order (a confounded parameter gives way to the
/// ones before it). Throws std::invalid_argument naming the joint for a joint the group
/// does not apply to, a joint in both dh and origins, a group selected twice.
std::vector<TreeParameter> TreeParameters(
    const TreeProblem& problem, const std::vector<GroupSelection>& selections,
    const std::vector<std::pair<TreeGroup, GroupPrior>>& priors);

/// D(x) = [R(w), t] for x = [t; w], and its inverse map.
Eigen::Isometry3d Correction(const Eigen::Matrix<double, 6, 1>& x);
Eigen::Matrix<double, 6, 1> CorrectionOf(const Eigen::Isometry3d& D);

class TreeMeasurementModel : public ResidualModel {
 public:
  /// Throws std::invalid_argument for a sample of the wrong size, a measurement list of
  /// the wrong size, or compliance on measured efforts with an effort missing.
  TreeMeasurementModel(const TreeProblem& problem, std::vector<TreeParameter> parameters);

  int NumParameters() const override { return static_cast<int>(parameters_.size()); }
  double Scale(int k) const override { return parameters_[k].scale; }
  double PriorSigma(int k) const override { return parameters_[k].prior_sigma; }
  int NumSamples() const override { return static_cast<int>(problem_.samples.size()); }
  int NumChannels() const override { return static_cast<int>(problem_.frames.size()); }
  int ChannelSize(int channel) const override { return problem_.frames[channel].pose ? 6 : 3; }
  const std::vector<Block>& Blocks() const override { return blocks_; }
  void Residual(int block, const Eigen::VectorXd& x, double* r) const override;
  void Residuals(const Eigen::VectorXd& x, const std::vector<int>& blocks,
                 const std::vector<int>& offset, double* out) const override;
  /// Analytic: every parameter moves the predicted frame by a twist (a rotation about or a
  /// translation along an axis somewhere on its chain), mapped onto the residual exactly to
  /// first order (for a pose: through the SO(3) Jacobians of the residual's log and of the
  /// corrections' rotation vectors).
  bool ResidualJacobian(int block, const Eigen::VectorXd& x, double* r,
                        Eigen::MatrixXd& J) const override;

  const std::vector<TreeParameter>& parameters() const { return parameters_; }
  /// The load on every variable of sample s (gravity or measured).
  const Eigen::VectorXd& Load(int s) const { return load_[s]; }

  /// The model at x: every joint's origin, the base, the frames' offsets, every joint's
  /// position in sample s.
  std::vector<Eigen::Isometry3d> Origins(const Eigen::VectorXd& x) const;
  Eigen::Isometry3d Base(const Eigen::VectorXd& x) const;
  Eigen::Isometry3d FrameOffset(int frame, const Eigen::VectorXd& x) const;
  Eigen::VectorXd JointPositions(int s, const Eigen::VectorXd& x) const;
  /// The predicted T_tracker_frame of frame f in sample s at x.
  Eigen::Isometry3d Predict(int s, int f, const Eigen::VectorXd& x) const;

 private:
  // The predictions of the frames `frames` in sample s, from origins at x.
  void PredictFrames(int s, const Eigen::VectorXd& x, const std::vector<Eigen::Isometry3d>& origins,
                     const Eigen::Isometry3d& base, const std::vector<int>& frames,
                     std::vector<Eigen::Isometry3d>& out) const;
  void BlockResidual(int block, const Eigen::Isometry3d& predicted, double* r) const;

  const TreeProblem& problem_;
  std::vector<TreeParameter> parameters_;
  std::vector<Block> blocks_;
  std::vector<Eigen::VectorXd> load_;
  std::vector<std::vector<int>> chain_;         ///< per frame, the joints from the root
  std::vector<std::optional<DhRow>> dh_;        ///< per joint with dh parameters, its row at x = 0
  std::vector<std::vector<int>> joint_params_;  ///< per joint: its dh / origin parameters
  std::vector<int> base_params_, offset_params_, compliance_params_;
  /// Per joint: the parameters that move its position, with d position / d parameter per
  /// unit load (offsets 1; compliance: the joint's factor on the variable, times the load).
  std::vector<std::vector<std::pair<int, double>>> position_params_;
  std::vector<std::vector<int>> frame_params_;
};

}  // namespace twinbench
