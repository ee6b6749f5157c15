#include "core/identification/tree_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/identification/kinematic_identification.hpp"
#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kLengthScale = 1e-3;  // 1 mm
constexpr double kAngleScale = 1e-3;   // 1 mrad
constexpr const char* kAxes[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};

struct GroupInfo {
  TreeGroup group;
  const char* name;
  bool joints;
};
constexpr std::array<GroupInfo, 6> kGroupInfo = {{
    {TreeGroup::kBase, "base", false},
    {TreeGroup::kFrames, "frames", false},
    {TreeGroup::kJointOffsets, "joint_offsets", true},
    {TreeGroup::kDh, "dh", true},
    {TreeGroup::kOrigins, "origins", true},
    {TreeGroup::kCompliance, "compliance", true},
}};

const GroupInfo& InfoOf(TreeGroup g) {
  for (const GroupInfo& i : kGroupInfo) {
    if (i.group == g) return i;
  }
  throw std::logic_error("unknown parameter group");
}

bool IsMovable(const TreeJoint& j) { return j.type != JointType::kFixed; }
bool IsPrismatic(const TreeJoint& j) { return j.type == JointType::kPrismatic; }

// A joint whose origin is a modified DH row and which turns or slides along its z.
bool HasDhRow(const TreeJoint& j) {
  return IsMovable(j) && (j.axis - Eigen::Vector3d::UnitZ()).norm() < 1e-12 &&
         DhRowOf(j.origin).has_value();
}

// The joints on the measured frames' chains, root first, each once.
std::vector<int> ChainJoints(const TreeProblem& p) {
  std::vector<int> joints;
  std::vector<bool> seen(p.tree->joints().size(), false);
  for (const MeasuredFrame& f : p.frames) {
    for (int j : p.tree->Chain(f.link)) {
      if (!seen[j]) joints.push_back(j), seen[j] = true;
    }
  }
  // Root first: a joint's chain position (its depth) orders them, ties by index.
  std::vector<std::size_t> depth(p.tree->joints().size(), 0);
  for (int j : joints)
    depth[j] = p.tree->Chain(p.tree->LinkIndex(p.tree->joints()[j].child)).size();
  std::stable_sort(joints.begin(), joints.end(), [&](int a, int b) {
    return depth[a] != depth[b] ? depth[a] < depth[b] : a < b;
  });
  return joints;
}

bool Applies(const KinematicTree& tree, TreeGroup g, int joint) {
  const TreeJoint& j = tree.joints()[joint];
  switch (g) {
    case TreeGroup::kJointOffsets:
      return IsMovable(j);
    case TreeGroup::kDh:
      return HasDhRow(j);
    case TreeGroup::kOrigins:
      return true;
    case TreeGroup::kCompliance:
      return IsMovable(j) && tree.VariableOf(joint).has_value();
    default:
      return false;
  }
}

const char* WhyNot(TreeGroup g) {
  switch (g) {
    case TreeGroup::kJointOffsets:
      return "it is fixed";
    case TreeGroup::kDh:
      return "it is fixed, its axis is not +z, or its origin is not a modified DH row "
             "Rx(alpha) Tx(a) Rz(theta) Tz(d) (use origins)";
    case TreeGroup::kCompliance:
      return "it is fixed or a mimic (its master's compliance deflects it)";
    default:
      return "";
  }
}

// The RMS load of every variable over the samples.
Eigen::VectorXd RmsLoads(const std::vector<Eigen::VectorXd>& loads, int n) {
  Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
  for (const Eigen::VectorXd& l : loads) s += l.cwiseAbs2();
  if (!loads.empty()) s /= static_cast<double>(loads.size());
  return s.cwiseSqrt();
}

std::vector<Eigen::VectorXd> LoadsOf(const TreeProblem& p) {
  const KinematicTree& tree = *p.tree;
  std::vector<Eigen::VectorXd> loads;
  loads.reserve(p.samples.size());
  for (std::size_t s = 0; s < p.samples.size(); ++s) {
    const TreeSample& sample = p.samples[s];
    if (p.load.source == TorqueSource::kMeasured) {
      loads.push_back(sample.effort.size() == tree.NumVariables()
                          ? sample.effort
                          : Eigen::VectorXd::Constant(tree.NumVariables(), NAN));
    } else {
      loads.push_back(tree.GravityLoad(sample.q, p.load.gravity, p.load.payload_link,
                                       p.load.payload_mass, p.load.payload_com));
    }
  }
  return loads;
}

