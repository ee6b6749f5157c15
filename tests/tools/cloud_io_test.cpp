// Point cloud files: every format the bench writes reads back exactly; files PCL writes
// (ascii, binary, binary_compressed, organised, with colours and normals) read as PCL reads
// them, and PCL reads the bench's; every malformed file is an error naming the file and the
// problem, never a crash.
#include "tools/cloud_io.hpp"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/math/draws.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

// The test's own folder (ctest runs the tests side by side).
fs::path Dir() {
  const fs::path d =
      fs::path(::testing::TempDir()) /
      (std::string("cloud_io_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(d);
  return d;
}

PointCloud RandomCloud(std::size_t n, bool colors, bool normals, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const float z = u(rng) + 1.0f, y = u(rng), x = u(rng);  // gcc's order of the arguments
    c.points.emplace_back(x, y, z);
    if (colors) c.colors.emplace_back(rng() % 256, rng() % 256, rng() % 256);
    if (normals) c.normals.push_back(DrawVector3([&] { return double(u(rng)); }).cast<float>().normalized());
  }
  return c;
}

void ExpectSame(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.has_colors(), b.has_colors());
  ASSERT_EQ(a.has_normals(), b.has_normals());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.points[i], b.points[i]) << i;
    if (a.has_colors()) {
      ASSERT_EQ(a.colors[i], b.colors[i]) << i;
    }
    if (a.has_normals()) {
      ASSERT_EQ(a.normals[i], b.normals[i]) << i;
    }
  }
}

// The message of the CloudFileError reading `path` throws ("" when it reads).
std::string ErrorOf(const fs::path& path) {
  try {
    ReadCloud(path.string());
  } catch (const CloudFileError& e) {
    return e.what();
  }
  return "";
}

