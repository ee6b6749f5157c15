#include "core/calibration/frame_estimation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Isometry3d kTArtJoint = PoseFromXyzRpy({1.2, -0.4, 1.1}, {0.3, -0.2, 2.4});
const Eigen::Isometry3d kTJointTarget = PoseFromXyzRpy({0.04, 0.10, -0.02}, {0.5, 0.2, -0.7});

std::vector<double> Angles(double first, double last, int count) {
  std::vector<double> a;
  for (int k = 0; k < count; ++k) a.push_back(first + (last - first) * k / (count - 1));
  return a;
}

// Exact grid built here from the model T_art_target = T_art_joint [Q, 0] T_joint_target,
// Q = Rz(z) R_inner(inner), independently of the library's simulator.
SphereJointGrid ExactGrid(int nz, int ninner, InnerAxis inner, double z0, double z1, double i0,
                          double i1) {
  SphereJointGrid g;
  g.z_angles = Angles(z0, z1, nz);
  g.inner_angles = Angles(i0, i1, ninner);
  g.inner_axis = inner;
  const Eigen::Vector3d inner_unit =
      inner == InnerAxis::kX ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  for (double z : g.z_angles) {
    for (double a : g.inner_angles) {
      Eigen::Isometry3d Q = Eigen::Isometry3d::Identity();
      Q.linear() =
          (Eigen::AngleAxisd(z, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(a, inner_unit))
              .toRotationMatrix();
      g.T_art_target.push_back(kTArtJoint * Q * kTJointTarget);
    }
  }
  return g;
}

SphereJointGrid HandGrid(int nz = 6, int nx = 6) {
  return ExactGrid(nz, nx, InnerAxis::kX, -45 * kDeg, 135 * kDeg, -45 * kDeg, 80 * kDeg);
}

TEST(FrameFromAxes, ExactAxesGiveTheFrame) {
  const Eigen::Matrix3d R = kTArtJoint.linear();
  const Eigen::Vector3d cor(0.1, 0.2, 0.3);
  const Eigen::Isometry3d T = FrameFromAxes(cor, R.col(0), R.col(2));
  EXPECT_LT((T.linear() - R).norm(), 1e-15);
  EXPECT_EQ(T.translation(), cor);
  // y as the inner axis (pan-tilt head).
  const Eigen::Isometry3d Ty =
      FrameFromAxes(cor, R.col(1), R.col(2), kDefaultMinAxesAngle, InnerAxis::kY);
  EXPECT_LT((Ty.linear() - R).norm(), 1e-15);
}

TEST(FrameFromAxes, GramSchmidtKeepsZExactly) {
  const Eigen::Matrix3d R = kTArtJoint.linear();
  // x tilted 2 deg towards z and slightly scaled: z stays, x is the part orthogonal to z.
  const Eigen::Vector3d x_bad = 1.3 * RotateAbout(R.col(0), R.col(1), -2 * kDeg);
  const Eigen::Isometry3d T = FrameFromAxes(Eigen::Vector3d::Zero(), x_bad, R.col(2));
  EXPECT_LT((T.linear().col(2) - R.col(2)).norm(), 1e-15);
  EXPECT_LT((T.linear().col(0) - R.col(0)).norm(), 1e-15);
  EXPECT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-15);
}

TEST(FrameFromAxes, BadAxesThrow) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  EXPECT_THROW(
      FrameFromAxes(Eigen::Vector3d::Zero(), RotateAbout(z, Eigen::Vector3d::UnitY(), 0.3), z),
      std::invalid_argument);  // 17 deg apart
  EXPECT_THROW(FrameFromAxes(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), z),
               std::invalid_argument);
  EXPECT_THROW(FrameFromAxes(Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::UnitX(), z),
               std::invalid_argument);
}

