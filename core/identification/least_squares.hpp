#pragma once
// The one identification core: robust nonlinear least squares of a measurement model's
// parameters, whatever the model (the bench's DH robot seen by its camera,
// kinematic_identification.hpp; any URDF seen by a tracker's markers). A model has
// parameters with a typical size each, channels (a measured frame: a 6-D pose [t; w] or a
// 3-D point) and blocks (one channel's observation in one sample); the core fits the
// parameters by Ceres (Levenberg-Marquardt, Huber loss) on the whitened residuals, decides
// which parameters the data can tell apart (ordered Gram-Schmidt on the column-normalised
// Jacobian; the confounded ones are reported with the ones that absorb them and held at 0),
// optionally estimates each channel's noise covariance from the fit and refits whitened by
// it (feasible GLS), drops gross outlier samples, and gives standard errors.

#include <Eigen/Core>
#include <vector>

namespace twinbench {

class ResidualModel {
 public:
  struct Block {
    int sample = 0;
    int channel = 0;
  };
  virtual ~ResidualModel() = default;
  virtual int NumParameters() const = 0;
  /// Parameter k's typical size (its SI unit): the step of its Jacobian column and the
  /// solver's unit.
  virtual double Scale(int k) const = 0;
  virtual int NumSamples() const = 0;
  virtual int NumChannels() const = 0;
  /// 6: a pose residual [t; w] (m, rad); 3: a point's (m).
  virtual int ChannelSize(int channel) const = 0;
  virtual const std::vector<Block>& Blocks() const = 0;
  /// Block b's residual and its derivative with respect to every parameter (J:
  /// ChannelSize x NumParameters, per SI unit), when the model has them analytically; false
  /// (the default): the core takes central differences of Residual.
  virtual bool ResidualJacobian(int /*block*/, const Eigen::VectorXd& /*x*/, double* /*r*/,
                                Eigen::MatrixXd& /*J*/) const {
    return false;
  }
  /// A Gaussian prior on parameter k: its standard deviation (SI) about 0 (the model's
  /// start); 0 (the default): none. A parameter with a prior is always identifiable.
  virtual double PriorSigma(int /*k*/) const { return 0.0; }
  /// Block b's residual (ChannelSize entries, SI) at the parameters x (NumParameters
  /// values, SI; 0 is the nominal model).
  virtual void Residual(int block, const Eigen::VectorXd& x, double* r) const = 0;
  /// The residuals of several blocks at the same x, each at out[offset[i]]. A model whose
  /// state for x is costly to set up overrides it to set it up once.
  virtual void Residuals(const Eigen::VectorXd& x, const std::vector<int>& blocks,
                         const std::vector<int>& offset, double* out) const {
    for (std::size_t i = 0; i < blocks.size(); ++i) Residual(blocks[i], x, out + offset[i]);
  }
};

struct LeastSquaresSettings {
  /// The starting whitening of every channel: translation residuals / sigma_t (m),
  /// rotation residuals / sigma_rot (rad), so that the Huber loss and the standard errors
  /// speak of measurement sigmas.
  double sigma_t = 0.5e-3;
  double sigma_rot = 2.0e-3;
  /// When true, each channel's noise is estimated instead: after a first fit with the
  /// sigmas above, the channel's residual covariance is estimated from the fit and the
  /// problem is solved again whitened by it (feasible generalised least squares), until
  /// the covariance settles (at most max_noise_iterations). The identifiability decision
  /// stays the first pass's.
  bool estimate_noise = false;
  int max_noise_iterations = 5;
  /// Degrees of freedom (the channel's blocks less its share of the parameters over its
  /// size) the estimate needs: at least min_noise_dof for the covariance's diagonal (else
  /// the sigmas stay), full_noise_dof for the full matrix.
  double min_noise_dof = 12.0;
  double full_noise_dof = 20.0;
  /// Huber loss threshold, in sigmas of the scaled residual; <= 0: plain least squares.
  double huber_sigmas = 3.0;
  /// Gross outliers (a registration in a wrong minimum): > 0 drops every sample whose
  /// whitened residual at the estimate (all its blocks, the norm) is longer than this, in
  /// sigmas of the final weighting (a Gaussian 6-D pose exceeds 8 once in ~10^10), and fits
  /// again, until none is left, at most 10 rounds and a fifth of the samples; the dropped
  /// ones are reported. 0: off.
  double outlier_sigmas = 0.0;
  /// A parameter is not identifiable when its column of the column-normalised Jacobian lies
  /// within this distance (the sine of the angle) of the span of the identifiable columns
  /// before it, in the model's parameter order.
  double identifiability_tolerance = 1e-3;
  /// A parameter is not identifiable either when a change of its typical size (Scale)
  /// moves the stacked whitened residuals by less than this in all (root sum of squares):
  /// the samples hardly see it (e.g. the compliance of a joint that carries no torque).
  double min_sensitivity = 0.05;
  int max_iterations = 100;
};

struct ChannelFit {
  int blocks = 0;  ///< observations of the channel fitted
  /// The covariance the final fit was whitened with (the sigmas' squares when fixed).
  Eigen::MatrixXd noise_covariance;
  int noise_iterations = 0;
  bool noise_full = false;
  /// RMS of the translation and rotation parts of the residuals, before (nominal) and
  /// after the fit (m, rad; rotation 0 for a point channel).
  double rms_t_before = 0.0, rms_t_after = 0.0, rms_rot_before = 0.0, rms_rot_after = 0.0;
};

struct LeastSquaresFit {
  Eigen::VectorXd x;               ///< SI; 0 for the unidentifiable parameters
  Eigen::VectorXd standard_error;  ///< SI; 0 for the unidentifiable parameters
  std::vector<bool> identifiable;
  /// For an unidentifiable parameter the identifiable ones that absorb it; for an
  /// identifiable one the unidentifiable ones it absorbs.
  std::vector<std::vector<int>> coupled;
  int rank = 0;
  double condition_number = 0.0;  ///< of the identifiable, column-normalised Jacobian
  int iterations = 0;
  bool converged = false;
  std::vector<ChannelFit> channels;
  std::vector<int> outliers;            ///< samples dropped as gross outliers, ascending
  std::vector<double> residual_sigmas;  ///< per sample at the fit (final whitening)
};

/// Fits `model`. Throws std::invalid_argument for no parameter, no block, a sigma <= 0, a
/// negative outlier_sigmas, a channel size other than 3 or 6, or fewer residuals than
/// parameters.
LeastSquaresFit FitResidualModel(const ResidualModel& model, const LeastSquaresSettings& settings);
/// The same on some samples only (the rest held out, e.g. a cross-validation fold);
/// residual_sigmas still covers every sample.
LeastSquaresFit FitResidualModel(const ResidualModel& model, const LeastSquaresSettings& settings,
                                 const std::vector<int>& samples);

/// The whitened residuals' derivative (rows: the blocks' entries in block order) with
/// respect to every parameter in its solver unit (Scale), at the nominal parameters,
/// whitened per channel by W[channel].
Eigen::MatrixXd NominalJacobian(const ResidualModel& model, const std::vector<Eigen::MatrixXd>& W);

}  // namespace twinbench