double PriorOf(const std::vector<std::pair<TreeGroup, GroupPrior>>& priors, TreeGroup g,
               const std::string& unit) {
  for (const auto& [group, prior] : priors) {
    if (group != g) continue;
    if (unit == "m") return prior.length;
    if (unit == "rad") return prior.angle;
    return prior.compliance;
  }
  return 0.0;
}

Eigen::Matrix<double, 6, 1> Six(const Eigen::VectorXd& x, const std::vector<int>& params,
                                const std::vector<TreeParameter>& all) {
  Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k : params) v[all[k].component] += x[k];
  return v;
}

Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d H;
  H << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return H;
}

// SO(3)'s right Jacobian: RotationExp(w + d) ~ RotationExp(w) RotationExp(Jr(w) d).
Eigen::Matrix3d RightJacobian(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const Eigen::Matrix3d H = Hat(w);
  if (t < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * H + H * H / 6.0;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / (t * t) * H +
         (t - std::sin(t)) / (t * t * t) * H * H;
}

// The inverse of SO(3)'s left Jacobian: log(Exp(d) R) ~ log(R) + JlInv(log R) d.
Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  const Eigen::Matrix3d H = Hat(phi);
  const double c =
      t < 1e-6 ? 1.0 / 12.0 : 1.0 / (t * t) - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t));
  return Eigen::Matrix3d::Identity() - 0.5 * H + c * H * H;
}

// A spatial twist (tracker frame): a point p moves by v + w x p.
struct Twist {
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
};
Twist Rotation(const Eigen::Vector3d& axis, const Eigen::Vector3d& through) {
  return {through.cross(axis), axis};
}
Twist Translation(const Eigen::Vector3d& axis) { return {axis, Eigen::Vector3d::Zero()}; }

// The twists of a correction T0 * [R(w), t] by each of its 6 components, at the frame
// T = A * T0 * Correction (A: the frame T0 is given in), from `first` component on.
void CorrectionTwists(const Eigen::Isometry3d& A_T0, const Eigen::Isometry3d& T,
                      const Eigen::Vector3d& w, const std::vector<int>& params,
                      const std::vector<TreeParameter>& all,
                      std::vector<std::pair<int, Twist>>& out) {
  if (params.empty()) return;
  const Eigen::Matrix3d Jr = RightJacobian(w);
  for (int k : params) {
    const int c = all[k].component;
    if (c < 3) {
      out.emplace_back(k, Translation(A_T0.linear().col(c)));
    } else {
      out.emplace_back(k, Rotation(T.linear() * Jr.col(c - 3), T.translation()));
    }
  }
}

}  // namespace

const char* TreeGroupName(TreeGroup g) { return InfoOf(g).name; }

std::optional<TreeGroup> TreeGroupFromName(const std::string& name) {
  for (const GroupInfo& i : kGroupInfo) {
    if (name == i.name) return i.group;
  }
  return std::nullopt;
}

bool IsJointGroup(TreeGroup g) { return InfoOf(g).joints; }

Eigen::Isometry3d Correction(const Eigen::Matrix<double, 6, 1>& x) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = RotationExp(x.tail<3>());
  D.translation() = x.head<3>();
  return D;
}

Eigen::Matrix<double, 6, 1> CorrectionOf(const Eigen::Isometry3d& D) {
  Eigen::Matrix<double, 6, 1> x;
  x << D.translation(), RotationLog(D.linear());
  return x;
}

std::vector<int> GroupJoints(const TreeProblem& problem, TreeGroup group) {
  std::vector<int> out;
  for (int j : ChainJoints(problem)) {
    if (Applies(*problem.tree, group, j)) out.push_back(j);
  }
  return out;
}

