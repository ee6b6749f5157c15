#include "core/identification/least_squares.hpp"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>  // ColPivHouseholderQR for the confounds
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace twinbench {
namespace {

// The 99 % point of the norm of a 6-D standard Gaussian: beyond it a block's whitened
// residual counts as an outlier in the noise and scale estimates.
constexpr double kOutlierNorm = 4.2;

template <int D>
using Vec = Eigen::Matrix<double, D, 1>;
template <int D>
using Mat = Eigen::Matrix<double, D, D>;

// W for a covariance: the inverse of its Cholesky factor; false when it is not positive
// definite (e.g. exact data: no noise to estimate).
template <int D>
bool WhiteningOf(const Mat<D>& cov, Mat<D>* W) {
  const Eigen::LLT<Mat<D>> llt(cov);
  if (llt.info() != Eigen::Success) return false;
  const Mat<D> L = llt.matrixL();
  *W = L.template triangularView<Eigen::Lower>().solve(Mat<D>::Identity());
  return W->allFinite();
}

// One channel's whitening and covariance, in fixed-size matrices (a pose's 6 or a point's
// 3), so that every product is the same whatever the channel.
struct Channel {
  int d = 6;
  Mat<6> W6 = Mat<6>::Zero(), cov6 = Mat<6>::Zero();
  Mat<3> W3 = Mat<3>::Zero(), cov3 = Mat<3>::Zero();

  // The starting whitening: translations / sigma_t, rotations / sigma_rot.
  Channel(int size, double sigma_t, double sigma_rot) : d(size) {
    if (d == 6) {
      W6.diagonal() << Eigen::Vector3d::Constant(1.0 / sigma_t),
          Eigen::Vector3d::Constant(1.0 / sigma_rot);
      cov6 = W6.diagonal().cwiseInverse().cwiseAbs2().asDiagonal();
    } else {
      W3.diagonal() = Eigen::Vector3d::Constant(1.0 / sigma_t);
      cov3 = W3.diagonal().cwiseInverse().cwiseAbs2().asDiagonal();
    }
  }
  void Whiten(const double* r, double* out) const {
    if (d == 6) {
      const Vec<6> v = W6 * Eigen::Map<const Vec<6>>(r);
      std::copy(v.data(), v.data() + 6, out);
    } else {
      const Vec<3> v = W3 * Eigen::Map<const Vec<3>>(r);
      std::copy(v.data(), v.data() + 3, out);
    }
  }
  Eigen::MatrixXd Covariance() const {
    return d == 6 ? Eigen::MatrixXd(cov6) : Eigen::MatrixXd(cov3);
  }
};

// The model restricted to some samples, with the parameters being fitted.
struct Problem {
  const ResidualModel& model;
  const LeastSquaresSettings& o;
  std::vector<int> blocks;  ///< the active blocks
  std::vector<int> row;     ///< each active block's first row in the stacked residuals
  int rows = 0;
  std::vector<Channel> channels;
  std::vector<double> scale;  ///< the model's, per parameter
  /// Per parameter: scale / prior sigma, the prior row's derivative in solver units; 0: no
  /// prior.
  std::vector<double> prior;

  // The parameters for solver values z of the parameters `free` (x = z * scale), in x.
  void X(const std::vector<int>& free, const double* z, Eigen::VectorXd& x) const {
    x.setZero(model.NumParameters());
    for (std::size_t k = 0; k < free.size(); ++k) x[free[k]] = z[k] * scale[free[k]];
  }
  Eigen::VectorXd X(const std::vector<int>& free, const double* z) const {
    Eigen::VectorXd x;
    X(free, z, x);
    return x;
  }
  int Size(int b) const { return model.ChannelSize(model.Blocks()[b].channel); }
  void Raw(int b, const Eigen::VectorXd& x, double* r) const { model.Residual(b, x, r); }
  void Whitened(int b, const Eigen::VectorXd& x, double* out) const {
    double r[6];
    model.Residual(b, x, r);
    channels[model.Blocks()[b].channel].Whiten(r, out);
  }
  double SquaredWhitened(int b, const Eigen::VectorXd& x) const {
    double w[6];
    Whitened(b, x, w);
    return Size(b) == 6 ? Eigen::Map<const Vec<6>>(w).squaredNorm()
                        : Eigen::Map<const Vec<3>>(w).squaredNorm();
  }
};

Problem MakeProblem(const ResidualModel& model, const LeastSquaresSettings& o,
                    const std::vector<int>& samples) {
  Problem p{model, o, {}, {}, 0, {}, {}, {}};
  for (int k = 0; k < model.NumParameters(); ++k) {
    p.scale.push_back(model.Scale(k));
    const double sigma = model.PriorSigma(k);
    if (sigma < 0.0 || !std::isfinite(sigma)) {
      throw std::invalid_argument("parameter " + std::to_string(k) + ": prior sigma " +
                                  std::to_string(sigma) + " (expected >= 0)");
    }
    p.prior.push_back(sigma > 0.0 ? p.scale.back() / sigma : 0.0);
  }
  std::vector<bool> active(model.NumSamples(), false);
  for (int s : samples) active[s] = true;
  const std::vector<ResidualModel::Block>& all = model.Blocks();
  for (std::size_t b = 0; b < all.size(); ++b) {
    if (!active[all[b].sample]) continue;
    p.blocks.push_back(static_cast<int>(b));
    p.row.push_back(p.rows);
    p.rows += model.ChannelSize(all[b].channel);
  }
  for (int c = 0; c < model.NumChannels(); ++c) {
    p.channels.emplace_back(model.ChannelSize(c), o.sigma_t, o.sigma_rot);
  }
  return p;
}

// The whitened residuals of every active block at x, stacked.
Eigen::VectorXd WhitenedAll(const Problem& p, const Eigen::VectorXd& x) {
  Eigen::VectorXd raw(p.rows), out(p.rows);
  p.model.Residuals(x, p.blocks, p.row, raw.data());
  for (std::size_t i = 0; i < p.blocks.size(); ++i) {
    p.channels[p.model.Blocks()[p.blocks[i]].channel].Whiten(raw.data() + p.row[i],
                                                             out.data() + p.row[i]);
  }
  return out;
}

// The free parameters that have a prior.
std::vector<int> PriorRows(const Problem& p, const std::vector<int>& free) {
  std::vector<int> rows;
  for (std::size_t k = 0; k < free.size(); ++k) {
    if (p.prior[free[k]] > 0.0) rows.push_back(static_cast<int>(k));
  }
  return rows;
}

// Block b's whitened residual and its derivative with respect to the free parameters' z
// (d x free, row-major into `jz` when given) from the model's analytic Jacobian; false when
// the model has none.
bool AnalyticBlock(const Problem& p, int b, const std::vector<int>& free, const Eigen::VectorXd& x,
                   double* w, double* jz) {
  double r[6];
  Eigen::MatrixXd J;
  if (!p.model.ResidualJacobian(b, x, r, J)) return false;
  const int d = p.Size(b);
  const Channel& ch = p.channels[p.model.Blocks()[b].channel];
  ch.Whiten(r, w);
  if (jz == nullptr) return true;
  const Eigen::MatrixXd WJ = d == 6 ? Eigen::MatrixXd(ch.W6 * J) : Eigen::MatrixXd(ch.W3 * J);
  const int n = static_cast<int>(free.size());
  for (int i = 0; i < d; ++i) {
    for (int k = 0; k < n; ++k) jz[i * n + k] = WJ(i, free[k]) * p.scale[free[k]];
  }
  return true;
}

// d(whitened residuals) / dz, all active blocks stacked (the model's analytic Jacobian, or
// central differences), then one row per prior (z_k scale_k / sigma_k: linear).
Eigen::MatrixXd Jacobian(const Problem& p, const std::vector<int>& free,
                         const std::vector<double>& z) {
  const std::vector<int> priors = PriorRows(p, free);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(p.rows + static_cast<int>(priors.size()),
                                            static_cast<int>(free.size()));
  for (std::size_t i = 0; i < priors.size(); ++i) {
    J(p.rows + static_cast<int>(i), priors[i]) = p.prior[free[priors[i]]];
  }
  if (!p.blocks.empty()) {
    const Eigen::VectorXd x = p.X(free, z.data());
    const int n = static_cast<int>(free.size());
    std::vector<double> w(6), jz(6 * std::max(1, n));
    if (AnalyticBlock(p, p.blocks[0], free, x, w.data(), jz.data())) {
      for (std::size_t i = 0; i < p.blocks.size(); ++i) {
        AnalyticBlock(p, p.blocks[i], free, x, w.data(), jz.data());
        const int d = p.Size(p.blocks[i]);
        for (int r = 0; r < d; ++r) {
          for (int k = 0; k < n; ++k) J(p.row[i] + r, k) = jz[r * n + k];
        }
      }
      return J;
    }
  }
  const double h = 1e-4;
  for (std::size_t k = 0; k < free.size(); ++k) {
    std::vector<double> zp = z, zm = z;
    zp[k] += h;
    zm[k] -= h;
    const Eigen::VectorXd rp = WhitenedAll(p, p.X(free, zp.data()));
    const Eigen::VectorXd rm = WhitenedAll(p, p.X(free, zm.data()));
    for (std::size_t i = 0; i < p.blocks.size(); ++i) {
      if (p.Size(p.blocks[i]) == 6) {
        J.block<6, 1>(p.row[i], k) = (Eigen::Map<const Vec<6>>(rp.data() + p.row[i]) -
                                      Eigen::Map<const Vec<6>>(rm.data() + p.row[i])) /
                                     (2 * h);
      } else {
        J.block<3, 1>(p.row[i], k) = (Eigen::Map<const Vec<3>>(rp.data() + p.row[i]) -
                                      Eigen::Map<const Vec<3>>(rm.data() + p.row[i])) /
                                     (2 * h);
      }
    }
  }
  return J;
}

// A block with the model's analytic Jacobian.
class AnalyticCost : public ceres::CostFunction {
 public:
  AnalyticCost(const Problem* p, const std::vector<int>* free, int block)
      : p_(p), free_(free), block_(block) {
    set_num_residuals(p->Size(block));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(free->size()));
  }
  bool Evaluate(double const* const* z, double* residuals, double** jacobians) const override {
    p_->X(*free_, z[0], x_);
    AnalyticBlock(*p_, block_, *free_, x_, residuals,
                  jacobians != nullptr ? jacobians[0] : nullptr);
    const int d = p_->Size(block_);
    return std::all_of(residuals, residuals + d, [](double v) { return std::isfinite(v); });
  }

 private:
  const Problem* p_;
  const std::vector<int>* free_;
  int block_;
  mutable Eigen::VectorXd x_;  ///< reused (Ceres evaluates on one thread)
};

struct BlockCost {
  const Problem* p;
  const std::vector<int>* free;
  int block;
  mutable Eigen::VectorXd x;  ///< the parameters, reused (Ceres evaluates on one thread)
  bool operator()(double const* const* z, double* residuals) const {
    p->X(*free, z[0], x);
    p->Whitened(block, x, residuals);
    const int d = p->Size(block);
    return std::all_of(residuals, residuals + d, [](double v) { return std::isfinite(v); });
  }
};

// A Gaussian prior's residual on one free parameter: z_k scale_k / sigma_k.
struct PriorCost {
  int k;
  double weight;
  bool operator()(double const* const* z, double* residual) const {
    residual[0] = z[0][k] * weight;
    return true;
  }
};

// RMS of the translation and rotation parts per channel.
void RmsErrors(const Problem& p, const Eigen::VectorXd& x, std::vector<ChannelFit>& fits,
               bool after) {
  std::vector<double> st(fits.size(), 0.0), sr(fits.size(), 0.0);
  std::vector<int> n(fits.size(), 0);
  for (int b : p.blocks) {
    const int c = p.model.Blocks()[b].channel;
    double r[6];
    p.Raw(b, x, r);
    st[c] += Eigen::Map<const Vec<3>>(r).squaredNorm();
    if (p.Size(b) == 6) sr[c] += Eigen::Map<const Vec<3>>(r + 3).squaredNorm();
    ++n[c];
  }
  for (std::size_t c = 0; c < fits.size(); ++c) {
    const double rt = n[c] ? std::sqrt(st[c] / n[c]) : 0.0;
    const double rr = n[c] ? std::sqrt(sr[c] / n[c]) : 0.0;
    (after ? fits[c].rms_t_after : fits[c].rms_t_before) = rt;
    (after ? fits[c].rms_rot_after : fits[c].rms_rot_before) = rr;
    fits[c].blocks = n[c];
  }
}

// Which parameters the data can tell apart, from the column-normalised Jacobian at the
// start; the confounds; the condition number of the identifiable columns.
void AnalyseIdentifiability(Eigen::MatrixXd J0, const LeastSquaresSettings& o, LeastSquaresFit& fit,
                            std::vector<int>& free) {
  const int P = static_cast<int>(J0.cols());
  fit.identifiable.assign(P, false);
  const Eigen::VectorXd norms = J0.colwise().norm();
  auto seen = [&](int k) { return norms[k] >= o.min_sensitivity && norms[k] > 0.0; };
  for (int k = 0; k < P; ++k) {
    // Columns the data hardly see take no part in the rank decision.
    if (seen(k)) {
      J0.col(k) /= norms[k];
    } else {
      J0.col(k).setZero();
    }
  }
  // In the model's parameter order, a column is identifiable when it leaves the span of the
  // identifiable ones before it by more than the tolerance (Gram-Schmidt, orthogonalised
  // twice): of a confounded set the earlier parameter stays.
  std::vector<Eigen::VectorXd> basis;
  for (int k = 0; k < P; ++k) {
    if (!seen(k)) continue;
    Eigen::VectorXd r = J0.col(k);
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& q : basis) r -= q.dot(r) * q;
    }
    const double left = r.norm();
    if (left >= o.identifiability_tolerance) {
      fit.identifiable[k] = true;
      basis.push_back(r / left);
    }
  }
  for (int k = 0; k < P; ++k) {
    if (fit.identifiable[k]) free.push_back(k);
  }
  fit.coupled.assign(P, {});
  if (free.empty()) return;
  Eigen::MatrixXd Jf(J0.rows(), free.size());
  for (std::size_t k = 0; k < free.size(); ++k) Jf.col(k) = J0.col(free[k]);
  // Confounds: an unidentifiable column written in the identifiable ones (least squares on
  // the normalised columns); a coefficient above 0.05 couples the two.
  if (static_cast<int>(free.size()) < P) {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qf(Jf);
    for (int k = 0; k < P; ++k) {
      if (fit.identifiable[k] || !seen(k)) continue;
      const Eigen::VectorXd beta = qf.solve(J0.col(k));
      for (std::size_t f = 0; f < free.size(); ++f) {
        if (std::abs(beta[f]) > 0.05) {
          fit.coupled[k].push_back(free[f]);
          fit.coupled[free[f]].push_back(k);
        }
      }
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jf);
  const Eigen::VectorXd sv = svd.singularValues();
  fit.condition_number = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1] : INFINITY;
}

