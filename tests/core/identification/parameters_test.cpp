// Parameter identity: every group's parameters have a name that parses back to them, a unit,
// a quantity and a joint; applying a change and reading the truth agree; the tolerances
// follow the quantity.
#include "core/identification/parameters.hpp"

#include <gtest/gtest.h>

#include <set>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(Parameters, EveryParameterHasANameThatParsesBackAndAUnit) {
  std::set<std::string> names;
  int total = 0;
  for (ParameterGroup g : AllParameterGroups()) {
    EXPECT_EQ(ParseParameterGroup(ParameterGroupName(g)), g);
    for (int i = 0; i < ParameterCount(g); ++i) {
      const ParameterId id{g, i};
      const std::string name = ParameterName(id);
      EXPECT_TRUE(names.insert(name).second) << name << " twice";
      EXPECT_EQ(ParseParameterName(name), id) << name;
      EXPECT_FALSE(std::string(ParameterUnit(id)).empty()) << name;
      ++total;
    }
  }
  EXPECT_EQ(total, 7 + 7 + 6 + 6 + 6 + 14);
  EXPECT_EQ(ChosenParameterCount(IdentificationChoice::All()), total);
  EXPECT_FALSE(ParseParameterGroup("joint_offset"));
  EXPECT_FALSE(ParseParameterName("joint_offset_8"));
  EXPECT_EQ(ParameterGroupNames(),
            "joint_offsets, stiffness, docking, extrinsics, tcp, link_lengths");
}

TEST(Parameters, NamesUnitsAndJointsOfEachKind) {
  EXPECT_EQ(ParameterName({ParameterGroup::kJointOffsets, 2}), "joint_offset_3");
  EXPECT_EQ(ParameterName({ParameterGroup::kStiffness, 4}), "stiffness_5");
  EXPECT_EQ(ParameterName({ParameterGroup::kDocking, 0}), "docking_tx");
  EXPECT_EQ(ParameterName({ParameterGroup::kExtrinsics, 4}), "extrinsics_ry");
  EXPECT_EQ(ParameterName({ParameterGroup::kTcp, 5}), "tcp_rz");
  EXPECT_EQ(ParameterName({ParameterGroup::kLinkLengths, 1}), "link_d_2");
  EXPECT_EQ(ParameterName({ParameterGroup::kLinkLengths, 8}), "link_a_2");
  EXPECT_STREQ(ParameterUnit({ParameterGroup::kJointOffsets, 0}), "deg");
  EXPECT_STREQ(ParameterUnit({ParameterGroup::kStiffness, 0}), "Nm/rad");
  EXPECT_STREQ(ParameterUnit({ParameterGroup::kDocking, 2}), "mm");
  EXPECT_STREQ(ParameterUnit({ParameterGroup::kDocking, 3}), "deg");
  EXPECT_STREQ(ParameterUnit({ParameterGroup::kLinkLengths, 13}), "mm");
  EXPECT_EQ(JointOf({ParameterGroup::kStiffness, 6}), 6);
  EXPECT_EQ(JointOf({ParameterGroup::kLinkLengths, 9}), 2);
  EXPECT_EQ(JointOf({ParameterGroup::kTcp, 1}), -1);
  EXPECT_THROW(ParameterName({ParameterGroup::kDocking, 6}), std::invalid_argument);
  EXPECT_THROW(ParameterName({ParameterGroup::kJointOffsets, -1}), std::invalid_argument);
}

