#include "core/kinematics/ik.hpp"

#include <Eigen/Cholesky>
#include <array>
#include <stdexcept>

#include "core/math/pose.hpp"

namespace twinbench {

ArmVector RandomArmConfiguration(const RobotKinematics& kin, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ArmVector q;
  for (int i = 0; i < kArmDof; ++i) {
    q[i] = kin.arm_lower[i] + u(rng) * (kin.arm_upper[i] - kin.arm_lower[i]);
  }
  return q;
}

RobotConfiguration RandomRobotConfiguration(const RobotKinematics& kin, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotConfiguration c;
  c.torso_yaw = -M_PI + 2 * M_PI * u(rng);
  for (int i = 0; i < kHeadDof; ++i) {
    c.head[i] = kin.head_lower[i] + u(rng) * (kin.head_upper[i] - kin.head_lower[i]);
  }
  c.arm = RandomArmConfiguration(kin, rng);
  return c;
}

namespace {

// Pose error as a 6-vector in arm-base coordinates: [p_target - p; log(R_target R^T)].
Vector6d TaskError(const Eigen::Isometry3d& target, const Eigen::Isometry3d& current) {
  return PoseDifference(current, target);
}

}  // namespace

IkResult SolveArmIk(const RobotKinematics& kin, const Eigen::Isometry3d& target, std::mt19937& rng,
                    const IkSettings& settings, const std::optional<ArmVector>& preferred) {
  if (!target.matrix().allFinite()) {
    throw std::invalid_argument("SolveArmIk: target pose has non-finite entries");
  }
  const ArmVector lower = kin.arm_lower.array() + settings.limit_margin;
  const ArmVector upper = kin.arm_upper.array() - settings.limit_margin;
  const ArmVector q_pref = preferred ? *preferred : RandomArmConfiguration(kin, rng);
  const ArmVector range = kin.arm_upper - kin.arm_lower;

  const ArmChain chain(kin);
  IkResult best;
  best.position_error = best.rotation_error = std::numeric_limits<double>::infinity();
  for (int start = 0; start < settings.max_starts; ++start) {
    // First start from the preferred configuration, later ones from random ones.
    ArmVector q = (start == 0) ? q_pref : RandomArmConfiguration(kin, rng);
    q = q.cwiseMax(lower).cwiseMin(upper);
    ++best.starts;
    for (int it = 0; it < settings.max_iterations; ++it) {
      ++best.iterations;
      // The pose and the Jacobian in one pass (the Jacobian is wasted on the last iteration).
      Eigen::Isometry3d T_armbase_tcp;
      ArmJacobian J = chain.FkAndJacobian(q, T_armbase_tcp);
      const Vector6d e = TaskError(target, T_armbase_tcp);
      const double ep = e.head<3>().norm(), er = e.tail<3>().norm();
      if (ep < settings.position_tolerance && er < settings.rotation_tolerance) {
        best.q = q;
        best.converged = true;
        best.position_error = ep;
        best.rotation_error = er;
        return best;
      }
      if (ep + er < best.position_error + best.rotation_error) {
        best.q = q;
        best.position_error = ep;
        best.rotation_error = er;
      }
      // Damped least squares step; the damping fades as the error shrinks so that the
      // last iterations converge quadratically (Gauss-Newton). Joints held at a limit that
      // the step would push further out are locked (their columns removed) and the step is
      // solved again on the others: clamping alone would stall the convergence there.
      const double lambda = std::min(0.05, 0.5 * (ep + er));
      ArmVector dq = ArmVector::Zero();
      std::array<bool, kArmDof> locked{};
      for (int pass = 0; pass < kArmDof; ++pass) {
        // The damped pseudo-inverse J^T (J J^T + lambda^2 I)^-1, which equals
        // sum_k s_k / (s_k^2 + lambda^2) v_k u_k^T of J's SVD, by one 6x6 Cholesky
        // factorisation: ~5x faster than the SVD of the 6x7 Jacobian. With lambda > 0 the
        // 6x6 matrix is positive definite even where J loses rank (joints locked, a
        // singular configuration); lambda is never 0 here (the loop returns first). It is
        // applied to vectors only: dq = J^T A^-1 e, and the null-space projection of the pull
        // p - J^T A^-1 (J p), two solves with one right-hand side each instead of forming the
        // 7x6 pseudo-inverse (Eigen's solve with a matrix right-hand side takes its blocked
        // kernels, over half of the IK's time).
        const Eigen::Matrix<double, 6, 6> JJt =
            J * J.transpose() + lambda * lambda * Eigen::Matrix<double, 6, 6>::Identity();
        const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> A(JJt);
        dq = J.transpose() * A.solve(e);
        // Null-space pull toward the preferred configuration, scaled by the joint ranges;
        // it fades near convergence so that it cannot fight the last Gauss-Newton steps.
        if (ep + er > 1e-6) {
          ArmVector pull = (q_pref - q).cwiseQuotient(range);
          for (int i = 0; i < kArmDof; ++i) {
            if (locked[i]) pull[i] = 0.0;
          }
          const Vector6d Jp = J * pull;
          dq += settings.null_space_gain * (pull - J.transpose() * A.solve(Jp));
        }
        bool changed = false;
        for (int i = 0; i < kArmDof; ++i) {
          const bool out = (q[i] <= lower[i] && dq[i] < 0.0) || (q[i] >= upper[i] && dq[i] > 0.0);
          if (out && !locked[i]) {
            locked[i] = true;
            J.col(i).setZero();
            changed = true;
          }
        }
        if (!changed) break;
      }
      for (int i = 0; i < kArmDof; ++i) {
        if (locked[i]) dq[i] = 0.0;
      }
      const double step = dq.cwiseAbs().maxCoeff();
      if (step > settings.max_step) dq *= settings.max_step / step;
      q = (q + dq).cwiseMax(lower).cwiseMin(upper);
    }
  }
  return best;
}

}  // namespace twinbench
