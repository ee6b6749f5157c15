#include "core/identification/kinematic_identification.hpp"

#include <algorithm>
#include <stdexcept>

#include "core/identification/least_squares.hpp"
#include "core/math/pose.hpp"

namespace twinbench {
namespace {

// The bench's robot seen by its camera as a model for the identification core: the chosen
// parameters (ChosenParameters order, each with its ParameterScale), one channel (the TCP's
// 6-D pose in the sensor frame), one block per sample: the pose residual of the predicted
// against the measured TCP.
class SensorTcpModel : public ResidualModel {
 public:
  SensorTcpModel(const RobotKinematics& nominal, const ArmVector& k_nominal,
                 const std::vector<IdentificationSample>& samples,
                 const IdentificationChoice& choice)
      : nominal_(nominal), samples_(samples), start_(NominalParameters(k_nominal)) {
    for (const ParameterId& id : ChosenParameters(choice)) {
      ids_.push_back(id);
      scales_.push_back(ParameterScale(id, k_nominal));
    }
    for (std::size_t i = 0; i < samples.size(); ++i) blocks_.push_back({static_cast<int>(i), 0});
  }
  int NumParameters() const override { return static_cast<int>(ids_.size()); }
  double Scale(int k) const override { return scales_[k]; }
  int NumSamples() const override { return static_cast<int>(samples_.size()); }
  int NumChannels() const override { return 1; }
  int ChannelSize(int) const override { return 6; }
  const std::vector<Block>& Blocks() const override { return blocks_; }
  void Residual(int block, const Eigen::VectorXd& x, double* r) const override {
    const IdentificationSample& s = samples_[block];
    const Vector6d v = PoseResidual(PredictSensorTcp(nominal_, State(x), s), s.T_sensor_tcp);
    std::copy(v.data(), v.data() + 6, r);
  }
  void Residuals(const Eigen::VectorXd& x, const std::vector<int>& blocks,
                 const std::vector<int>& offset, double* out) const override {
    const KinematicParameters p = State(x);
    for (std::size_t i = 0; i < blocks.size(); ++i) {
      const IdentificationSample& s = samples_[blocks[i]];
      const Vector6d v = PoseResidual(PredictSensorTcp(nominal_, p, s), s.T_sensor_tcp);
      std::copy(v.data(), v.data() + 6, out + offset[i]);
    }
  }
  // The parameter state for the values x, in the chosen parameters' order.
  KinematicParameters State(const Eigen::VectorXd& x) const {
    KinematicParameters p = start_;
    // A zero leaves the state as it is (a rotation by the identity); skipping it saves the
    // trigonometry of every parameter the fit holds at nominal.
    for (std::size_t k = 0; k < ids_.size(); ++k) {
      if (x[k] != 0.0) ApplyParameter(ids_[k], x[k], p);
    }
    return p;
  }
  const std::vector<ParameterId>& ids() const { return ids_; }

 private:
  const RobotKinematics& nominal_;
  const std::vector<IdentificationSample>& samples_;
  KinematicParameters start_;
  std::vector<ParameterId> ids_;
  std::vector<double> scales_;
  std::vector<Block> blocks_;
};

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
  const SensorTcpModel model(nominal, k_nominal, samples, choice);
  Eigen::MatrixXd J = NominalJacobian(model, {Eigen::MatrixXd(W)});
  for (int k = 0; k < model.NumParameters(); ++k) {
    const ParameterId& id = model.ids()[k];
    // The state change of one report unit: K one percent up is c = 1 / (1.01 K) ~ c - 0.01 c.
    const double x_per_unit = id.group == ParameterGroup::kStiffness ? -0.01 / k_nominal[id.index]
                                                                     : 1.0 / ReportFactor(id);
    J.col(k) *= x_per_unit / model.Scale(k);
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

IdentificationResult IdentifyKinematics(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                        const std::vector<IdentificationSample>& samples,
                                        const IdentificationSettings& o) {
  if (samples.empty()) throw std::invalid_argument("IdentifyKinematics: no samples");
  if (!(k_nominal.array() > 0.0).all()) {
    throw std::invalid_argument("IdentifyKinematics: nominal stiffness must be > 0");
  }
  const SensorTcpModel model(nominal, k_nominal, samples, o.choice);
  if (model.NumParameters() == 0) {
    throw std::invalid_argument("IdentifyKinematics: no parameter chosen");
  }
  LeastSquaresFit fit;
  try {
    fit = FitResidualModel(model, o);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("IdentifyKinematics: ") + e.what());
  }
  IdentificationResult res;
  res.estimate = model.State(fit.x);
  res.chosen = model.NumParameters();
  res.rank = fit.rank;
  res.condition_number = fit.condition_number;
  const ChannelFit& c = fit.channels.front();
  res.rms_t_before = c.rms_t_before;
  res.rms_t_after = c.rms_t_after;
  res.rms_rot_before = c.rms_rot_before;
  res.rms_rot_after = c.rms_rot_after;
  res.iterations = fit.iterations;
  res.converged = fit.converged;
  res.noise_covariance = c.noise_covariance;
  res.noise_iterations = c.noise_iterations;
  res.noise_full = c.noise_full;
  res.outliers = fit.outliers;
  res.residual_sigmas = fit.residual_sigmas;
  // Every chosen parameter as reported: its estimate and standard error in its unit (a
  // stiffness as K = 1/c, its error through dK = K^2 dc).
  for (int k = 0; k < model.NumParameters(); ++k) {
    const ParameterId& id = model.ids()[k];
    IdentifiedParameter p;
    p.id = id;
    p.identifiable = fit.identifiable[k];
    for (int j : fit.coupled[k]) p.coupled_with.push_back(model.ids()[j]);
    if (id.group == ParameterGroup::kStiffness) {
      const double K = 1.0 / res.estimate.compliance[id.index];
      p.value = K;
      p.standard_error = K * K * fit.standard_error[k];
    } else {
      p.value = fit.x[k] * ReportFactor(id);
      p.standard_error = fit.standard_error[k] * ReportFactor(id);
    }
    res.parameters.push_back(p);
  }
  return res;
}

}  // namespace twinbench