TEST(Parameters, ChoiceSelectsGroupsInJacobianOrder) {
  const IdentificationChoice d;  // offsets and stiffness
  EXPECT_TRUE(d.Has(ParameterGroup::kJointOffsets) && d.Has(ParameterGroup::kStiffness));
  EXPECT_FALSE(d.Has(ParameterGroup::kTcp));
  EXPECT_EQ(ChosenParameterCount(d), 14);
  EXPECT_EQ(ChosenParameterCount(IdentificationChoice::None()), 0);
  const std::vector<ParameterId> p =
      ChosenParameters({ParameterGroup::kLinkLengths, ParameterGroup::kJointOffsets});
  ASSERT_EQ(p.size(), 21u);
  EXPECT_EQ(p.front(), (ParameterId{ParameterGroup::kJointOffsets, 0}));
  EXPECT_EQ(p[7], (ParameterId{ParameterGroup::kLinkLengths, 0}));
  EXPECT_EQ(p.back(), (ParameterId{ParameterGroup::kLinkLengths, 13}));
}

// A change applied to the errors reads back as the truth of that parameter, in its unit.
TEST(Parameters, ApplyingAChangeMovesTheTruthByItInReportUnits) {
  const double x = 1.7e-3;  // rad or m
  for (ParameterGroup g : AllParameterGroups()) {
    if (g == ParameterGroup::kStiffness || g == ParameterGroup::kTcp) continue;
    for (int i = 0; i < ParameterCount(g); ++i) {
      const ParameterId id{g, i};
      KinematicParameters p = NominalParameters(ArmVector::Constant(1e4));
      ApplyParameter(id, x, p);
      const std::optional<double> t = TrueParameterValue(id, p.errors, JointStiffness{});
      ASSERT_TRUE(t) << ParameterName(id);
      EXPECT_NEAR(*t, x * ReportFactor(id), 1e-12) << ParameterName(id);
      // No other parameter of the group moved.
      for (int k = 0; k < ParameterCount(g); ++k) {
        if (k == i) continue;
        EXPECT_NEAR(*TrueParameterValue({g, k}, p.errors, JointStiffness{}), 0.0, 1e-12)
            << ParameterName({g, k}) << " after " << ParameterName(id);
      }
    }
  }
  // The stiffness is estimated as a compliance and its truth is the true K; the TCP frame
  // stands for the measurement's bias and has none.
  KinematicParameters p = NominalParameters(ArmVector::Constant(1e4));
  ApplyParameter({ParameterGroup::kStiffness, 3}, 1e-5, p);
  EXPECT_NEAR(p.compliance[3], 1e-4 + 1e-5, 1e-15);
  JointStiffness k;
  k.k_true[3] = 8000;
  EXPECT_EQ(*TrueParameterValue({ParameterGroup::kStiffness, 3}, {}, k), 8000);
  EXPECT_FALSE(TrueParameterValue({ParameterGroup::kTcp, 0}, {}, k));
  ApplyParameter({ParameterGroup::kTcp, 5}, 0.01, p);
  EXPECT_NEAR(RotationLog(p.tcp.linear()).z(), 0.01, 1e-12);
  EXPECT_THROW(ReportFactor({ParameterGroup::kStiffness, 0}), std::invalid_argument);
}

TEST(Parameters, ToleranceFollowsTheQuantity) {
  ParameterTolerances t;
  t.joint_angle = 0.02 * kDeg;
  t.stiffness_fraction = 0.05;
  t.translation = 0.5e-3;
  t.rotation = 0.05 * kDeg;
  EXPECT_NEAR(ParameterTolerance({ParameterGroup::kJointOffsets, 1}, t, 0), 0.02, 1e-12);
  EXPECT_NEAR(ParameterTolerance({ParameterGroup::kStiffness, 1}, t, 6000), 300, 1e-9);
  EXPECT_NEAR(ParameterTolerance({ParameterGroup::kStiffness, 1}, t, 100), 5, 1e-12);
  EXPECT_NEAR(ParameterTolerance({ParameterGroup::kDocking, 2}, t, 0), 0.5, 1e-12);
  EXPECT_NEAR(ParameterTolerance({ParameterGroup::kExtrinsics, 3}, t, 0), 0.05, 1e-12);
  EXPECT_NEAR(ParameterTolerance({ParameterGroup::kLinkLengths, 10}, t, 0), 0.5, 1e-12);
}

}  // namespace
}  // namespace twinbench
