#pragma once
// Exact nearest-neighbour queries on a fixed set of 3D points: a small owner of a nanoflann
// kd-tree over std::vector<Eigen::Vector3f> (float, squared Euclidean distance). Private to
// twinbench_core (nanoflann is linked PRIVATE): include it from core .cpp files (and tests),
// never from a public header.
//
// Every query is a pure function of the query arguments, so calling it from many threads
// at once (OpenMP) is safe and gives the same answer for any thread count.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <nanoflann.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace twinbench {

/// One neighbour: index into KdTree::points() and squared distance (m^2).
struct Neighbor {
  int index = -1;
  float sq_distance = std::numeric_limits<float>::infinity();
};

class KdTree {
 public:
  /// Builds the tree (copies the points). Throws std::invalid_argument on a non-finite
  /// point or a leaf size < 1.
  explicit KdTree(std::vector<Eigen::Vector3f> points, int leaf_size = 16)
      : data_(std::make_unique<Data>()) {
    if (leaf_size < 1) {
      throw std::invalid_argument("KdTree: leaf_size is " + std::to_string(leaf_size) +
                                  ", expected >= 1");
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].allFinite()) {
        throw std::invalid_argument("KdTree: point " + std::to_string(i) +
                                    " is not finite (NaN or inf)");
      }
    }
    data_->points = std::move(points);
    index_ =
        std::make_unique<Index>(3, *data_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size));
  }

  std::size_t size() const { return data_->points.size(); }
  const std::vector<Eigen::Vector3f>& points() const { return data_->points; }

  /// The nearest point within `max_distance` (m, inclusive), or {-1, inf} if there is none.
  Neighbor Nearest(const Eigen::Vector3f& query,
                   float max_distance = std::numeric_limits<float>::infinity()) const {
    NearestSet set{{-1, SquaredBound(max_distance)}};
    if (size() > 0) index_->findNeighbors(set, query.data(), nanoflann::SearchParams());
    if (set.best.index < 0) set.best.sq_distance = std::numeric_limits<float>::infinity();
    return set.best;
  }

  /// The k nearest points within `max_distance` (m, inclusive), in ascending distance
  /// (fewer if there are fewer); `out` is cleared first and its capacity reused.
  void KNearest(const Eigen::Vector3f& query, int k, std::vector<Neighbor>& out,
                float max_distance = std::numeric_limits<float>::infinity()) const {
    out.clear();
    if (k <= 0 || size() == 0) return;
    out.resize(std::min<std::size_t>(static_cast<std::size_t>(k), size()));
    KnnSet set{out.data(), out.size(), 0, SquaredBound(max_distance)};
    index_->findNeighbors(set, query.data(), nanoflann::SearchParams());
    out.resize(set.count);
  }

  /// All points within `radius` (m, inclusive) in ascending distance; `out` is cleared
  /// first and its capacity reused.
  void Radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out) const {
    out.clear();
    if (!(radius >= 0.0f) || size() == 0) return;
    RadiusSet set{&out, SquaredBound(radius)};
    index_->findNeighbors(set, query.data(), nanoflann::SearchParams());
    std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
      return a.sq_distance < b.sq_distance || (a.sq_distance == b.sq_distance && a.index < b.index);
    });
  }

 private:
  // nanoflann's dataset interface.
  struct Data {
    std::vector<Eigen::Vector3f> points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::uint32_t i, std::size_t dim) const { return points[i][dim]; }
    template <class Bbox>
    bool kdtree_get_bbox(Bbox&) const {
      return false;
    }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<
      nanoflann::L2_Simple_Adaptor<float, Data, float, std::uint32_t>, Data, 3, std::uint32_t>;

  // Squared distance bound that keeps points at exactly `distance` (inclusive).
  static float SquaredBound(float distance) {
    return std::nextafter(distance * distance, std::numeric_limits<float>::infinity());
  }

  // Result sets: nanoflann prunes with worstDist() and offers points closer than it.
  struct NearestSet {
    Neighbor best;
    float worstDist() const { return best.sq_distance; }
    bool full() const { return true; }
    bool addPoint(float d2, std::uint32_t i) {
      if (d2 < best.sq_distance) best = {static_cast<int>(i), d2};
      return true;
    }
  };
  struct KnnSet {
    Neighbor* data;
    std::size_t capacity;
    std::size_t count;
    float sq_bound;
    float worstDist() const { return count < capacity ? sq_bound : data[capacity - 1].sq_distance; }
    bool full() const { return count == capacity; }
    bool addPoint(float d2, std::uint32_t i) {
      // Insertion into the sorted prefix; ties keep the earlier-found point first.
      // nanoflann compares against a bound cached per leaf, so re-check it here.
      if (count == capacity && !(d2 < data[capacity - 1].sq_distance)) return true;
      std::size_t j = count < capacity ? count++ : capacity - 1;
      while (j > 0 && data[j - 1].sq_distance > d2) {
        data[j] = data[j - 1];
        --j;
      }
      data[j] = {static_cast<int>(i), d2};
      return true;
    }
  };
  struct RadiusSet {
    std::vector<Neighbor>* out;
    float sq_radius;
    float worstDist() const { return sq_radius; }
    bool full() const { return true; }
    bool addPoint(float d2, std::uint32_t i) {
      out->push_back({static_cast<int>(i), d2});
      return true;
    }
  };

  std::unique_ptr<Data> data_;  // owned here so that moving the tree keeps Index valid
  std::unique_ptr<Index> index_;
};

}  // namespace twinbench
