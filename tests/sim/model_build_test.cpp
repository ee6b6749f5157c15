// Model generation (Ch. 4) on the twin's own upright view sequence, against the truth.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/math/pose.hpp"
#include "core/model/model_builder.hpp"
#include "core/registration/fine_registration.hpp"
#include "sim/model_views.hpp"
#include "test_paths.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(ModelBuild, UprightSequenceOfTheDefaultTwin) {
  const Scenario s = LoadScenario(test::SourcePath("scenarios/default.yaml"));
  std::vector<std::string> skipped;
  const std::vector<CapturedView> views =
      CaptureViews(s, 0, ViewSequenceAngles("upright"), &skipped);
  ASSERT_EQ(views.size(), 19u) << (skipped.empty() ? "" : skipped[0]);
  std::vector<PointCloud> clouds;
  std::vector<Eigen::Isometry3d> T_fk, T_true;
  for (const auto& v : views) {
    clouds.push_back(v.cloud);
    T_fk.push_back(v.T_sensor_tcp_fk);
    T_true.push_back(v.T_sensor_tcp_true);
  }
  const PairwiseRegistrar gicp = [](const PointCloud& source, const PointCloud& model,
                                    const Eigen::Isometry3d& guess) {
    FineRegistrationSettings f;
    f.residual = FineResidual::kGeneralized;
    f.max_correspondence_distance = 0.008;  // build-model's default
    f.num_threads = 2;
    return RegisterFine(source, model, guess, f);
  };
  const ModelBuildResult r = BuildModel(clouds, T_fk, gicp);
  ASSERT_TRUE(r.passed);
  const ModelBuildAttempt& a = r.kept();
  // The occlusion: the max-depth peak of the turning hand (views 12-14, 90-110 deg) and
  // everything after it are rejected; at least 8 views are kept.
  const std::vector<double> depth = [&] {
    std::vector<double> d;
    for (const auto& c : clouds) d.push_back(DepthsOf(c).max_depth);
    return d;
  }();
  const int peak = static_cast<int>(std::max_element(depth.begin(), depth.end()) - depth.begin());
  for (const int k : a.used) EXPECT_LT(k, peak - 1) << "view " << k << " is at the occlusion";
  EXPECT_GE(a.used.size(), 8u);
  // Every registered motion follows the true view motion (the FK ones are up to 1 deg off).
  const std::vector<Eigen::Isometry3d> S_true = SyntheticMotions(T_true, r.best_view);
  for (const int k : a.used) {
    const PoseError e = ComputePoseError(a.metaview.H[k], S_true[k]);
    EXPECT_LT(e.e_theta, 0.6 * kDeg) << "view " << k;
  }
  // The origin agrees with the best view's FK pose (the synthetic model's origin) ...
  const PoseError vs_fk = ComputePoseError(r.origin, T_fk[r.best_view]);
  EXPECT_LT(vs_fk.e_t, 1.5e-3);
  EXPECT_LT(vs_fk.e_theta, 0.6 * kDeg);
  // ... and so carries FK's error at the build pose, not more than it.
  const PoseError vs_true = ComputePoseError(r.origin, T_true[r.best_view]);
  const PoseError fk = ComputePoseError(T_fk[r.best_view], T_true[r.best_view]);
  EXPECT_LT(vs_true.e_t, fk.e_t + 0.5e-3);
  // Registered to the hand's design geometry, the origin is free of FK's error: the issue's
  // target, 1 mm / 0.2 deg from the true TCP_0.
  std::vector<double> angles;
  for (const int k : a.used) angles.push_back(views[k].angle_deg);
  const DesignOrigin d =
      OriginFromDesign(r.model_sensor, DesignHandModel(s, 0, angles, 0.001), r.origin);
  ASSERT_TRUE(d.fit.converged);
  const PoseError design = ComputePoseError(d.origin, T_true[r.best_view]);
  EXPECT_LT(design.e_t, 1e-3) << design.e_t * 1e3 << " mm";
  EXPECT_LT(design.e_theta, 0.2 * kDeg) << design.e_theta / kDeg << " deg";
  // The model: ~thesis size, and in the TCP frame around the origin.
  EXPECT_GT(r.model_tcp.size(), 30000u);
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const auto& p : r.model_tcp.points) centroid += p / float(r.model_tcp.size());
  EXPECT_LT(centroid.norm(), 0.1f);
}

}  // namespace
}  // namespace twinbench
