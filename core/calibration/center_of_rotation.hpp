#pragma once
// Centre of rotation (CoR) of a joint from tracked target poses (Sec. 5.2.1): hot-spot
// calibration on the full 6-DOF poses (Eq. 5.5-5.9; HSE by SVD pseudo-inverse, HSA by least
// squares), and one entry point over all four estimators (HSE, HSA, SFE, SFA).

#include <Eigen/Geometry>
#include <vector>

#include "core/calibration/sphere_fit.hpp"

namespace twinbench {

enum class HotSpotSolver {
  kSvdPseudoInverse,  ///< HSE: x = A^+ b with A^+ = V Sigma^+ U^T (Eq. 5.7-5.8)
  kLeastSquares,      ///< HSA: min |b - A x|^2 (Eq. 5.9) by column-pivoting Householder QR
};

struct HotSpotSettings {
  HotSpotSolver solver = HotSpotSolver::kSvdPseudoInverse;
  /// Largest accepted condition number of A (Eq. 5.6). For poses R_i = R Exp(w_i) it is
  /// kappa ~= 2 / theta_perp, theta_perp the rms rotation (rad) about the axes perpendicular to
  /// the dominant one (a hinge gives infinity), and the CoR error is ~ kappa sigma_t / sqrt(2n).
  /// 50 needs theta_perp >= 2.3 deg, i.e. about +/-4 deg (8 deg) of motion about a second
  /// axis -- the same range the sphere fit's thickness threshold asks for.
  double max_condition_number = 50.0;
};

struct HotSpotResult {
  Eigen::Vector3d p_art_cor = Eigen::Vector3d::Zero();     ///< O_art: CoR in the tracker frame (m)
  Eigen::Vector3d p_target_cor = Eigen::Vector3d::Zero();  ///< O_tg: CoR in the target frame (m)
  double rmse = 0.0;              ///< RMS over poses of |R_i O_tg + t_i - O_art| (m)
  double max_residual = 0.0;      ///< max over poses of the same (m)
  double condition_number = 0.0;  ///< sigma_max / sigma_min of A
  int rank = 0;                   ///< numerical rank of A (relative tolerance 1e-9); 6 when solved
  int num_measurements = 0;
};

/// Hot-spot calibration: solves [R_i -I] [O_tg; O_art] = -t_i (Eq. 5.6) for n target poses
/// T_art_target_i = (R_i, t_i) of a target rigidly fixed to a body rotating about a fixed
/// point. Throws std::invalid_argument on fewer than 3 poses (2 poses give rank <= 5), non-finite
/// or non-rigid poses, rank < 6 (identical orientations: rank 3; rotation about one axis:
/// rank 5, the CoR is free along it), a condition number above the setting (small range of
/// motion), or bad settings. Positions may all lie on one circle: only orientations matter.
HotSpotResult EstimateCenterHotSpot(const std::vector<Eigen::Isometry3d>& T_art_target,
                                    const HotSpotSettings& settings = {});

/// The four CoR estimators of the thesis's study (Sec. 5.2.1).
enum class CorMethod {
  kHotSpotSvd,           ///< HSE
  kHotSpotLeastSquares,  ///< HSA
  kSphereFitEigen,       ///< SFE
  kSphereFitCobyla,      ///< SFA
};

/// "HSE", "HSA", "SFE", "SFA".
const char* CorMethodName(CorMethod method);
constexpr CorMethod kCorMethods[] = {CorMethod::kHotSpotSvd, CorMethod::kHotSpotLeastSquares,
                                     CorMethod::kSphereFitEigen, CorMethod::kSphereFitCobyla};

struct CenterOfRotationSettings {
  CorMethod method = CorMethod::kSphereFitEigen;
  HotSpotSettings hot_spot;  ///< used by HSE/HSA; its solver is set from `method`
  SphereFitSettings
      sphere_fit;  ///< used by SFE/SFA (positions only); its solver is set from `method`
};

struct CenterOfRotationResult {
  CorMethod method = CorMethod::kSphereFitEigen;
  Eigen::Vector3d p_art_cor = Eigen::Vector3d::Zero();  ///< CoR in the tracker frame (m)
  double rmse = 0.0;                                    ///< the method's residual RMS (m)
  bool converged = false;  ///< always true for HSE/HSA, SphereFitResult::converged otherwise
  int iterations = 0;
};

/// CoR by the chosen method; throws as EstimateCenterHotSpot or FitSphere do.
CenterOfRotationResult EstimateCenterOfRotation(const std::vector<Eigen::Isometry3d>& T_art_target,
                                                const CenterOfRotationSettings& settings = {});

}  // namespace twinbench
