// NeighborGrid's radius queries (and their half, WithinAfter) against brute force: clustered and spread clouds, cells
// smaller and larger than the radius, duplicates, points on cell faces, tiny clouds.
#include "core/perception/neighbor_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace twinbench {
namespace {

// The brute-force answer with the grid's metric: indices j != i with d^2 < r^2, sorted.
std::vector<std::uint32_t> BruteWithin(const std::vector<Eigen::Vector3f>& pts, int i, double r) {
  const float r2 = static_cast<float>(r * r);
  std::vector<std::uint32_t> out;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    float d2 = 0.0f;
    for (int a = 0; a < 3; ++a) {
      const float diff = pts[i][a] - pts[j][a];
      d2 += diff * diff;
    }
    if (d2 < r2 && j != static_cast<std::size_t>(i)) out.push_back(static_cast<std::uint32_t>(j));
  }
  return out;
}

std::vector<std::uint32_t> Indices(std::vector<GridNeighbor> found) {
  std::vector<std::uint32_t> out;
  for (const auto& f : found) out.push_back(f.index);
  std::sort(out.begin(), out.end());
  return out;
}

TEST(NeighborGrid, WithinMatchesBruteForce) {
  std::mt19937 rng(3);
  std::normal_distribution<float> blob(0.0f, 0.004f);
  std::uniform_real_distribution<float> spread(-0.05f, 0.05f);
  std::vector<Eigen::Vector3f> pts;
  // Drawn z, y, x: gcc's order of the arguments when these were one call.
  for (int i = 0; i < 600; ++i) {
    const float z = 0.5f + blob(rng), y = blob(rng), x = blob(rng);
    pts.emplace_back(x, y, z);
  }
  for (int i = 0; i < 300; ++i) {
    const float z = 0.5f + spread(rng), y = spread(rng), x = spread(rng);
    pts.emplace_back(x, y, z);
  }
  pts.push_back(pts[5]);  // a duplicate: at distance 0, still a neighbour
  pts.push_back(pts[5]);
  // Points on a regular 1 mm lattice: distances exactly at the radius, points on faces.
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) pts.emplace_back(0.06f + 0.001f * i, 0.001f * j, 0.5f);
  }
  long found = 0;
  for (const double radius : {0.001, 0.003, 0.005, 0.02}) {
    for (const float cell : {0.0007f, 0.001f, static_cast<float>(1.001 * radius), 0.013f, 1.0f}) {
      const NeighborGrid grid(pts, cell);
      std::vector<GridNeighbor> out;
      // WithinAfter: over all points, each pair of Within's once.
      std::vector<std::vector<std::uint32_t>> after(pts.size());
      for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
        grid.Within(i, radius, out);
        ASSERT_EQ(Indices(out), BruteWithin(pts, i, radius))
            << "point " << i << ", radius " << radius << ", cell " << cell;
        found += static_cast<long>(out.size());
        grid.WithinAfter(i, radius, out);
        for (const GridNeighbor& f : out) {
          after[i].push_back(f.index);
          after[f.index].push_back(static_cast<std::uint32_t>(i));
        }
      }
      for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
        std::sort(after[i].begin(), after[i].end());
        ASSERT_EQ(after[i], BruteWithin(pts, i, radius))
            << "point " << i << " after, radius " << radius << ", cell " << cell;
      }
    }
  }
  EXPECT_GT(found, 100000);  // the queries were not trivially empty
}

TEST(NeighborGrid, TinyAndDegenerateClouds) {
  const std::vector<Eigen::Vector3f> none;
  const NeighborGrid empty(none, 0.01f);
  const std::vector<Eigen::Vector3f> one{{0.1f, 0.2f, 0.3f}};
  std::vector<GridNeighbor> out{{7, 1.0f}};
  NeighborGrid(one, 0.01f).Within(0, 0.5, out);
  EXPECT_TRUE(out.empty());
  // A line along x only: the box is flat in y and z.
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(0.002f * i, 0.0f, 0.0f);
  const NeighborGrid grid(line, 0.003f);
  grid.Within(10, 0.0045, out);
  EXPECT_EQ(Indices(out), (std::vector<std::uint32_t>{8, 9, 11, 12}));
  // A cell far too small for the box grows (2^24 cells at most), answers stay exact.
  std::vector<Eigen::Vector3f> wide{
      {0.0f, 0.0f, 0.0f}, {10.0f, 10.0f, 10.0f}, {0.001f, 0.0f, 0.0f}};
  const NeighborGrid coarse(wide, 1e-5f);
  EXPECT_GT(coarse.cell(), 1e-5f);
  coarse.Within(0, 0.002, out);
  EXPECT_EQ(Indices(out), (std::vector<std::uint32_t>{2}));
}

TEST(NeighborGrid, InputContracts) {
  const std::vector<Eigen::Vector3f> pts{{0.0f, 0.0f, 0.0f},
                                         {std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f}};
  EXPECT_THROW(NeighborGrid(pts, 0.01f), std::invalid_argument);
  const std::vector<Eigen::Vector3f> ok{{0.0f, 0.0f, 0.0f}};
  EXPECT_THROW(NeighborGrid(ok, 0.0f), std::invalid_argument);
  EXPECT_THROW(NeighborGrid(ok, std::numeric_limits<float>::infinity()), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
