// The calibration ladder on a tree with known errors (tree_model, tree_identification,
// tree_simulation): exact recovery without noise, the ladder's residuals, the calibrated
// tree's FK, confounds, priors, folds, mimic joints, bad selections.
#include "core/identification/tree_identification.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/identification/tree_simulation.hpp"
#include "core/kinematics/dh.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TreeJoint Revolute(const std::string& name, const std::string& parent, const std::string& child,
                   const DhRow& row, double lo, double hi) {
  TreeJoint j;
  j.name = name;
  j.type = JointType::kRevolute;
  j.parent = parent;
  j.child = child;
  j.origin = DhFixedPart(row);
  j.lower = lo;
  j.upper = hi;
  return j;
}

TreeLink Link(const std::string& name, double mass, const Eigen::Vector3d& com) {
  TreeLink l;
  l.name = name;
  l.inertial.mass = mass;
  l.inertial.com = com;
  return l;
}

// A 5-DOF arm in modified DH (a Panda's first five rows) on a fixed mount, a flange, and a
// mimic joint (the last one follows joint 2 with multiplier -0.5).
KinematicTree Arm() {
  std::vector<TreeLink> links = {
      Link("base", 0, {0, 0, 0}),           Link("mount", 0, {0, 0, 0}),
      Link("l1", 4.0, {0, 0, -0.05}),       Link("l2", 0.7, {0, -0.03, 0}),
      Link("l3", 3.2, {0.03, 0.04, -0.07}), Link("l4", 3.6, {-0.05, 0.1, 0.03}),
      Link("l5", 1.2, {0, 0.04, -0.04}),    Link("l6", 0.8, {0.01, 0, 0.06}),
      Link("flange", 0, {0, 0, 0})};
  std::vector<TreeJoint> joints;
  TreeJoint mount;
  mount.name = "mount_fixed";
  mount.parent = "base";
  mount.child = "mount";
  mount.origin.translation() = Eigen::Vector3d(0.1, -0.05, 0.2);
  joints.push_back(mount);
  joints.push_back(Revolute("j1", "mount", "l1", {0.333, 0, 0, 0}, -2.8, 2.8));
  joints.push_back(Revolute("j2", "l1", "l2", {0, 0, 0, -M_PI / 2}, -1.7, 1.7));
  joints.push_back(Revolute("j3", "l2", "l3", {0.316, 0, 0, M_PI / 2}, -2.8, 2.8));
  joints.push_back(Revolute("j4", "l3", "l4", {0, 0, 0.0825, M_PI / 2}, -3.0, -0.1));
  joints.push_back(Revolute("j5", "l4", "l5", {0.384, 0, -0.0825, -M_PI / 2}, -2.8, 2.8));
  TreeJoint m = Revolute("j6", "l5", "l6", {0, 0, 0, M_PI / 2}, -3.0, 3.0);
  m.mimic = Mimic{"j2", -0.5, 0.1};
  joints.push_back(m);
  TreeJoint flange;
  flange.name = "flange_fixed";
  flange.parent = "l6";
  flange.child = "flange";
  flange.origin.translation() = Eigen::Vector3d(0.088, 0, 0.107);
  joints.push_back(flange);
  return KinematicTree(links, joints);
}

Eigen::Isometry3d Pose(double x, double y, double z, double rx, double ry, double rz) {
  Eigen::Matrix<double, 6, 1> v;
  v << x, y, z, rx, ry, rz;
  return Correction(v);
}

// The measured frames: a 6-D target on the flange, markers on the flange and on link 4.
std::vector<MeasuredFrame> Frames(const KinematicTree& tree) {
  return {{"target", tree.LinkIndex("flange"), true, Pose(0.02, 0.01, 0.05, 0.1, -0.2, 0.3)},
          {"m_flange", tree.LinkIndex("flange"), false, Pose(-0.03, 0.04, 0.02, 0, 0, 0)},
          {"m_elbow", tree.LinkIndex("l4"), false, Pose(0.05, 0.02, 0.03, 0, 0, 0)}};
}

