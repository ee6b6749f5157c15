// Filters of Sec. 2.2 on synthetic clouds with known answers and brute-force oracles, and
// the voxel grid's Table 2.2 on the twin's rendered hand.
#include "core/perception/filters.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <tuple>

#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

// A noisy plane z = 0.5 m on a jittered grid (spacing `step`), with colours and pixels.
PointCloud NoisyPlane(int side, double step, double noise, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise);
  PointCloud c;
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      c.points.emplace_back(static_cast<float>(i * step + n(rng)),
                            static_cast<float>(j * step + n(rng)),
                            static_cast<float>(0.5 + n(rng)));
      c.colors.emplace_back(static_cast<std::uint8_t>(i % 256), static_cast<std::uint8_t>(j % 256),
                            7);
      c.pixels.push_back(i * side + j);
    }
  }
  return c;
}

PointCloud WithNaN() {
  PointCloud c;
  for (int i = 0; i < 30; ++i) c.points.emplace_back(0.01f * i, 0.0f, 0.5f);
  c.points[3].y() = std::numeric_limits<float>::quiet_NaN();
  return c;
}

// ---------------------------------------------------------------------------------------
// Pass-through.
// ---------------------------------------------------------------------------------------
TEST(PassThrough, KeepsExactlyThePointsInsideTheBoundsWithAttributes) {
  PointCloud c;
  const float z[6] = {0.3f, 0.7f, 0.70001f, 0.69999f, 1.5f, -0.1f};
  for (int i = 0; i < 6; ++i) {
    c.points.emplace_back(0.1f * i, -0.2f * i, z[i]);
    c.colors.emplace_back(i, 2 * i, 3 * i);
    c.normals.emplace_back(0.0f, 0.0f, 1.0f);
    c.pixels.push_back(100 + i);
  }
  const PointCloud out = PassThrough(c);  // z <= 0.7 m (Sec. 2.2)
  ASSERT_EQ(out.size(), 4u);
  const int expected[4] = {0, 1, 3, 5};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(out.points[k], c.points[expected[k]]);
    EXPECT_EQ(out.colors[k], c.colors[expected[k]]);
    EXPECT_EQ(out.pixels[k], 100 + expected[k]);
  }
  EXPECT_EQ(out.normals.size(), 4u);

  PassThroughSettings band;
  band.axis = 1;  // y in [-0.65, -0.15]: points 1, 2, 3
  band.min = -0.65;
  band.max = -0.15;
  const PointCloud y = PassThrough(c, band);
  ASSERT_EQ(y.size(), 3u);
  EXPECT_EQ(y.pixels, (std::vector<int>{101, 102, 103}));
  EXPECT_TRUE(PassThrough(PointCloud{}).empty());
}