// The robust fit from the current z, whitened by the current channels.
void Solve(const Problem& p, const std::vector<int>& free, std::vector<double>& z,
           LeastSquaresFit& fit) {
  ceres::Problem problem;
  Eigen::MatrixXd probe;
  double r[6];
  const bool analytic =
      !p.blocks.empty() && p.model.ResidualJacobian(p.blocks[0], p.X(free, z.data()), r, probe);
  for (int b : p.blocks) {
    ceres::CostFunction* cost = nullptr;
    if (analytic) {
      cost = new AnalyticCost(&p, &free, b);
    } else {
      auto* numeric = new ceres::DynamicNumericDiffCostFunction<BlockCost, ceres::CENTRAL>(
          new BlockCost{&p, &free, b, Eigen::VectorXd()});
      numeric->AddParameterBlock(static_cast<int>(free.size()));
      numeric->SetNumResiduals(p.Size(b));
      cost = numeric;
    }
    problem.AddResidualBlock(
        cost, p.o.huber_sigmas > 0.0 ? new ceres::HuberLoss(p.o.huber_sigmas) : nullptr, z.data());
  }
  for (const int k : PriorRows(p, free)) {
    auto* cost = new ceres::DynamicNumericDiffCostFunction<PriorCost, ceres::CENTRAL>(
        new PriorCost{k, p.prior[free[k]]});
    cost->AddParameterBlock(static_cast<int>(free.size()));
    cost->SetNumResiduals(1);
    problem.AddResidualBlock(cost, nullptr, z.data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = p.o.max_iterations;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-14;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  fit.iterations += static_cast<int>(summary.iterations.size());
  fit.converged = summary.termination_type == ceres::CONVERGENCE;
}

// A channel's new covariance from the fit's residuals (winsorized: a block whose whitened
// residual is beyond the 99 % point of a 6-D Gaussian, 4.2, counts as if it were on that
// point, so that a failed registration cannot inflate the noise of all), per degree of
// freedom, its diagonal only unless `full`. False when it cannot whiten.
template <int D>
bool NewCovariance(const Problem& p, int channel, const Eigen::VectorXd& x, double dof, bool full,
                   const Mat<D>& W, Mat<D>* cov_out, Mat<D>* W_out) {
  Mat<D> cov = Mat<D>::Zero();
  for (int b : p.blocks) {
    if (p.model.Blocks()[b].channel != channel) continue;
    double raw[6];
    p.Raw(b, x, raw);
    const Vec<D> r = Eigen::Map<const Vec<D>>(raw);
    const double norm = (W * r).norm();
    const double c = norm > kOutlierNorm ? kOutlierNorm / norm : 1.0;
    cov += (c * c) * r * r.transpose();
  }
  cov /= dof;
  if (!full) cov = Mat<D>(cov.diagonal().asDiagonal());
  if (!(cov.diagonal().minCoeff() > 1e-24) || !WhiteningOf<D>(cov, W_out)) return false;
  *cov_out = cov;
  return true;
}

// Feasible GLS: each channel's residual covariance of the fit, its whitening, a new fit;
// until the sigmas change by less than 1 %. Few blocks estimate a covariance poorly and
// whitening by it overfits (a direction the residuals happen not to spread in gets all the
// weight): the full matrix needs many degrees of freedom, its diagonal fewer, below that
// the sigmas stay.
void EstimateNoise(Problem& p, const std::vector<int>& free, std::vector<double>& z,
                   LeastSquaresFit& fit) {
  const int C = static_cast<int>(p.channels.size());
  std::vector<double> dof(C, 0.0);
  std::vector<bool> estimable(C, false);
  for (int c = 0; c < C; ++c) {
    const double rows_c = static_cast<double>(fit.channels[c].blocks) * p.channels[c].d;
    const double share = C == 1 ? 1.0 : rows_c / p.rows;
    dof[c] = static_cast<double>(fit.channels[c].blocks) -
             free.size() / static_cast<double>(p.channels[c].d) * share;
    estimable[c] = dof[c] >= p.o.min_noise_dof;
  }
  for (int it = 0; p.o.estimate_noise && it < p.o.max_noise_iterations; ++it) {
    const Eigen::VectorXd x = p.X(free, z.data());
    bool updated = false;
    double change = 0.0;
    for (int c = 0; c < C; ++c) {
      if (!estimable[c]) continue;
      Channel& ch = p.channels[c];
      const bool full = dof[c] >= p.o.full_noise_dof;
      fit.channels[c].noise_full = full;
      const Eigen::VectorXd before = ch.Covariance().diagonal();
      bool ok = false;
      if (ch.d == 6) {
        Mat<6> cov, W;
        ok = NewCovariance<6>(p, c, x, dof[c], full, ch.W6, &cov, &W);
        if (ok) ch.W6 = W, ch.cov6 = cov;
      } else {
        Mat<3> cov, W;
        ok = NewCovariance<3>(p, c, x, dof[c], full, ch.W3, &cov, &W);
        if (ok) ch.W3 = W, ch.cov3 = cov;
      }
      if (!ok) {
        estimable[c] = false;
        continue;
      }
      const Eigen::VectorXd after = ch.Covariance().diagonal();
      change = std::max(
          change, (after.cwiseSqrt().array() / before.cwiseSqrt().array() - 1.0).abs().maxCoeff());
      fit.channels[c].noise_iterations = it + 1;
      updated = true;
    }
    if (!updated) break;
    Solve(p, free, z, fit);
    if (change < 0.01) break;
  }
}

// Standard errors from the Jacobian at the solution: cov(z) = s^2 (J^T J)^-1, s^2 the
// residual variance per degree of freedom (the residuals are in sigma units), winsorized
// like the noise: an outlier block would otherwise scale every error bar.
Eigen::VectorXd StandardErrors(const Problem& p, const std::vector<int>& free,
                               const std::vector<double>& z) {
  const Eigen::MatrixXd J = Jacobian(p, free, z);
  const Eigen::VectorXd x = p.X(free, z.data());
  double ssr = 0.0;
  for (int b : p.blocks) ssr += std::min(p.SquaredWhitened(b, x), kOutlierNorm * kOutlierNorm);
  for (const int k : PriorRows(p, free)) ssr += std::pow(z[k] * p.prior[free[k]], 2);
  const double dof = static_cast<double>(J.rows() - J.cols());
  const double s2 = dof > 0 ? ssr / dof : 0.0;
  const Eigen::MatrixXd cov =
      (J.transpose() * J).ldlt().solve(Eigen::MatrixXd::Identity(free.size(), free.size()));
  return (s2 * cov.diagonal()).cwiseMax(0.0).cwiseSqrt();
}

void CheckInputs(const ResidualModel& m, const LeastSquaresSettings& o, int rows) {
  if (m.NumParameters() == 0) throw std::invalid_argument("no parameter chosen");
  if (m.Blocks().empty()) throw std::invalid_argument("no samples");
  if (!(o.sigma_t > 0.0) || !(o.sigma_rot > 0.0)) {
    throw std::invalid_argument("sigma_t and sigma_rot must be > 0");
  }
  for (int c = 0; c < m.NumChannels(); ++c) {
    if (m.ChannelSize(c) != 3 && m.ChannelSize(c) != 6) {
      throw std::invalid_argument("channel " + std::to_string(c) + " has size " +
                                  std::to_string(m.ChannelSize(c)) + " (expected 3 or 6)");
    }
  }
  if (rows < m.NumParameters()) {
    throw std::invalid_argument(std::to_string(rows) + " residuals for " +
                                std::to_string(m.NumParameters()) + " parameters");
  }
}

LeastSquaresFit FitOnce(const ResidualModel& model, const LeastSquaresSettings& o,
                        const std::vector<int>& samples) {
  Problem p = MakeProblem(model, o, samples);
  CheckInputs(model, o, p.rows);
  const int P = model.NumParameters();
  LeastSquaresFit fit;
  fit.channels.resize(model.NumChannels());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(P);
  RmsErrors(p, zero, fit.channels, /*after=*/false);
  for (int c = 0; c < model.NumChannels(); ++c) {
    fit.channels[c].noise_covariance = p.channels[c].Covariance();
  }
  std::vector<int> all(P);
  for (int k = 0; k < P; ++k) all[k] = k;
  std::vector<int> free;
  AnalyseIdentifiability(Jacobian(p, all, std::vector<double>(P, 0.0)), o, fit, free);
  fit.rank = static_cast<int>(free.size());
  std::vector<double> z(free.size(), 0.0);
  if (!free.empty()) {
    Solve(p, free, z, fit);
    EstimateNoise(p, free, z, fit);
  } else {
    fit.converged = true;
  }
  fit.x = p.X(free, z.data());
  RmsErrors(p, fit.x, fit.channels, /*after=*/true);
  for (int c = 0; c < model.NumChannels(); ++c) {
    fit.channels[c].noise_covariance = p.channels[c].Covariance();
  }
  fit.standard_error = Eigen::VectorXd::Zero(P);
  if (!free.empty()) {
    const Eigen::VectorXd se_z = StandardErrors(p, free, z);
    for (std::size_t k = 0; k < free.size(); ++k) {
      fit.standard_error[free[k]] = se_z[k] * model.Scale(free[k]);
    }
  }
  return fit;
}

// Every sample's whitened residual norm at the fit (all its blocks), whitened by the
// channels' final covariances; zeros when one cannot whiten.
std::vector<double> ResidualSigmas(const ResidualModel& model, const LeastSquaresFit& fit) {
  std::vector<double> sq(model.NumSamples(), 0.0);
  std::vector<Channel> channels;
  for (int c = 0; c < model.NumChannels(); ++c) {
    Channel ch(model.ChannelSize(c), 1.0, 1.0);
    const Eigen::MatrixXd& cov = fit.channels[c].noise_covariance;
    const bool ok =
        ch.d == 6 ? WhiteningOf<6>(Mat<6>(cov), &ch.W6) : WhiteningOf<3>(Mat<3>(cov), &ch.W3);
    if (!ok) return std::vector<double>(model.NumSamples(), 0.0);
    channels.push_back(ch);
  }
  const std::vector<ResidualModel::Block>& blocks = model.Blocks();
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    double r[6], w[6];
    model.Residual(static_cast<int>(b), fit.x, r);
    const Channel& ch = channels[blocks[b].channel];
    ch.Whiten(r, w);
    sq[blocks[b].sample] += ch.d == 6 ? Eigen::Map<const Vec<6>>(w).squaredNorm()
                                      : Eigen::Map<const Vec<3>>(w).squaredNorm();
  }
  std::vector<double> out(sq.size());
  for (std::size_t s = 0; s < sq.size(); ++s) out[s] = std::sqrt(sq[s]);
  return out;
}

// Rows of the given samples' blocks.
int RowsOf(const ResidualModel& model, const std::vector<int>& samples) {
  std::vector<bool> active(model.NumSamples(), false);
  for (int s : samples) active[s] = true;
  int rows = 0;
  for (const ResidualModel::Block& b : model.Blocks()) {
    if (active[b.sample]) rows += model.ChannelSize(b.channel);
  }
  return rows;
}

}  // namespace

