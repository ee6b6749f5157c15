#include "core/registration/coarse_registration.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>

#include "core/math/draws.hpp"
#include "core/math/pose.hpp"
#include "core/perception/filters.hpp"
#include "core/registration/coarse_matching.hpp"
#include "core/registration/coarse_sac_ia.hpp"
#include "core/registration/coarse_sampling.hpp"
#include "core/registration/descriptors.hpp"
#include "core/registration/fine_registration.hpp"
#include "core/registration/kdtree.hpp"
#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

CoarseRegistrationSettings SettingsFor(Descriptor d) {
  CoarseRegistrationSettings s;
  s.descriptor = d;
  s.feature_radius = d == Descriptor::kFpfh ? 0.02 : 0.03;  // Sec. 3.1.2-3.1.3
  s.normal_radius = 0.5 * s.feature_radius;
  s.num_threads = 2;
  return s;
}

const char* Name(Descriptor d) {
  return d == Descriptor::kFpfh ? "FPFH" : d == Descriptor::kShot ? "SHOT" : "CSHOT";
}

// The hand cloud of the default scenario, voxelized at 2 mm (sensor frame).
const PointCloud& HandVoxels() {
  static const PointCloud c = VoxelGrid(test::RenderDefaultHand().hand_cloud_sensor, {0.002});
  return c;
}

// A source made from `cloud` by a known motion: a rotation of `angle` about a random axis
// through the centroid, a translation of `shift` in a random direction, and Gaussian noise
// of `sigma` per coordinate, all from `seed`. T_target_source is the motion's inverse; the
// sensor (the cloud's origin) moves with the cloud.
struct MovedCloud {
  PointCloud cloud;
  Eigen::Isometry3d T_target_source;
  Eigen::Vector3d centroid_target;
};
MovedCloud MoveCloud(const PointCloud& cloud, double angle, double shift, double sigma,
                     unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Vector3d axis = DrawVector3([&] { return double(gauss(rng)); }).normalized();
  const Eigen::Vector3d dir = DrawVector3([&] { return double(gauss(rng)); }).normalized();
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) c += p.cast<double>();
  c /= static_cast<double>(cloud.size());
  Eigen::Isometry3d T_source_target = Eigen::Isometry3d::Identity();
  T_source_target.linear() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
  T_source_target.translation() = c + shift * dir - T_source_target.linear() * c;
  MovedCloud m{Transformed(cloud, T_source_target), T_source_target.inverse(), c};
  m.cloud.normals.clear();
  for (auto& p : m.cloud.points) {
    p += DrawVector3([&] { return double(gauss(rng)); }).cast<float>() * static_cast<float>(sigma);
  }
  return m;
}

struct Errors {
  double angle_deg;
  double centroid_mm;  ///< displacement of the hand's centroid
};
Errors ErrorsOf(const Eigen::Isometry3d& T_est, const MovedCloud& m) {
  const Eigen::Isometry3d d = m.T_target_source.inverse() * T_est;
  const Eigen::Vector3d c_source = m.T_target_source.inverse() * m.centroid_target;
  return {RotationAngle(d.linear()) / kDeg,
          (T_est * c_source - m.T_target_source * c_source).norm() * 1e3};
}

class CoarseOnHand : public ::testing::TestWithParam<Descriptor> {};