TEST(PassThrough, InputContracts) {
  EXPECT_THROW(PassThrough(WithNaN()), std::invalid_argument);
  PointCloud c;
  c.points.emplace_back(0.0f, 0.0f, 0.5f);
  c.colors.resize(2);
  EXPECT_THROW(PassThrough(c), std::invalid_argument);
  c.colors.clear();
  PassThroughSettings s;
  s.axis = 3;
  EXPECT_THROW(PassThrough(c, s), std::invalid_argument);
  s = {};
  s.min = 1.0;
  s.max = 0.5;
  EXPECT_THROW(PassThrough(c, s), std::invalid_argument);
  s.min = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(PassThrough(c, s), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Voxel grid.
// ---------------------------------------------------------------------------------------
TEST(VoxelGrid, CentroidsColoursNormalsAndPixelsOfKnownVoxels) {
  // Leaf 1 cm. Voxel (0,0,0) holds p0, p1, p2; voxel (1,0,0) p3; voxel (-1,2,0) p4, p5
  // (negative coordinates floor down).
  PointCloud c;
  c.points = {{0.001f, 0.002f, 0.003f}, {0.009f, 0.004f, 0.001f},  {0.005f, 0.009f, 0.008f},
              {0.015f, 0.005f, 0.005f}, {-0.002f, 0.021f, 0.001f}, {-0.008f, 0.029f, 0.009f}};
  c.colors = {{10, 20, 30}, {20, 40, 60}, {30, 60, 91}, {1, 2, 3}, {0, 0, 0}, {255, 255, 254}};
  c.normals = {{0, 0, 1}, {0, 1, 0}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
  c.pixels = {0, 1, 2, 3, 4, 5};
  VoxelGridSettings s;
  s.leaf_size = 0.01;
  const PointCloud v = VoxelGrid(c, s);
  ASSERT_EQ(v.size(), 3u);
  // Order: x fastest, then y, then z: (0,0,0), (1,0,0), (-1,2,0) -> keys y=0 before y=2.
  const Eigen::Vector3d c0 =
      (c.points[0].cast<double>() + c.points[1].cast<double>() + c.points[2].cast<double>()) / 3.0;
  EXPECT_TRUE(v.points[0].isApprox(c0.cast<float>(), 1e-7f)) << v.points[0].transpose();
  EXPECT_EQ(v.points[1], c.points[3]);
  EXPECT_TRUE(v.points[2].isApprox(Eigen::Vector3f(-0.005f, 0.025f, 0.005f), 1e-6f));
  EXPECT_EQ(v.colors[0], Rgb(20, 40, 60));  // (10+20+30)/3, (20+40+60)/3, round(181/3)
  EXPECT_EQ(v.colors[2], Rgb(128, 128, 127));
  EXPECT_TRUE(v.normals[0].isApprox(Eigen::Vector3f(0, 1, 2).normalized(), 1e-6f));
  EXPECT_EQ(v.normals[1], Eigen::Vector3f(1, 0, 0));
  EXPECT_EQ(v.normals[2], Eigen::Vector3f(1, 0, 0));  // opposite normals cancel: the first
  // The pixel of the member nearest the centroid.
  int nearest = 0;
  for (int i = 1; i < 3; ++i) {
    if ((c.points[i].cast<double>() - c0).norm() < (c.points[nearest].cast<double>() - c0).norm())
      nearest = i;
  }
  EXPECT_EQ(v.pixels[0], nearest);
  EXPECT_EQ(v.pixels[1], 3);
}

TEST(VoxelGrid, MatchesABruteForceOracleAndIgnoresInputOrder) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  PointCloud c;
  for (int i = 0; i < 20000; ++i) {
    const float z = 0.5f + u(rng), y = u(rng), x = u(rng);  // gcc's order of the arguments
    c.points.emplace_back(x, y, z);
  }
  const double leaf = 0.0035;
  // Oracle: a map from the voxel index to the member sum, ordered (z, y, x).
  std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3d, int>> voxels;
  for (const auto& p : c.points) {
    const auto key = std::make_tuple(static_cast<long>(std::floor(p.z() / leaf)),
                                     static_cast<long>(std::floor(p.y() / leaf)),
                                     static_cast<long>(std::floor(p.x() / leaf)));
    auto& acc = voxels[key];
    if (acc.second == 0) acc.first.setZero();
    acc.first += p.cast<double>();
    ++acc.second;
  }
  VoxelGridSettings s;
  s.leaf_size = leaf;
  const PointCloud v = VoxelGrid(c, s);
  ASSERT_EQ(v.size(), voxels.size());
  std::size_t k = 0;
  for (const auto& [key, acc] : voxels) {
    const Eigen::Vector3f expected = (acc.first / acc.second).cast<float>();
    ASSERT_TRUE(v.points[k].isApprox(expected, 1e-6f)) << k;
    ++k;
  }
  // A shuffled input gives the same points in the same order (sums in double: equal to
  // the last float bit or within one).
  PointCloud shuffled = c;
  std::shuffle(shuffled.points.begin(), shuffled.points.end(), rng);
  const PointCloud w = VoxelGrid(shuffled, s);
  ASSERT_EQ(w.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) ASSERT_TRUE(w.points[i].isApprox(v.points[i], 1e-6f));
}

TEST(VoxelGrid, InputContracts) {
  EXPECT_THROW(VoxelGrid(WithNaN()), std::invalid_argument);
  PointCloud c;
  c.points.emplace_back(0.0f, 0.0f, 0.5f);
  c.pixels = {1, 2};
  EXPECT_THROW(VoxelGrid(c), std::invalid_argument);
  c.pixels.clear();
  VoxelGridSettings s;
  s.leaf_size = 0.0;
  EXPECT_THROW(VoxelGrid(c, s), std::invalid_argument);
  s.leaf_size = -1.0;
  EXPECT_THROW(VoxelGrid(c, s), std::invalid_argument);
  c.points.emplace_back(1e6f, -1e6f, 1e6f);
  s.leaf_size = 1e-9;  // 2e15 voxels per axis
  EXPECT_THROW(VoxelGrid(c, s), std::invalid_argument);
  EXPECT_TRUE(VoxelGrid(PointCloud{}).empty());
}

// Table 2.2: points vs leaf size. Thesis: 93,914 raw; 93,914 (0.5 mm), 51,140 (1),
// 28,150 (1.5), 17,780 (2), 12,250 (2.5), 8,987 (3), 6,834 (3.5).
TEST(VoxelGrid, ReproducesTable2_2OnTheRenderedHand) {
  const PointCloud& hand = test::RenderDefaultHand().hand_cloud_sensor;
  const double leaf_mm[7] = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5};
  const double thesis[7] = {93914, 51140, 28150, 17780, 12250, 8987, 6834};
  const double thesis_raw = 93914;
  std::size_t count[7];
  std::printf("Table 2.2 on the rendered hand (exact depth, %zu raw points)\n", hand.size());
  std::printf("  leaf (mm)   points   / raw   thesis / raw\n");
  for (int i = 0; i < 7; ++i) {
    VoxelGridSettings s;
    s.leaf_size = leaf_mm[i] * 1e-3;
    count[i] = VoxelGrid(hand, s).size();
    std::printf("  %9.1f %8zu  %6.3f  %6.3f\n", leaf_mm[i], count[i],
                static_cast<double>(count[i]) / hand.size(), thesis[i] / thesis_raw);
  }
  ASSERT_GT(hand.size(), 40000u);
  for (int i = 1; i < 7; ++i) EXPECT_LT(count[i], count[i - 1]) << leaf_mm[i] << " mm";
  // 0.5 mm is finer than the pixel footprint (0.5-0.7 mm at 0.35-0.48 m): almost nothing
  // merges, as in the thesis.
  EXPECT_GT(static_cast<double>(count[0]) / hand.size(), 0.9);
  // Beyond the pixel footprint the count falls like a surface's, ~1 / leaf^2: the ratios to
  // the 1 mm count follow the thesis's within 25 %.
  for (int i = 2; i < 7; ++i) {
    const double ours = static_cast<double>(count[i]) / count[1];
    const double theirs = thesis[i] / thesis[1];
    EXPECT_NEAR(ours / theirs, 1.0, 0.25) << leaf_mm[i] << " mm: " << ours << " vs " << theirs;
  }
}

// ---------------------------------------------------------------------------------------
// Statistical outlier removal (Eq. 2.11).
// ---------------------------------------------------------------------------------------
TEST(StatisticalOutlierRemoval, RemovesPlantedOutliersAndKeepsACleanPlane) {
  std::mt19937 rng(5);
  PointCloud c = NoisyPlane(100, 0.002, 0.0002, rng);  // 10,000 points, 2 mm apart
  const std::size_t plane = c.size();
  // 100 outliers 1-3 cm off the plane, anywhere over it.
  std::uniform_real_distribution<float> over(0.0f, 0.2f), off(0.01f, 0.03f);
  std::bernoulli_distribution side(0.5);
  for (int i = 0; i < 100; ++i) {
    // gcc's order of the arguments (right to left, a product's left operand first)
    const float sign = side(rng) ? 1.0f : -1.0f;
    const float z = 0.5f + sign * off(rng), y = over(rng), x = over(rng);
    c.points.emplace_back(x, y, z);
    c.colors.emplace_back(255, 0, 0);
    c.pixels.push_back(-1 - i);
  }
  const OutlierRemovalResult r = RemoveStatisticalOutliers(c);
  std::size_t outliers_kept = 0;
  for (int i : r.kept) outliers_kept += static_cast<std::size_t>(i) >= plane;
  std::printf("SOR: kept %zu of %zu plane points, %zu of 100 outliers; mu %.3f mm, sigma %.3f mm\n",
              r.kept.size() - outliers_kept, plane, outliers_kept, r.mean_distance * 1e3,
              r.stddev * 1e3);
  EXPECT_EQ(outliers_kept, 0u);
  EXPECT_GT(r.kept.size(), static_cast<std::size_t>(0.99 * plane));
  // Attributes follow the kept points.
  ASSERT_EQ(r.cloud.size(), r.kept.size());
  ASSERT_EQ(r.cloud.pixels.size(), r.kept.size());
  for (std::size_t k = 0; k < r.kept.size(); ++k) {
    EXPECT_EQ(r.cloud.pixels[k], c.pixels[r.kept[k]]);
    EXPECT_EQ(r.cloud.colors[k], c.colors[r.kept[k]]);
  }
}

// `n` points drawn uniformly in a 5 cm cube (x, y, z drawn in that order).
PointCloud RandomCube(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 0.05f);
  PointCloud c;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3f p;
    for (int k = 0; k < 3; ++k) p[k] = u(rng);
    c.points.push_back(p);
  }
  return c;
}