void Write(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(CloudIo, EveryWrittenFormatReadsBackExactly) {
  for (bool colors : {false, true}) {
    for (bool normals : {false, true}) {
      const PointCloud c = RandomCloud(500, colors, normals);
      const fs::path d = Dir();
      const std::vector<std::pair<std::string, std::function<void(const std::string&)>>> writers = {
          {"a.pcd", [&](const std::string& p) { WritePcd(p, c, PcdData::kAscii); }},
          {"b.pcd", [&](const std::string& p) { WritePcd(p, c, PcdData::kBinary); }},
          {"c.pcd", [&](const std::string& p) { WritePcd(p, c, PcdData::kBinaryCompressed); }},
          {"a.ply", [&](const std::string& p) { WritePly(p, c, false); }},
          {"b.ply", [&](const std::string& p) { WritePly(p, c, true); }}};
      for (const auto& [name, write] : writers) {
        SCOPED_TRACE(name + (colors ? " rgb" : "") + (normals ? " normals" : ""));
        write((d / name).string());
        CloudFileInfo info;
        ExpectSame(ReadCloud((d / name).string(), &info), c);
        EXPECT_EQ(info.invalid_points, 0u);
      }
      WriteCloud((d / "c.xyz").string(), c);
      const PointCloud xyz = ReadCloud((d / "c.xyz").string());
      ASSERT_EQ(xyz.size(), c.size());
      EXPECT_EQ(xyz.points, c.points);
    }
  }
}

TEST(CloudIo, PclsFilesReadAsPclReadsThemAndPclReadsOurs) {
  pcl::PointCloud<pcl::PointXYZRGBNormal> organised;
  organised.width = 40;
  organised.height = 30;
  organised.is_dense = false;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int invalid = 0;
  for (std::size_t i = 0; i < 40 * 30; ++i) {
    pcl::PointXYZRGBNormal p;
    if (i % 7 == 3) {  // an invalid pixel: PCL's NaN point
      p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      ++invalid;
    } else {
      p.x = u(rng);
      p.y = u(rng);
      p.z = 2.0f + u(rng);
    }
    p.r = rng() % 256;
    p.g = rng() % 256;
    p.b = rng() % 256;
    const float ny = u(rng), nx = u(rng);  // gcc's order of the arguments
    const Eigen::Vector3f n = Eigen::Vector3f(nx, ny, 1.0f).normalized();
    p.normal_x = n.x();
    p.normal_y = n.y();
    p.normal_z = n.z();
    p.curvature = u(rng);
    organised.push_back(p);
  }
  organised.width = 40;
  organised.height = 30;
  const fs::path d = Dir();
  pcl::PCDWriter writer;
  writer.writeASCII((d / "pcl_ascii.pcd").string(), organised, 9);
  writer.writeBinary((d / "pcl_binary.pcd").string(), organised);
  writer.writeBinaryCompressed((d / "pcl_compressed.pcd").string(), organised);
  for (const char* name : {"pcl_ascii.pcd", "pcl_binary.pcd", "pcl_compressed.pcd"}) {
    SCOPED_TRACE(name);
    CloudFileInfo info;
    const PointCloud c = ReadCloud((d / name).string(), &info);
    EXPECT_EQ(info.width, 40u);
    EXPECT_EQ(info.height, 30u);
    EXPECT_EQ(info.invalid_points, static_cast<std::size_t>(invalid));
    ASSERT_EQ(c.size(), organised.size() - invalid);
    ASSERT_TRUE(c.has_colors() && c.has_normals());
    std::size_t k = 0;
    for (const auto& p : organised.points) {
      if (std::isnan(p.x)) continue;
      const float tol = std::string(name) == "pcl_ascii.pcd" ? 1e-6f : 0.0f;
      ASSERT_NEAR(c.points[k].x(), p.x, tol) << k;
      ASSERT_NEAR(c.points[k].z(), p.z, tol) << k;
      ASSERT_NEAR(c.normals[k].y(), p.normal_y, tol) << k;
      ASSERT_EQ(c.colors[k], Rgb(p.r, p.g, p.b)) << k;
      ++k;
    }
  }
  // PCL reads what the bench writes, binary_compressed included.
  const PointCloud ours = RandomCloud(300, true, true);
  for (PcdData data : {PcdData::kAscii, PcdData::kBinary, PcdData::kBinaryCompressed}) {
    const std::string path = (d / "ours.pcd").string();
    WritePcd(path, ours, data);
    pcl::PointCloud<pcl::PointXYZRGBNormal> back;
    ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
    ASSERT_EQ(back.size(), ours.size());
    for (std::size_t i = 0; i < ours.size(); ++i) {
      ASSERT_EQ(back[i].x, ours.points[i].x());
      ASSERT_EQ(back[i].normal_z, ours.normals[i].z());
      ASSERT_EQ(Rgb(back[i].r, back[i].g, back[i].b), ours.colors[i]);
    }
  }
}

TEST(CloudIo, PlyOfOtherWritersWithFacesAndBigEndian) {
  const fs::path d = Dir();
  // Faces before the vertices, big-endian doubles, an extra vertex property.
  std::string ply =
      "ply\nformat binary_big_endian 1.0\ncomment made by hand\nelement face 2\n"
      "property list uchar int vertex_indices\nelement vertex 3\nproperty double x\n"
      "property double y\nproperty double z\nproperty float confidence\nend_header\n";
  auto be = [&](const void* v, int n) {
    const char* c = static_cast<const char*>(v);
    for (int k = n - 1; k >= 0; --k) ply.push_back(c[k]);
  };
  for (int f = 0; f < 2; ++f) {
    ply.push_back(3);
    for (int k = 0; k < 3; ++k) be(&k, 4);
  }
  const double xyz[3][3] = {{0.1, 0.2, 0.3}, {-1, 2, 3.5}, {7, 8, 9}};
  for (const auto& p : xyz) {
    for (double v : p) be(&v, 8);
    const float conf = 0.5f;
    be(&conf, 4);
  }
  Write(d / "be.ply", ply);
  const PointCloud c = ReadCloud((d / "be.ply").string());
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[1], Eigen::Vector3f(-1, 2, 3.5));
  EXPECT_FALSE(c.has_colors());
  // ASCII with a face element after the vertices.
  Write(d / "a.ply",
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "1 2 3 255 0 10\n4 5 6 1 2 3\n3 0 1 1\n");
  const PointCloud a = ReadCloud((d / "a.ply").string());
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a.colors[0], Rgb(255, 0, 10));
}

