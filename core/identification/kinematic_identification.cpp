#include "core/identification/kinematic_identification.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>  // ColPivHouseholderQR for the confounds
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

// The 99 % point of the norm of a 6-D standard Gaussian: beyond it a pose's whitened
// residual counts as an outlier in the noise and scale estimates.
constexpr double kOutlierNorm = 4.2;

// The chosen parameters with their Jacobian column scales (ParameterScale).
struct Spec {
  ParameterId id;
  double scale;
};

std::vector<Spec> Specs(const IdentificationChoice& c, const ArmVector& k_nominal) {
  std::vector<Spec> s;
  for (const ParameterId& id : ChosenParameters(c))
    s.push_back({id, ParameterScale(id, k_nominal)});
  return s;
}

// The state for normalised free variables z (x = z * scale) added to the start.
KinematicParameters Apply(const KinematicParameters& start, const std::vector<Spec>& specs,
                          const std::vector<int>& free, const double* z) {
  KinematicParameters p = start;
  for (std::size_t k = 0; k < free.size(); ++k) {
    const Spec& s = specs[free[k]];
    ApplyParameter(s.id, z[k] * s.scale, p);
  }
  return p;
}

// The whitened residual W r: W = L^-1 for the noise covariance L L^T, so that W r has unit
// covariance and the Huber loss and the standard errors speak of measurement sigmas.
Vector6d ScaledResidual(const RobotKinematics& nominal, const KinematicParameters& p,
                        const IdentificationSample& s, const Matrix6d& W) {
  return W * PoseResidual(PredictSensorTcp(nominal, p, s), s.T_sensor_tcp);
}

// W for a covariance: the inverse of its Cholesky factor. Throws when it is not positive
// definite (e.g. exact data: no noise to estimate).
bool WhiteningOf(const Matrix6d& cov, Matrix6d* W) {
  const Eigen::LLT<Matrix6d> llt(cov);
  if (llt.info() != Eigen::Success) return false;
  const Matrix6d L = llt.matrixL();
  *W = L.triangularView<Eigen::Lower>().solve(Matrix6d::Identity());
  return W->allFinite();
}

// d(scaled residuals) / dz by central differences, all samples stacked.
Eigen::MatrixXd Jacobian(const RobotKinematics& nominal, const KinematicParameters& start,
                         const std::vector<Spec>& specs, const std::vector<int>& free,
                         const std::vector<double>& z,
                         const std::vector<IdentificationSample>& samples, const Matrix6d& W) {
  Eigen::MatrixXd J(6 * samples.size(), free.size());
  const double h = 1e-4;
  for (std::size_t k = 0; k < free.size(); ++k) {
    std::vector<double> zp = z, zm = z;
    zp[k] += h;
    zm[k] -= h;
    const KinematicParameters pp = Apply(start, specs, free, zp.data());
    const KinematicParameters pm = Apply(start, specs, free, zm.data());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      J.block<6, 1>(6 * i, k) = (ScaledResidual(nominal, pp, samples[i], W) -
                                 ScaledResidual(nominal, pm, samples[i], W)) /
                                (2 * h);
    }
  }
  return J;
}

struct PoseCost {
  const RobotKinematics* nominal;
  const KinematicParameters* start;
  const std::vector<Spec>* specs;
  const std::vector<int>* free;
  const IdentificationSample* sample;
  const Matrix6d* W;
  bool operator()(double const* const* z, double* residuals) const {
    const Vector6d r = ScaledResidual(*nominal, Apply(*start, *specs, *free, z[0]), *sample, *W);
    for (int k = 0; k < 6; ++k) residuals[k] = r[k];
    return r.allFinite();
  }
};

void RmsErrors(const RobotKinematics& nominal, const KinematicParameters& p,
               const std::vector<IdentificationSample>& samples, double* rms_t, double* rms_rot) {
  double st = 0.0, sr = 0.0;
  for (const auto& s : samples) {
    const Vector6d r = PoseResidual(PredictSensorTcp(nominal, p, s), s.T_sensor_tcp);
    st += r.head<3>().squaredNorm();
    sr += r.tail<3>().squaredNorm();
  }
  *rms_t = std::sqrt(st / samples.size());
  *rms_rot = std::sqrt(sr / samples.size());
}

}  // namespace