TEST(StatisticalOutlierRemoval, StatisticsMatchABruteForceOracle) {
  const PointCloud c = RandomCube(600, 9);
  OutlierRemovalSettings s;
  s.k = 8;
  s.d_thres = 0.5;
  s.two_sided = true;
  const OutlierRemovalResult r = RemoveStatisticalOutliers(c, s);
  // Oracle: sorted distances to every other point.
  std::vector<double> mean(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::vector<double> d;
    for (std::size_t j = 0; j < c.size(); ++j) {
      if (j != i) d.push_back((c.points[i] - c.points[j]).cast<double>().norm());
    }
    std::sort(d.begin(), d.end());
    mean[i] = std::accumulate(d.begin(), d.begin() + s.k, 0.0) / s.k;
  }
  const double mu = std::accumulate(mean.begin(), mean.end(), 0.0) / mean.size();
  double sq = 0.0;
  for (double m : mean) sq += (m - mu) * (m - mu);
  const double sigma = std::sqrt(sq / (mean.size() - 1));
  EXPECT_NEAR(r.mean_distance, mu, 1e-7);
  EXPECT_NEAR(r.stddev, sigma, 1e-7);
  EXPECT_NEAR(r.lower, mu - 0.5 * sigma, 1e-7);
  EXPECT_NEAR(r.upper, mu + 0.5 * sigma, 1e-7);
  std::vector<int> expected;
  for (std::size_t i = 0; i < mean.size(); ++i) {
    // Points within float noise of a bound may go either way.
    if (std::abs(mean[i] - r.lower) < 1e-7 || std::abs(mean[i] - r.upper) < 1e-7) continue;
    if (mean[i] >= r.lower && mean[i] <= r.upper) expected.push_back(static_cast<int>(i));
  }
  std::vector<int> kept = r.kept;
  kept.erase(std::remove_if(kept.begin(), kept.end(),
                            [&](int i) {
                              return std::abs(mean[i] - r.lower) < 1e-7 ||
                                     std::abs(mean[i] - r.upper) < 1e-7;
                            }),
             kept.end());
  EXPECT_EQ(kept, expected);
  // The same answer with one thread.
  s.num_threads = 1;
  EXPECT_EQ(RemoveStatisticalOutliers(c, s).kept, r.kept);
}