struct Truth {
  TreeProblem problem;  ///< the true base and frames
  std::vector<TreeParameter> parameters;
  Eigen::VectorXd x;  ///< the true joint-group corrections
};

const std::vector<GroupSelection> kJointGroups = {
    {TreeGroup::kJointOffsets, {}}, {TreeGroup::kDh, {}}, {TreeGroup::kCompliance, {}}};

Truth MakeTruth(const KinematicTree& tree) {
  Truth t;
  t.problem.tree = &tree;
  t.problem.frames = Frames(tree);
  t.problem.base = Pose(1.2, -0.4, 0.3, 0.05, -0.1, 2.0);
  t.parameters = TreeParameters(t.problem, kJointGroups, {});
  t.x = Eigen::VectorXd::Zero(static_cast<int>(t.parameters.size()));
  for (std::size_t k = 0; k < t.parameters.size(); ++k) {
    const TreeParameter& p = t.parameters[k];
    const double u = std::sin(3.7 * static_cast<double>(k) + 1.0);  // spread in [-1, 1]
    if (p.group == TreeGroup::kJointOffsets) t.x[k] = 0.2 * kDeg * u;
    if (p.group == TreeGroup::kDh) t.x[k] = p.unit == "m" ? 1.5e-3 * u : 0.1 * kDeg * u;
    if (p.group == TreeGroup::kCompliance) t.x[k] = (1.0 + 0.3 * u) * 1e-4;  // K ~ 10^4 Nm/rad
    // What no tracker can tell from the base or the frames, the truth leaves out: joint 1's
    // origin and offset (the base absorbs them), the last joint's offset and d (the frames
    // on its link do).
    if (p.name.find(".j1") != std::string::npos || p.name == "offset.j6" || p.name == "dh.d.j6") {
      t.x[k] = 0.0;
    }
  }
  return t;
}

// The problem the identification starts from: nominal frames off by millimetres, the base
// estimated from the data.
TreeProblem Start(const Truth& t, std::vector<TreeSample> samples) {
  TreeProblem p = t.problem;
  p.samples = std::move(samples);
  for (MeasuredFrame& f : p.frames) {
    f.offset = f.offset * Pose(0.004, -0.003, 0.002, f.pose ? 0.02 : 0, f.pose ? -0.01 : 0, 0);
  }
  p.base = EstimateBase(p);
  return p;
}

// A log of the truth, as the identification starts from it.
TreeProblem Simulated(const Truth& t, int samples, unsigned seed, double sigma_mm, double sigma_deg,
                      double occlusion = 0.0, double effort_sigma = -1.0) {
  TreeSimulationSettings sim;
  sim.samples = samples;
  sim.seed = seed;
  sim.sigma_t = 1e-3 * sigma_mm;
  sim.sigma_rot = sigma_deg * kDeg;
  sim.occlusion = occlusion;
  sim.effort_sigma = effort_sigma;
  return Start(t, SimulateTreeSamples(t.problem, t.parameters, t.x, sim));
}

TreeIdentificationSettings Ladder(int folds) {
  TreeIdentificationSettings o;
  o.sigma_t = 0.1e-3;
  o.sigma_rot = 0.05 * kDeg;
  o.huber_sigmas = 0.0;
  o.folds = folds;
  o.threads = 2;
  o.ladder = {{"base and frames", {{TreeGroup::kBase, {}}, {TreeGroup::kFrames, {}}}},
              {"+ joint offsets", {{TreeGroup::kJointOffsets, {}}}},
              {"+ geometry", {{TreeGroup::kDh, {}}}},
              {"+ compliance", {{TreeGroup::kCompliance, {}}}}};
  return o;
}