// 20 seeded trials: 30 deg about a random axis, 5 cm, 0.5 mm noise, no pre-guess. Success:
// the coarse estimate lies in the fine stage's basin (< 5 deg, < 1 cm at the hand), and a
// short point-to-point ICP from it (RegisterFine, 1 cm, 30 iterations) ends within
// 0.5 deg / 1 mm.
TEST_P(CoarseOnHand, RecoversAKnownMotionIn90PercentOfTrials) {
  const Descriptor d = GetParam();
  const PointCloud& target = HandVoxels();
  CoarseRegistrationSettings s = SettingsFor(d);
  FineRegistrationSettings icp;
  icp.max_correspondence_distance = 0.01;
  icp.max_iterations = 30;
  icp.num_threads = 2;
  const FineRegistrationTarget prepared(target, icp);
  constexpr int kTrials = 20;
  int coarse_ok = 0, refined_ok = 0;
  double worst_refined_deg = 0.0, worst_refined_mm = 0.0;
  std::vector<StageTime> mean_times;
  for (int trial = 0; trial < kTrials; ++trial) {
    const MovedCloud m = MoveCloud(target, 30.0 * kDeg, 0.05, 0.0005, 100 + trial);
    s.source_viewpoint = m.T_target_source.inverse().translation();
    s.seed = 1 + trial;
    const RegistrationResult r = RegisterCoarse(m.cloud, target, std::nullopt, s);
    const Errors e = ErrorsOf(r.T_target_source, m);
    const RegistrationResult f = RegisterFine(m.cloud, prepared, r.T_target_source, icp);
    const Errors ef = ErrorsOf(f.T_target_source, m);
    const bool ok = r.converged && e.angle_deg < 5.0 && e.centroid_mm < 10.0;
    const bool refined = ef.angle_deg < 0.5 && ef.centroid_mm < 1.0;
    coarse_ok += ok;
    refined_ok += ok && refined;
    worst_refined_deg = std::max(worst_refined_deg, ef.angle_deg);
    worst_refined_mm = std::max(worst_refined_mm, ef.centroid_mm);
    if (mean_times.empty()) mean_times.assign(r.times.size(), {"", 0.0});
    for (std::size_t i = 0; i < r.times.size() && i < mean_times.size(); ++i) {
      mean_times[i].stage = r.times[i].stage;
      mean_times[i].ms += r.times[i].ms / kTrials;
    }
    if (!ok || !refined) {
      std::printf("%s trial %d: coarse %.2f deg %.2f mm, refined %.3f deg %.3f mm (%s)\n", Name(d),
                  trial, e.angle_deg, e.centroid_mm, ef.angle_deg, ef.centroid_mm,
                  r.message.c_str());
    }
  }
  std::printf(
      "%s: %d / %d coarse within 5 deg / 1 cm, %d / %d refined within 0.5 deg / 1 mm "
      "(worst refined %.3f deg %.3f mm); mean ms:",
      Name(d), coarse_ok, kTrials, refined_ok, kTrials, worst_refined_deg, worst_refined_mm);
  for (const auto& t : mean_times) std::printf(" %s %.0f", t.stage.c_str(), t.ms);
  std::printf("\n");
  EXPECT_GE(coarse_ok, 18);
  EXPECT_GE(refined_ok, 18);
}

INSTANTIATE_TEST_SUITE_P(Descriptors, CoarseOnHand,
                         ::testing::Values(Descriptor::kFpfh, Descriptor::kShot,
                                           Descriptor::kCshot),
                         [](const ::testing::TestParamInfo<Descriptor>& p) {
                           return std::string(Name(p.param));
                         });

}  // namespace
}  // namespace twinbench