std::vector<TreeParameter> TreeParameters(
    const TreeProblem& problem, const std::vector<GroupSelection>& selections,
    const std::vector<std::pair<TreeGroup, GroupPrior>>& priors) {
  const KinematicTree& tree = *problem.tree;
  std::vector<TreeParameter> out;
  std::vector<bool> selected(kGroupInfo.size(), false);
  std::vector<int> geometry_group(tree.joints().size(), -1);  // dh or origins, per joint
  const Eigen::VectorXd rms_load = RmsLoads(LoadsOf(problem), tree.NumVariables());
  double max_rms_load = 0.0;
  for (int v = 0; v < rms_load.size(); ++v) {
    if (std::isfinite(rms_load[v])) max_rms_load = std::max(max_rms_load, rms_load[v]);
  }
  auto add = [&](TreeParameter p) {
    p.prior_sigma = PriorOf(priors, p.group, p.unit);
    out.push_back(std::move(p));
  };
  for (const GroupSelection& sel : selections) {
    const int gi = static_cast<int>(sel.group);
    if (selected[gi]) {
      throw std::invalid_argument(std::string("group ") + TreeGroupName(sel.group) +
                                  " selected twice");
    }
    selected[gi] = true;
    if (!IsJointGroup(sel.group) && !sel.joints.empty()) {
      throw std::invalid_argument(std::string("group ") + TreeGroupName(sel.group) +
                                  " takes no joints");
    }
    const std::string g = TreeGroupName(sel.group);
    if (sel.group == TreeGroup::kBase) {
      for (int c = 0; c < 6; ++c) {
        add({sel.group, -1, -1, c, std::string("base.") + kAxes[c], c < 3 ? "m" : "rad",
             c < 3 ? kLengthScale : kAngleScale, 0.0});
      }
      continue;
    }
    if (sel.group == TreeGroup::kFrames) {
      for (std::size_t f = 0; f < problem.frames.size(); ++f) {
        const int n = problem.frames[f].pose ? 6 : 3;
        for (int c = 0; c < n; ++c) {
          add({sel.group, -1, static_cast<int>(f), c,
               "frame." + problem.frames[f].name + "." + kAxes[c], c < 3 ? "m" : "rad",
               c < 3 ? kLengthScale : kAngleScale, 0.0});
        }
      }
      continue;
    }
    const std::vector<int> joints =
        sel.joints.empty() ? GroupJoints(problem, sel.group) : sel.joints;
    for (int j : joints) {
      const TreeJoint& joint = tree.joints().at(j);
      if (!Applies(tree, sel.group, j)) {
        throw std::invalid_argument("joint '" + joint.name + "' cannot take " + g + ": " +
                                    WhyNot(sel.group));
      }
      if (std::count(joints.begin(), joints.end(), j) > 1) {
        throw std::invalid_argument("joint '" + joint.name + "' named twice in " + g);
      }
      const bool prismatic = IsPrismatic(joint);
      const char* pos_unit = prismatic ? "m" : "rad";
      switch (sel.group) {
        case TreeGroup::kJointOffsets:
          add({sel.group, j, -1, 0, "offset." + joint.name, pos_unit,
               prismatic ? kLengthScale : kAngleScale, 0.0});
          break;
        case TreeGroup::kCompliance: {
          // A load at the level of rounding (a vertical axis's gravity torque, ~1e-15 of the
          // others) is none: the scale 1 rad/Nm then shows the compliance unseen, where
          // typical / load would call a change of 1e12 rad/Nm typical.
          const double load = rms_load[*tree.VariableOf(j)];
          const double typical = prismatic ? kLengthScale : kAngleScale;
          const bool loaded = std::isfinite(load) && load > 1e-9 * std::max(1.0, max_rms_load);
          add({sel.group, j, -1, 0, "compliance." + joint.name, prismatic ? "m/N" : "rad/Nm",
               loaded ? typical / load : 1.0, 0.0});
          break;
        }
        case TreeGroup::kDh:
        case TreeGroup::kOrigins: {
          if (geometry_group[j] >= 0) {
            throw std::invalid_argument("joint '" + joint.name + "' in both dh and origins");
          }
          geometry_group[j] = gi;
          if (sel.group == TreeGroup::kDh) {
            const char* names[3] = {"alpha", "a", prismatic ? "theta" : "d"};
            const bool length[3] = {false, true, !prismatic};
            for (int c = 0; c < 3; ++c) {
              add({sel.group, j, -1, c, std::string("dh.") + names[c] + "." + joint.name,
                   length[c] ? "m" : "rad", length[c] ? kLengthScale : kAngleScale, 0.0});
            }
          } else {
            for (int c = 0; c < 6; ++c) {
              add({sel.group, j, -1, c, std::string("origin.") + kAxes[c] + "." + joint.name,
                   c < 3 ? "m" : "rad", c < 3 ? kLengthScale : kAngleScale, 0.0});
            }
          }
          break;
        }
        default:
          break;
      }
    }
  }
  return out;
}

