#pragma once
// The calibration ladder on any robot (issue 15): each rung adds parameter groups to the
// one before ("base and marker frames" -> "+ joint offsets" -> "+ geometry" -> "+
// compliance"), is fitted on every sample by the one identification core
// (least_squares.hpp) and cross-validated by k folds of samples (fit on k - 1, residuals of
// the one held out), so that a rung that only fits noise shows as a held-out residual that
// does not fall. The calibrated tree folds a rung's corrections into the joint origins
// and adds the measured frames as fixed links.

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "core/identification/least_squares.hpp"
#include "core/identification/tree_model.hpp"

namespace twinbench {

struct LadderRung {
  std::string name;
  std::vector<GroupSelection> add;  ///< the groups this rung adds to the previous rungs'
};

struct TreeIdentificationSettings : LeastSquaresSettings {
  std::vector<LadderRung> ladder;
  std::vector<std::pair<TreeGroup, GroupPrior>> priors;
  /// Cross-validation folds (samples assigned by a seeded shuffle); < 2: none.
  int folds = 5;
  unsigned seed = 1;
  /// Folds fitted at once (OpenMP); the results do not depend on it.
  int threads = 1;
};

/// Residuals over blocks: translation (a point's distance) and, for pose targets, rotation
/// angle. SI (m, rad).
struct ResidualSummary {
  int count = 0, rotation_count = 0;
  double mean_t = 0.0, max_t = 0.0, rms_t = 0.0;
  double mean_r = 0.0, max_r = 0.0, rms_r = 0.0;
};

struct BlockResidualRecord {
  int sample = 0, frame = 0;
  Eigen::Matrix<double, 6, 1> fit = Eigen::Matrix<double, 6, 1>::Zero();  ///< point: 3 + 0
  /// At the fit of the folds without this sample (when cross-validated).
  Eigen::Matrix<double, 6, 1> held_out = Eigen::Matrix<double, 6, 1>::Zero();
};

struct TreeEstimate {
  TreeParameter parameter;
  bool identifiable = false;
  double value = 0.0;           ///< SI, the correction (0 when unidentifiable)
  double standard_error = 0.0;  ///< SI
  /// For an unidentifiable parameter the identifiable ones that absorb it, for an
  /// identifiable one the unidentifiable ones it absorbs (names).
  std::vector<std::string> coupled_with;
};

struct RungResult {
  std::string name;
  std::vector<GroupSelection> groups;  ///< all of the rung's, cumulative
  std::vector<TreeEstimate> parameters;
  Eigen::VectorXd x;  ///< the fit (SI)
  int rank = 0;
  double condition_number = 0.0;
  int iterations = 0;
  bool converged = false;
  std::vector<int> outliers;  ///< samples dropped as gross outliers
  std::vector<ChannelFit> channels;
  ResidualSummary fit, cv;
  std::vector<ResidualSummary> fit_frames, cv_frames;  ///< per measured frame
  std::vector<BlockResidualRecord> residuals;
  bool cross_validated = false;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();  ///< T_tracker_root at the fit
  std::vector<Eigen::Isometry3d> frame_offsets;            ///< T_link_frame at the fit
  double seconds_fit = 0.0, seconds_cv = 0.0;
};

struct TreeIdentification {
  std::vector<RungResult> rungs;
  int samples = 0, blocks = 0;
};

/// Progress: rung index, what it is doing ("fit", "fold 3/5").
using LadderProgress = std::function<void(int rung, const std::string& stage)>;

/// Fits every rung. Throws std::invalid_argument for an empty ladder, a rung that adds
/// nothing, a bad selection (TreeParameters), fewer residuals than a rung's parameters.
TreeIdentification IdentifyTree(const TreeProblem& problem,
                                const TreeIdentificationSettings& settings,
                                const LadderProgress& progress = {});

/// The model of a rung's fit as a tree: joint origins with the dh / origin corrections and
/// the joint offsets folded in (origin * Motion(offset)), and each measured frame a fixed
/// link `frame_links[f]` on its link (a point frame: its offset's translation). With the
/// compliance applied to the joint positions (theta = q + c tau), its FK of the frame links
/// is the fit's prediction (in the root frame; the base frame T_tracker_root is the rung's
/// `base`). Throws std::invalid_argument when a frame link's name is taken.
KinematicTree CalibratedTree(const TreeProblem& problem, const RungResult& rung,
                             const std::vector<std::string>& frame_links);

/// A rung's compliance per variable (0 where it has none).
Eigen::VectorXd RungCompliance(const TreeProblem& problem, const RungResult& rung);

/// The samples of each fold: a seeded shuffle dealt round-robin.
std::vector<std::vector<int>> CrossValidationFolds(int samples, int folds, unsigned seed);

}  // namespace twinbench