namespace twinbench {
namespace {

// The hand seen at `angle_deg` (TCP frame) and where its sensor was, in the TCP frame.
Eigen::Vector3d SensorInTcp(double angle_deg) {
  const Eigen::Isometry3d T_tcp_sensor0 = test::RenderDefaultHand().T_sensor_tcp.inverse();
  return Eigen::AngleAxisd(-angle_deg * kDeg, Eigen::Vector3d::UnitZ()) *
         T_tcp_sensor0.translation();
}
PointCloud ViewWithNormals(double angle_deg, double leaf) {
  PointCloud c = VoxelGrid(test::HandViewInTcpFrame(angle_deg), {leaf});
  c.normals = EstimateNormals(c, 0.01, SensorInTcp(angle_deg).cast<float>(), 2);
  return c;
}


// CPU time of this process (all threads), ms.
double CpuMs() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
         (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

// The benchmark's problem size: a ~20k-point source against a ~65k-point target (a partial
// model of two views, with its own normals). Prints wall and CPU time per stage.
TEST(CoarseLarge, TwentyThousandAgainstSixtyFiveThousandPointsLandInTheFineBasin) {
  PointCloud target = ViewWithNormals(0.0, 0.00085);
  Append(target, ViewWithNormals(40.0, 0.00085));
  const PointCloud view = VoxelGrid(test::HandViewInTcpFrame(20.0), {0.0011});
  const MovedCloud m = MoveCloud(view, 30.0 * kDeg, 0.05, 0.0005, 7);
  std::printf("source %zu points, target %zu points\n", m.cloud.size(), target.size());
  EXPECT_GT(m.cloud.size(), 18000u);
  EXPECT_GT(target.size(), 60000u);
  for (Descriptor d : {Descriptor::kFpfh, Descriptor::kShot, Descriptor::kCshot}) {
    CoarseRegistrationSettings s = SettingsFor(d);
    s.source_viewpoint = m.T_target_source.inverse() * SensorInTcp(20.0);
    const double cpu0 = CpuMs();
    const RegistrationResult r = RegisterCoarse(m.cloud, target, std::nullopt, s);
    const double cpu_ms = CpuMs() - cpu0;
    const Errors e = ErrorsOf(r.T_target_source, m);
    std::printf("%s: wall %.0f ms, CPU %.0f ms (", Name(d), r.total_ms(), cpu_ms);
    for (const auto& t : r.times) std::printf(" %s %.0f", t.stage.c_str(), t.ms);
    std::printf(" ), error %.2f deg %.2f mm\n", e.angle_deg, e.centroid_mm);
    EXPECT_TRUE(r.converged) << r.message;
    // Times are the benchmark's business (twinbench bench registration); here the large
    // problem must land in the fine stage's basin.
    EXPECT_LT(e.angle_deg, 10.0) << Name(d);
    EXPECT_LT(e.centroid_mm, 20.0) << Name(d);
  }
}

// Determinism: a seed fixes the result; the thread count does not change it.
TEST(CoarseDeterminism, SameSeedSameResultForOneAndTwoThreads) {
  const PointCloud& target = HandVoxels();
  const MovedCloud m = MoveCloud(target, 30.0 * kDeg, 0.05, 0.0005, 3);
  for (Descriptor d : {Descriptor::kFpfh, Descriptor::kShot, Descriptor::kCshot}) {
    CoarseRegistrationSettings s = SettingsFor(d);
    s.source_viewpoint = m.T_target_source.inverse().translation();
    s.max_iterations = 200;
    s.num_threads = 1;
    const RegistrationResult a = RegisterCoarse(m.cloud, target, std::nullopt, s);
    s.num_threads = 2;
    const RegistrationResult b = RegisterCoarse(m.cloud, target, std::nullopt, s);
    const RegistrationResult c = RegisterCoarse(m.cloud, target, std::nullopt, s);
    s.seed = 2;
    const RegistrationResult other = RegisterCoarse(m.cloud, target, std::nullopt, s);
    EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix()) << Name(d);
    EXPECT_TRUE(b.T_target_source.matrix() == c.T_target_source.matrix()) << Name(d);
    EXPECT_EQ(a.fitness, b.fitness) << Name(d);
    EXPECT_EQ(a.num_inliers, b.num_inliers) << Name(d);
    // Another seed draws other hypotheses (the seed is used at all).
    EXPECT_FALSE(other.T_target_source.matrix() == b.T_target_source.matrix()) << Name(d);
  }
}

// The pre-guess moves the source first and the result is composed with it: a guess 60 deg
// and 10 cm off still ends at the true motion (descriptors do not care where the source
// sits), and the true motion as guess is kept or improved.
TEST(CoarsePreGuess, IsComposedWithTheEstimate) {
  const PointCloud& target = HandVoxels();
  const MovedCloud m = MoveCloud(target, 30.0 * kDeg, 0.05, 0.0005, 5);
  CoarseRegistrationSettings s = SettingsFor(Descriptor::kFpfh);
  s.source_viewpoint = m.T_target_source.inverse().translation();
  Eigen::Isometry3d off = Eigen::Isometry3d::Identity();
  off.linear() = Eigen::AngleAxisd(60.0 * kDeg, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  off.translation() = Eigen::Vector3d(0.1, 0.0, -0.05);
  const RegistrationResult far = RegisterCoarse(m.cloud, target, off * m.T_target_source, s);
  const Errors e_far = ErrorsOf(far.T_target_source, m);
  EXPECT_TRUE(far.converged) << far.message;
  EXPECT_LT(e_far.angle_deg, 5.0);
  EXPECT_LT(e_far.centroid_mm, 10.0);
  const RegistrationResult exact = RegisterCoarse(m.cloud, target, m.T_target_source, s);
  const Errors e_exact = ErrorsOf(exact.T_target_source, m);
  EXPECT_LT(e_exact.angle_deg, 2.0);
  EXPECT_LT(e_exact.centroid_mm, 3.0);
  // The stages are timed.
  std::vector<std::string> stages;
  for (const auto& t : exact.times) stages.push_back(t.stage);
  for (const char* want : {"normals", "descriptors", "matching", "sac-ia"}) {
    EXPECT_NE(std::find(stages.begin(), stages.end(), want), stages.end()) << want;
  }
}

TEST(CoarseContracts, BadInputThrowsOrReportsNeverSilentlySucceeds) {
  const PointCloud& hand = HandVoxels();
  const CoarseRegistrationSettings s = SettingsFor(Descriptor::kFpfh);
  const auto reg = [&](const PointCloud& a, const PointCloud& b,
                       const CoarseRegistrationSettings& st) {
    return RegisterCoarse(a, b, std::nullopt, st);
  };
  EXPECT_THROW(reg(PointCloud{}, hand, s), std::invalid_argument);
  EXPECT_THROW(reg(hand, PointCloud{}, s), std::invalid_argument);
  PointCloud nan = hand;
  nan.points[10].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(reg(nan, hand, s), std::invalid_argument);
  EXPECT_THROW(reg(hand, nan, s), std::invalid_argument);
  PointCloud two;
  two.points = {hand.points[0], hand.points[1]};
  EXPECT_THROW(reg(two, hand, s), std::invalid_argument);
  PointCloud bad_normals = hand;
  bad_normals.normals.assign(3, Eigen::Vector3f::UnitZ());
  EXPECT_THROW(reg(bad_normals, hand, s), std::invalid_argument);
  PointCloud grey = hand;
  grey.colors.clear();
  EXPECT_THROW(reg(grey, hand, SettingsFor(Descriptor::kCshot)), std::invalid_argument);
  EXPECT_NO_THROW(reg(grey, hand, SettingsFor(Descriptor::kShot)));
  const Eigen::Isometry3d nan_guess(Eigen::Matrix4d::Constant(std::nan("")));
  EXPECT_THROW(RegisterCoarse(hand, hand, nan_guess, s), std::invalid_argument);
  for (auto change : std::vector<void (*)(CoarseRegistrationSettings&)>{
           [](CoarseRegistrationSettings& x) { x.sac_samples = 2; },
           [](CoarseRegistrationSettings& x) { x.feature_radius = 0.0; },
           [](CoarseRegistrationSettings& x) { x.normal_radius = -0.01; },
           [](CoarseRegistrationSettings& x) { x.correspondence_randomness = 0; },
           [](CoarseRegistrationSettings& x) { x.max_iterations = 0; },
           [](CoarseRegistrationSettings& x) { x.num_threads = 0; },
           [](CoarseRegistrationSettings& x) { x.voxel_leaf = std::nan(""); },
           [](CoarseRegistrationSettings& x) { x.max_correspondence_distance = 0.0; }}) {
    CoarseRegistrationSettings bad = s;
    change(bad);
    EXPECT_THROW(reg(hand, hand, bad), std::invalid_argument);
  }
  // Too sparse to describe (points 5 cm apart, radius 2 cm): reported, not thrown.
  PointCloud sparse;
  for (int i = 0; i < 20; ++i) sparse.points.emplace_back(0.05f * i, 0.03f * (i % 3), 0.5f);
  const RegistrationResult r = reg(sparse, sparse, s);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("too few described points"), std::string::npos) << r.message;
  // Missing normals are computed; given normals are used: both register.
  PointCloud with_normals = hand;
  with_normals.normals = EstimateNormals(hand, 0.01, Eigen::Vector3f::Zero(), 2);
  const MovedCloud m = MoveCloud(hand, 20.0 * kDeg, 0.03, 0.0, 11);
  CoarseRegistrationSettings sv = s;
  sv.source_viewpoint = m.T_target_source.inverse().translation();
  const RegistrationResult given = RegisterCoarse(m.cloud, with_normals, std::nullopt, sv);
  const Errors e = ErrorsOf(given.T_target_source, m);
  EXPECT_TRUE(given.converged) << given.message;
  EXPECT_LT(e.angle_deg, 5.0);
  EXPECT_LT(e.centroid_mm, 10.0);
}

// The private steps against independent oracles.
TEST(CoarseSteps, DescriptorNeighboursMatchASortedBruteForce) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Eigen::MatrixXf q(40, 37), r(40, 301);
  for (Eigen::Index i = 0; i < q.size(); ++i) q.data()[i] = u(rng);
  for (Eigen::Index i = 0; i < r.size(); ++i) r.data()[i] = u(rng);
  for (int threads : {1, 2}) {
    const std::vector<int> knn = KNearestDescriptors(q, r, 10, threads);
    ASSERT_EQ(knn.size(), 37u * 10u);
    for (Eigen::Index a = 0; a < q.cols(); ++a) {
      std::vector<std::pair<double, int>> all;
      for (Eigen::Index b = 0; b < r.cols(); ++b) {
        all.push_back({(q.col(a) - r.col(b)).cast<double>().squaredNorm(), static_cast<int>(b)});
      }
      std::sort(all.begin(), all.end());
      for (int k = 0; k < 10; ++k) EXPECT_EQ(knn[a * 10 + k], all[k].second);
    }
  }
  EXPECT_EQ(KNearestDescriptors(q, r.leftCols(4), 10, 1).size(), 37u * 4u);  // k > size
}

TEST(CoarseSteps, UniformSampleKeepsThePointNearestEachCellCentre) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  std::vector<Eigen::Vector3f> p(3000);
  for (auto& x : p) x = DrawVector3([&] { return double(u(rng)); }).cast<float>();
  const double h = 0.01;
  const std::vector<int> keep = UniformSampleIndices(p, h);
  std::map<std::array<long, 3>, int> best;
  for (int i = 0; i < static_cast<int>(p.size()); ++i) {
    const std::array<long, 3> c{std::lround(std::floor(p[i].x() / h)),
                                std::lround(std::floor(p[i].y() / h)),
                                std::lround(std::floor(p[i].z() / h))};
    const Eigen::Vector3f centre((c[0] + 0.5) * h, (c[1] + 0.5) * h, (c[2] + 0.5) * h);
    auto it = best.find(c);
    if (it == best.end() ||
        (p[i] - centre).squaredNorm() < (p[it->second] - centre).squaredNorm()) {
      best[c] = i;
    }
  }
  ASSERT_EQ(keep.size(), best.size());
  std::vector<int> expected;
  for (const auto& [c, i] : best) expected.push_back(i);
  std::vector<int> sorted = keep;
  std::sort(sorted.begin(), sorted.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(sorted, expected);
  EXPECT_EQ(UniformSampleIndices(p, 0.0).size(), p.size());
}

TEST(CoarseSteps, SacIaWithExactCorrespondencesRecoversTheMotion) {
  const PointCloud& hand = HandVoxels();
  const MovedCloud m = MoveCloud(hand, 40.0 * kDeg, 0.08, 0.0, 6);
  // Source keypoints = the moved cloud; the one candidate of each is its true partner.
  std::vector<int> candidates(m.cloud.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) candidates[i] = static_cast<int>(i);
  const KdTree tree(hand.points);
  SacIaSettings s;
  s.max_iterations = 20;
  const SacIaResult r = SampleConsensusInitialAlignment(m.cloud.points, candidates, 1, hand.points,
                                                        m.cloud.points, tree, s);
  ASSERT_TRUE(r.found);
  const Errors e = ErrorsOf(r.T_target_source, m);
  EXPECT_LT(e.angle_deg, 1e-3);
  EXPECT_LT(e.centroid_mm, 1e-3);
  EXPECT_EQ(r.num_inliers, m.cloud.size());
  EXPECT_LT(r.error, 1e-6 * m.cloud.size());
}

// SIFT keypoints + ICP on the keypoints (Sec. 3.1.1) from an H_fk-like pre-guess (3 deg,
// 1 cm off): local, so the pre-guess is what it needs. The twin's hand texture is low in
// contrast: Table 3.1's min contrast 5 (0-255 grey levels) leaves ~16 keypoints, 1 leaves
// ~200.
SiftSettings SiftForTwin() {
  SiftSettings s;
  s.min_contrast = 1.0;
  s.num_threads = 2;
  return s;
}

TEST(Sift, ImprovesAnFkLikePreGuess) {
  const PointCloud& hand = test::RenderDefaultHand().hand_cloud_sensor;
  int better = 0, within = 0;
  constexpr int kTrials = 5;
  for (int trial = 0; trial < kTrials; ++trial) {
    const MovedCloud m = MoveCloud(hand, 10.0 * kDeg, 0.02, 0.0, 200 + trial);
    std::mt19937 rng(300 + trial);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::Isometry3d error = Eigen::Isometry3d::Identity();
    error.linear() =
        Eigen::AngleAxisd(3.0 * kDeg, DrawVector3([&] { return double(g(rng)); }).normalized())
            .matrix();
    error.translation() = 0.01 * DrawVector3([&] { return double(g(rng)); }).normalized();
    const Eigen::Isometry3d guess = error * m.T_target_source;
    const RegistrationResult r = RegisterSift(m.cloud, hand, guess, SiftForTwin());
    const Errors e0 = ErrorsOf(guess, m), e = ErrorsOf(r.T_target_source, m);
    std::printf("SIFT trial %d: guess %.2f deg %.2f mm -> %.2f deg %.2f mm (%s), %.0f ms:", trial,
                e0.angle_deg, e0.centroid_mm, e.angle_deg, e.centroid_mm,
                r.converged ? "converged" : r.message.c_str(), r.total_ms());
    for (const auto& t : r.times) std::printf(" %s %.0f", t.stage.c_str(), t.ms);
    std::printf("\n");
    better += e.angle_deg < e0.angle_deg && e.centroid_mm < e0.centroid_mm;
    within += e.angle_deg < 1.0 && e.centroid_mm < 2.0;
  }
  EXPECT_EQ(better, kTrials);
  EXPECT_GE(within, kTrials - 1);
}

TEST(Sift, DeterministicAndInputContracts) {
  const PointCloud& hand = test::RenderDefaultHand().hand_cloud_sensor;
  const MovedCloud m = MoveCloud(hand, 5.0 * kDeg, 0.01, 0.0, 9);
  SiftSettings s = SiftForTwin();
  const RegistrationResult a = RegisterSift(m.cloud, hand, std::nullopt, s);
  s.num_threads = 1;
  const RegistrationResult b = RegisterSift(m.cloud, hand, std::nullopt, s);
  EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix());
  EXPECT_EQ(a.fitness, b.fitness);