TEST(CloudIo, AMalformedFileIsAnErrorNamingTheFileAndTheProblem) {
  const fs::path d = Dir();
  const PointCloud c = RandomCloud(100, true, false);
  WritePcd((d / "good.pcd").string(), c, PcdData::kBinary);
  const std::string good = Bytes(d / "good.pcd");
  WritePcd((d / "good_c.pcd").string(), c, PcdData::kBinaryCompressed);
  const std::string good_c = Bytes(d / "good_c.pcd");
  WritePly((d / "good.ply").string(), c, true);
  const std::string good_ply = Bytes(d / "good.ply");
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"truncated.pcd", good.substr(0, good.size() - 100), "DATA binary: truncated: 1500 bytes"},
      {"truncated_c.pcd", good_c.substr(0, good_c.size() - 40),
       "DATA binary_compressed: truncated"},
      {"fields.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nPOINTS 1\nDATA "
       "ascii\n1 2 3\n",
       "3 FIELDS but 2 SIZE, 3 TYPE and 3 COUNT entries"},
      {"values.pcd", header + "1 2 3\n4 5\n", "point 1: 2 values, the fields have 3"},
      {"nan.pcd", header + "1 2 3\n4 nan 6\n",
       "point 1: coordinates (4.000000, nan, 6.000000) not finite"},
      {"allnan.pcd", header + "nan nan nan\nnan nan nan\n", "no valid point (all 2 are NaN)"},
      {"empty.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA "
       "binary\n",
       "no points"},
      {"short.pcd", header + "1 2 3\n", "DATA ascii: 1 points, but the header says 2"},
      {"word.pcd", header + "1 2 3\n4 x 6\n", "point 1: field y: 'x' is not a number"},
      {"noxyz.pcd", "FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "no x, y and z fields"},
      {"points.pcd",
       "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 2\nPOINTS 5\nDATA ascii\n",
       "POINTS 5 is not WIDTH x HEIGHT = 3 x 2"},
      {"notpcd.pcd", "hello world\n", "header line 1: unknown key 'hello' (not a PCD file?)"},
      {"nodata.pcd", "VERSION 0.7\nFIELDS x y z\n", "no DATA line"},
      {"faces.ply",
       "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
       "end_header\n3 0 1 2\n",
       "no vertices (a PLY of faces only has no points to read)"},
      {"truncated.ply", good_ply.substr(0, good_ply.size() - 7),
       "element vertex 99: the file ends"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header"},
      {"bad.xyz", "1 2 3\n4 5\n", "line 2: 2 values, expected x y z"},
      {"empty.xyz", "# nothing\n", "no points"},
      {"cloud.obj", "v 1 2 3\n", "unknown extension '.obj'"},
  };
  for (const auto& [name, bytes, why] : cases) {
    Write(d / name, bytes);
    const std::string e = ErrorOf(d / name);
    EXPECT_NE(e.find((d / name).string() + ": "), std::string::npos) << name << ": " << e;
    EXPECT_NE(e.find(why), std::string::npos) << name << ": " << e;
  }
  // Corrupt LZF data: the right sizes, wrong bytes.
  std::string corrupt = good_c;
  for (std::size_t k = corrupt.size() - 200; k < corrupt.size(); ++k) corrupt[k] = '\xff';
  Write(d / "corrupt.pcd", corrupt);
  EXPECT_NE(ErrorOf(d / "corrupt.pcd").find("does not decompress"), std::string::npos)
      << ErrorOf(d / "corrupt.pcd");
  EXPECT_NE(ErrorOf(d / "missing.pcd").find("no such file"), std::string::npos);
  // Every prefix of a binary PCD and a binary PLY is an error, never a crash.
  for (const auto& [name, bytes] :
       {std::pair{"p.pcd", good}, std::pair{"p.ply", good_ply}, std::pair{"q.pcd", good_c}}) {
    for (std::size_t n = 0; n < bytes.size(); n += 37) {
      Write(d / name, bytes.substr(0, n));
      EXPECT_FALSE(ErrorOf(d / name).empty()) << name << " cut at " << n;
    }
  }
}

}  // namespace
}  // namespace twinbench
