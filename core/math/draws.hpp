#pragma once
// Random vectors drawn in one fixed order, whatever the compiler. C++ leaves the order in
// which a call's arguments are evaluated unspecified: `Eigen::Vector3d(n(rng), n(rng),
// n(rng))` is drawn z, y, x by gcc and x, y, z by clang, so the same seed made another twin
// (tracker noise, calibration jitter) under each. The order here is gcc's, in which every
// record so far was made.

#include <Eigen/Core>

namespace twinbench {

/// (x, y, z) from three calls of `draw`, made z first, then y, then x.
template <class Draw>
Eigen::Vector3d DrawVector3(Draw&& draw) {
  const double z = draw();
  const double y = draw();
  const double x = draw();
  return Eigen::Vector3d(x, y, z);
}

}  // namespace twinbench
