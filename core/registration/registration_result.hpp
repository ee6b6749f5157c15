#pragma once
// What every registration method returns (STYLE.md: settings struct + result struct).

#include <Eigen/Geometry>
#include <limits>
#include <string>
#include <vector>

namespace twinbench {

/// Wall time of one stage of a method (e.g. "normals", "descriptors", "sac-ia", "icp").
struct StageTime {
  std::string stage;
  double ms = 0.0;
};

struct RegistrationResult {
  /// Maps source points into the target frame: p_target = T_target_source * p_source.
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  /// The thesis's fitness score (Sec. 6.5): mean squared distance (m^2) from each
  /// transformed source point to its nearest target point, over the source points whose
  /// nearest target point lies within the method's max correspondence distance (PCL's
  /// getFitnessScore; the thesis's footnote says "sum", its tables show the mean).
  double fitness = std::numeric_limits<double>::infinity();
  /// RMS distance (m) over the inlier correspondences of the last iteration.
  double inlier_rmse = std::numeric_limits<double>::infinity();
  std::size_t num_inliers = 0;
  std::vector<StageTime> times;
  /// Why the method did not converge (empty when it did).
  std::string message;

  double total_ms() const {
    double t = 0.0;
    for (const auto& s : times) t += s.ms;
    return t;
  }
};

}  // namespace twinbench