Vector6d PoseResidual(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b) {
  const Eigen::Isometry3d dT = T_a.inverse() * T_b;
  Vector6d r;
  r.head<3>() = dT.translation();
  r.tail<3>() = RotationLog(dT.linear());
  return r;
}

Eigen::MatrixXd NominalSensitivity(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                   const std::vector<IdentificationSample>& samples,
                                   const IdentificationChoice& choice, const Matrix6d& W) {
  if (!(k_nominal.array() > 0.0).all()) {
    throw std::invalid_argument("NominalSensitivity: nominal stiffness must be > 0");
  }
  const std::vector<Spec> specs = Specs(choice, k_nominal);
  std::vector<int> all(specs.size());
  for (std::size_t k = 0; k < specs.size(); ++k) all[k] = static_cast<int>(k);
  Eigen::MatrixXd J = Jacobian(nominal, NominalParameters(k_nominal), specs, all,
                               std::vector<double>(specs.size(), 0.0), samples, W);
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const Spec& s = specs[k];
    // The state change of one report unit: K one percent up is c = 1 / (1.01 K) ~ c - 0.01 c.
    const double x_per_unit = s.id.group == ParameterGroup::kStiffness
                                  ? -0.01 / k_nominal[s.id.index]
                                  : 1.0 / ReportFactor(s.id);
    J.col(k) *= x_per_unit / s.scale;
  }
  return J;
}

Eigen::Isometry3d PredictSensorTcp(const RobotKinematics& nominal, const KinematicParameters& p,
                                   const IdentificationSample& s) {
  RobotConfiguration q;
  q.torso_yaw = s.torso_yaw;
  q.head = s.head;
  q.arm = s.motor_angles + s.torques.cwiseProduct(p.compliance);
  RobotKinematics kin = ApplyKinematicErrors(nominal, p.errors);
  kin.T_flange_tcp = kin.T_flange_tcp * p.tcp;
  return ComputeFrames(kin, q).T_sensor_tcp;
}

namespace {

// Which chosen parameters the poses can tell apart, from the column-normalised Jacobian at
// the start.
struct Identifiability {
  std::vector<bool> identifiable;
  std::vector<int> free;  ///< the identifiable ones' indices into the specs
  std::vector<std::vector<ParameterId>> coupled;
  double condition_number = 0.0;
};

Identifiability AnalyseIdentifiability(Eigen::MatrixXd J0, const std::vector<Spec>& specs,
                                       const IdentificationSettings& o) {
  Identifiability out;
  out.identifiable.assign(specs.size(), false);
  const Eigen::VectorXd norms = J0.colwise().norm();
  auto seen = [&](std::size_t k) { return norms[k] >= o.min_sensitivity && norms[k] > 0.0; };
  for (Eigen::Index k = 0; k < J0.cols(); ++k) {
    // Columns the poses hardly see take no part in the rank decision.
    if (seen(k)) {
      J0.col(k) /= norms[k];
    } else {
      J0.col(k).setZero();
    }
  }
  // In the order of the groups (ParameterGroup: offsets, compliance, docking, extrinsics,
  // the TCP frame, link lengths), a column is identifiable when it leaves the span of the
  // identifiable ones before it by more than the tolerance (Gram-Schmidt, orthogonalised
  // twice): of a confounded set, the robot's own parameters come first and the TCP-frame
  // correction (the measurement's bias) is the one reported as not identifiable.
  std::vector<Eigen::VectorXd> basis;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (!seen(k)) continue;
    Eigen::VectorXd r = J0.col(k);
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& q : basis) r -= q.dot(r) * q;
    }
    const double left = r.norm();
    if (left >= o.identifiability_tolerance) {
      out.identifiable[k] = true;
      basis.push_back(r / left);
    }
  }
  for (std::size_t k = 0; k < specs.size(); ++k) {
    if (out.identifiable[k]) out.free.push_back(static_cast<int>(k));
  }
  out.coupled.resize(specs.size());
  if (out.free.empty()) return out;
  Eigen::MatrixXd Jf(J0.rows(), out.free.size());
  for (std::size_t k = 0; k < out.free.size(); ++k) Jf.col(k) = J0.col(out.free[k]);
  // Confounds: an unidentifiable column written in the identifiable ones (least squares on
  // the normalised columns); a coefficient above 0.05 couples the two.
  if (out.free.size() < specs.size()) {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qf(Jf);
    for (std::size_t k = 0; k < specs.size(); ++k) {
      if (out.identifiable[k] || !seen(k)) continue;
      const Eigen::VectorXd beta = qf.solve(J0.col(k));
      for (std::size_t f = 0; f < out.free.size(); ++f) {
        if (std::abs(beta[f]) > 0.05) {
          out.coupled[k].push_back(specs[out.free[f]].id);
          out.coupled[out.free[f]].push_back(specs[k].id);
        }
      }
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jf);
  const Eigen::VectorXd sv = svd.singularValues();
  out.condition_number = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1] : INFINITY;
  return out;
}

