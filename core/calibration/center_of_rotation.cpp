#include "core/calibration/center_of_rotation.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/calibration/measurement_checks.hpp"

namespace twinbench {

HotSpotResult EstimateCenterHotSpot(const std::vector<Eigen::Isometry3d>& T_art_target,
                                    const HotSpotSettings& settings) {
  const std::string fn = "EstimateCenterHotSpot";
  const int n = static_cast<int>(T_art_target.size());
  if (n < 3) {
    throw std::invalid_argument(fn +
                                ": needs at least 3 target poses (2 poses give A rank <= 5), "
                                "got " +
                                std::to_string(n));
  }
  RequireRigidPoses(T_art_target, fn, "T_art_target");
  if (!(settings.max_condition_number >= 1.0)) {
    throw std::invalid_argument(fn + ": max_condition_number = " +
                                std::to_string(settings.max_condition_number) + ", expected >= 1");
  }

  // Eq. 5.6: [R_i  -I] [O_tg; O_art] = -t_i, stacked over the n poses.
  Eigen::MatrixXd A(3 * n, 6);
  Eigen::VectorXd b(3 * n);
  for (int i = 0; i < n; ++i) {
    A.block<3, 3>(3 * i, 0) = T_art_target[i].linear();
    A.block<3, 3>(3 * i, 3) = -Eigen::Matrix3d::Identity();
    b.segment<3>(3 * i) = -T_art_target[i].translation();
  }

  // Rank and condition of A from its singular values (A is dimensionless: only the
  // orientations enter it).
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd sigma = svd.singularValues();
  HotSpotResult result;
  result.num_measurements = n;
  result.rank = static_cast<int>((sigma.array() > 1e-9 * sigma(0)).count());
  result.condition_number =
      sigma(5) > 0.0 ? sigma(0) / sigma(5) : std::numeric_limits<double>::infinity();
  if (result.rank < 6) {
    throw std::invalid_argument(
        fn + ": A (Eq. 5.6) has rank " + std::to_string(result.rank) +
        " < 6: the orientations do not span rotations about two axes (rank 3: all "
        "orientations identical; rank 5: rotation about a single axis, the CoR is free along "
        "it)");
  }
  if (result.condition_number > settings.max_condition_number) {
    const double theta_perp_deg = 2.0 / result.condition_number * 180.0 / M_PI;
    throw std::invalid_argument(
        fn + ": A (Eq. 5.6) has condition number " + std::to_string(result.condition_number) +
        " > " + std::to_string(settings.max_condition_number) +
        ": range of motion too small (rms rotation about the second axis ~" +
        std::to_string(theta_perp_deg) + " deg, need >= " +
        std::to_string(2.0 / settings.max_condition_number * 180.0 / M_PI) + " deg)");
  }

  Eigen::Matrix<double, 6, 1> x;
  if (settings.solver == HotSpotSolver::kSvdPseudoInverse) {
    // HSE, Eq. 5.7-5.8: x = V Sigma^+ U^T b; Sigma^+ inverts the non-zero singular values
    // (all six are, after the rank check above).
    Eigen::VectorXd sigma_plus = Eigen::VectorXd::Zero(6);
    for (int k = 0; k < 6; ++k) {
      if (sigma(k) > 1e-9 * sigma(0)) sigma_plus(k) = 1.0 / sigma(k);
    }
    x = svd.matrixV() * (sigma_plus.asDiagonal() * (svd.matrixU().transpose() * b));
  } else {
    // HSA, Eq. 5.9: Householder QR with column pivoting on A itself. It differs from HSE in
    // method, not in answer: for full-rank A both give the unique least-squares solution, to
    // rounding (~kappa * 1e-16); QR needs no SVD and never forms A^T A (whose condition
    // kappa^2 the normal equations would pay); for a rank-deficient A (rejected above) QR would
    // give a basic solution, the pseudo-inverse the minimum-norm one. The thesis's HSA
    // (numpy.linalg.lstsq) was itself SVD-based, hence its "almost identical" results.
    x = A.colPivHouseholderQr().solve(b);
  }
  result.p_target_cor = x.head<3>();
  result.p_art_cor = x.tail<3>();

  // Residuals of Eq. 5.5: O_art - (R_i O_tg + t_i).
  double sum_sq = 0.0;
  for (const auto& T : T_art_target) {
    const double e = (T * result.p_target_cor - result.p_art_cor).norm();
    sum_sq += e * e;
    result.max_residual = std::max(result.max_residual, e);
  }
  result.rmse = std::sqrt(sum_sq / n);
  return result;
}

const char* CorMethodName(CorMethod method) {
  switch (method) {
    case CorMethod::kHotSpotSvd:
      return "HSE";
    case CorMethod::kHotSpotLeastSquares:
      return "HSA";
    case CorMethod::kSphereFitEigen:
      return "SFE";
    case CorMethod::kSphereFitCobyla:
      return "SFA";
  }
  return "unknown";
}

CenterOfRotationResult EstimateCenterOfRotation(const std::vector<Eigen::Isometry3d>& T_art_target,
                                                const CenterOfRotationSettings& settings) {
  CenterOfRotationResult result;
  result.method = settings.method;
  if (settings.method == CorMethod::kHotSpotSvd ||
      settings.method == CorMethod::kHotSpotLeastSquares) {
    HotSpotSettings hot_spot = settings.hot_spot;
    hot_spot.solver = settings.method == CorMethod::kHotSpotSvd ? HotSpotSolver::kSvdPseudoInverse
                                                                : HotSpotSolver::kLeastSquares;
    const HotSpotResult r = EstimateCenterHotSpot(T_art_target, hot_spot);
    result.p_art_cor = r.p_art_cor;
    result.rmse = r.rmse;
    result.converged = true;
    result.iterations = 1;
    return result;
  }
  RequireRigidPoses(T_art_target, "EstimateCenterOfRotation", "T_art_target");
  SphereFitSettings sphere_fit = settings.sphere_fit;
  sphere_fit.solver = settings.method == CorMethod::kSphereFitEigen
                          ? SphereFitSolver::kGeneralizedEigen
                          : SphereFitSolver::kCobyla;
  const SphereFitResult r = FitSphere(Positions(T_art_target), sphere_fit);
  result.p_art_cor = r.p_art_cor;
  result.rmse = r.rmse;
  result.converged = r.converged;
  result.iterations = r.iterations;
  return result;
}

}  // namespace twinbench
