#include "core/calibration/calibration_study.hpp"

#include <cmath>
#include <stdexcept>

#include "core/calibration/measurement_checks.hpp"
#include "core/math/draws.hpp"
#include "core/math/pose.hpp"

namespace twinbench {
namespace {

// Norms and the mean of error vectors.
class ErrorAccumulator {
 public:
  void Add(const Eigen::Vector3d& e) {
    norms_.push_back(e.norm());
    sum_ += e;
  }
  ErrorStatistics Statistics() const {
    ErrorStatistics s;
    s.count = static_cast<int>(norms_.size());
    if (s.count == 0) return s;
    double sum = 0.0, sum_sq = 0.0;
    for (double v : norms_) {
      sum += v;
      sum_sq += v * v;
      s.max = std::max(s.max, v);
    }
    s.mean = sum / s.count;
    s.rms = std::sqrt(sum_sq / s.count);
    s.bias = (sum_ / s.count).norm();
    return s;
  }
  const std::vector<double>& norms() const { return norms_; }

 private:
  std::vector<double> norms_;
  Eigen::Vector3d sum_ = Eigen::Vector3d::Zero();
};

// Stream of trial t: seeded by (seed, t, the studies' tag), independent of every other trial.
constexpr std::uint32_t kStudyTrialStream = 0x5eedu;
std::mt19937 TrialStream(std::uint32_t seed, int trial) {
  std::seed_seq seq{seed, static_cast<std::uint32_t>(trial), kStudyTrialStream};
  return std::mt19937(seq);
}

// Rotation vector taking the unit direction `truth` to `estimate` (angle = their angle).
Eigen::Vector3d DirectionError(const Eigen::Vector3d& truth, const Eigen::Vector3d& estimate) {
  const Eigen::Vector3d c = truth.cross(estimate);
  const double angle = std::atan2(c.norm(), truth.dot(estimate));
  if (c.norm() < 1e-300) return Eigen::Vector3d(angle, 0.0, 0.0);
  return angle * c.normalized();
}

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

void ValidateCommon(const std::string& fn, int num_trials, const TrackerNoise& noise,
                    const SphereJointRange& range, const SphereJointTruth& truth) {
  if (num_trials < 1) {
    throw std::invalid_argument(fn + ": num_trials = " + std::to_string(num_trials) +
                                ", expected >= 1");
  }
  if (!(noise.sigma_t >= 0.0) || !(noise.sigma_r >= 0.0) || !std::isfinite(noise.sigma_t) ||
      !std::isfinite(noise.sigma_r)) {
    throw std::invalid_argument(fn + ": noise sigma_t = " + std::to_string(noise.sigma_t) +
                                " m, sigma_r = " + std::to_string(noise.sigma_r) +
                                " rad; expected finite and >= 0");
  }
  if (!(range.z_min < range.z_max) || !(range.inner_min < range.inner_max) ||
      !std::isfinite(range.z_min + range.z_max + range.inner_min + range.inner_max)) {
    throw std::invalid_argument(fn +
                                ": range of motion needs finite z_min < z_max and "
                                "inner_min < inner_max");
  }
  if (!truth.T_art_joint.matrix().allFinite() || !truth.T_joint_target.matrix().allFinite()) {
    throw std::invalid_argument(fn + ": truth has non-finite poses");
  }
}

void RequireCount(const std::string& fn, const std::string& name, int value, int minimum) {
  if (value < minimum) {
    throw std::invalid_argument(fn + ": " + name + " = " + std::to_string(value) +
                                ", expected >= " + std::to_string(minimum));
  }
}

void RecordFailure(StudyCounts* counts, const std::exception& e) {
  ++counts->num_failed;
  if (counts->first_failure.empty()) counts->first_failure = e.what();
}

}  // namespace

SphereJointTruth::SphereJointTruth()
    : T_art_joint(PoseFromXyzRpy({1.2, -0.4, 1.1}, {0.3, -0.2, 2.4})),
      T_joint_target(PoseFromXyzRpy({0.04, 0.10, -0.02}, {0.5, 0.2, -0.7})) {}

std::vector<double> EvenlySpacedAngles(double first, double last, int count) {
  if (count < 1) {
    throw std::invalid_argument("EvenlySpacedAngles: count = " + std::to_string(count) +
                                ", expected >= 1");
  }
  if (count == 1) return {first};
  std::vector<double> angles;
  for (int k = 0; k < count; ++k) angles.push_back(first + (last - first) * k / (count - 1));
  return angles;
}

SphereJointGrid SimulateSphereJointGrid(const SphereJointTruth& truth,
                                        const std::vector<double>& z_angles,
                                        const std::vector<double>& inner_angles,
                                        InnerAxis inner_axis, const TrackerNoise& noise,
                                        std::mt19937& rng) {
  SphereJointGrid grid;
  grid.z_angles = z_angles;
  grid.inner_angles = inner_angles;
  grid.inner_axis = inner_axis;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (double z : z_angles) {
    for (double inner : inner_angles) {
      // T_art_target = T_art_joint [Q, 0] T_joint_target.
      Eigen::Isometry3d Q = Eigen::Isometry3d::Identity();
      Q.linear() = SphereJointRotation(z, inner, inner_axis);
      Eigen::Isometry3d T = truth.T_art_joint * Q * truth.T_joint_target;
      // Tracker noise: translation in the tracker frame, rotation in the target frame.
      const Eigen::Vector3d dt = DrawVector3([&] { return normal(rng); });
      const Eigen::Vector3d dw = DrawVector3([&] { return normal(rng); });
      T.translation() += noise.sigma_t * dt;
      T.linear() = T.linear() * RotationExp(noise.sigma_r * dw);
      grid.T_art_target.push_back(T);
    }
  }
  return grid;
}

CorStudyResult RunCorStudy(const CorStudySettings& settings) {
  const std::string fn = "RunCorStudy";
  ValidateCommon(fn, settings.num_trials, settings.noise, settings.range, settings.truth);
  RequireCount(fn, "num_z", settings.num_z, 1);
  RequireCount(fn, "num_inner", settings.num_inner, 1);
  const std::vector<double> z =
      EvenlySpacedAngles(settings.range.z_min, settings.range.z_max, settings.num_z);
  const std::vector<double> inner =
      EvenlySpacedAngles(settings.range.inner_min, settings.range.inner_max, settings.num_inner);
  const Eigen::Vector3d m_true = settings.truth.T_art_joint.translation();
  {
    // The pattern itself must be valid: estimate once on noise-free data (throws if not).
    std::mt19937 rng(settings.seed);
    EstimateCenterOfRotation(
        SimulateSphereJointGrid(settings.truth, z, inner, settings.range.inner_axis,
                                TrackerNoise{0, 0}, rng)
            .T_art_target,
        settings.estimator);
  }

  CorStudyResult result;
  result.counts.num_trials = settings.num_trials;
  ErrorAccumulator cor;
  for (int t = 0; t < settings.num_trials; ++t) {
    std::mt19937 rng = TrialStream(settings.seed, t);
    const SphereJointGrid grid = SimulateSphereJointGrid(
        settings.truth, z, inner, settings.range.inner_axis, settings.noise, rng);
    CenterOfRotationSettings estimator = settings.estimator;
    estimator.sphere_fit.seed = rng();
    try {
      const CenterOfRotationResult r = EstimateCenterOfRotation(grid.T_art_target, estimator);
      if (!r.converged) ++result.counts.num_not_converged;
      if (!r.p_art_cor.allFinite()) continue;
      cor.Add(r.p_art_cor - m_true);
    } catch (const std::invalid_argument& e) {
      RecordFailure(&result.counts, e);
    }
  }
  result.cor_error = cor.Statistics();
  result.errors = cor.norms();
  return result;
}

AxisStudyResult RunAxisStudy(const AxisStudySettings& settings) {
  const std::string fn = "RunAxisStudy";
  ValidateCommon(fn, settings.num_trials, settings.noise, settings.range, settings.truth);
  RequireCount(fn, "num_measurements", settings.num_measurements, 3);
  const bool about_z = settings.axis == StudyAxis::kZ;
  const std::vector<double> sweep =
      about_z ? EvenlySpacedAngles(settings.range.z_min, settings.range.z_max,
                                   settings.num_measurements)
              : EvenlySpacedAngles(settings.range.inner_min, settings.range.inner_max,
                                   settings.num_measurements);
  const std::vector<double> z = about_z ? sweep : std::vector<double>{0.0};
  const std::vector<double> inner = about_z ? std::vector<double>{0.0} : sweep;
  const Eigen::Vector3d m_true = settings.truth.T_art_joint.translation();
  const Eigen::Vector3d axis_true =
      settings.truth.T_art_joint.linear() *
      (about_z ? Eigen::Vector3d::UnitZ()
               : (settings.range.inner_axis == InnerAxis::kX ? Eigen::Vector3d::UnitX()
                                                             : Eigen::Vector3d::UnitY()));
  {
    std::mt19937 rng(settings.seed);
    FitAxisOfRotation(
        Positions(SimulateSphereJointGrid(settings.truth, z, inner, settings.range.inner_axis,
                                          TrackerNoise{0, 0}, rng)
                      .T_art_target),
        m_true, settings.estimator);
  }

  AxisStudyResult result;
  result.counts.num_trials = settings.num_trials;
  ErrorAccumulator angle;
  for (int t = 0; t < settings.num_trials; ++t) {
    std::mt19937 rng = TrialStream(settings.seed, t);
    const SphereJointGrid grid = SimulateSphereJointGrid(
        settings.truth, z, inner, settings.range.inner_axis, settings.noise, rng);
    AxisFitSettings estimator = settings.estimator;
    estimator.seed = rng();
    try {
      const AxisFitResult r = FitAxisOfRotation(Positions(grid.T_art_target), m_true, estimator);
      if (!r.converged) ++result.counts.num_not_converged;
      angle.Add(DirectionError(axis_true, r.axis));
    } catch (const std::invalid_argument& e) {
      RecordFailure(&result.counts, e);
    }
  }
  result.angle_error = angle.Statistics();
  result.errors = angle.norms();
  return result;
}

FrameStudyResult RunFrameStudy(const FrameStudySettings& settings) {
  const std::string fn = "RunFrameStudy";
  ValidateCommon(fn, settings.num_trials, settings.noise, settings.range, settings.truth);
  RequireCount(fn, "num_z", settings.num_z, 3);
  RequireCount(fn, "num_inner", settings.num_inner, 3);
  const std::vector<double> z =
      EvenlySpacedAngles(settings.range.z_min, settings.range.z_max, settings.num_z);
  const std::vector<double> inner =
      EvenlySpacedAngles(settings.range.inner_min, settings.range.inner_max, settings.num_inner);
  const Eigen::Isometry3d& T_art_joint = settings.truth.T_art_joint;
  const Eigen::Isometry3d T_target_joint = settings.truth.T_joint_target.inverse();
  const Eigen::Vector3d rpy_true = RpyFromRotation(T_art_joint.linear());
  const Eigen::Vector3d inner_unit = settings.range.inner_axis == InnerAxis::kX
                                         ? Eigen::Vector3d::UnitX()
                                         : Eigen::Vector3d::UnitY();
  {
    std::mt19937 rng(settings.seed);
    EstimateJointFrame(SimulateSphereJointGrid(settings.truth, z, inner, settings.range.inner_axis,
                                               TrackerNoise{0, 0}, rng),
                       settings.estimator);
  }

  FrameStudyResult result;
  result.counts.num_trials = settings.num_trials;
  ErrorAccumulator translation, rotation, roll, pitch, yaw, aor_z, aor_inner, mount_t, mount_r;
  for (int t = 0; t < settings.num_trials; ++t) {
    std::mt19937 rng = TrialStream(settings.seed, t);
    const SphereJointGrid grid = SimulateSphereJointGrid(
        settings.truth, z, inner, settings.range.inner_axis, settings.noise, rng);
    FrameEstimationSettings estimator = settings.estimator;
    estimator.cor.sphere_fit.seed = rng();
    estimator.axis_fit.seed = rng();
    try {
      const FrameEstimationResult r = EstimateJointFrame(grid, estimator);
      if (!r.converged) ++result.counts.num_not_converged;
      if (!r.cor.p_art_cor.allFinite()) continue;
      translation.Add(r.T_art_joint.translation() - T_art_joint.translation());
      rotation.Add(RotationLog(T_art_joint.linear().transpose() * r.T_art_joint.linear()));
      const Eigen::Vector3d rpy = RpyFromRotation(r.T_art_joint.linear());
      roll.Add({WrapAngle(rpy.x() - rpy_true.x()), 0.0, 0.0});
      pitch.Add({WrapAngle(rpy.y() - rpy_true.y()), 0.0, 0.0});
      yaw.Add({WrapAngle(rpy.z() - rpy_true.z()), 0.0, 0.0});
      aor_z.Add(DirectionError(T_art_joint.linear() * Eigen::Vector3d::UnitZ(), r.aor_z));
      aor_inner.Add(DirectionError(T_art_joint.linear() * inner_unit, r.aor_inner));
      mount_t.Add(r.mounting.T_target_joint.translation() - T_target_joint.translation());
      mount_r.Add(
          RotationLog(T_target_joint.linear().transpose() * r.mounting.T_target_joint.linear()));
    } catch (const std::invalid_argument& e) {
      RecordFailure(&result.counts, e);
    }
  }
  result.translation = translation.Statistics();
  result.rotation = rotation.Statistics();
  result.roll = roll.Statistics();
  result.pitch = pitch.Statistics();
  result.yaw = yaw.Statistics();
  result.aor_z = aor_z.Statistics();
  result.aor_inner = aor_inner.Statistics();
  result.mounting_translation = mount_t.Statistics();
  result.mounting_rotation = mount_r.Statistics();
  return result;
}

}  // namespace twinbench
