#pragma once
// Visibility consistency of a registered model against a reference model seen from the
// same sensor (Sec. 4.3.2): both are projected into z-buffers at 0.15 deg per pixel
// (angular, from the sensor's origin); out-of-bounds percentage (Eq. 4.24), z-buffer MSE
// (Eq. 4.25) and the 3D RMS of nearest-neighbour distances.

#include <cstddef>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

struct VisibilitySettings {
  double resolution_deg = 0.15;  ///< per pixel, both angles
  double half_fov_deg = 35.0;    ///< the z-buffer covers +/- this about the optical axis
  /// A registered pixel is consistent when the reference has a pixel there whose range
  /// differs by at most this (m): otherwise the ray meets a registered point that is
  /// closer, further away or absent in the reference (Sec. 4.3.2's definition). 5 mm: the
  /// FK motions of the synthetic model are themselves up to ~1 deg off on the twin.
  double consistency_tolerance = 0.005;
};

struct VisibilityConsistency {
  std::size_t registered_pixels = 0;  ///< N_y
  std::size_t reference_pixels = 0;
  std::size_t out_of_bounds = 0;       ///< registered pixels with no reference pixel
  double out_of_bounds_percent = 0.0;  ///< Eq. 4.24
  /// Eq. 4.25 over the pixels both cover (m^2), divided by those pixels (the printed N_y
  /// would also count pixels without a reference depth); rms = its root (m).
  double zbuffer_mse = 0.0;
  double zbuffer_rms = 0.0;
  double rms_3d =
      0.0;  ///< m, RMS distance from each registered point to its nearest reference point
  double median_3d = 0.0;  ///< m, median of those distances
  /// Registered pixels out of bounds or off by more than consistency_tolerance, percent.
  double inconsistent_percent = 0.0;
  double zbuffer_median = 0.0;  ///< m, median |x - y| over the pixels both cover
};

/// Compares `registered` with `reference`, both in the sensor frame (z ahead). Throws
/// std::invalid_argument on an empty or malformed cloud or settings <= 0.
VisibilityConsistency CompareVisibility(const PointCloud& registered, const PointCloud& reference,
                                        const VisibilitySettings& settings = {});

}  // namespace twinbench
