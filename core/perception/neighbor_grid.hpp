#pragma once
// Exact fixed-radius neighbours among a cloud's own points, for all of its points: the points
// sorted into cubic cells (a counting sort over the cells of the cloud's bounding box), a
// query scanning the block of cells its radius reaches. The Euclidean clustering asks this of
// every point (5 mm on the hand's 2 mm voxels, ~20 neighbours each): ~0.6 us per point
// against ~1 us for the k-d tree's radius search. (For the k nearest, k = 20, the tree is
// faster at that density: the k-th neighbour lies ~6 mm away, the grid's blocks hold ~300.)

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace twinbench {

/// One neighbour: its index in the cloud and its squared distance (m^2), computed as
/// nanoflann's L2 metric does (((dx^2) + dy^2) + dz^2 in float), so the same number.
struct GridNeighbor {
  std::uint32_t index = 0;
  float sq_distance = 0.0f;
};

class NeighborGrid {
 public:
  /// Sorts `points` (kept by reference: they must outlive the grid) into cells of side
  /// `cell` (m). Any cell gives exact answers; one a little over the radius asked for gives
  /// the fastest. The cell grows when the box would need more than 2^24 cells. Throws
  /// std::invalid_argument on a non-finite point or cell <= 0.
  NeighborGrid(const std::vector<Eigen::Vector3f>& points, float cell);

  /// Every point j != i with |p_j - p_i|^2 < radius^2 (strictly, as nanoflann's radius
  /// search; radius^2 in double, then float), in no particular order. `out` is overwritten.
  void Within(int i, double radius, std::vector<GridNeighbor>& out) const;

  /// Within's neighbours of i that come after i in the grid's order: in a later cell (cells
  /// ordered x fastest, then y, then z) or in i's own cell with a larger index. Over all i,
  /// every pair closer than the radius once, from half the cells (for the clustering's
  /// edges). `out` is overwritten.
  void WithinAfter(int i, double radius, std::vector<GridNeighbor>& out) const;

  float cell() const { return cell_; }

 private:
  // Cell coordinates of a point, clamped to the box.
  Eigen::Array3i CellOf(const Eigen::Vector3f& p) const;
  // The cells a query of `radius` about cell c scans on each side along each axis.
  int Reach(double radius) const;
  // A radius query about point i: `scan(cell of i, Reach, add)` passes candidates to `add`,
  // which keeps those closer than the radius other than i.
  template <class Scan>
  void Query(int i, double radius, std::vector<GridNeighbor>& out, Scan&& scan) const;
  // Adds the points of cells [lo, hi] (box coordinates, clamped) that `keep` accepts.
  template <class Keep>
  void ScanBlock(const Eigen::Array3i& lo, const Eigen::Array3i& hi, Keep&& keep) const;

  const std::vector<Eigen::Vector3f>& points_;
  float cell_ = 0.0f;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Array3i dims_ = Eigen::Array3i::Ones();
  std::vector<std::uint32_t> start_;  // cell c's points: order_[start_[c] .. start_[c + 1])
  std::vector<std::uint32_t> order_;  // point indices sorted by cell, ascending within one
};

}  // namespace twinbench
