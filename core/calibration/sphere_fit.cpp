#include "core/calibration/sphere_fit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "core/calibration/measurement_checks.hpp"

namespace twinbench {
namespace {

using Vector5d = Eigen::Matrix<double, 5, 1>;
using Matrix5d = Eigen::Matrix<double, 5, 5>;

// Eq. 5.18: u^T C u = b^2 + c^2 + d^2 - 4ae, Pratt's normalisation (Eq. 5.14).
Matrix5d PrattConstraint() {
  Matrix5d C = Matrix5d::Zero();
  C(0, 4) = C(4, 0) = -2.0;
  C(1, 1) = C(2, 2) = C(3, 3) = 1.0;
  return C;
}

// Eq. 5.22: m = -(b, c, d) / 2a.
Eigen::Vector3d CentreOf(const Vector5d& u) { return -u.segment<3>(1) / (2.0 * u(0)); }

// Eq. 5.23 as it should read: r^2 = |m|^2 - e/a (the thesis's line drops the square).
double RadiusSquaredOf(const Vector5d& u) { return CentreOf(u).squaredNorm() - u(4) / u(0); }

// SFE: the generalised eigenproblem S u = lambda C u (Eq. 5.21), solved as the ordinary one of
// C^-1 S (C is invertible, S may be singular for exact data). Each eigenvector scaled to
// u^T C u = 1 costs u^T S u = lambda; the best fit is the real pair with the least cost
// (Bookstein, Fitzgibbon: the non-negative eigenvalue of least cost).
bool SolveGeneralizedEigen(const Eigen::Matrix<double, Eigen::Dynamic, 5>& D, const Matrix5d& S,
                           Vector5d* u_best) {
  const Matrix5d C = PrattConstraint();
  Matrix5d C_inv = Matrix5d::Zero();
  C_inv(0, 4) = C_inv(4, 0) = -0.5;
  C_inv(1, 1) = C_inv(2, 2) = C_inv(3, 3) = 1.0;
  const Eigen::EigenSolver<Matrix5d> eig(C_inv * S);
  if (eig.info() != Eigen::Success) return false;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 5; ++k) {
    const std::complex<double> lambda = eig.eigenvalues()(k);
    if (std::abs(lambda.imag()) > 1e-9 * (1.0 + std::abs(lambda.real()))) continue;
    const Vector5d v = eig.eigenvectors().col(k).real();
    const double q = v.dot(C * v);
    if (!(q > 1e-12 * v.squaredNorm())) continue;  // u^T C u = 1 unreachable
    const Vector5d u = v / std::sqrt(q);
    const double cost = (D * u).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      *u_best = u;
    }
  }
  return std::isfinite(best_cost);
}

struct CobylaProblem {
  Eigen::Matrix<double, Eigen::Dynamic, 5> D;  // Eq. 5.16, scaled by 1 / sqrt(n)
  Matrix5d C;
};

// Eq. 5.17: f = (D u)^T (D u) = u^T S u, summed as squared algebraic distances: u^T S u would
// cancel terms of size |S| to reach ~0 at an exact fit and cap the precision of a value-only
// minimiser at sqrt(machine epsilon).
double CobylaCost(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  const auto* problem = static_cast<const CobylaProblem*>(data);
  const Eigen::Map<const Vector5d> u(x);
  return (problem->D * u).squaredNorm();
}

// Eq. 5.18: u^T C u - 1 = 0.
double CobylaConstraint(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  const auto* problem = static_cast<const CobylaProblem*>(data);
  const Eigen::Map<const Vector5d> u(x);
  return u.dot(problem->C * u) - 1.0;
}

// SFA: COBYLA on Eq. 5.19 from seeded random feasible starts; the feasible end point of least
// cost wins (Sec. 5.2.1, "10 different initializations").
bool SolveCobyla(const Eigen::Matrix<double, Eigen::Dynamic, 5>& D,
                 const SphereFitSettings& settings, Vector5d* u_best, SphereFitResult* result) {
  CobylaProblem problem{D, PrattConstraint()};
  std::mt19937 rng(settings.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  double best_cost = std::numeric_limits<double>::infinity();
  bool best_converged = false;
  for (int start = 0; start < settings.num_starts; ++start) {
    // A random direction scaled onto the constraint (redrawn while u^T C u <= 0).
    Vector5d u0;
    double q = 0.0;
    do {
      for (int k = 0; k < 5; ++k) u0(k) = normal(rng);
      q = u0.dot(problem.C * u0);
    } while (q < 1e-3 * u0.squaredNorm());
    u0 /= std::sqrt(q);

    nlopt::opt opt(nlopt::LN_COBYLA, 5);
    opt.set_min_objective(CobylaCost, &problem);
    opt.add_equality_constraint(CobylaConstraint, &problem, 1e-12);
    opt.set_xtol_rel(settings.x_tolerance);
    opt.set_maxeval(settings.max_evaluations);
    opt.set_initial_step(0.25);
    std::vector<double> x(u0.data(), u0.data() + 5);
    double f = 0.0;
    nlopt::result code = nlopt::FAILURE;
    try {
      code = opt.optimize(x, f);
    } catch (const std::exception&) {
      code = nlopt::FAILURE;  // roundoff-limited or failed: keep the last point, not converged
    }
    result->iterations += opt.get_numevals();
    const Vector5d u = Eigen::Map<const Vector5d>(x.data());
    const double violation = std::abs(u.dot(problem.C * u) - 1.0);
    if (!u.allFinite() || violation > 1e-6) continue;
    const bool converged = code > 0 && code != nlopt::MAXEVAL_REACHED;
    if (converged) ++result->num_starts_converged;
    const Vector5d u_feasible = u / std::sqrt(u.dot(problem.C * u));
    const double cost = (D * u_feasible).squaredNorm();
    if (cost < best_cost) {
      best_cost = cost;
      best_converged = converged;
      *u_best = u_feasible;
    }
  }
  return std::isfinite(best_cost) && best_converged;
}

}  // namespace