TreeMeasurementModel::TreeMeasurementModel(const TreeProblem& problem,
                                           std::vector<TreeParameter> parameters)
    : problem_(problem), parameters_(std::move(parameters)) {
  const KinematicTree& tree = *problem.tree;
  const std::size_t F = problem.frames.size();
  for (std::size_t s = 0; s < problem.samples.size(); ++s) {
    const TreeSample& sample = problem.samples[s];
    if (sample.q.size() != tree.NumVariables()) {
      throw std::invalid_argument("sample " + std::to_string(s) + ": " +
                                  std::to_string(sample.q.size()) + " joint values for " +
                                  std::to_string(tree.NumVariables()) + " variables");
    }
    if (sample.measured.size() != F) {
      throw std::invalid_argument("sample " + std::to_string(s) + ": " +
                                  std::to_string(sample.measured.size()) + " measurements for " +
                                  std::to_string(F) + " frames");
    }
    for (std::size_t f = 0; f < F; ++f) {
      if (sample.measured[f]) blocks_.push_back({static_cast<int>(s), static_cast<int>(f)});
    }
  }
  load_ = LoadsOf(problem);
  position_params_.assign(tree.joints().size(), {});
  const Eigen::VectorXd at_zero = tree.JointPositions(Eigen::VectorXd::Zero(tree.NumVariables()));
  for (const MeasuredFrame& f : problem.frames) chain_.push_back(tree.Chain(f.link));
  dh_.assign(tree.joints().size(), std::nullopt);
  joint_params_.assign(tree.joints().size(), {});
  frame_params_.assign(F, {});
  for (std::size_t k = 0; k < parameters_.size(); ++k) {
    const TreeParameter& p = parameters_[k];
    const int ki = static_cast<int>(k);
    switch (p.group) {
      case TreeGroup::kBase:
        base_params_.push_back(ki);
        break;
      case TreeGroup::kFrames:
        frame_params_.at(p.frame).push_back(ki);
        break;
      case TreeGroup::kJointOffsets:
        offset_params_.push_back(ki);
        position_params_.at(p.joint).emplace_back(ki, 1.0);
        break;
      case TreeGroup::kCompliance: {
        compliance_params_.push_back(ki);
        const Eigen::VectorXd unit = tree.JointPositions(
            Eigen::VectorXd::Unit(tree.NumVariables(), *tree.VariableOf(p.joint)));
        for (std::size_t j = 0; j < tree.joints().size(); ++j) {
          const double factor = unit[j] - at_zero[j];
          if (factor != 0.0) position_params_[j].emplace_back(ki, factor);
        }
        if (problem.load.source != TorqueSource::kMeasured) break;
        const int v = *tree.VariableOf(p.joint);
        for (std::size_t s = 0; s < load_.size(); ++s) {
          if (!std::isfinite(load_[s][v])) {
            throw std::invalid_argument("sample " + std::to_string(s) + ": no effort of joint '" +
                                        tree.joints()[p.joint].name + "' for its compliance");
          }
        }
        break;
      }
      case TreeGroup::kDh:
        dh_.at(p.joint) = DhRowOf(tree.joints()[p.joint].origin);
        joint_params_[p.joint].push_back(ki);
        break;
      case TreeGroup::kOrigins:
        joint_params_.at(p.joint).push_back(ki);
        break;
    }
  }
}

std::vector<Eigen::Isometry3d> TreeMeasurementModel::Origins(const Eigen::VectorXd& x) const {
  const std::vector<TreeJoint>& joints = problem_.tree->joints();
  std::vector<Eigen::Isometry3d> origins(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const std::vector<int>& params = joint_params_[j];
    if (params.empty()) {
      origins[j] = joints[j].origin;
    } else if (dh_[j]) {
      DhRow row = *dh_[j];
      for (int k : params) {
        const int c = parameters_[k].component;
        if (c == 0) row.alpha += x[k];
        if (c == 1) row.a += x[k];
        if (c == 2) (IsPrismatic(joints[j]) ? row.theta_offset : row.d) += x[k];
      }
      origins[j] = DhFixedPart(row);
    } else {
      origins[j] = joints[j].origin * Correction(Six(x, params, parameters_));
    }
  }
  return origins;
}

Eigen::Isometry3d TreeMeasurementModel::Base(const Eigen::VectorXd& x) const {
  return problem_.base * Correction(Six(x, base_params_, parameters_));
}