// The float squared distance as the k-d tree sums it (dimension by dimension).
float SearchDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  float d = 0.0f;
  for (int k = 0; k < 3; ++k) d += (a[k] - b[k]) * (a[k] - b[k]);
  return d;
}

// The search's lists: each point's k + 1 nearest, as a brute-force sort of the float
// squared distances gives them; and carried through subsets.
TEST(StatisticalOutlierRemoval, ListsEachPointsNearestAsABruteForceSearch) {
  const PointCloud c = RandomCube(500, 12);
  OutlierRemovalSettings s;
  s.k = 6;
  const OutlierRemovalResult r = RemoveStatisticalOutliers(c, s);
  const CloudNeighbors& nb = r.neighbors;
  ASSERT_EQ(nb.size(), c.size());
  ASSERT_EQ(nb.stride, 7);
  for (std::size_t i = 0; i < c.size(); ++i) {
    std::vector<std::pair<float, int>> all;
    for (std::size_t j = 0; j < c.size(); ++j) {
      all.push_back({SearchDistance(c.points[i], c.points[j]), static_cast<int>(j)});
    }
    std::sort(all.begin(), all.end());
    ASSERT_EQ(nb.count[i], 7);
    EXPECT_EQ(nb.index[i * 7], static_cast<int>(i));  // itself first
    for (int m = 0; m < 7; ++m) {
      EXPECT_EQ(nb.index[i * 7 + m], all[m].second) << "point " << i << " neighbour " << m;
      EXPECT_EQ(nb.sq_distance[i * 7 + m], all[m].first);
    }
    EXPECT_EQ(nb.bound[i], all[6].first);
    EXPECT_TRUE(nb.HoldsNearest(i, 6));
    EXPECT_FALSE(nb.HoldsNearest(i, 7));  // the 7th nearest could tie with the 8th
  }

  // Every other point kept: the lists of the kept points among themselves.
  std::vector<int> kept;
  for (int i = 0; i < 500; i += 2) kept.push_back(i);
  const CloudNeighbors sub = SubsetNeighbors(nb, kept);
  ASSERT_EQ(sub.size(), kept.size());
  int held = 0;
  for (std::size_t j = 0; j < kept.size(); ++j) {
    const int i = kept[j];
    std::vector<std::pair<float, int>> all;
    for (std::size_t m = 0; m < kept.size(); ++m) {
      all.push_back({SearchDistance(c.points[i], c.points[kept[m]]), static_cast<int>(m)});
    }
    std::sort(all.begin(), all.end());
    EXPECT_EQ(sub.bound[j], nb.bound[i]);
    for (int m = 0; m < sub.count[j]; ++m) {
      EXPECT_EQ(sub.index[j * 7 + m], all[m].second);
      EXPECT_EQ(sub.sq_distance[j * 7 + m], all[m].first);
    }
    // Held for k means: the first k are the k nearest of the subset, in order.
    for (int k = 1; k <= 6; ++k) {
      if (!sub.HoldsNearest(j, k)) continue;
      ++held;
      for (int m = 0; m < k; ++m) EXPECT_EQ(sub.index[j * 7 + m], all[m].second);
      EXPECT_LT(all[k - 1].first, all[k].first);
    }
  }
  EXPECT_GT(held, 200);
  EXPECT_THROW(SubsetNeighbors(nb, {0, 500}), std::invalid_argument);
}