// The least-squares problem over the identifiable parameters z (x = z * scale), solved
// robustly (Huber) by Ceres, weighted by the current whitening W.
struct Fit {
  const RobotKinematics& nominal;
  const KinematicParameters& start;
  const std::vector<Spec>& specs;
  const std::vector<int>& free;
  const std::vector<IdentificationSample>& samples;
  const IdentificationSettings& o;
  std::vector<double> z;
  Matrix6d W;

  void Solve(IdentificationResult& res) {
    ceres::Problem problem;
    for (const auto& s : samples) {
      auto* cost = new ceres::DynamicNumericDiffCostFunction<PoseCost, ceres::CENTRAL>(
          new PoseCost{&nominal, &start, &specs, &free, &s, &W});
      cost->AddParameterBlock(static_cast<int>(free.size()));
      cost->SetNumResiduals(6);
      problem.AddResidualBlock(
          cost, o.huber_sigmas > 0.0 ? new ceres::HuberLoss(o.huber_sigmas) : nullptr, z.data());
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_QR;
    options.max_num_iterations = o.max_iterations;
    options.function_tolerance = 1e-16;
    options.gradient_tolerance = 1e-16;
    options.parameter_tolerance = 1e-14;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    res.iterations += static_cast<int>(summary.iterations.size());
    res.converged = summary.termination_type == ceres::CONVERGENCE;
  }

  // Feasible GLS: the residual covariance of the fit (per degree of freedom, robust), its
  // whitening, a new fit; until the sigmas change by less than 1 %.
  // Few poses estimate a covariance poorly and whitening by it overfits (a direction the
  // residuals happen not to spread in gets all the weight): the full 6x6 needs many
  // degrees of freedom, its diagonal fewer, below that the sigmas stay.
  void EstimateNoise(IdentificationResult& res) {
    const double dof = static_cast<double>(samples.size()) - free.size() / 6.0;
    const bool full = dof >= o.full_noise_dof;
    for (int it = 0; o.estimate_noise && dof >= o.min_noise_dof && it < o.max_noise_iterations;
         ++it) {
      const KinematicParameters p = Apply(start, specs, free, z.data());
      // Winsorized scatter: a pose whose whitened residual is beyond the 99 % point of a
      // 6-D Gaussian (|W r| > 4.2) counts as if it were on that point, so that a failed
      // registration (a 5 deg outlier among 0.1 deg ones) cannot inflate the noise of all.
      // A Huber weight 4.2 / |W r| is not enough: the outlier's share still grows as |r|.
      Matrix6d cov = Matrix6d::Zero();
      for (const auto& s : samples) {
        const Vector6d r = PoseResidual(PredictSensorTcp(nominal, p, s), s.T_sensor_tcp);
        const double norm = (W * r).norm();
        const double c = norm > kOutlierNorm ? kOutlierNorm / norm : 1.0;
        cov += (c * c) * r * r.transpose();
      }
      cov /= dof;
      if (!full) cov = Matrix6d(cov.diagonal().asDiagonal());
      res.noise_full = full;
      Matrix6d W_new;
      if (!(cov.diagonal().minCoeff() > 1e-24) || !WhiteningOf(cov, &W_new)) break;
      const double change = (cov.diagonal().cwiseSqrt().array() /
                                 res.noise_covariance.diagonal().cwiseSqrt().array() -
                             1.0)
                                .abs()
                                .maxCoeff();
      W = W_new;
      res.noise_covariance = cov;
      res.noise_iterations = it + 1;
      Solve(res);
      if (change < 0.01) break;
    }
  }

  // Standard errors from the Jacobian at the solution: cov(z) = s^2 (J^T J)^-1, s^2 the
  // residual variance per degree of freedom (the residuals are in sigma units).
  Eigen::VectorXd StandardErrors(const KinematicParameters& estimate) const {
    const Eigen::MatrixXd J = Jacobian(nominal, start, specs, free, z, samples, W);
    double ssr = 0.0;
    // Winsorized like the noise: an outlier pose would otherwise scale every error bar.
    for (const auto& s : samples) {
      ssr += std::min(ScaledResidual(nominal, estimate, s, W).squaredNorm(),
                      kOutlierNorm * kOutlierNorm);
    }
    const double dof = static_cast<double>(J.rows() - J.cols());
    const double s2 = dof > 0 ? ssr / dof : 0.0;
    const Eigen::MatrixXd cov =
        (J.transpose() * J).ldlt().solve(Eigen::MatrixXd::Identity(free.size(), free.size()));
    return (s2 * cov.diagonal()).cwiseMax(0.0).cwiseSqrt();
  }
};

void CheckInputs(const ArmVector& k_nominal, const std::vector<IdentificationSample>& samples,
                 const std::vector<Spec>& specs, const IdentificationSettings& o) {
  if (samples.empty()) throw std::invalid_argument("IdentifyKinematics: no samples");
  if (!(k_nominal.array() > 0.0).all()) {
    throw std::invalid_argument("IdentifyKinematics: nominal stiffness must be > 0");
  }
  if (!(o.sigma_t > 0.0) || !(o.sigma_rot > 0.0)) {
    throw std::invalid_argument("IdentifyKinematics: sigma_t and sigma_rot must be > 0");
  }
  if (specs.empty()) throw std::invalid_argument("IdentifyKinematics: no parameter chosen");
  if (6 * samples.size() < specs.size()) {
    throw std::invalid_argument("IdentifyKinematics: " + std::to_string(6 * samples.size()) +
                                " residuals for " + std::to_string(specs.size()) + " parameters");
  }
}

// Every chosen parameter as reported: identifiable or not, its estimate and standard error
// in its unit (a stiffness as K = 1/c, its error through dK = K^2 dc).
std::vector<IdentifiedParameter> Report(const std::vector<Spec>& specs, const Identifiability& id,
                                        const std::vector<double>& z, const Eigen::VectorXd& se_z,
                                        const KinematicParameters& estimate) {
  std::vector<IdentifiedParameter> out;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const Spec& s = specs[k];
    IdentifiedParameter p;
    p.id = s.id;
    p.identifiable = id.identifiable[k];
    p.coupled_with = id.coupled[k];
    const auto it = std::find(id.free.begin(), id.free.end(), static_cast<int>(k));
    const double x = it == id.free.end() ? 0.0 : z[it - id.free.begin()] * s.scale;
    const double se = it == id.free.end() ? 0.0 : se_z[it - id.free.begin()] * s.scale;
    if (s.id.group == ParameterGroup::kStiffness) {
      const double K = 1.0 / estimate.compliance[s.id.index];
      p.value = K;
      p.standard_error = K * K * se;
    } else {
      p.value = x * ReportFactor(s.id);
      p.standard_error = se * ReportFactor(s.id);
    }
    out.push_back(p);
  }
  return out;
}

