#include "core/registration/coarse_sampling.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace twinbench {

namespace {

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    return static_cast<std::size_t>(k.x * 73856093LL ^ k.y * 19349663LL ^ k.z * 83492791LL);
  }
};

CellKey CellOf(const Eigen::Vector3f& p, double size) {
  return {static_cast<std::int64_t>(std::floor(p.x() / size)),
          static_cast<std::int64_t>(std::floor(p.y() / size)),
          static_cast<std::int64_t>(std::floor(p.z() / size))};
}

// Cell of every point, numbered in the order cells are first met; `keys` gets the cells.
std::vector<int> CellIds(const std::vector<Eigen::Vector3f>& points, double size,
                         std::vector<CellKey>& keys) {
  std::unordered_map<CellKey, int, CellHash> id_of;
  id_of.reserve(points.size());
  std::vector<int> ids(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CellKey k = CellOf(points[i], size);
    const auto [it, inserted] = id_of.emplace(k, static_cast<int>(id_of.size()));
    if (inserted) keys.push_back(k);
    ids[i] = it->second;
  }
  return ids;
}

}  // namespace

std::vector<int> UniformSampleIndices(const std::vector<Eigen::Vector3f>& points, double spacing) {
  if (!std::isfinite(spacing)) {
    throw std::invalid_argument("UniformSampleIndices: spacing is " + std::to_string(spacing) +
                                ", expected a finite size in metres");
  }
  std::vector<int> out;
  if (spacing <= 0.0) {
    out.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) out[i] = static_cast<int>(i);
    return out;
  }
  std::vector<CellKey> keys;
  const std::vector<int> ids = CellIds(points, spacing, keys);
  out.assign(keys.size(), -1);
  std::vector<float> best(keys.size(), 0.0f);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int c = ids[i];
    const Eigen::Vector3f centre =
        (Eigen::Vector3d(keys[c].x + 0.5, keys[c].y + 0.5, keys[c].z + 0.5) * spacing)
            .cast<float>();
    const float d2 = (points[i] - centre).squaredNorm();
    if (out[c] < 0 || d2 < best[c]) {
      out[c] = static_cast<int>(i);
      best[c] = d2;
    }
  }
  return out;
}

}  // namespace twinbench
