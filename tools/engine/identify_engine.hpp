#pragma once
// The identify engine (issue 15): a robot's URDF, a measurement log of joint positions and
// tracker measurements, a config naming the measured frames and the ladder -> every rung
// fitted and cross-validated (core/identification/tree_identification), estimates beside
// the truth when a sidecar gives it, the calibrated URDF of the last rung (checked by
// reading it back). The command line (tools/identify_command.cpp) is a thin front end.

#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/identification/tree_identification.hpp"
#include "core/kinematics/kinematic_tree.hpp"
#include "sim/identify_config.hpp"
#include "sim/measurement_log.hpp"

namespace twinbench {

/// Input that does not fit together (a frame's link not in the URDF, a joint named in the
/// ladder that is not in it, efforts missing for the compliance, fewer measurements than
/// parameters, ...): the message names the file and the problem. Exit code 2.
class IdentifyInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The injected truth of a log the bench wrote (tracker-log, synth-log): T_tracker_root,
/// each frame's T_link_frame, and every joint parameter by name (SI; one absent is 0);
/// `geometry` says which group (dh or origins) each joint's geometric truth is given in.
struct TruthSidecar {
  std::string path;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  std::map<std::string, Eigen::Isometry3d> frames;
  std::map<std::string, double> parameters;
  std::map<std::string, std::string> geometry;
  std::string source;  ///< what wrote it (for the report)
};
/// Reads a sidecar (truth.json). Throws RecordError naming the file and key.
TruthSidecar ReadTruthSidecar(const std::string& path);
void WriteTruthSidecar(const std::string& path, const TruthSidecar& truth);

struct IdentifyInputs {
  IdentifyConfig config;
  std::shared_ptr<const KinematicTree> tree;
  std::string urdf_xml, robot_name;
  MeasurementLog log;
  std::optional<TruthSidecar> truth;
  TreeProblem problem;  ///< the log's samples, the frames and the base's start
  bool base_estimated = false;
  std::vector<LadderRung> ladder;  ///< the config's, joint names resolved
};

/// Reads everything and checks that it fits together; writes nothing. `log_path` / `truth_path`
/// override the config's ("" keeps it). Throws YamlError (the config), UrdfError,
/// MeasurementLogError, RecordError (the truth) or IdentifyInputError.
IdentifyInputs LoadIdentifyInputs(const std::string& config_path, const std::string& log_path = "",
                                  const std::string& truth_path = "");

/// The config's measured frames and joint load on `tree`, links resolved. Throw
/// IdentifyInputError naming the config's key for a link the URDF does not have.
std::vector<MeasuredFrame> ConfigFrames(const IdentifyConfig& config, const KinematicTree& tree);
TreeLoad ConfigLoad(const IdentifyConfig& config, const KinematicTree& tree);

/// The config's ladder with its joint names resolved; without one the standard ladder:
/// base and frames; + joint offsets; + geometry (dh on the joints whose origin is a modified
/// DH row, origins on the others); + compliance. Throws IdentifyInputError for a joint the
/// URDF does not have.
std::vector<LadderRung> ResolveIdentifyLadder(const IdentifyConfig& config,
                                              const TreeProblem& problem);

/// The truth of an estimate, when the sidecar gives one in its parameterisation.
struct EstimateTruth {
  bool known = false;
  double value = 0.0;  ///< SI, the injected value
  /// The truth in the rung's own terms: the rung fitted without noise to what the true model
  /// predicts at the log's samples. It differs from `value` by the share of what the
  /// parameter absorbs (a dropped parameter it stands in for, an error the rung does not
  /// model). Needs the truth of every measured frame.
  bool projected_known = false;
  double projected = 0.0;
  /// Identifiable in both fits: the estimate should be `projected` within its standard error.
  bool judged = false;
};

struct IdentifyResult {
  TreeIdentification identification;
  std::vector<std::vector<EstimateTruth>> truth;    ///< per rung, per parameter (with a sidecar)
  std::shared_ptr<const KinematicTree> calibrated;  ///< the last rung's
  std::vector<std::string> frame_links;             ///< the measured frames' links in it
  std::string calibrated_urdf;                      ///< its text
  /// The calibrated URDF read back: its FK of the frame links (compliance applied) against
  /// the fit's prediction, worst over the samples (m; rad for the targets' axes).
  double urdf_check_t = 0.0, urdf_check_r = 0.0;
  double seconds = 0.0;
};

/// Fits the ladder. Throws IdentifyInputError for a rung the data cannot fit (fewer
/// residuals than parameters, a bad selection).
IdentifyResult RunIdentify(const IdentifyInputs& inputs, const LadderProgress& progress = {});

}  // namespace twinbench
