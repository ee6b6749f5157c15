#pragma once
// Point cloud files: ASCII PCD (v0.7, fields x y z rgb, rgb packed as PCL does) and ASCII
// PLY (x y z red green blue). Readers throw std::runtime_error naming the file, line and
// problem.

#include <string>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

void WritePcd(const std::string& path, const PointCloud& cloud);
void WritePly(const std::string& path, const PointCloud& cloud);
/// Reads what WritePcd writes (ASCII, x y z [rgb]); colours when the file has rgb.
PointCloud ReadPcd(const std::string& path);

}  // namespace twinbench
