#pragma once
// Point cloud files, as a user has them (README "Point cloud files"): PCD v0.7 (DATA ascii,
// binary and binary_compressed; organised or not; any fields, of which x y z, rgb / rgba
// and normal_x normal_y normal_z are read), PLY (ascii, binary little and big endian; the
// vertex element's x y z, nx ny nz, red green blue; other elements skipped) and plain XYZ
// text (x y z per line, further columns ignored). Written: PCD (ascii, binary,
// binary_compressed) and PLY (ascii, binary) with x y z, colours and normals when the cloud
// has them. A bad file is a CloudFileError naming the file, the place (line, point, byte)
// and the problem.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

/// A point cloud file that cannot be read. Exit code 2.
class CloudFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a reader found beside the cloud.
struct CloudFileInfo {
  std::string format;               ///< "pcd ascii", "pcd binary", "ply binary_little_endian", ...
  std::vector<std::string> fields;  ///< as the file names them
  std::size_t width = 0, height = 1;  ///< height > 1: an organised cloud (PCD)
  /// Points left out because every coordinate was NaN (an organised cloud's invalid pixel,
  /// PCL's convention); a point with only some coordinates NaN, or an infinite one, is an
  /// error.
  std::size_t invalid_points = 0;
  /// The file had normals that were dropped because a kept point's normal is not finite.
  bool normals_dropped = false;
  std::size_t bytes = 0;  ///< the file's size
};

/// Reads a cloud by its extension: .pcd, .ply, .xyz / .txt / .pts. Throws CloudFileError
/// (also for a cloud without a valid point).
PointCloud ReadCloud(const std::string& path, CloudFileInfo* info = nullptr);
/// The same for one format, whatever the extension.
PointCloud ReadPcd(const std::string& path, CloudFileInfo* info = nullptr);
PointCloud ReadPly(const std::string& path, CloudFileInfo* info = nullptr);
PointCloud ReadXyz(const std::string& path, CloudFileInfo* info = nullptr);

enum class PcdData { kAscii, kBinary, kBinaryCompressed };

/// PCD with x y z (F4), rgb (U4, 0x00RRGGBB) and normal_x normal_y normal_z when the cloud
/// has them; ascii to 9 significant digits (floats read back exactly).
void WritePcd(const std::string& path, const PointCloud& cloud, PcdData data = PcdData::kAscii);
/// PLY with x y z (float), nx ny nz, red green blue (uchar).
void WritePly(const std::string& path, const PointCloud& cloud, bool binary = false);
/// By extension (.pcd binary, .ply binary, .xyz); throws std::runtime_error for another.
void WriteCloud(const std::string& path, const PointCloud& cloud);

}  // namespace twinbench