LeastSquaresFit FitResidualModel(const ResidualModel& model, const LeastSquaresSettings& o) {
  std::vector<int> all(model.NumSamples());
  for (int s = 0; s < model.NumSamples(); ++s) all[s] = s;
  return FitResidualModel(model, o, all);
}

LeastSquaresFit FitResidualModel(const ResidualModel& model, const LeastSquaresSettings& o,
                                 const std::vector<int>& samples) {
  if (o.outlier_sigmas < 0.0 || !std::isfinite(o.outlier_sigmas)) {
    throw std::invalid_argument("outlier_sigmas must be >= 0");
  }
  for (const int s : samples) {
    if (s < 0 || s >= model.NumSamples()) {
      throw std::invalid_argument("sample " + std::to_string(s) + " of " +
                                  std::to_string(model.NumSamples()));
    }
  }
  std::vector<int> kept = samples;
  LeastSquaresFit fit = FitOnce(model, o, kept);
  fit.residual_sigmas = ResidualSigmas(model, fit);
  if (!(o.outlier_sigmas > 0.0)) return fit;
  // Drop, fit again, until no sample is beyond the threshold of the new fit's weighting; a
  // set with more than a fifth beyond it is not one of a few failed measurements, and its
  // fit is kept as it is.
  const std::size_t max_dropped = kept.size() / 5;
  std::vector<int> dropped;
  std::vector<double> sigmas = fit.residual_sigmas;
  for (int round = 0; round < 10; ++round) {
    std::vector<int> next, out;
    for (int s : kept) (sigmas[s] > o.outlier_sigmas ? out : next).push_back(s);
    if (out.empty() || dropped.size() + out.size() > max_dropped ||
        RowsOf(model, next) < model.NumParameters()) {
      break;
    }
    LeastSquaresFit refit = FitOnce(model, o, next);
    sigmas = ResidualSigmas(model, refit);
    dropped.insert(dropped.end(), out.begin(), out.end());
    kept = next;
    fit = std::move(refit);
  }
  std::sort(dropped.begin(), dropped.end());
  fit.outliers = dropped;
  fit.residual_sigmas = ResidualSigmas(model, fit);
  return fit;
}

Eigen::MatrixXd NominalJacobian(const ResidualModel& model, const std::vector<Eigen::MatrixXd>& W) {
  const LeastSquaresSettings o;
  std::vector<int> samples(model.NumSamples());
  for (int s = 0; s < model.NumSamples(); ++s) samples[s] = s;
  Problem p = MakeProblem(model, o, samples);
  for (int c = 0; c < model.NumChannels(); ++c) {
    if (p.channels[c].d == 6) {
      p.channels[c].W6 = W.at(c);
    } else {
      p.channels[c].W3 = W.at(c);
    }
  }
  const int P = model.NumParameters();
  std::vector<int> all(P);
  for (int k = 0; k < P; ++k) all[k] = k;
  return Jacobian(p, all, std::vector<double>(P, 0.0));
}

}  // namespace twinbench
