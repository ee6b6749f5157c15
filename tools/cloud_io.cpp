#include "tools/cloud_io.hpp"

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace twinbench {
namespace {

std::ofstream Open(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  out.precision(9);
  return out;
}

// 0x00RRGGBB, written as an unsigned integer (TYPE U): the same 4 bytes PCL packs into a
// float, without printing denormal floats.
std::uint32_t PackRgb(const Rgb& c) {
  return (std::uint32_t(c[0]) << 16) | (std::uint32_t(c[1]) << 8) | c[2];
}

Rgb UnpackRgb(std::uint32_t v) {
  return Rgb(static_cast<std::uint8_t>((v >> 16) & 0xff),
             static_cast<std::uint8_t>((v >> 8) & 0xff), static_cast<std::uint8_t>(v & 0xff));
}

}  // namespace

void WritePcd(const std::string& path, const PointCloud& cloud) {
  std::ofstream out = Open(path);
  const bool rgb = cloud.has_colors();
  out << "# .PCD v0.7 - twinbench\nVERSION 0.7\nFIELDS x y z" << (rgb ? " rgb" : "")
      << "\nSIZE 4 4 4" << (rgb ? " 4" : "") << "\nTYPE F F F" << (rgb ? " U" : "")
      << "\nCOUNT 1 1 1" << (rgb ? " 1" : "") << "\nWIDTH " << cloud.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << cloud.size() << "\nDATA ascii\n";
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    out << p.x() << ' ' << p.y() << ' ' << p.z();
    if (rgb) out << ' ' << PackRgb(cloud.colors[i]);
    out << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

void WritePly(const std::string& path, const PointCloud& cloud) {
  std::ofstream out = Open(path);
  const bool rgb = cloud.has_colors();
  out << "ply\nformat ascii 1.0\ncomment twinbench\nelement vertex " << cloud.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (rgb) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "end_header\n";
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    out << p.x() << ' ' << p.y() << ' ' << p.z();
    if (rgb) {
      out << ' ' << int(cloud.colors[i][0]) << ' ' << int(cloud.colors[i][1]) << ' '
          << int(cloud.colors[i][2]);
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error(path + ": write failed");
}

PointCloud ReadPcd(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  int line_no = 0;
  std::vector<std::string> fields;
  long points = -1;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "FIELDS") {
      for (std::string f; ss >> f;) fields.push_back(f);
    } else if (key == "POINTS") {
      ss >> points;
    } else if (key == "DATA") {
      std::string kind;
      ss >> kind;
      if (kind != "ascii") fail("only DATA ascii is read, got " + kind);
      break;
    }
  }
  const bool xyz = fields.size() >= 3 && fields[0] == "x" && fields[1] == "y" && fields[2] == "z";
  if (!xyz) fail("expected FIELDS x y z [rgb]");
  const bool rgb = fields.size() == 4 && fields[3] == "rgb";
  if (!rgb && fields.size() != 3) fail("expected FIELDS x y z [rgb]");
  if (points < 0) fail("no POINTS line before DATA");
  PointCloud cloud;
  cloud.points.reserve(points);
  while (static_cast<long>(cloud.size()) < points && std::getline(in, line)) {
    ++line_no;
    std::istringstream ss(line);
    float x, y, z;
    std::uint32_t c = 0;
    if (!(ss >> x >> y >> z) || (rgb && !(ss >> c))) fail("malformed point");
    cloud.points.emplace_back(x, y, z);
    if (rgb) cloud.colors.push_back(UnpackRgb(c));
  }
  if (static_cast<long>(cloud.size()) != points) {
    fail("expected " + std::to_string(points) + " points, got " + std::to_string(cloud.size()));
  }
  return cloud;
}

}  // namespace twinbench