  EXPECT_THROW(RegisterSift(PointCloud{}, hand, std::nullopt, s), std::invalid_argument);
  EXPECT_THROW(RegisterSift(hand, PointCloud{}, std::nullopt, s), std::invalid_argument);
  PointCloud grey = hand;
  grey.colors.clear();
  EXPECT_THROW(RegisterSift(grey, hand, std::nullopt, s), std::invalid_argument);
  PointCloud nan = hand;
  nan.points[5].z() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(RegisterSift(nan, hand, std::nullopt, s), std::invalid_argument);
  for (auto change : std::vector<void (*)(SiftSettings&)>{
           [](SiftSettings& x) { x.min_scale = 0.0; }, [](SiftSettings& x) { x.octaves = 0; },
           [](SiftSettings& x) { x.scales_per_octave = 0; },
           [](SiftSettings& x) { x.min_contrast = -1.0; },
           [](SiftSettings& x) { x.max_correspondence_distance = 0.0; },
           [](SiftSettings& x) { x.max_iterations = 0; },
           [](SiftSettings& x) { x.num_threads = 0; }}) {
    SiftSettings bad = s;
    change(bad);
    EXPECT_THROW(RegisterSift(hand, hand, std::nullopt, bad), std::invalid_argument);
  }
  // A texture-less cloud has no intensity extrema: reported, not a silent identity.
  PointCloud flat = hand;
  for (auto& c : flat.colors) c = Rgb(128, 128, 128);
  const RegistrationResult r = RegisterSift(flat, flat, std::nullopt, s);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("too few SIFT keypoints"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace twinbench
