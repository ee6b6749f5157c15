#include "core/identification/tree_simulation.hpp"

#include <Eigen/Geometry>  // umeyama
#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace twinbench {
namespace {

// Uniform in [0, 1) from the generator's own output (not a standard distribution: those
// differ between standard libraries, the logs must not).
double Uniform(std::mt19937& rng) { return (rng() >> 5) * (1.0 / 134217728.0); }

// Standard normal (Box-Muller on Uniform).
double Normal(std::mt19937& rng) {
  const double u1 = 1.0 - Uniform(rng), u2 = Uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

double DrawJoint(const TreeJoint& j, double margin, std::mt19937& rng) {
  double lo = j.lower, hi = j.upper;
  if (!std::isfinite(lo) || !std::isfinite(hi) || j.type == JointType::kContinuous) {
    const double r = j.type == JointType::kPrismatic ? 1.0 : M_PI;
    lo = -r, hi = r;
  }
  if (hi - lo > 2.0 * margin) lo += margin, hi -= margin;
  return lo + (hi - lo) * Uniform(rng);
}

}  // namespace

std::vector<TreeSample> SimulateTreeSamples(const TreeProblem& truth,
                                            const std::vector<TreeParameter>& parameters,
                                            const Eigen::VectorXd& x,
                                            const TreeSimulationSettings& o) {
  const KinematicTree& tree = *truth.tree;
  const std::size_t F = truth.frames.size();
  std::mt19937 rng(o.seed);
  TreeProblem p = truth;
  p.samples.clear();
  p.load.source = TorqueSource::kGravity;
  for (int s = 0; s < o.samples; ++s) {
    TreeSample sample;
    sample.q.resize(tree.NumVariables());
    for (int v = 0; v < tree.NumVariables(); ++v) {
      sample.q[v] = DrawJoint(tree.joints()[tree.variables()[v]], o.limit_margin, rng);
    }
    sample.measured.assign(F, Eigen::Isometry3d::Identity());
    p.samples.push_back(sample);
  }
  const TreeMeasurementModel model(p, parameters);
  std::vector<TreeSample> out = p.samples;
  for (int s = 0; s < o.samples; ++s) {
    TreeSample& sample = out[s];
    const int always = static_cast<int>(rng() % static_cast<unsigned>(F));
    for (std::size_t f = 0; f < F; ++f) {
      Eigen::Isometry3d T = model.Predict(s, static_cast<int>(f), x);
      Eigen::Matrix<double, 6, 1> n;
      for (int k = 0; k < 6; ++k) n[k] = Normal(rng);
      const bool hidden = Uniform(rng) < o.occlusion && static_cast<int>(f) != always;
      if (truth.frames[f].pose) {
        n.head<3>() *= o.sigma_t;
        n.tail<3>() *= o.sigma_rot;
        T = T * Correction(n);
      } else {
        T.translation() += o.sigma_t * n.head<3>();
        T.linear().setIdentity();
      }
      sample.measured[f] = hidden ? std::nullopt : std::optional<Eigen::Isometry3d>(T);
    }
    if (o.effort_sigma >= 0.0) {
      sample.effort = model.Load(s);
      for (int v = 0; v < tree.NumVariables(); ++v)
        sample.effort[v] += o.effort_sigma * Normal(rng);
    }
  }
  return out;
}

Eigen::Isometry3d EstimateBase(const TreeProblem& problem) {
  const KinematicTree& tree = *problem.tree;
  std::vector<Eigen::Vector3d> in_root, in_tracker;
  for (const TreeSample& s : problem.samples) {
    if (s.q.size() != tree.NumVariables()) continue;
    const std::vector<Eigen::Isometry3d> links = tree.LinkPoses(s.q);
    for (std::size_t f = 0; f < problem.frames.size() && f < s.measured.size(); ++f) {
      if (!s.measured[f]) continue;
      const MeasuredFrame& frame = problem.frames[f];
      in_root.push_back(links[frame.link] * frame.offset.translation());
      in_tracker.push_back(s.measured[f]->translation());
    }
  }
  const int n = static_cast<int>(in_root.size());
  Eigen::Matrix3Xd A(3, n), B(3, n);
  for (int i = 0; i < n; ++i) A.col(i) = in_root[i], B.col(i) = in_tracker[i];
  if (n >= 3) {
    const Eigen::Matrix3Xd centred = A.colwise() - A.rowwise().mean();
    const Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(centred);
    const Eigen::Vector3d sv = svd.singularValues();
    // The points must span a plane: the second singular value well above rounding.
    if (sv[1] > 1e-6 * std::max(1.0, sv[0])) {
      Eigen::Isometry3d T;
      T.matrix() = Eigen::umeyama(A, B, false);
      return T;
    }
  }
  throw std::invalid_argument(
      "the measured positions do not span a plane (" + std::to_string(n) +
      " measurements): the base frame cannot be estimated from them; give base.guess");
}

}  // namespace twinbench
