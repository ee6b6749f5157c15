#include "core/identification/attribution.hpp"

#include <stdexcept>

namespace twinbench {
namespace {

// Column i of a sample's scaled Jacobian, times its torque for the compliance.
Vector6d Column(const ArmJacobian& J, const IdentificationSample& s, int i, bool with_torque) {
  return J.col(i) * (with_torque ? s.torques[i] : 1.0);
}

// The share of one error explained by the best multiple of one column.
double ExplainedShare(const Vector6d& error, const Vector6d& col) {
  const double e2 = error.squaredNorm();
  const double den = col.squaredNorm();
  const double alpha = den > 0.0 ? col.dot(error) / den : 0.0;
  return 1.0 - (error - alpha * col).squaredNorm() / e2;
}

}  // namespace

JointAttribution AttributeToJoints(const RobotKinematics& nominal, const ArmVector& k_nominal,
                                   const std::vector<IdentificationSample>& samples, double sigma_t,
                                   double sigma_rot) {
  if (!(k_nominal.array() > 0.0).all()) {
    throw std::invalid_argument("AttributeToJoints: nominal stiffness must be > 0");
  }
  if (!(sigma_t > 0.0) || !(sigma_rot > 0.0)) {
    throw std::invalid_argument("AttributeToJoints: sigma_t and sigma_rot must be > 0");
  }
  JointAttribution a;
  const KinematicParameters start = NominalParameters(k_nominal);
  std::vector<Vector6d> errors;
  std::vector<ArmJacobian> jacobians;
  double total = 0.0;
  for (const auto& s : samples) {
    Vector6d e = PoseResidual(PredictSensorTcp(nominal, start, s), s.T_sensor_tcp);
    ArmJacobian J =
        ArmTcpBodyJacobian(nominal, s.motor_angles + s.torques.cwiseQuotient(k_nominal));
    e.head<3>() /= sigma_t;
    e.tail<3>() /= sigma_rot;
    J.topRows<3>() /= sigma_t;
    J.bottomRows<3>() /= sigma_rot;
    errors.push_back(e);
    jacobians.push_back(J);
    total += e.squaredNorm();
  }
  // Per pose: the best single-joint fit of that pose's error.
  for (std::size_t p = 0; p < samples.size(); ++p) {
    ArmVector off = ArmVector::Zero(), com = ArmVector::Zero();
    for (int i = 0; i < kArmDof && errors[p].squaredNorm() > 0.0; ++i) {
      off[i] = ExplainedShare(errors[p], Column(jacobians[p], samples[p], i, false));
      com[i] = ExplainedShare(errors[p], Column(jacobians[p], samples[p], i, true));
    }
    a.pose_offset.push_back(off);
    a.pose_compliance.push_back(com);
  }
  // Over all poses: one multiple of the column for every pose.
  for (int i = 0; i < kArmDof; ++i) {
    for (const bool with_torque : {false, true}) {
      double num = 0.0, den = 0.0;
      for (std::size_t p = 0; p < samples.size(); ++p) {
        const Vector6d col = Column(jacobians[p], samples[p], i, with_torque);
        num += col.dot(errors[p]);
        den += col.squaredNorm();
      }
      const double alpha = den > 0.0 ? num / den : 0.0;
      double left = 0.0;
      for (std::size_t p = 0; p < samples.size(); ++p) {
        left +=
            (errors[p] - alpha * Column(jacobians[p], samples[p], i, with_torque)).squaredNorm();
      }
      (with_torque ? a.compliance : a.offset)[i] = total > 0.0 ? 1.0 - left / total : 0.0;
      if (!with_torque) a.offset_value[i] = alpha;
    }
  }
  return a;
}

}  // namespace twinbench
