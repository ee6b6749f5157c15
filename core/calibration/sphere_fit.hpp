#pragma once
// Geometrically constrained sphere fit of target positions (Chang and Pollard, Pratt's
// normalisation; Eq. 5.10-5.23): the centre of rotation (CoR) of a joint from positions only.
// SFE solves the constrained problem exactly as a generalised eigenproblem, SFA
// approximately with COBYLA from several seeded starts.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace twinbench {

enum class SphereFitSolver {
  kGeneralizedEigen,  ///< SFE: S u = lambda C u (Eq. 5.21), least-cost eigenpair with u^T C u = 1
  kCobyla,            ///< SFA: COBYLA (NLopt) on Eq. 5.19 from num_starts seeded starts
};

struct SphereFitSettings {
  SphereFitSolver solver = SphereFitSolver::kGeneralizedEigen;
  /// Smallest accepted ratio of out-of-plane to largest in-plane rms spread of the points.
  /// Points on one circle (coplanar, great circle or not) give 0 and leave the centre free
  /// along the circle's normal. A cap of half-angle alpha gives ~alpha / sqrt(12), so 0.02
  /// needs a range of motion of about 8 deg; below that the cap's depth (0.24 % of the
  /// radius: 0.3 mm at 12 cm) is under the tracker's 1-5 mm noise.
  double min_thickness_ratio = 0.02;
  int num_starts = 10;         ///< SFA: number of COBYLA starts
  std::uint32_t seed = 1;      ///< SFA: seed of the start points
  int max_evaluations = 6000;  ///< SFA: cost evaluations per start
  double x_tolerance = 1e-13;  ///< SFA: relative step tolerance on u (normalised data)
};

struct SphereFitResult {
  Eigen::Vector3d p_art_cor =
      Eigen::Vector3d::Zero();  ///< sphere centre m (Eq. 5.22), tracker frame (m)
  double radius = 0.0;          ///< r (m); Eq. 5.23 gives r^2
  /// u = (a, b, c, d, e) of the centred and scaled data (see sphere_fit.cpp), u^T C u = 1.
  Eigen::Matrix<double, 5, 1> u = Eigen::Matrix<double, 5, 1>::Zero();
  double algebraic_cost = 0.0;   ///< u^T S u / n (normalised data, dimensionless)
  double rmse = 0.0;             ///< RMS of |v_k - m| - r (m)
  double max_residual = 0.0;     ///< max of ||v_k - m| - r| (m)
  double thickness_ratio = 0.0;  ///< out-of-plane / in-plane rms spread (degeneracy indicator)
  bool converged = false;        ///< a finite sphere was found (SFA: best start converged)
  int iterations = 0;            ///< SFA: cost evaluations over all starts; SFE: 1
  int num_starts_converged = 0;  ///< SFA: starts that ended on the constraint; SFE: 1
  int num_measurements = 0;
};

/// Fits a sphere to target positions v_k in the tracker frame. Throws std::invalid_argument on
/// fewer than 4 points (a sphere has 4 degrees of freedom), non-finite points, all points
/// identical, coplanar or nearly coplanar points (thickness ratio below the setting), or bad
/// settings.
SphereFitResult FitSphere(const std::vector<Eigen::Vector3d>& p_art_target,
                          const SphereFitSettings& settings = {});

}  // namespace twinbench