// HoldsNearest on hand-made lists: ties, the bound, too few listed.
TEST(CloudNeighbors, HoldsTheNearestOnlyBeyondDoubt) {
  CloudNeighbors nb;
  nb.stride = 4;
  nb.count = {4, 4, 2, 4};
  nb.index = {0, 1, 2, 3, 1, 0, 2, 3, 2, 0, -1, -1, 3, 2, 1, 0};
  nb.sq_distance = {0, 1, 2, 3, 0, 1, 1, 4, 0, 1, 0, 0, 0, 1, 2, 2};
  nb.bound = {3, 4, 9, 2};
  EXPECT_TRUE(nb.HoldsNearest(0, 3));   // 0 < 1 < 2 < the 4th's 3
  EXPECT_FALSE(nb.HoldsNearest(0, 4));  // the 4th at the bound: another could tie
  EXPECT_TRUE(nb.HoldsNearest(1, 1));
  EXPECT_FALSE(nb.HoldsNearest(1, 2));  // two at distance 1: either could be second
  EXPECT_FALSE(nb.HoldsNearest(1, 3));
  EXPECT_TRUE(nb.HoldsNearest(2, 2));   // both listed, the rest at least 9 away
  EXPECT_FALSE(nb.HoldsNearest(2, 3));  // only two listed
  EXPECT_TRUE(nb.HoldsNearest(3, 2));
  EXPECT_FALSE(nb.HoldsNearest(3, 3));  // the 3rd ties with the 4th
  EXPECT_FALSE(nb.HoldsNearest(4, 1));  // no such point
  EXPECT_FALSE(nb.HoldsNearest(0, 0));
}