IdentificationResult IdentifyOnce(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                  const std::vector<IdentificationSample>& samples,
                                  const IdentificationSettings& o) {
  const std::vector<Spec> specs = Specs(o.choice, k_nominal);
  CheckInputs(k_nominal, samples, specs, o);
  const KinematicParameters start = NominalParameters(k_nominal);
  IdentificationResult res;
  res.chosen = static_cast<int>(specs.size());
  RmsErrors(nominal, start, samples, &res.rms_t_before, &res.rms_rot_before);

  // Identifiability at the start, on the column-normalised Jacobian, weighted by the
  // given sigmas.
  Matrix6d W = Matrix6d::Zero();
  W.diagonal() << Eigen::Vector3d::Constant(1.0 / o.sigma_t),
      Eigen::Vector3d::Constant(1.0 / o.sigma_rot);
  res.noise_covariance = W.diagonal().cwiseInverse().cwiseAbs2().asDiagonal();
  std::vector<int> all(specs.size());
  for (std::size_t k = 0; k < specs.size(); ++k) all[k] = static_cast<int>(k);
  const Identifiability id = AnalyseIdentifiability(
      Jacobian(nominal, start, specs, all, std::vector<double>(specs.size(), 0.0), samples, W),
      specs, o);
  res.rank = static_cast<int>(id.free.size());
  res.condition_number = id.condition_number;

  Fit fit{nominal, start, specs, id.free, samples, o, std::vector<double>(id.free.size(), 0.0), W};
  Eigen::VectorXd se_z = Eigen::VectorXd::Zero(id.free.size());
  if (!id.free.empty()) {
    fit.Solve(res);
    fit.EstimateNoise(res);
  } else {
    res.converged = true;
  }
  res.estimate = Apply(start, specs, id.free, fit.z.data());
  RmsErrors(nominal, res.estimate, samples, &res.rms_t_after, &res.rms_rot_after);
  if (!id.free.empty()) se_z = fit.StandardErrors(res.estimate);
  res.parameters = Report(specs, id, fit.z, se_z, res.estimate);
  return res;
}

