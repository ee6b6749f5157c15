#include "core/identification/pose_design.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace twinbench {

namespace {

// A weak prior on every parameter (a standard error of 1000 tolerances, or 1000 units for a
// nuisance) keeps the information invertible while the set cannot yet see every parameter.
Eigen::MatrixXd Prior(const std::vector<double>& tolerance) {
  Eigen::VectorXd d(tolerance.size());
  for (std::size_t k = 0; k < tolerance.size(); ++k) {
    const double se = 1e3 * (tolerance[k] > 0.0 ? tolerance[k] : 1.0);
    d[k] = 1.0 / (se * se);
  }
  return d.asDiagonal();
}

Eigen::VectorXd Variances(const Eigen::MatrixXd& information) {
  const Eigen::LLT<Eigen::MatrixXd> llt(information);
  const Eigen::MatrixXd cov =
      llt.solve(Eigen::MatrixXd::Identity(information.rows(), information.cols()));
  return cov.diagonal();
}

double Criterion(const Eigen::VectorXd& variances, const Eigen::VectorXd& weights) {
  return variances.dot(weights);
}

std::vector<double> Se(const Eigen::VectorXd& variances) {
  std::vector<double> out(variances.size());
  for (Eigen::Index k = 0; k < variances.size(); ++k) out[k] = std::sqrt(variances[k]);
  return out;
}

}  // namespace

PoseDesign DesignPoses(const RobotKinematics& nominal, const ArmVector& k_nominal,
                       const std::vector<IdentificationSample>& candidates, int count,
                       const PoseDesignSettings& o) {
  if (count < 1 || count > static_cast<int>(candidates.size())) {
    throw std::invalid_argument("DesignPoses: " + std::to_string(count) + " poses of " +
                                std::to_string(candidates.size()) + " candidates");
  }
  if (!(o.sigma.array() > 0.0).all()) {
    throw std::invalid_argument("DesignPoses: the sigmas must be > 0");
  }
  const std::vector<ParameterId> parameters = ChosenParameters(o.choice);
  const std::size_t P = parameters.size();
  if (P == 0) throw std::invalid_argument("DesignPoses: no parameter chosen");
  std::vector<double> tolerance = o.tolerance;
  if (tolerance.empty()) tolerance.assign(P, 1.0);
  if (tolerance.size() != P) {
    throw std::invalid_argument("DesignPoses: " + std::to_string(tolerance.size()) +
                                " tolerances for " + std::to_string(P) + " parameters");
  }
  for (double t : tolerance) {
    if (!(t >= 0.0) || !std::isfinite(t)) {
      throw std::invalid_argument("DesignPoses: a tolerance must be >= 0");
    }
  }
  const Matrix6d W = Matrix6d(o.sigma.cwiseInverse().asDiagonal());
  const KinematicParameters p0 = NominalParameters(k_nominal);
  // Linearised where each candidate's measurement is what the nominal model predicts.
  std::vector<IdentificationSample> at_nominal = candidates;
  for (auto& s : at_nominal) s.T_sensor_tcp = PredictSensorTcp(nominal, p0, s);
  const Eigen::MatrixXd J = NominalSensitivity(nominal, k_nominal, at_nominal, o.choice, W);
  std::vector<Eigen::MatrixXd> info(candidates.size());
  Eigen::MatrixXd all = Prior(tolerance);
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto block = J.middleRows(6 * i, 6);
    info[i] = block.transpose() * block;
    all += info[i];
  }

  PoseDesign d;
  d.parameters = parameters;
  const Eigen::VectorXd var_all = Variances(all);
  d.se_all = Se(var_all);
  Eigen::VectorXd weights = Eigen::VectorXd::Zero(P);
  d.in_criterion.assign(P, false);
  for (std::size_t k = 0; k < P; ++k) {
    if (tolerance[k] > 0.0 && d.se_all[k] <= tolerance[k]) {
      d.in_criterion[k] = true;
      weights[k] = 1.0 / (tolerance[k] * tolerance[k]);
    }
  }

  Eigen::MatrixXd first = Prior(tolerance);
  for (int i = 0; i < count; ++i) first += info[i];
  const Eigen::VectorXd var_first = Variances(first);
  d.se_first = Se(var_first);
  d.criterion_first = Criterion(var_first, weights);

  // Greedy forward selection. Each step tries every candidate left (a P x P Cholesky each:
  // 300 candidates x 30 steps of 20 parameters take milliseconds).
  Eigen::MatrixXd A = Prior(tolerance);
  std::vector<bool> used(candidates.size(), false);
  for (int n = 0; n < count; ++n) {
    double best = std::numeric_limits<double>::infinity();
    int best_i = -1;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (used[i]) continue;
      const double c = Criterion(Variances(A + info[i]), weights);
      if (c < best) {
        best = c;
        best_i = static_cast<int>(i);
      }
    }
    used[best_i] = true;
    d.chosen.push_back(best_i);
    A += info[best_i];
  }
  const Eigen::VectorXd var_design = Variances(A);
  d.se_design = Se(var_design);
  d.criterion_design = Criterion(var_design, weights);
  return d;
}

}  // namespace twinbench