TEST(MountingTransform, ExactPosesGiveTheMounting) {
  const SphereJointGrid g = HandGrid(3, 3);
  std::vector<Eigen::Matrix3d> Q;
  for (double z : g.z_angles) {
    for (double x : g.inner_angles) Q.push_back(SphereJointRotation(z, x));
  }
  const MountingResult r = EstimateMountingTransform(kTArtJoint, g.T_art_target, Q);
  const Eigen::Isometry3d truth = kTJointTarget.inverse();
  EXPECT_LT((r.T_target_joint.matrix() - truth.matrix()).norm(), 1e-12);
  EXPECT_LT(r.rms_translation, 1e-12);
  EXPECT_LT(r.rms_rotation, 1e-7);
  EXPECT_THROW(EstimateMountingTransform(kTArtJoint, g.T_art_target, {Q[0]}),
               std::invalid_argument);
  EXPECT_THROW(EstimateMountingTransform(kTArtJoint, {}, {}), std::invalid_argument);
}

TEST(JointFrame, ExactHandGridRecoversFrameAndMounting) {
  for (CorMethod method : {CorMethod::kSphereFitEigen, CorMethod::kHotSpotSvd}) {
    FrameEstimationSettings s;
    s.cor.method = method;
    const FrameEstimationResult r = EstimateJointFrame(HandGrid(), s);
    EXPECT_TRUE(r.converged);
    EXPECT_LT((r.T_art_joint.translation() - kTArtJoint.translation()).norm(), 1e-9);
    EXPECT_LT(RotationAngle(kTArtJoint.linear().transpose() * r.T_art_joint.linear()), 1e-9);
    const Eigen::Isometry3d truth = kTJointTarget.inverse();
    EXPECT_LT((r.mounting.T_target_joint.translation() - truth.translation()).norm(), 1e-9);
    EXPECT_LT(RotationAngle(truth.linear().transpose() * r.mounting.T_target_joint.linear()), 1e-9);
    EXPECT_NEAR(r.axes_angle, M_PI / 2, 1e-9);
    EXPECT_EQ(r.z_circles.size(), 6u);
    EXPECT_EQ(r.inner_circles.size(), 6u);
  }
}

TEST(JointFrame, InnerCirclesTurnWithTheOuterJoint) {
  // The model behind the back-rotation: the circle at z_i turns about AoR_x turned by z_i.
  const SphereJointGrid g = HandGrid();
  const FrameEstimationResult r = EstimateJointFrame(g);
  const Eigen::Vector3d x = kTArtJoint.linear().col(0);
  const Eigen::Vector3d z = kTArtJoint.linear().col(2);
  for (std::size_t i = 0; i < g.z_angles.size(); ++i) {
    EXPECT_LT((r.inner_circles[i].axis - RotateAbout(x, z, g.z_angles[i])).norm(), 1e-9) << i;
    EXPECT_LT((r.z_circles[i].axis - z).norm(), 1e-9) << i;
  }
}

TEST(JointFrame, PanTiltHeadWithYInner) {
  // Head: pan (z) -90..90 deg, tilt (y) -20..40 deg (Sec. 5.2.1).
  const SphereJointGrid g =
      ExactGrid(5, 5, InnerAxis::kY, -90 * kDeg, 90 * kDeg, -20 * kDeg, 40 * kDeg);
  const FrameEstimationResult r = EstimateJointFrame(g);
  EXPECT_LT((r.T_art_joint.translation() - kTArtJoint.translation()).norm(), 1e-9);
  EXPECT_LT(RotationAngle(kTArtJoint.linear().transpose() * r.T_art_joint.linear()), 1e-9);
}

TEST(JointFrame, BadGridsThrow) {
  SphereJointGrid g = HandGrid(6, 6);
  SphereJointGrid small = HandGrid(2, 6);
  EXPECT_THROW(EstimateJointFrame(small), std::invalid_argument);
  SphereJointGrid missing = g;
  missing.T_art_target.pop_back();
  EXPECT_THROW(EstimateJointFrame(missing), std::invalid_argument);
  SphereJointGrid unordered = g;
  std::swap(unordered.z_angles[1], unordered.z_angles[2]);
  EXPECT_THROW(EstimateJointFrame(unordered), std::invalid_argument);
  SphereJointGrid nan = g;
  nan.inner_angles[0] = std::nan("");
  EXPECT_THROW(EstimateJointFrame(nan), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
