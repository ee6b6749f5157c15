#pragma once
// Metaview registration (Alg. 4), the model origin by the closing test (Eq. 4.9-4.12,
// averaged by Eq. 4.13-4.17) and the synthetic transformations (Eq. 4.18-4.23).
//
// AveragePoses (Eq. 4.13-4.17) lives in core/math/pose.hpp.
//
// Views are clouds in the sensor frame, all seen from one sensor pose (the head holds
// still while the hand turns). H_k maps view k into the best view's frame, the model's.

#include <Eigen/Geometry>
#include <functional>
#include <vector>

#include "core/perception/point_cloud.hpp"
#include "core/registration/registration_result.hpp"

namespace twinbench {

/// One pair-wise registration: source (a view, sensor frame) to the model so far, from
/// the guess (model <- source).
using PairwiseRegistrar = std::function<RegistrationResult(
    const PointCloud& source, const PointCloud& model, const Eigen::Isometry3d& guess)>;

struct MetaviewSettings {
  double model_leaf = 0.001;  ///< m, the growing model is kept on this voxel grid (0: none)
};

struct MetaviewResult {
  PointCloud model;  ///< best view's sensor frame
  /// Per view of the sequence: H_k (model <- view k); identity for the best view and for
  /// views not in the order.
  std::vector<Eigen::Isometry3d> H;
  std::vector<bool> registered;           ///< per view: part of the model
  std::vector<RegistrationResult> steps;  ///< per ordered view after the best, in order
  double ms = 0.0;
};

/// Alg. 4: M = view order[0]; each next view is registered to M and added. The guess for
/// view j is H_m of the registered view m nearest in index, composed with the FK motion
/// between them when `fk_motions` (S_k per view, Eq. 4.23) is given: H_m S_m^-1 S_j.
/// A step that does not converge is kept out of the model (registered = false). Throws
/// std::invalid_argument on an empty order, an index out of range or a repeated index.
MetaviewResult MetaviewRegistration(const std::vector<PointCloud>& views,
                                    const std::vector<int>& order, const PairwiseRegistrar& reg,
                                    const std::vector<Eigen::Isometry3d>& fk_motions = {},
                                    const MetaviewSettings& settings = {});

/// Eq. 4.23 with the sensor fixed: S_k = T_sensor_tcp_0 T_sensor_tcp_k^-1, the motion that
/// maps view k onto view `reference` by forward kinematics.
std::vector<Eigen::Isometry3d> SyntheticMotions(const std::vector<Eigen::Isometry3d>& T_sensor_tcp,
                                                int reference);

/// Eq. 4.12 per view: TCP_0 estimate H_k T_sensor_tcp_k (best view's sensor frame).
std::vector<Eigen::Isometry3d> OriginEstimates(const std::vector<Eigen::Isometry3d>& H,
                                               const std::vector<Eigen::Isometry3d>& T_sensor_tcp,
                                               const std::vector<int>& views);

/// The views in `views` moved by `motions` and merged (voxelized at leaf, 0 = none): the
/// synthetic model (motions S_k) or the true one (the twin's true motions).
PointCloud MergeViews(const std::vector<PointCloud>& clouds,
                      const std::vector<Eigen::Isometry3d>& motions, const std::vector<int>& views,
                      double leaf);

}  // namespace twinbench
