#pragma once
// Modified Denavit-Hartenberg links (Khalil-Dombre / Craig, Eq. 4.3-4.4).

#include <Eigen/Geometry>
#include <optional>

namespace twinbench {

/// One row of a modified DH table (Table 4.1 / 4.2). Lengths in m, angles in rad.
struct DhRow {
  double d = 0.0;             ///< offset along z_i (m)
  double theta_offset = 0.0;  ///< constant added to the joint variable (rad)
  double a = 0.0;             ///< length along x_{i-1} (m)
  double alpha = 0.0;         ///< twist about x_{i-1} (rad)
};

/// T^{i}_{i-1} = Rx(alpha) Tx(a) Rz(theta) Tz(d), theta = q + theta_offset (Eq. 4.3-4.4).
Eigen::Isometry3d DhTransform(const DhRow& row, double q);
/// The same with cos(alpha) and sin(alpha) given, for a chain evaluated many times (ArmChain):
/// the same matrix bit for bit when they are std::cos / std::sin of row.alpha.
Eigen::Isometry3d DhTransform(const DhRow& row, double q, double cos_alpha, double sin_alpha);

/// The joint-independent part Rx(alpha) Tx(a) Rz(theta_offset) Tz(d): the pose of link i's
/// frame at q = 0 in link i-1's frame. DhTransform(row, q) == DhFixedPart(row) * Rz(q).
Eigen::Isometry3d DhFixedPart(const DhRow& row);

/// The modified DH row whose fixed part is `origin` (a joint's origin in its parent link,
/// the joint turning about its z), when there is one: origin's z axis has no x component
/// in the parent frame (alpha turns about the parent's x) and its translation lies in the
/// plane of the parent's x and the new z. Within `tolerance` (m, and the rotation
/// matrices' entries); nullopt otherwise. DhFixedPart(*DhRowOf(T)) == T within it.
std::optional<DhRow> DhRowOf(const Eigen::Isometry3d& origin, double tolerance = 1e-9);

}  // namespace twinbench