TEST(StatisticalOutlierRemoval, LowerBoundOfEq2_11RemovesDenseClumps) {
  // A plane with a clump of 40 points within 0.1 mm: their mean kNN distance is far below
  // mu_k - sigma_k. Eq. 2.11 as printed (two-sided) removes them; the default keeps them.
  std::mt19937 rng(3);
  PointCloud c = NoisyPlane(60, 0.002, 0.0001, rng);
  const std::size_t plane = c.size();
  std::normal_distribution<float> tiny(0.0f, 0.00005f);
  for (int i = 0; i < 40; ++i) {
    const float z = 0.5f + tiny(rng), y = 0.06f + tiny(rng), x = 0.06f + tiny(rng);  // gcc's order
    c.points.emplace_back(x, y, z);
    c.colors.emplace_back(0, 0, 0);
    c.pixels.push_back(-1);
  }
  auto clump_kept = [&](const OutlierRemovalResult& r) {
    return std::count_if(r.kept.begin(), r.kept.end(),
                         [&](int i) { return static_cast<std::size_t>(i) >= plane; });
  };
  OutlierRemovalSettings s;
  s.k = 20;
  EXPECT_EQ(clump_kept(RemoveStatisticalOutliers(c, s)), 40);
  s.two_sided = true;
  EXPECT_EQ(clump_kept(RemoveStatisticalOutliers(c, s)), 0);
}

TEST(StatisticalOutlierRemoval, InputContracts) {
  EXPECT_THROW(RemoveStatisticalOutliers(WithNaN()), std::invalid_argument);
  EXPECT_THROW(RemoveStatisticalOutliers(PointCloud{}), std::invalid_argument);
  PointCloud few;
  for (int i = 0; i < 20; ++i) few.points.emplace_back(0.01f * i, 0.0f, 0.5f);
  EXPECT_THROW(RemoveStatisticalOutliers(few), std::invalid_argument);  // k = 20 needs 21
  few.points.emplace_back(0.3f, 0.0f, 0.5f);
  EXPECT_NO_THROW(RemoveStatisticalOutliers(few));
  OutlierRemovalSettings s;
  s.k = 0;
  EXPECT_THROW(RemoveStatisticalOutliers(few, s), std::invalid_argument);
  s = {};
  s.d_thres = -1.0;
  EXPECT_THROW(RemoveStatisticalOutliers(few, s), std::invalid_argument);
  s = {};
  s.num_threads = 0;
  EXPECT_THROW(RemoveStatisticalOutliers(few, s), std::invalid_argument);
  few.normals.resize(3);
  EXPECT_THROW(RemoveStatisticalOutliers(few), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// Euclidean clustering.
// ---------------------------------------------------------------------------------------
TEST(EuclideanClusters, SeparatesBlobsByTheTolerance) {
  // Two lines of points 4 mm apart (one chain each), 2 cm between the lines, and a lone
  // point; tolerance 5 mm.
  PointCloud c;
  for (int i = 0; i < 30; ++i) c.points.emplace_back(0.004f * i, 0.0f, 0.5f);   // 0..29
  for (int i = 0; i < 20; ++i) c.points.emplace_back(0.004f * i, 0.02f, 0.5f);  // 30..49
  c.points.emplace_back(0.5f, 0.5f, 0.5f);                                      // 50
  EuclideanClusterSettings s;
  s.tolerance = 0.005;
  auto clusters = EuclideanClusters(c, s);
  ASSERT_EQ(clusters.size(), 3u);
  EXPECT_EQ(clusters[0].size(), 30u);
  EXPECT_EQ(clusters[0].front(), 0);
  EXPECT_EQ(clusters[1].size(), 20u);
  EXPECT_EQ(clusters[1].front(), 30);
  EXPECT_EQ(clusters[2], std::vector<int>{50});
  s.min_size = 2;
  EXPECT_EQ(EuclideanClusters(c, s).size(), 2u);
  s.tolerance = 0.0039;  // below the spacing: every point alone
  s.min_size = 1;
  EXPECT_EQ(EuclideanClusters(c, s).size(), c.size());
  s.tolerance = 0.021;  // joins the lines
  EXPECT_EQ(EuclideanClusters(c, s).size(), 2u);
  EXPECT_TRUE(EuclideanClusters(PointCloud{}, s).empty());
}

TEST(EuclideanClusters, InputContracts) {
  EXPECT_THROW(EuclideanClusters(WithNaN()), std::invalid_argument);
  PointCloud c;
  c.points.emplace_back(0.0f, 0.0f, 0.5f);
  EuclideanClusterSettings s;
  s.tolerance = 0.0;
  EXPECT_THROW(EuclideanClusters(c, s), std::invalid_argument);
  s = {};
  s.min_size = 0;
  EXPECT_THROW(EuclideanClusters(c, s), std::invalid_argument);
  s = {};
  s.num_threads = 0;
  EXPECT_THROW(EuclideanClusters(c, s), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