// The true value of an estimate: the joint groups' from the truth, the base's and frames'
// from the true frames against the start.
double TrueValue(const Truth& t, const TreeProblem& start, const TreeEstimate& e) {
  const TreeParameter& p = e.parameter;
  if (p.group == TreeGroup::kBase) {
    return CorrectionOf(start.base.inverse() * t.problem.base)[p.component];
  }
  if (p.group == TreeGroup::kFrames) {
    const MeasuredFrame& s = start.frames[p.frame];
    const MeasuredFrame& f = t.problem.frames[p.frame];
    if (!f.pose) return (f.offset.translation() - s.offset.translation())[p.component];
    return CorrectionOf(s.offset.inverse() * f.offset)[p.component];
  }
  for (std::size_t k = 0; k < t.parameters.size(); ++k) {
    if (t.parameters[k].name == p.name) return t.x[k];
  }
  return 0.0;
}

TEST(TreeIdentification, RecoversEveryErrorExactlyWithoutNoise) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  const TreeProblem start = Simulated(t, 120, 7, 0, 0, 0.2);
  const TreeIdentification id = IdentifyTree(start, Ladder(0));
  ASSERT_EQ(id.rungs.size(), 4u);
  const RungResult& last = id.rungs.back();
  EXPECT_TRUE(last.converged);
  int compared = 0;
  for (const TreeEstimate& e : last.parameters) {
    if (!e.identifiable) continue;
    const double truth = TrueValue(t, start, e);
    if (e.parameter.group == TreeGroup::kCompliance) {
      EXPECT_NEAR(e.value / truth, 1.0, 1e-6) << e.parameter.name;
    } else {
      EXPECT_NEAR(e.value, truth, 1e-8) << e.parameter.name;
    }
    ++compared;
  }
  // Of 6 + 12 frames + 6 offsets + 18 dh + 5 compliance, all but joint 1's (offset, alpha,
  // a, d; no gravity load about its vertical axis) and joint 6's offset and d.
  EXPECT_EQ(compared, 6 + 12 + 4 + 14 + 4);
  EXPECT_LT(last.fit.max_t, 1e-9);
  EXPECT_LT(last.fit.max_r, 1e-9);
  // Each rung explains more than the one before.
  for (std::size_t r = 1; r < id.rungs.size(); ++r) {
    EXPECT_LT(id.rungs[r].fit.rms_t, id.rungs[r - 1].fit.rms_t) << id.rungs[r].name;
  }
}

TEST(TreeIdentification, TheLadderAndItsCrossValidationWithNoise) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  const TreeProblem start = Simulated(t, 200, 3, 0.1, 0.05);
  const TreeIdentification id = IdentifyTree(start, Ladder(5));
  const RungResult& last = id.rungs.back();
  ASSERT_TRUE(last.cross_validated);
  // The full model leaves the noise: a 3-D point's RMS distance is sqrt(3) sigma.
  EXPECT_NEAR(last.fit_frames[1].rms_t, std::sqrt(3.0) * 0.1e-3, 0.02e-3);
  // Held out, slightly more than fitted, far less than the rung without compliance.
  EXPECT_GT(last.cv.rms_t, last.fit.rms_t);
  EXPECT_LT(last.cv.rms_t, 1.1 * last.fit.rms_t);
  EXPECT_LT(last.cv.rms_t, 0.5 * id.rungs[2].cv.rms_t);
  // Every compliance within 4 standard errors; the stiffness (1 / c) within 3 % on the
  // loaded joints 2-4 (standard errors 0.6, 1.8, 2.4 %; the wrist's 5 carries too little).
  int determined = 0;
  for (const TreeEstimate& e : last.parameters) {
    if (e.parameter.group != TreeGroup::kCompliance || e.parameter.name == "compliance.j1") {
      continue;
    }
    ASSERT_TRUE(e.identifiable) << e.parameter.name;
    const double truth = TrueValue(t, start, e);
    EXPECT_LT(std::abs(e.value - truth), 4.0 * e.standard_error) << e.parameter.name;
    if (e.parameter.name != "compliance.j5") {
      EXPECT_NEAR(truth / e.value, 1.0, 0.03) << e.parameter.name;
      ++determined;
    }
  }
  EXPECT_GE(determined, 3);
}

