#pragma once
// Pieces the record schemas share (tools/engine/schema_*.cpp only): poses, error tuples and
// bounds to JSON and back, in the units their keys name.

#include <Eigen/Geometry>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/math/pose.hpp"
#include "core/verification/error_bounds.hpp"
#include "sim/scenario.hpp"
#include "tools/engine/json_reader.hpp"

namespace twinbench::schema {

inline constexpr double kDeg = M_PI / 180.0;

/// {matrix (row-major 4x4), xyz_m, rpy_deg}; read back from the matrix.
nlohmann::json Pose(const Eigen::Isometry3d& T);
Eigen::Isometry3d Pose(const JsonIn& j);
/// {count, max_e_t_mm, mean_e_t_mm, std_e_t_mm, max_e_theta_deg, mean_..., std_...}.
nlohmann::json Bounds(const ErrorBounds& b);
ErrorBounds Bounds(const JsonIn& j);
/// A vector's elements times `scale`, as a JSON array.
nlohmann::json Scaled(const Eigen::VectorXd& v, double scale);
/// The JSON array of the values.
nlohmann::json Array(const std::vector<double>& v);
std::vector<double> Doubles(const JsonIn& j);
std::vector<std::string> Strings(const JsonIn& j);

/// The one of `values` whose name(value) the string `j` holds; a RecordError listing them.
template <typename E>
E Named(const JsonIn& j, std::initializer_list<E> values, const char* (*name)(E)) {
  const std::string given = j.String();
  std::string allowed;
  for (E v : values) {
    if (given == name(v)) return v;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name(v));
  }
  j.Fail("expected one of " + allowed + ", got '" + given + "'");
}

/// The measurement sources and their names.
inline constexpr std::initializer_list<MeasurementSource> kSources = {
    MeasurementSource::kRegistration, MeasurementSource::kTracker, MeasurementSource::kTruth};

}  // namespace twinbench::schema