SphereFitResult FitSphere(const std::vector<Eigen::Vector3d>& p_art_target,
                          const SphereFitSettings& settings) {
  const std::string fn = "FitSphere";
  const int n = static_cast<int>(p_art_target.size());
  if (n < 4) {
    throw std::invalid_argument(fn +
                                ": needs at least 4 target positions (a sphere has 4 "
                                "degrees of freedom), got " +
                                std::to_string(n));
  }
  RequireFinitePoints(p_art_target, fn, "p_art_target");
  if (!(settings.min_thickness_ratio >= 0.0 && settings.min_thickness_ratio < 1.0)) {
    throw std::invalid_argument(
        fn + ": min_thickness_ratio = " + std::to_string(settings.min_thickness_ratio) +
        ", expected in [0, 1)");
  }
  if (settings.solver == SphereFitSolver::kCobyla &&
      (settings.num_starts < 1 || settings.max_evaluations < 10 || !(settings.x_tolerance > 0.0))) {
    throw std::invalid_argument(fn + ": COBYLA needs num_starts >= 1 (got " +
                                std::to_string(settings.num_starts) +
                                "), max_evaluations >= 10 (got " +
                                std::to_string(settings.max_evaluations) + ") and x_tolerance > 0");
  }

  // Degeneracy: identical or coplanar points leave the centre undetermined.
  const PointSpread spread = ComputePointSpread(p_art_target);
  if (spread.total_rms < kIdenticalSpreadM) {
    throw std::invalid_argument(
        fn + ": all " + std::to_string(n) + " target positions are identical (rms spread " +
        std::to_string(spread.total_rms) + " m): the joint did not move the target");
  }
  SphereFitResult result;
  result.num_measurements = n;
  result.thickness_ratio = spread.rms(2) / spread.rms(0);
  if (result.thickness_ratio < settings.min_thickness_ratio) {
    throw std::invalid_argument(
        fn + ": target positions are (nearly) coplanar, thickness ratio " +
        std::to_string(result.thickness_ratio) + " < " +
        std::to_string(settings.min_thickness_ratio) +
        ": points on one circle (or a small range of motion) leave the centre free along the "
        "normal; rotate the joint about a second axis");
  }

  // Centre and scale the data: the fitted sphere is unchanged (Pratt's constraint is
  // translation invariant, Eq. 5.15) and S stays well conditioned.
  const Eigen::Vector3d centroid = spread.centroid;
  const double scale = spread.total_rms;
  // Eq. 5.16-5.17: rows (w, x, y, z, 1) with w = x^2 + y^2 + z^2, scaled by 1 / sqrt(n);
  // S = D^T D.
  Eigen::Matrix<double, Eigen::Dynamic, 5> D(n, 5);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d q = (p_art_target[k] - centroid) / scale;
    D.row(k) << q.squaredNorm(), q.x(), q.y(), q.z(), 1.0;
  }
  D /= std::sqrt(static_cast<double>(n));
  const Matrix5d S = D.transpose() * D;

  Vector5d u = Vector5d::Zero();
  bool solved = false;
  if (settings.solver == SphereFitSolver::kGeneralizedEigen) {
    solved = SolveGeneralizedEigen(D, S, &u);
    result.iterations = 1;
    result.num_starts_converged = solved ? 1 : 0;
  } else {
    solved = SolveCobyla(D, settings, &u, &result);
  }
  // a = 0 is a plane (infinite radius): not a sphere.
  if (u.allFinite() && std::abs(u(0)) > 1e-12 && RadiusSquaredOf(u) > 0.0) {
    result.u = u;
    result.algebraic_cost = (D * u).squaredNorm();
    result.p_art_cor = centroid + scale * CentreOf(u);
    result.radius = scale * std::sqrt(RadiusSquaredOf(u));
    result.converged = solved;
  } else {
    result.converged = false;
    result.p_art_cor = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    result.radius = std::numeric_limits<double>::quiet_NaN();
    result.rmse = result.max_residual = std::numeric_limits<double>::quiet_NaN();
    return result;
  }

  // Geometric residuals (Eq. 5.10 before squaring): |v_k - m| - r.
  double sum_sq = 0.0;
  for (const auto& p : p_art_target) {
    const double e = (p - result.p_art_cor).norm() - result.radius;
    sum_sq += e * e;
    result.max_residual = std::max(result.max_residual, std::abs(e));
  }
  result.rmse = std::sqrt(sum_sq / n);
  return result;
}

}  // namespace twinbench
