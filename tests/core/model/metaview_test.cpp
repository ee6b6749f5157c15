// Metaview registration (Alg. 4), the closing test's origin (Eq. 4.12-4.17), synthetic
// motions (Eq. 4.23) and visibility consistency (Eq. 4.24-4.25), on clouds with known
// motions.
#include "core/model/metaview.hpp"

#include <gtest/gtest.h>

#include "core/math/pose.hpp"
#include "core/model/visibility.hpp"
#include "core/registration/fine_registration.hpp"
#include "support/rendered_hand.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The hand turned about the TCP z axis: view k is the TCP-frame hand (seen from the default
// camera at angle a_k) placed at T_sensor_tcp_k = T0 * Rz(a_k)^-1... i.e. the rendered
// views of a hand turning in front of a fixed camera.
struct Sequence {
  std::vector<PointCloud> views;
  std::vector<Eigen::Isometry3d> T_sensor_tcp;
};
Sequence TurningHand(const std::vector<double>& angles_deg) {
  const Eigen::Isometry3d T0 = test::RenderDefaultHand(0, false).T_sensor_tcp;
  Sequence s;
  for (const double a : angles_deg) {
    const Eigen::Isometry3d Tk =
        T0 * PoseFromXyzRpy(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, a * kDeg));
    s.T_sensor_tcp.push_back(Tk);
    s.views.push_back(Transformed(test::HandViewInTcpFrame(a), Tk));
  }
  return s;
}

PairwiseRegistrar Gicp() {
  return [](const PointCloud& source, const PointCloud& model, const Eigen::Isometry3d& guess) {
    FineRegistrationSettings f;
    f.residual = FineResidual::kGeneralized;
    f.max_correspondence_distance = 0.005;
    f.num_threads = 2;
    return RegisterFine(source, model, guess, f);
  };
}

TEST(SyntheticMotions, MapEachViewOntoTheReference) {
  const Sequence s = TurningHand({-10, 0, 10});
  const auto S = SyntheticMotions(s.T_sensor_tcp, 1);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(ComputePoseError(S[k] * s.T_sensor_tcp[k], s.T_sensor_tcp[1]).e_t, 1e-12);
  }
  EXPECT_NEAR(RotationAngle(S[0].linear()), 10 * kDeg, 1e-9);
}

TEST(ClosingTest, ExactMotionsGiveTheExactOrigin) {
  const Sequence s = TurningHand({-20, -10, 0, 10});
  const auto S = SyntheticMotions(s.T_sensor_tcp, 2);
  const auto E = OriginEstimates(S, s.T_sensor_tcp, {0, 1, 2, 3});
  const Eigen::Isometry3d origin = AveragePoses(E);
  EXPECT_LT(ComputePoseError(origin, s.T_sensor_tcp[2]).e_t, 1e-12);
  EXPECT_LT(ComputePoseError(origin, s.T_sensor_tcp[2]).e_theta, 1e-9);
}

TEST(AveragePoses, SymmetricRotationsAverageToTheMiddle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  std::vector<Eigen::Isometry3d> poses;
  for (const double a : {-0.2, 0.0, 0.2}) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.5 + a, axis).toRotationMatrix();
    T.translation() = Eigen::Vector3d(a, 1.0, -a);
    poses.push_back(T);
  }
  const Eigen::Isometry3d m = AveragePoses(poses);
  EXPECT_LT((m.linear() - Eigen::AngleAxisd(0.5, axis).toRotationMatrix()).norm(), 1e-12);
  EXPECT_LT((m.translation() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_THROW(AveragePoses({}), std::invalid_argument);
}

TEST(MetaviewRegistration, RecoversTheViewsMotionsFromAPerturbedFkGuess) {
  const Sequence s = TurningHand({-20, -10, 0, 10, 20});
  const auto S_true = SyntheticMotions(s.T_sensor_tcp, 2);
  // What FK believes: each motion 0.5 deg and 1 mm off.
  std::vector<Eigen::Isometry3d> S_fk = S_true;
  for (std::size_t k = 0; k < S_fk.size(); ++k) {
    if (k == 2) continue;
    S_fk[k] =
        S_fk[k] * PoseFromXyzRpy(Eigen::Vector3d(0.001, 0, 0), Eigen::Vector3d(0.5 * kDeg, 0, 0));
  }
  const MetaviewResult r = MetaviewRegistration(s.views, {2, 3, 1, 4, 0}, Gicp(), S_fk);
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(r.registered[k]) << k;
    const PoseError e = ComputePoseError(r.H[k], S_true[k]);
    EXPECT_LT(e.e_theta, 0.05 * kDeg) << "view " << k;
    EXPECT_LT(e.e_t, 0.2e-3) << "view " << k;
  }
  EXPECT_EQ(r.steps.size(), 4u);
  EXPECT_THROW(MetaviewRegistration(s.views, {2, 2}, Gicp()), std::invalid_argument);
  EXPECT_THROW(MetaviewRegistration(s.views, {}, Gicp()), std::invalid_argument);
  EXPECT_THROW(MetaviewRegistration(s.views, {9}, Gicp()), std::invalid_argument);
}

TEST(Visibility, AModelIsConsistentWithItselfAndAShiftedViewIsNot) {
  const Sequence s = TurningHand({-10, 0, 10});
  const auto S = SyntheticMotions(s.T_sensor_tcp, 1);
  const PointCloud reference = MergeViews(s.views, S, {0, 1, 2}, 0.001);
  const VisibilityConsistency same = CompareVisibility(reference, reference);
  EXPECT_EQ(same.out_of_bounds, 0u);
  EXPECT_DOUBLE_EQ(same.zbuffer_mse, 0.0);
  EXPECT_DOUBLE_EQ(same.inconsistent_percent, 0.0);
  EXPECT_GT(same.registered_pixels, 1000u);
  // One view shifted 5 mm sideways (x) in the sensor frame.
  std::vector<Eigen::Isometry3d> shifted = S;
  shifted[2].translation() += Eigen::Vector3d(0.005, 0, 0);
  const PointCloud registered = MergeViews(s.views, shifted, {0, 1, 2}, 0.001);
  const VisibilityConsistency v = CompareVisibility(registered, reference);
  EXPECT_GT(v.out_of_bounds_percent, 1.0);
  EXPECT_GT(v.zbuffer_mse, 1e-7);  // > (0.3 mm)^2
  EXPECT_GT(v.rms_3d, 0.3e-3);
  EXPECT_THROW(CompareVisibility(PointCloud{}, reference), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