TEST(TreeIdentification, CalibratedTreeReproducesTheFit) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  const TreeProblem start = Simulated(t, 80, 1, 0.1, 0.05);
  const TreeIdentification id = IdentifyTree(start, Ladder(0));
  const RungResult& last = id.rungs.back();
  const KinematicTree cal = CalibratedTree(start, last, {"target_frame", "m1", "m2"});
  std::vector<TreeParameter> params;
  for (const TreeEstimate& e : last.parameters) params.push_back(e.parameter);
  const TreeMeasurementModel model(start, params);
  const Eigen::VectorXd c = RungCompliance(start, last);
  double worst = 0.0;
  for (int s = 0; s < model.NumSamples(); ++s) {
    const Eigen::VectorXd q = start.samples[s].q + c.cwiseProduct(model.Load(s));
    for (int f = 0; f < 3; ++f) {
      const Eigen::Isometry3d fk = last.base * cal.LinkPose(cal.LinkIndex(f == 0   ? "target_frame"
                                                                          : f == 1 ? "m1"
                                                                                   : "m2"),
                                                            q);
      const Eigen::Isometry3d pred = model.Predict(s, f, last.x);
      worst = std::max(worst, (fk.translation() - pred.translation()).norm());
      if (f == 0) worst = std::max(worst, (fk.linear() - pred.linear()).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_THROW(CalibratedTree(start, last, {"l4", "m1", "m2"}), std::invalid_argument);
}

TEST(TreeIdentification, ConfoundsAreReportedAndPriorsHold) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  TreeProblem start = Simulated(t, 60, 1, 0, 0);
  TreeIdentificationSettings o = Ladder(0);
  // Joint 3's origin correction beside its offset: its rotation about z is the offset.
  const int j3 = tree.JointIndex("j3");
  o.ladder = {{"all",
               {{TreeGroup::kBase, {}},
                {TreeGroup::kFrames, {}},
                {TreeGroup::kJointOffsets, {}},
                {TreeGroup::kOrigins, {j3}}}}};
  const TreeIdentification id = IdentifyTree(start, o);
  bool found = false;
  for (const TreeEstimate& e : id.rungs[0].parameters) {
    if (e.parameter.name != "origin.rz.j3") continue;
    found = true;
    EXPECT_FALSE(e.identifiable);
    EXPECT_NE(std::find(e.coupled_with.begin(), e.coupled_with.end(), "offset.j3"),
              e.coupled_with.end());
  }
  EXPECT_TRUE(found);
  // A tight prior on the joint offsets holds them at the start.
  o.ladder = {
      {"all", {{TreeGroup::kBase, {}}, {TreeGroup::kFrames, {}}, {TreeGroup::kJointOffsets, {}}}}};
  o.priors = {{TreeGroup::kJointOffsets, GroupPrior{0.0, 1e-9, 0.0}}};
  const TreeIdentification held = IdentifyTree(start, o);
  for (const TreeEstimate& e : held.rungs[0].parameters) {
    if (e.parameter.group == TreeGroup::kJointOffsets) {
      EXPECT_LT(std::abs(e.value), 1e-8);
    }
  }
}

TEST(TreeIdentification, MeasuredEffortsServeTheCompliance) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  TreeProblem start = Simulated(t, 100, 1, 0, 0, 0.0, 0.0);
  start.load.source = TorqueSource::kMeasured;
  const TreeIdentification id = IdentifyTree(start, Ladder(0));
  for (const TreeEstimate& e : id.rungs.back().parameters) {
    if (e.parameter.group == TreeGroup::kCompliance && e.identifiable) {
      EXPECT_NEAR(e.value / TrueValue(t, start, e), 1.0, 1e-6) << e.parameter.name;
    }
  }
  start.samples[4].effort[1] = NAN;
  EXPECT_THROW(IdentifyTree(start, Ladder(0)), std::invalid_argument);
}

