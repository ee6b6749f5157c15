#pragma once
// The bench's own point cloud: plain vectors, no PCL in public headers. Points are in
// metres in the frame the owner names (e.g. `cloud_sensor`, `model_tcp`).

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace twinbench {

using Rgb = Eigen::Matrix<std::uint8_t, 3, 1>;

struct PointCloud {
  std::vector<Eigen::Vector3f> points;   ///< m
  std::vector<Rgb> colors;               ///< empty, or one per point
  std::vector<Eigen::Vector3f> normals;  ///< empty, or one unit normal per point
  /// Empty, or per point the image pixel it came from (row * width + col). Kept by filters
  /// that select points; the voxel grid keeps the pixel of the member nearest the centroid.
  std::vector<int> pixels;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_pixels() const { return !pixels.empty(); }
};

/// Each point's nearest neighbours within its cloud, as far as a search found them: point
/// i's count[i] neighbours are entries [i * stride, i * stride + count[i]) of `index`
/// (indices into the cloud, in ascending distance, the point itself first) and of
/// `sq_distance` (m^2), and every point of the cloud not listed lies at a squared distance
/// of at least bound[i]. The outlier removal's search gives them, and the registration takes
/// its GICP covariances' neighbours from them instead of searching again
/// (RegisterFineAndRefine).
struct CloudNeighbors {
  int stride = 0;
  std::vector<int> count;
  std::vector<int> index;
  std::vector<float> sq_distance;
  std::vector<float> bound;

  std::size_t size() const { return count.size(); }
  bool empty() const { return count.empty(); }
  /// Whether point i's k nearest are listed beyond doubt: at least k listed, no two of the
  /// first k at the same distance, the k-th nearer than the next listed and than the bound
  /// (so that a search, whatever its order among equals, finds the same k in the same order).
  bool HoldsNearest(std::size_t i, int k) const;
};

/// The neighbours among the points at `indices` (as Subset keeps them), renumbered: a
/// neighbour not kept is left out, and the bounds stand. Throws std::invalid_argument when
/// an index is outside `neighbors`.
CloudNeighbors SubsetNeighbors(const CloudNeighbors& neighbors, const std::vector<int>& indices);

/// Throws std::invalid_argument (naming `what`) when the attribute vectors' sizes disagree
/// with the point count or a point is not finite.
void CheckCloud(const PointCloud& cloud, const char* what);

/// The cloud with points (and normals) mapped by T: p' = T p.
PointCloud Transformed(const PointCloud& cloud, const Eigen::Isometry3d& T);

/// The points at `indices`, with every attribute the cloud has.
PointCloud Subset(const PointCloud& cloud, const std::vector<int>& indices);

/// Appends `other` (which must carry the same attributes) to `cloud`.
void Append(PointCloud& cloud, const PointCloud& other);

}  // namespace twinbench
