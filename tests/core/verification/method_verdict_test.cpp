// Judging a method over a campaign on hand-made poses with known answers.
#include "core/verification/method_verdict.hpp"

#include <gtest/gtest.h>

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

PoseError Tuple(double e_t, double e_theta) {
  PoseError e;
  e.e_t = e_t;
  e.e_theta = e_theta;
  return e;
}

// Ten poses near 1e-6 m^2 fitness, 5000 points, estimated errors 0.1 mm above the truth and
// the registration 0.2 mm off; pose 7 a failed fit, pose 8 a sparse cloud.
std::vector<MethodPose> Poses() {
  std::vector<MethodPose> out;
  for (int i = 0; i < 10; ++i) {
    MethodPose p;
    p.pose = i;
    p.registered = true;
    p.fitness = (1.0 + 0.02 * i) * 1e-6;
    p.truth = Tuple((2.0 + 0.1 * i) * 1e-3, (0.3 + 0.01 * i) * kDeg);
    p.estimated = Tuple(p.truth.e_t + 0.1e-3, p.truth.e_theta);
    p.registration_error = Tuple(0.2e-3, 0.05 * kDeg);
    p.hand_points = 5000;
    out.push_back(p);
  }
  out[7].fitness = 1e-4;  // 100 times worse: rejected, and was wrong
  out[7].registration_error = Tuple(3e-3, 1 * kDeg);
  out[8].hand_points = 100;  // sparse: rejected although right
  return out;
}

ErrorBounds Truth(const std::vector<MethodPose>& poses) {
  std::vector<PoseError> t;
  for (const auto& p : poses) t.push_back(p.truth);
  return BoundsOf(t);
}

TEST(MethodVerdict, RejectsPoorFitsAndSparseCloudsAndSaysWhatItGotWrong) {
  const std::vector<MethodPose> poses = Poses();
  const PoseRejection r = RejectPoses(poses, {}, 0.25);
  EXPECT_EQ(r.rejected, 2);
  EXPECT_FALSE(r.kept[7]);
  EXPECT_FALSE(r.kept[8]);
  EXPECT_EQ(r.sparse_poses, std::vector<int>{8});
  VerdictTolerances tol;
  tol.estimator = BoundEstimator::kMax;
  const MethodVerdict v = JudgeMethod(poses, r, Truth(poses), {}, tol);
  EXPECT_EQ(v.rejected_poses, (std::vector<int>{7, 8}));
  EXPECT_EQ(v.rejected_but_right_poses, std::vector<int>{8});
  EXPECT_TRUE(v.kept_but_wrong_poses.empty());
  EXPECT_DOUBLE_EQ(v.success_percent, 80.0);
  EXPECT_EQ(v.bounds.count, 8);
  EXPECT_NEAR(v.median_abs_e_t_difference, 0.1e-3, 1e-12);
  EXPECT_NEAR(v.registration_error_max_t, 0.2e-3, 1e-15);
  // 80 % success is below 90 %; the bounds are within 1 mm / 0.2 deg.
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0], "success rate 80.0 % below 90 %");
  EXPECT_FALSE(v.pass);
  tol.min_success_percent = 75.0;
  EXPECT_TRUE(JudgeMethod(poses, r, Truth(poses), {}, tol).pass);
}

TEST(MethodVerdict, JudgesTheModelBoundsWhenAskedAndSaysWhenThereAreNone) {
  const std::vector<MethodPose> poses = Poses();
  const PoseRejection r = RejectPoses(poses, {}, 0.0);
  VerdictTolerances tol;
  tol.min_success_percent = 0.0;
  ModelBoundsInput model;
  model.parameters = 46;
  MethodVerdict v = JudgeMethod(poses, r, Truth(poses), model, tol);
  ASSERT_EQ(v.reasons.size(), 1u);
  EXPECT_EQ(v.reasons[0],
            "9 kept poses are too few for the model-based bounds (46 parameters; at least 16 "
            "poses)");
  ErrorBounds off = Truth(poses);
  off.max_e_t += 1.5e-3;
  off.max_e_theta += 0.25 * kDeg;
  model.bounds = off;
  v = JudgeMethod(poses, r, Truth(poses), model, tol);
  ASSERT_EQ(v.reasons.size(), 2u);
  EXPECT_NE(v.reasons[0].find("model-based translational bound"), std::string::npos);
  EXPECT_NE(v.reasons[0].find("1.500 mm off"), std::string::npos);
  EXPECT_NE(v.reasons[1].find("model-based rotational bound"), std::string::npos);
  model.bounds = Truth(poses);
  EXPECT_TRUE(JudgeMethod(poses, r, Truth(poses), model, tol).pass);
  EXPECT_THROW(JudgeMethod(poses, PoseRejection{}, Truth(poses), model, tol),
               std::invalid_argument);
}

// Without the truth: the rejection, success rate and bounds as with it; nothing of what needs
// the truth; the bounds judged against a reference (the tracker's) within the widened
// tolerance, or said not judged.
TEST(MethodVerdict, WithoutTheTruthJudgesWhatItCanAndSaysWhatNot) {
  const std::vector<MethodPose> poses = Poses();
  const PoseRejection rejection = RejectPoses(poses, {}, 0.5);
  VerdictTolerances tol;
  tol.estimator = BoundEstimator::kMax;
  tol.min_success_percent = 70.0;  // two of the ten are rejected
  const MethodVerdict with = JudgeMethod(poses, rejection, Truth(poses), {}, tol);
  const MethodVerdict none = JudgeMethodWithoutTruth(poses, rejection, std::nullopt, {}, tol);
  EXPECT_FALSE(none.truth);
  EXPECT_EQ(none.rejected_poses, with.rejected_poses);
  EXPECT_EQ(none.success_percent, with.success_percent);
  EXPECT_EQ(none.bounds.max_e_t, with.bounds.max_e_t);
  EXPECT_TRUE(none.kept_but_wrong_poses.empty());
  EXPECT_TRUE(none.rejected_but_right_poses.empty());
  EXPECT_EQ(none.registration_error_max_t, 0.0);
  ASSERT_EQ(none.not_judged.size(), 2u);
  EXPECT_NE(none.not_judged[1].find("the bounds: no truth"), std::string::npos);
  // A reference 1.5 mm below: outside the 1 mm tolerance, inside it widened by 1 mm.
  BoundsReference ref;
  ref.bounds = with.bounds;
  ref.bounds.max_e_t -= 1.5e-3;
  ref.name = "tracker's";
  const MethodVerdict strict = JudgeMethodWithoutTruth(poses, rejection, ref, {}, tol);
  ASSERT_EQ(strict.reasons.size(), 1u) << strict.reasons.front();
  EXPECT_NE(strict.reasons[0].find("off the tracker's"), std::string::npos) << strict.reasons[0];
  ref.extra_t = 1e-3;
  EXPECT_TRUE(JudgeMethodWithoutTruth(poses, rejection, ref, {}, tol).pass);
  // Measured on some poses only, the reference judges the method's bounds on those.
  ref.extra_t = 0.0;
  ref.judged = ref.bounds;
  ref.judged_name = "Eq. 7.1 on the poses it saw";
  const MethodVerdict some = JudgeMethodWithoutTruth(poses, rejection, ref, {}, tol);
  EXPECT_TRUE(some.pass);
  ASSERT_EQ(some.not_judged.size(), 2u);
  EXPECT_NE(some.not_judged[1].find("judged instead: Eq. 7.1 on the poses it saw against the "
                                    "tracker's"),
            std::string::npos)
      << some.not_judged[1];
}

}  // namespace
}  // namespace twinbench
