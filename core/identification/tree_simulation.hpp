#pragma once
// Measurement logs of any tree with known errors (issue 15): the calibration model itself at
// chosen true parameters, sampled at random configurations with tracker noise and
// occlusions. What the identification of such a log must recover is exactly the chosen
// truth, so tests of any robot need no twin; the twin's own logs (tracker-log) are the
// independent check.

#include <Eigen/Geometry>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/identification/tree_model.hpp"

namespace twinbench {

struct TreeSimulationSettings {
  int samples = 100;
  unsigned seed = 1;
  double sigma_t = 0.0;    ///< tracker noise per axis (m)
  double sigma_rot = 0.0;  ///< per axis (rad), pose targets
  /// The probability that a frame is not seen in a sample (at least one frame always is).
  double occlusion = 0.0;
  /// Joints drawn uniformly in [lower + margin, upper - margin] of their range (continuous
  /// and unlimited ones in [-pi, pi] or [-1, 1] m).
  double limit_margin = 0.05;
  /// Log the load of every variable as its effort, with this noise (Nm or N); < 0: none.
  double effort_sigma = -1.0;
};

/// The samples of `truth` (the problem with the true base and frame offsets) at the true
/// corrections `x` of `parameters` (joint groups only need to be there), drawn with their
/// configurations, noise and occlusions from `settings.seed`. The load on each joint is
/// the truth's (gravity at the drawn configuration, or the problem's own efforts are
/// ignored).
std::vector<TreeSample> SimulateTreeSamples(const TreeProblem& truth,
                                            const std::vector<TreeParameter>& parameters,
                                            const Eigen::VectorXd& x,
                                            const TreeSimulationSettings& settings);

/// A starting T_tracker_root from the data: the rigid transform (Umeyama, no scale) that
/// best maps every measured frame's position as the tree predicts it at its start (root
/// frame) onto where the tracker saw it. Throws std::invalid_argument when the positions
/// do not span a plane (fewer than 3 distinct, or collinear).
Eigen::Isometry3d EstimateBase(const TreeProblem& problem);

}  // namespace twinbench