// The whitened residual norm of each sample at the result's estimate.
std::vector<double> ResidualSigmas(const RobotKinematics& nominal,
                                   const std::vector<IdentificationSample>& samples,
                                   const IdentificationResult& r) {
  std::vector<double> out(samples.size(), 0.0);
  Matrix6d W;
  if (!WhiteningOf(r.noise_covariance, &W)) return out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    out[i] = (W * PoseResidual(PredictSensorTcp(nominal, r.estimate, samples[i]),
                               samples[i].T_sensor_tcp))
                 .norm();
  }
  return out;
}

}  // namespace

IdentificationResult IdentifyKinematics(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                        const std::vector<IdentificationSample>& samples,
                                        const IdentificationSettings& o) {
  if (o.outlier_sigmas < 0.0 || !std::isfinite(o.outlier_sigmas)) {
    throw std::invalid_argument("IdentifyKinematics: outlier_sigmas must be >= 0");
  }
  IdentificationResult res = IdentifyOnce(nominal, k_nominal, samples, o);
  res.residual_sigmas = ResidualSigmas(nominal, samples, res);
  if (!(o.outlier_sigmas > 0.0)) return res;
  // Drop, fit again, until no sample is beyond the threshold of the new fit's weighting; a
  // set with more than a fifth beyond it is not one of a few failed measurements, and its
  // fit is kept as it is.
  const std::size_t max_dropped = samples.size() / 5;
  std::vector<int> kept(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) kept[i] = static_cast<int>(i);
  std::vector<int> dropped;
  std::vector<double> kept_sigmas = res.residual_sigmas;
  for (int round = 0; round < 10; ++round) {
    std::vector<int> next, out;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      (kept_sigmas[k] > o.outlier_sigmas ? out : next).push_back(kept[k]);
    }
    if (out.empty() || dropped.size() + out.size() > max_dropped ||
        6 * next.size() < static_cast<std::size_t>(res.chosen)) {
      break;
    }
    std::vector<IdentificationSample> subset;
    for (int i : next) subset.push_back(samples[i]);
    IdentificationResult refit = IdentifyOnce(nominal, k_nominal, subset, o);
    kept_sigmas = ResidualSigmas(nominal, subset, refit);
    dropped.insert(dropped.end(), out.begin(), out.end());
    kept = next;
    res = std::move(refit);
  }
  std::sort(dropped.begin(), dropped.end());
  res.outliers = dropped;
  res.residual_sigmas = ResidualSigmas(nominal, samples, res);
  return res;
}

}  // namespace twinbench
