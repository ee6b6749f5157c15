#include "core/perception/neighbor_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace twinbench {

namespace {

constexpr double kMaxCells = 16777216.0;  // 2^24

// nanoflann's L2_Simple_Adaptor: ((0 + d0^2) + d1^2) + d2^2 in float.
inline float SqDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  float r = 0.0f;
  for (int d = 0; d < 3; ++d) {
    const float diff = a[d] - b[d];
    r += diff * diff;
  }
  return r;
}

}  // namespace

NeighborGrid::NeighborGrid(const std::vector<Eigen::Vector3f>& points, float cell)
    : points_(points), cell_(cell) {
  if (!(cell > 0.0f) || !std::isfinite(cell)) {
    throw std::invalid_argument("NeighborGrid: cell is " + std::to_string(cell) +
                                " m, expected > 0");
  }
  Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument("NeighborGrid: point " + std::to_string(i) +
                                  " is not finite (NaN or inf)");
    }
    lo = i == 0 ? points[i] : Eigen::Vector3f(lo.cwiseMin(points[i]));
    hi = i == 0 ? points[i] : Eigen::Vector3f(hi.cwiseMax(points[i]));
  }
  origin_ = lo;
  // Cells of the box; coarser ones where the box would need too many.
  for (;;) {
    const Eigen::Array3d n = ((hi - lo).cast<double>().array() / cell_).floor() + 1.0;
    if (n.prod() <= kMaxCells) {
      dims_ = n.cast<int>();
      break;
    }
    cell_ *= 2.0f;
  }
  const std::size_t cells = static_cast<std::size_t>(dims_.prod());
  // Counting sort by cell (x fastest, then y, then z); indices ascend within a cell.
  std::vector<std::uint32_t> cell_of(points.size());
  start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Array3i c = CellOf(points[i]);
    cell_of[i] = static_cast<std::uint32_t>((c.z() * dims_.y() + c.y()) * dims_.x() + c.x());
    ++start_[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  order_.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    order_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
}

Eigen::Array3i NeighborGrid::CellOf(const Eigen::Vector3f& p) const {
  const Eigen::Array3f f = ((p - origin_).array() / cell_).floor();
  return f.cast<int>().max(0).min(dims_ - 1);
}

template <class Keep>
void NeighborGrid::ScanBlock(const Eigen::Array3i& lo_in, const Eigen::Array3i& hi_in,
                             Keep&& keep) const {
  const Eigen::Array3i lo = lo_in.max(0), hi = hi_in.min(dims_ - 1);
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      // The row's cells are consecutive, so are their points.
      const std::size_t row = (static_cast<std::size_t>(z) * dims_.y() + y) * dims_.x();
      const std::uint32_t end = start_[row + hi.x() + 1];
      for (std::uint32_t k = start_[row + lo.x()]; k < end; ++k) keep(order_[k]);
    }
  }
}

int NeighborGrid::Reach(double radius) const {
  // A point in a cell r + 1 away along an axis is at least r cells away: r cells cover the
  // radius (with room for rounding).
  const double cells = std::ceil(radius * 1.0001 / cell_);
  return static_cast<int>(std::min(cells, static_cast<double>(dims_.maxCoeff())));
}

template <class Scan>
void NeighborGrid::Query(int i, double radius, std::vector<GridNeighbor>& out, Scan&& scan) const {
  out.clear();
  if (!(radius > 0.0) || points_.empty()) return;
  const Eigen::Vector3f& p = points_[i];
  const float r2 = static_cast<float>(radius * radius);
  scan(CellOf(p), Reach(radius), [&](std::uint32_t j) {
    const float d2 = SqDistance(p, points_[j]);
    if (d2 < r2 && j != static_cast<std::uint32_t>(i)) out.push_back({j, d2});
  });
}

void NeighborGrid::Within(int i, double radius, std::vector<GridNeighbor>& out) const {
  Query(i, radius, out,
        [&](const Eigen::Array3i& c, int r, const auto& add) { ScanBlock(c - r, c + r, add); });
}

void NeighborGrid::WithinAfter(int i, double radius, std::vector<GridNeighbor>& out) const {
  Query(i, radius, out, [&](const Eigen::Array3i& c, int r, const auto& add) {
    // i's own cell: the larger indices (they ascend within a cell).
    const std::size_t own =
        (static_cast<std::size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x();
    for (std::uint32_t k = start_[own]; k < start_[own + 1]; ++k) {
      if (order_[k] > static_cast<std::uint32_t>(i)) add(order_[k]);
    }
    // The rest of its row, the later rows of its layer, the later layers.
    ScanBlock(Eigen::Array3i(c.x() + 1, c.y(), c.z()), Eigen::Array3i(c.x() + r, c.y(), c.z()),
              add);
    ScanBlock(Eigen::Array3i(c.x() - r, c.y() + 1, c.z()),
              Eigen::Array3i(c.x() + r, c.y() + r, c.z()), add);
    ScanBlock(Eigen::Array3i(c.x() - r, c.y() - r, c.z() + 1), c + r, add);
  });
}

}  // namespace twinbench