TEST(TreeIdentification, AnalyticJacobianIsTheResidualsDerivative) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  TreeProblem start = Simulated(t, 6, 1, 1.0, 0.5);
  // Every group, dh on joints 2-5 and origins on the mount, joint 1 and 6 and the flange.
  const std::vector<GroupSelection> groups = {
      {TreeGroup::kBase, {}},
      {TreeGroup::kFrames, {}},
      {TreeGroup::kJointOffsets, {}},
      {TreeGroup::kDh,
       {tree.JointIndex("j2"), tree.JointIndex("j3"), tree.JointIndex("j4"),
        tree.JointIndex("j5")}},
      {TreeGroup::kOrigins,
       {tree.JointIndex("mount_fixed"), tree.JointIndex("j1"), tree.JointIndex("j6"),
        tree.JointIndex("flange_fixed")}},
      {TreeGroup::kCompliance, {}}};
  const TreeMeasurementModel model(start, TreeParameters(start, groups, {}));
  Eigen::VectorXd x(model.NumParameters());
  for (int k = 0; k < x.size(); ++k) x[k] = 20.0 * model.Scale(k) * std::sin(1.3 * k + 0.4);
  for (int b = 0; b < static_cast<int>(model.Blocks().size()); ++b) {
    const int d = model.ChannelSize(model.Blocks()[b].channel);
    double r[6], rp[6], rm[6];
    Eigen::MatrixXd J;
    ASSERT_TRUE(model.ResidualJacobian(b, x, r, J));
    double r0[6];
    model.Residual(b, x, r0);
    for (int i = 0; i < d; ++i) EXPECT_NEAR(r[i], r0[i], 1e-15);
    for (int k = 0; k < model.NumParameters(); ++k) {
      const double h = 1e-4 * model.Scale(k);
      Eigen::VectorXd xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      model.Residual(b, xp, rp);
      model.Residual(b, xm, rm);
      for (int i = 0; i < d; ++i) {
        const double numeric = (rp[i] - rm[i]) / (2 * h);
        // Per typical change of the parameter: 1e-9 of a millimetre or milliradian.
        EXPECT_NEAR(J(i, k) * model.Scale(k), numeric * model.Scale(k), 1e-9)
            << model.parameters()[k].name << " row " << i << " block " << b;
      }
    }
  }
}

TEST(TreeIdentification, FoldsPartitionTheSamplesTheSameWayEveryTime) {
  const auto a = CrossValidationFolds(23, 5, 9);
  const auto b = CrossValidationFolds(23, 5, 9);
  EXPECT_EQ(a, b);
  std::vector<int> all;
  for (const auto& f : a) {
    EXPECT_GE(f.size(), 4u);
    all.insert(all.end(), f.begin(), f.end());
  }
  std::sort(all.begin(), all.end());
  for (int s = 0; s < 23; ++s) EXPECT_EQ(all[s], s);
  EXPECT_NE(CrossValidationFolds(23, 5, 10), a);
}

TEST(TreeIdentification, BadSelectionsNameTheJoint) {
  const KinematicTree tree = Arm();
  const Truth t = MakeTruth(tree);
  auto message = [&](const std::vector<GroupSelection>& groups) -> std::string {
    try {
      TreeParameters(t.problem, groups, {});
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(
      message({{TreeGroup::kJointOffsets, {tree.JointIndex("mount_fixed")}}}).find("mount_fixed"),
      std::string::npos);
  EXPECT_NE(message({{TreeGroup::kCompliance, {tree.JointIndex("j6")}}}).find("mimic"),
            std::string::npos);
  EXPECT_NE(message({{TreeGroup::kDh, {}}, {TreeGroup::kOrigins, {tree.JointIndex("j2")}}})
                .find("both dh and origins"),
            std::string::npos);
  EXPECT_NE(message({{TreeGroup::kBase, {}}, {TreeGroup::kBase, {}}}).find("twice"),
            std::string::npos);
  // The flange's fixed origin is no modified DH row of a moving joint.
  EXPECT_NE(message({{TreeGroup::kDh, {tree.JointIndex("flange_fixed")}}}).find("origins"),
            std::string::npos);
}

}  // namespace
}  // namespace twinbench
