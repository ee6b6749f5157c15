#include "core/calibration/axis_of_rotation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>
#include <string>

#include "core/calibration/measurement_checks.hpp"
#include "core/math/draws.hpp"

namespace twinbench {
namespace {

// Data of the planar-radial cost.
struct AxisProblem {
  std::vector<Eigen::Vector3d> d;  // v_k - m
  std::vector<Eigen::Vector3d> u;  // v_k - v_mean (Eq. 5.28)
  double normaliser = 1.0;         // 1 / sum |v_k - m|^2: the Nelder-Mead cost is dimensionless
  // The start's chart: n(alpha, beta) = normalise(n0 + alpha e1 + beta e2).
  Eigen::Vector3d n0, e1, e2;
};

struct AxisCost {
  double planar = 0.0;  // f_p (Eq. 5.29), m^2
  double radial = 0.0;  // f_r (Eq. 5.33), m^2
  double radius = 0.0;  // r (Eq. 5.34), m
};

// Eq. 5.35: f = f_p + f_r, f_p = sum (u_k . n)^2 (= n^T S n, Eq. 5.31) and
// f_r = sum (|(I - n n^T)(v_k - m)| - r)^2 with r from Eq. 5.34. Summed as squares of small
// residuals, not as n^T S n: the matrix form cancels terms of size |S| to reach ~0 at an exact
// fit, which would cap the axis's precision at sqrt(machine epsilon) ~ 1e-8 rad.
AxisCost EvaluateAxisCost(const AxisProblem& problem, const Eigen::Vector3d& n) {
  AxisCost cost;
  for (const auto& u : problem.u) cost.planar += u.dot(n) * u.dot(n);
  std::vector<double> w_norm(problem.d.size());
  for (std::size_t k = 0; k < problem.d.size(); ++k) {
    w_norm[k] = (problem.d[k] - problem.d[k].dot(n) * n).norm();  // Eq. 5.32
    cost.radius += w_norm[k];
  }
  cost.radius /= static_cast<double>(problem.d.size());
  for (double w : w_norm) cost.radial += (w - cost.radius) * (w - cost.radius);
  return cost;
}

Eigen::Vector3d ChartAxis(const AxisProblem& problem, const double* x) {
  return (problem.n0 + x[0] * problem.e1 + x[1] * problem.e2).normalized();
}

double NelderMeadCost(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  const auto* problem = static_cast<const AxisProblem*>(data);
  const AxisCost c = EvaluateAxisCost(*problem, ChartAxis(*problem, x));
  return (c.planar + c.radial) * problem->normaliser;
}

// Rotation about n from the first to the last point: the sum of the signed angles between
// consecutive projections w_k (Eq. 5.32).
double SweptAngle(const std::vector<Eigen::Vector3d>& d, const Eigen::Vector3d& n) {
  double angle = 0.0;
  for (std::size_t k = 0; k + 1 < d.size(); ++k) {
    const Eigen::Vector3d w0 = d[k] - d[k].dot(n) * n;
    const Eigen::Vector3d w1 = d[k + 1] - d[k + 1].dot(n) * n;
    angle += std::atan2(n.dot(w0.cross(w1)), w0.dot(w1));
  }
  return angle;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

Eigen::Vector3d RotateAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& about,
                            double angle) {
  return Eigen::AngleAxisd(angle, about.normalized()) * axis;
}

Eigen::Vector3d AverageDirections(const std::vector<Eigen::Vector3d>& directions) {
  if (directions.empty()) {
    throw std::invalid_argument("AverageDirections: empty set of directions");
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& a : directions) sum += a.normalized();
  if (!(sum.norm() > 1e-9 * static_cast<double>(directions.size()))) {
    throw std::invalid_argument("AverageDirections: the directions cancel (sum ~ 0), no mean");
  }
  return sum.normalized();
}

namespace {

void CheckAxisInputs(const std::vector<Eigen::Vector3d>& p_art_target,
                     const Eigen::Vector3d& p_art_cor, const AxisFitSettings& settings) {
  const std::string fn = "FitAxisOfRotation";
  const int n = static_cast<int>(p_art_target.size());
  if (n < 3) {
    throw std::invalid_argument(fn + ": needs at least 3 target positions on the circle, got " +
                                std::to_string(n));
  }
  RequireFinitePoints(p_art_target, fn, "p_art_target");
  if (!p_art_cor.allFinite()) {
    throw std::invalid_argument(fn + ": p_art_cor has a non-finite coordinate (NaN or inf)");
  }
  if (settings.num_starts < 1 || settings.max_evaluations < 10 || settings.max_restarts < 0 ||
      !(settings.x_tolerance > 0.0) || !(settings.inlier_angle > 0.0) ||
      !(settings.min_spread_ratio >= 0.0 && settings.min_spread_ratio < 1.0)) {
    throw std::invalid_argument(
        fn + ": bad settings: need num_starts >= 1 (got " + std::to_string(settings.num_starts) +
        "), max_evaluations >= 10 (got " + std::to_string(settings.max_evaluations) +
        "), max_restarts >= 0, x_tolerance > 0, inlier_angle > 0 and min_spread_ratio in [0, 1)");
  }
}

// Degeneracy: identical or collinear points do not define a circle's plane.
void CheckSpread(const PointSpread& spread, int n, double ratio, double min_ratio) {
  const std::string fn = "FitAxisOfRotation";
  if (spread.total_rms < kIdenticalSpreadM) {
    throw std::invalid_argument(
        fn + ": all " + std::to_string(n) + " target positions are identical (rms spread " +
        std::to_string(spread.total_rms) + " m): the joint did not move the target");
  }
  if (ratio < min_ratio) {
    throw std::invalid_argument(fn + ": target positions are (nearly) collinear, spread ratio " +
                                std::to_string(ratio) + " < " + std::to_string(min_ratio) +
                                ": the arc is too short (small range of motion) to define the "
                                "plane of rotation");
  }
}

// Nelder-Mead from one start direction in its own gnomonic chart (no poles, no flat
// direction; n and -n cost the same, so the chart reaches every axis), restarted in a fresh
// chart at its own result until it stops moving: a collapsed simplex can halt it away from a
// minimum (the thesis's "not perfect" fmin).
Eigen::Vector3d AxisFromStart(AxisProblem& problem, const Eigen::Vector3d& n0,
                              const AxisFitSettings& settings, int* evaluations, bool* converged) {
  Eigen::Vector3d axis = n0.normalized();
  *converged = false;
  for (int pass = 0; pass <= settings.max_restarts; ++pass) {
    problem.n0 = axis;
    problem.e1 = problem.n0.unitOrthogonal();
    problem.e2 = problem.n0.cross(problem.e1);
    nlopt::opt opt(nlopt::LN_NELDERMEAD, 2);
    opt.set_min_objective(NelderMeadCost, &problem);
    opt.set_xtol_abs(settings.x_tolerance);
    opt.set_maxeval(settings.max_evaluations);
    opt.set_initial_step(pass == 0 ? 0.3 : 0.01);
    std::vector<double> x = {0.0, 0.0};
    double f = 0.0;
    nlopt::result code = nlopt::FAILURE;
    try {
      code = opt.optimize(x, f);
    } catch (const std::exception&) {
      code = nlopt::FAILURE;  // keep the last point, not converged
    }
    *evaluations += opt.get_numevals();
    const Eigen::Vector3d next = ChartAxis(problem, x.data());
    const double moved = std::hypot(x[0], x[1]);
    axis = next;
    *converged = code > 0 && code != nlopt::MAXEVAL_REACHED && axis.allFinite();
    if (!*converged || (pass > 0 && moved <= 10.0 * settings.x_tolerance)) break;
  }
  // Sign: the commanded motion is a positive rotation about the axis.
  if (SweptAngle(problem.d, axis) < 0.0) axis = -axis;
  return axis;
}

// RANSAC on angular differences (Eq. 5.38): every start is a hypothesis (exhaustive sampling,
// as the starts are few); the largest consensus set wins, ties go to the lower cost. -1 when
// no start is finite.
int BestConsensus(const std::vector<Eigen::Vector3d>& axes, const std::vector<double>& costs,
                  double inlier_angle) {
  int best = -1;
  int best_count = 0;
  for (std::size_t h = 0; h < axes.size(); ++h) {
    if (!axes[h].allFinite()) continue;
    int count = 0;
    for (const auto& a : axes) {
      if (a.allFinite() && AngleBetween(a, axes[h]) <= inlier_angle) ++count;
    }
    if (count > best_count || (count == best_count && costs[h] < costs[best])) {
      best = static_cast<int>(h);
      best_count = count;
    }
  }
  return best;
}

}  // namespace

AxisFitResult FitAxisOfRotation(const std::vector<Eigen::Vector3d>& p_art_target,
                                const Eigen::Vector3d& p_art_cor, const AxisFitSettings& settings) {
  CheckAxisInputs(p_art_target, p_art_cor, settings);
  const int n = static_cast<int>(p_art_target.size());
  const PointSpread spread = ComputePointSpread(p_art_target);
  AxisFitResult result;
  result.num_measurements = n;
  if (spread.total_rms >= kIdenticalSpreadM) result.spread_ratio = spread.rms(1) / spread.rms(0);
  CheckSpread(spread, n, result.spread_ratio, settings.min_spread_ratio);

  // Eq. 5.28: u_k = v_k - v_mean for the planar term; d_k = v_k - m for the radial term.
  AxisProblem problem;
  double sum_d2 = 0.0;
  for (const auto& v : p_art_target) {
    problem.u.push_back(v - spread.centroid);
    problem.d.push_back(v - p_art_cor);
    sum_d2 += problem.d.back().squaredNorm();
  }
  problem.normaliser = 1.0 / std::max(sum_d2, 1e-300);

  // Nelder-Mead from seeded random directions.
  std::mt19937 rng(settings.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> start_costs;
  std::vector<bool> start_converged;
  for (int start = 0; start < settings.num_starts; ++start) {
    Eigen::Vector3d n0;
    do {
      n0 = DrawVector3([&] { return normal(rng); });
    } while (n0.norm() < 1e-3);
    bool converged = false;
    const Eigen::Vector3d axis =
        AxisFromStart(problem, n0, settings, &result.iterations, &converged);
    result.start_axes.push_back(axis);
    const AxisCost c = EvaluateAxisCost(problem, axis);
    start_costs.push_back(c.planar + c.radial);
    start_converged.push_back(converged);
  }
  const int best = BestConsensus(result.start_axes, start_costs, settings.inlier_angle);
  if (best < 0) {
    result.converged = false;
    return result;
  }
  // Average the consensus set (Sec. 5.2.2 step 3), then recompute the fit at the mean axis.
  std::vector<Eigen::Vector3d> inliers;
  for (const auto& a : result.start_axes) {
    if (a.allFinite() && AngleBetween(a, result.start_axes[best]) <= settings.inlier_angle) {
      inliers.push_back(a);
    }
  }
  result.axis = AverageDirections(inliers);
  result.num_inliers = static_cast<int>(inliers.size());
  for (const auto& a : result.start_axes)
    result.start_angles.push_back(AngleBetween(a, result.axis));

  const AxisCost c = EvaluateAxisCost(problem, result.axis);
  result.cost = c.planar + c.radial;
  result.planar_rms = std::sqrt(c.planar / n);
  result.radial_rms = std::sqrt(c.radial / n);
  result.radius = c.radius;
  result.tau = (spread.centroid - p_art_cor).dot(result.axis);        // Eq. 5.37
  result.p_art_circle_centre = p_art_cor + result.tau * result.axis;  // Eq. 5.36
  result.swept_angle = SweptAngle(problem.d, result.axis);
  result.converged = 2 * result.num_inliers > settings.num_starts && start_converged[best];
  return result;
}

}  // namespace twinbench
