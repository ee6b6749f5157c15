#pragma once
// Fine registration: one ICP loop with pluggable residuals (Alg. 1; Eq. 3.5; Eq. 3.6-3.7):
// point-to-point, point-to-plane and generalized ICP share correspondence search,
// convergence test and bookkeeping; only the residual and its linearization differ.

#include <Eigen/Geometry>
#include <memory>

#include "core/math/field_range.hpp"
#include "core/perception/point_cloud.hpp"
#include "core/registration/registration_result.hpp"

namespace twinbench {

enum class FineResidual { kPointToPoint, kPointToPlane, kGeneralized };
constexpr FineResidual kFineResiduals[] = {FineResidual::kPointToPoint, FineResidual::kPointToPlane,
                                           FineResidual::kGeneralized};
/// As written in scenarios and reports: "point-to-point", "point-to-plane", "gicp".
const char* FineResidualName(FineResidual r);

struct FineRegistrationSettings {
  FineResidual residual = FineResidual::kPointToPoint;
  double max_correspondence_distance = 1.0;  ///< m (the thesis's d_max, Sec. 3.2)
  int max_iterations = 100;
  /// Converged when one iteration moves the source by less than both: its rotation angle and
  /// the displacement of the source's centroid (explicit criteria; PCL's GICP defaults stop
  /// 3.8 deg short on a 5 deg problem).
  double translation_tolerance = 1e-7;  ///< m
  double rotation_tolerance = 1e-7;     ///< rad
  double gicp_epsilon = 1e-4;           ///< Eq. 3.7: uncertainty along the normal
  /// GICP's robust scale k (m; 0 = none, the thesis's least squares): each pair's squared
  /// Mahalanobis residual m^2 = d^T W d counts as c^2 log(1 + m^2 / c^2) with
  /// c^2 = k^2 / (2 eps), the m^2 of a pair k off along both normals (a Cauchy loss,
  /// minimized by iteratively reweighted Gauss-Newton).
  double gicp_robust_scale = 0.0;
  int covariance_neighbors = 20;  ///< k for normals / covariances (plane, GICP)
  /// Anderson acceleration of the ICP fixed-point iteration: how many past updates the next
  /// iterate mixes (0 = plain Alg. 1). An accelerated iterate that would raise the energy is
  /// replaced by the plain one; the result is still a point where Alg. 1's own step is below
  /// the tolerances, reached in fewer iterations.
  int anderson_depth = 5;
  /// Warm-up: the loop first runs on about this many evenly strided source points (0 = off)
  /// to 10x the tolerances, then on all of them from there; convergence is always tested on
  /// the whole source with the tolerances above. RegistrationResult::iterations counts the
  /// whole-source iterations.
  int warm_up_points = 1000;
  /// A second pass from the first one's result that pairs only points within this distance
  /// (m; 0 = none): it drops what the first pass took in but lies off the target, e.g. the
  /// stereo's background band at the hand's silhouette. Applied by RegisterFineAndRefine
  /// (the registration pipeline); RegisterFine is one pass.
  double refine_distance = 0.0;
  int num_threads = 1;

  /// The scenario keys (registration.fine.*, scenarios/README.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f.Name("residual", residual, kFineResiduals, &FineResidualName);
    f.Number("max_correspondence_distance_m", max_correspondence_distance, OpenClosed(0, 10));
    f.Number("refine_distance_m", refine_distance, Closed(0, 1));
    f.Int("max_iterations", max_iterations, 1, 100000);
    f.Number("translation_tolerance_m", translation_tolerance, OpenClosed(0, 0.01));
    f.Number("rotation_tolerance_deg", rotation_tolerance, OpenClosed(0, 1), kFieldRadPerDeg);
    f.Number("gicp_epsilon", gicp_epsilon, OpenClosed(0, 1));
    f.Number("gicp_robust_scale_m", gicp_robust_scale, Closed(0, 1));
    f.Int("covariance_neighbors", covariance_neighbors, 3, 200);
    f.Int("anderson_depth", anderson_depth, 0, 20);
    f.Int("warm_up_points", warm_up_points, 0, 1000000);
  }
};

/// A target cloud prepared once (search index, normals / covariances as the residual
/// needs) and reused for many sources, e.g. the hand model against every pose's cloud.
class FineRegistrationTarget {
 public:
  FineRegistrationTarget(const PointCloud& target, const FineRegistrationSettings& settings);
  ~FineRegistrationTarget();
  FineRegistrationTarget(FineRegistrationTarget&&) noexcept;
  FineRegistrationTarget& operator=(FineRegistrationTarget&&) noexcept;
  const PointCloud& cloud() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// Registers `source` to the prepared target starting from `initial_T_target_source`.
/// Throws std::invalid_argument on an empty / non-finite source or too few points (< 3);
/// a residual needing normals computes them. Non-convergence is reported, not thrown.
RegistrationResult RegisterFine(const PointCloud& source, const FineRegistrationTarget& target,
                                const Eigen::Isometry3d& initial_T_target_source,
                                const FineRegistrationSettings& settings);

/// RegisterFine, then, when settings.refine_distance > 0, a second pass from its result that
/// pairs only points within refine_distance (no warm-up; the source's GICP covariances are
/// the first pass's). The first pass then only has to bring the source within reach: it stops
/// at 10x the tolerances, unpolished. The refined result replaces it; its iterations and
/// stage times include the first pass's. When the refinement finds no fit (nothing within
/// refine_distance, or no finite result), the first pass is finished instead (to the
/// tolerances, polished, from where it stopped) and `message` says so. RegisterFine itself
/// ignores refine_distance.
///
/// `source_neighbors` (may be null or empty): the source's nearest neighbours as a search
/// already found them (HandCloudResult::neighbors). The GICP covariances take each point's
/// covariance_neighbors nearest from them where they hold those beyond doubt
/// (CloudNeighbors::HoldsNearest) and search the rest, so the result is the same as
/// without them. Throws std::invalid_argument when their size is not the source's.
RegistrationResult RegisterFineAndRefine(const PointCloud& source,
                                         const FineRegistrationTarget& target,
                                         const Eigen::Isometry3d& initial_T_target_source,
                                         const FineRegistrationSettings& settings,
                                         const CloudNeighbors* source_neighbors = nullptr);

/// Convenience: prepares the target and registers.
RegistrationResult RegisterFine(const PointCloud& source, const PointCloud& target,
                                const Eigen::Isometry3d& initial_T_target_source,
                                const FineRegistrationSettings& settings);

/// The fitness score of RegistrationResult for a given transform.
double FitnessScore(const PointCloud& source, const FineRegistrationTarget& target,
                    const Eigen::Isometry3d& T_target_source, double max_distance);

}  // namespace twinbench
