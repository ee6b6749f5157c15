#pragma once
// The whole model generation of Ch. 4 in one call: Alg. 7 around Alg. 2-5. The upper
// cut-off starts at the full depth range and is lowered by 10 % until the metaview model
// is visibility-consistent with the synthetic model (Sec. 4.3.2); then the origin by the
// closing test (Eq. 4.12, averaged by Eq. 4.13-4.17) and the model in the TCP frame.

#include <Eigen/Geometry>
#include <vector>

#include "core/model/metaview.hpp"
#include "core/model/view_selection.hpp"
#include "core/model/visibility.hpp"

namespace twinbench {

struct ModelBuildSettings {
  ThresholdingSettings thresholding;       ///< cut_off kFraction: Alg. 7 lowers `fraction`
  double cut_off_step = 0.9;               ///< the cut-off's factor per failed attempt (Alg. 7)
  VisibilitySettings visibility;           ///< consistency_tolerance 5 mm (see model/README.md)
  double max_inconsistent_percent = 15.0;  ///< the check Alg. 7 leaves open
  MetaviewSettings metaview;
  double synthetic_leaf = 0.001;  ///< m, the synthetic model's grid
};

struct ModelBuildAttempt {
  double fraction = 1.0;
  ViewSelection selection;
  MetaviewResult metaview;
  std::vector<int> used;  ///< views registered into the model, in order
  VisibilityConsistency vs_synthetic;
  double worst_deviation = 0.0;  ///< rad, max over used views of |S_k^-1 H_k|
  bool passed = false;
};

struct ModelBuildResult {
  std::vector<ModelBuildAttempt> attempts;  ///< the last is the one kept
  bool passed = false;                      ///< the kept attempt passed the check
  int best_view = -1;
  std::vector<Eigen::Isometry3d> S;                 ///< Eq. 4.23 per view, onto the best view
  std::vector<Eigen::Isometry3d> origin_estimates;  ///< Eq. 4.12, one per used view
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< T_sensor_tcp of the model
  PointCloud model_sensor;                                   ///< best view's sensor frame
  PointCloud model_tcp;  ///< the model in its origin's (TCP) frame
  PointCloud synthetic;  ///< the used views moved by S_k
  const ModelBuildAttempt& kept() const { return attempts.back(); }
};

/// Builds the model from `views` (sensor frame, one sensor pose) with the FK TCP pose of
/// each. Stops when an attempt passes or fewer than 3 views are left (then the last attempt
/// with 3 or more views is kept, passed = false). Throws std::invalid_argument for fewer
/// than 3 views, mismatched sizes or a cut-off step outside (0, 1), and std::runtime_error
/// when not even the full range leaves 3 views.
ModelBuildResult BuildModel(const std::vector<PointCloud>& views,
                            const std::vector<Eigen::Isometry3d>& T_sensor_tcp_fk,
                            const PairwiseRegistrar& registrar,
                            const ModelBuildSettings& settings = {});

/// Beyond the thesis: the model's origin from registering it (GICP) to the hand's design
/// geometry, a cloud in the TCP frame (from CAD). Needs no FK, so it does not inherit the
/// build pose's FK error as the closing test does. `guess` is a T_sensor_tcp to start from
/// (the closing test's origin).
struct DesignOrigin {
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< T_sensor_tcp
  RegistrationResult fit;                                    ///< design <- model
};
DesignOrigin OriginFromDesign(const PointCloud& model_sensor, const PointCloud& design_tcp,
                              const Eigen::Isometry3d& guess, double max_correspondence = 0.005,
                              int num_threads = 2);

}  // namespace twinbench