Eigen::Isometry3d TreeMeasurementModel::FrameOffset(int frame, const Eigen::VectorXd& x) const {
  const MeasuredFrame& f = problem_.frames[frame];
  const Eigen::Matrix<double, 6, 1> d = Six(x, frame_params_[frame], parameters_);
  if (f.pose) return f.offset * Correction(d);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = f.offset.translation() + d.head<3>();
  return T;
}

Eigen::VectorXd TreeMeasurementModel::JointPositions(int s, const Eigen::VectorXd& x) const {
  const KinematicTree& tree = *problem_.tree;
  Eigen::VectorXd q = problem_.samples[s].q;
  for (int k : compliance_params_) {
    const int v = *tree.VariableOf(parameters_[k].joint);
    q[v] += x[k] * load_[s][v];
  }
  Eigen::VectorXd pos = tree.JointPositions(q);
  for (int k : offset_params_) pos[parameters_[k].joint] += x[k];
  return pos;
}

void TreeMeasurementModel::PredictFrames(int s, const Eigen::VectorXd& x,
                                         const std::vector<Eigen::Isometry3d>& origins,
                                         const Eigen::Isometry3d& base,
                                         const std::vector<int>& frames,
                                         std::vector<Eigen::Isometry3d>& out) const {
  const KinematicTree& tree = *problem_.tree;
  const Eigen::VectorXd pos = JointPositions(s, x);
  out.resize(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const int f = frames[i];
    Eigen::Isometry3d T = base;
    for (int j : chain_[f]) T = T * origins[j] * tree.Motion(j, pos[j]);
    out[i] = T * FrameOffset(f, x);
  }
}

Eigen::Isometry3d TreeMeasurementModel::Predict(int s, int f, const Eigen::VectorXd& x) const {
  std::vector<Eigen::Isometry3d> out;
  PredictFrames(s, x, Origins(x), Base(x), {f}, out);
  return out[0];
}

void TreeMeasurementModel::BlockResidual(int block, const Eigen::Isometry3d& predicted,
                                         double* r) const {
  const Block& b = blocks_[block];
  const Eigen::Isometry3d& measured = *problem_.samples[b.sample].measured[b.channel];
  if (problem_.frames[b.channel].pose) {
    const Vector6d v = PoseResidual(predicted, measured);
    std::copy(v.data(), v.data() + 6, r);
  } else {
    const Eigen::Vector3d v = measured.translation() - predicted.translation();
    std::copy(v.data(), v.data() + 3, r);
  }
}

void TreeMeasurementModel::Residual(int block, const Eigen::VectorXd& x, double* r) const {
  BlockResidual(block, Predict(blocks_[block].sample, blocks_[block].channel, x), r);
}

void TreeMeasurementModel::Residuals(const Eigen::VectorXd& x, const std::vector<int>& blocks,
                                     const std::vector<int>& offset, double* out) const {
  const std::vector<Eigen::Isometry3d> origins = Origins(x);
  const Eigen::Isometry3d base = Base(x);
  std::vector<Eigen::Isometry3d> predicted;
  // The blocks of one sample are consecutive: its joint positions are computed once.
  for (std::size_t i = 0; i < blocks.size();) {
    const int s = blocks_[blocks[i]].sample;
    std::size_t end = i;
    std::vector<int> frames;
    while (end < blocks.size() && blocks_[blocks[end]].sample == s) {
      frames.push_back(blocks_[blocks[end]].channel);
      ++end;
    }
    PredictFrames(s, x, origins, base, frames, predicted);
    for (std::size_t k = i; k < end; ++k) {
      BlockResidual(blocks[k], predicted[k - i], out + offset[k]);
    }
    i = end;
  }
}

bool TreeMeasurementModel::ResidualJacobian(int block, const Eigen::VectorXd& x, double* r,
                                            Eigen::MatrixXd& J) const {
  const KinematicTree& tree = *problem_.tree;
  const Block& b = blocks_[block];
  const MeasuredFrame& frame = problem_.frames[b.channel];
  const std::vector<TreeJoint>& joints = tree.joints();
  const Eigen::VectorXd pos = JointPositions(b.sample, x);
  std::vector<std::pair<int, Twist>> twists;  // (parameter, its twist per unit)
  // The base: T_tracker_root = base0 * Correction.
  const Eigen::Isometry3d base = Base(x);
  CorrectionTwists(problem_.base, base, Six(x, base_params_, parameters_).tail<3>(), base_params_,
                   parameters_, twists);
  Eigen::Isometry3d A = base;
  for (int j : chain_[b.channel]) {
    const std::vector<int>& geometry = joint_params_[j];
    Eigen::Isometry3d origin;
    if (!geometry.empty() && dh_[j]) {
      // Rx(alpha) Tx(a) Rz(theta) Tz(d) at the corrected row: alpha turns about the parent's
      // x, a slides along it, theta turns about the z after them, d slides along that z.
      DhRow row = *dh_[j];
      const bool prismatic = IsPrismatic(joints[j]);
      for (int k : geometry) {
        const int c = parameters_[k].component;
        if (c == 0) row.alpha += x[k];
        if (c == 1) row.a += x[k];
        if (c == 2) (prismatic ? row.theta_offset : row.d) += x[k];
      }
      const Eigen::Vector3d x_axis = A.linear().col(0);
      Eigen::Isometry3d P2 = A * Eigen::AngleAxisd(row.alpha, Eigen::Vector3d::UnitX());
      P2.translation() += row.a * x_axis;
      for (int k : geometry) {
        const int c = parameters_[k].component;
        if (c == 0) twists.emplace_back(k, Rotation(x_axis, A.translation()));
        if (c == 1) twists.emplace_back(k, Translation(x_axis));
        if (c == 2) {
          twists.emplace_back(k, prismatic ? Rotation(P2.linear().col(2), P2.translation())
                                           : Translation(P2.linear().col(2)));
        }
      }
      origin = DhFixedPart(row);
    } else if (!geometry.empty()) {
      const Eigen::Matrix<double, 6, 1> d = Six(x, geometry, parameters_);
      origin = joints[j].origin * Correction(d);
      CorrectionTwists(A * joints[j].origin, A * origin, d.tail<3>(), geometry, parameters_,
                       twists);
    } else {
      origin = joints[j].origin;
    }
    const Eigen::Isometry3d Jf = A * origin;  // the joint frame, before its motion
    if (!position_params_[j].empty()) {
      const Eigen::Vector3d axis = Jf.linear() * joints[j].axis;
      const Twist unit =
          IsPrismatic(joints[j]) ? Translation(axis) : Rotation(axis, Jf.translation());
      for (const auto& [k, factor] : position_params_[j]) {
        const bool compliance = parameters_[k].group == TreeGroup::kCompliance;
        const double scale =
            compliance ? factor * load_[b.sample][*tree.VariableOf(parameters_[k].joint)] : factor;
        twists.emplace_back(k, Twist{scale * unit.v, scale * unit.w});
      }
    }
    A = Jf * tree.Motion(j, pos[j]);
  }
  // The frame on its link.
  const Eigen::Isometry3d T = A * FrameOffset(b.channel, x);
  const std::vector<int>& fp = frame_params_[b.channel];
  if (frame.pose) {
    CorrectionTwists(A * frame.offset, T, Six(x, fp, parameters_).tail<3>(), fp, parameters_,
                     twists);
  } else {
    for (int k : fp) twists.emplace_back(k, Translation(A.linear().col(parameters_[k].component)));
  }
  BlockResidual(block, T, r);
  const int d = frame.pose ? 6 : 3;
  J.setZero(d, NumParameters());
  if (frame.pose) {
    // r = [t; w] of D = T^-1 T_meas; T -> T [R(wb), vb] makes D -> [R(-wb), -vb] D:
    // dt = -vb + [t]x wb, dw = -JlInv(w) wb.
    const Eigen::Matrix3d Rt = T.linear().transpose();
    const Eigen::Vector3d rt(r[0], r[1], r[2]), rw(r[3], r[4], r[5]);
    const Eigen::Matrix3d Jl = LeftJacobianInverse(rw), Ht = Hat(rt);
    for (const auto& [k, tw] : twists) {
      const Eigen::Vector3d wb = Rt * tw.w;
      const Eigen::Vector3d vb = Rt * (tw.v + tw.w.cross(T.translation()));
      J.col(k).head<3>() += -vb + Ht * wb;
      J.col(k).tail<3>() += -Jl * wb;
    }
  } else {
    const Eigen::Vector3d p = T.translation();
    for (const auto& [k, tw] : twists) J.col(k) += -(tw.v + tw.w.cross(p));
  }
  return true;
}

}  // namespace twinbench
