// The kinematic tree on small trees with known answers: forward kinematics, Jacobians
// against finite differences, mimic chains, the gravity load against the potential's
// derivative, and the checks of a malformed tree.
#include "core/kinematics/kinematic_tree.hpp"

#include <gtest/gtest.h>

#include <random>

namespace twinbench {
namespace {

TreeJoint Joint(const std::string& name, JointType type, const std::string& parent,
                const std::string& child, const Eigen::Vector3d& xyz,
                const Eigen::Vector3d& axis = Eigen::Vector3d::UnitZ()) {
  TreeJoint j;
  j.name = name;
  j.type = type;
  j.parent = parent;
  j.child = child;
  j.origin =
      Eigen::Translation3d(xyz) * Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized());
  j.axis = axis;
  return j;
}

std::vector<TreeLink> Links(std::initializer_list<const char*> names) {
  std::vector<TreeLink> out;
  for (const char* n : names) out.push_back({n, {}});
  return out;
}

// base -> a (revolute z) -> b (prismatic x) -> c (continuous y, mimics a: 2 q_a + 0.1) -> d
// (fixed); and base -> e (revolute x), a second chain.
KinematicTree Tree() {
  std::vector<TreeJoint> joints = {
      Joint("ja", JointType::kRevolute, "base", "a", {0.1, 0, 0.2}),
      Joint("jb", JointType::kPrismatic, "a", "b", {0, 0.3, 0}, Eigen::Vector3d(1, 0, 0)),
      Joint("jc", JointType::kContinuous, "b", "c", {0.2, 0, 0}, Eigen::Vector3d(0, 2, 0)),
      Joint("jd", JointType::kFixed, "c", "d", {0, 0, 0.15}),
      Joint("je", JointType::kRevolute, "base", "e", {-0.1, 0, 0.2}, Eigen::Vector3d(1, 0, 0)),
  };
  joints[2].mimic = Mimic{"ja", 2.0, 0.1};
  std::vector<TreeLink> links = Links({"base", "a", "b", "c", "d", "e"});
  links[3].inertial.mass = 2.0;
  links[3].inertial.com = Eigen::Vector3d(0.05, 0.02, 0.1);
  links[5].inertial.mass = 1.5;
  links[5].inertial.com = Eigen::Vector3d(0, 0.1, 0);
  return KinematicTree(links, joints);
}

TEST(KinematicTree, ForwardKinematicsComposesOriginsAndMotions) {
  const KinematicTree t = Tree();
  ASSERT_EQ(t.NumVariables(), 3);  // ja, jb, je; jc follows ja
  EXPECT_FALSE(t.VariableOf(t.JointIndex("jc")));
  EXPECT_FALSE(t.VariableOf(t.JointIndex("jd")));
  const Eigen::Vector3d q(0.4, 0.05, -0.7);
  const Eigen::VectorXd x = t.JointPositions(q);
  EXPECT_DOUBLE_EQ(x[t.JointIndex("jc")], 2.0 * 0.4 + 0.1);
  // d by hand: origins and motions composed root to tip.
  const auto& J = t.joints();
  const Eigen::Isometry3d expected =
      J[0].origin * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()) * J[1].origin *
      Eigen::Translation3d(0.05 * Eigen::Vector3d::UnitX()) * J[2].origin *
      Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitY()) * J[3].origin;
  const int d = t.LinkIndex("d");
  EXPECT_LT((t.LinkPose(d, q).matrix() - expected.matrix()).norm(), 1e-12);
  EXPECT_LT((t.LinkPoses(q)[d].matrix() - expected.matrix()).norm(), 1e-12);
  EXPECT_EQ(t.Chain(d), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(t.LinkPose(t.root(), q).isApprox(Eigen::Isometry3d::Identity()));
}

TEST(KinematicTree, JacobianMatchesFiniteDifferences) {
  const KinematicTree t = Tree();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double q2 = u(rng), q1 = 0.1 * u(rng), q0 = u(rng);  // gcc's order of the arguments
    const Eigen::Vector3d q(q0, q1, q2);
    const Eigen::Vector3d p(0.03, -0.02, 0.05);
    for (const char* link : {"d", "e", "b"}) {
      const int l = t.LinkIndex(link);
      const Eigen::MatrixXd J = t.PointJacobian(l, q, p);
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6;
        Eigen::Vector3d qp = q, qm = q;
        qp[k] += h;
        qm[k] -= h;
        const Eigen::Isometry3d Tp = t.LinkPose(l, qp), Tm = t.LinkPose(l, qm);
        const Eigen::Vector3d v = (Tp * p - Tm * p) / (2 * h);
        const Eigen::Matrix3d dR = (Tp.linear() - Tm.linear()) / (2 * h);
        const Eigen::Matrix3d W = dR * t.LinkPose(l, q).linear().transpose();
        const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
        EXPECT_LT((J.col(k).head<3>() - v).norm(), 1e-7) << link << " variable " << k;
        EXPECT_LT((J.col(k).tail<3>() - w).norm(), 1e-7) << link << " variable " << k;
      }
    }
  }
}

TEST(KinematicTree, GravityLoadIsThePotentialsDerivative) {
  const KinematicTree t = Tree();
  const Eigen::Vector3d g(0, 0, -9.81), q(0.3, 0.02, 0.5), p_extra(0.01, 0, 0.02);
  const int c = t.LinkIndex("c");
  // V = -sum m g . p_com; Q = -dV/dq.
  auto potential = [&](const Eigen::Vector3d& x) {
    double v = 0.0;
    const auto T = t.LinkPoses(x);
    for (std::size_t l = 0; l < t.links().size(); ++l) {
      v -= t.links()[l].inertial.mass * g.dot(T[l] * t.links()[l].inertial.com);
    }
    return v - 3.0 * g.dot(T[c] * p_extra);
  };
  const Eigen::VectorXd Q = t.GravityLoad(q, g, c, 3.0, p_extra);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d qp = q, qm = q;
    qp[k] += 1e-6;
    qm[k] -= 1e-6;
    EXPECT_NEAR(Q[k], -(potential(qp) - potential(qm)) / 2e-6, 1e-6) << "variable " << k;
  }
  EXPECT_NE(Q[0], 0.0);
}

TEST(KinematicTree, MalformedTreesAreRejectedWithTheirName) {
  auto error = [](std::vector<TreeLink> links, std::vector<TreeJoint> joints) {
    try {
      KinematicTree(std::move(links), std::move(joints));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const auto base = Links({"base", "a", "b"});
  const TreeJoint ja = Joint("ja", JointType::kRevolute, "base", "a", {0, 0, 0});
  const TreeJoint jb = Joint("jb", JointType::kRevolute, "a", "b", {0, 0, 0});
  EXPECT_NE(error(base, {ja}).find("more than one root link: b"), std::string::npos);
  EXPECT_NE(error(base, {ja, Joint("jb", JointType::kRevolute, "a", "x", {0, 0, 0})})
                .find("joint 'jb': no link 'x'"),
            std::string::npos);
  EXPECT_NE(error(base, {ja, jb, Joint("jc", JointType::kFixed, "b", "a", {0, 0, 0})})
                .find("link 'a' is the child of joints 'ja' and 'jc'"),
            std::string::npos);
  TreeJoint zero = jb;
  zero.axis = Eigen::Vector3d::Zero();
  EXPECT_NE(error(base, {ja, zero}).find("joint 'jb': its axis is zero"), std::string::npos);
  TreeJoint limits = jb;
  limits.lower = 1.0;
  limits.upper = -1.0;
  EXPECT_NE(error(base, {ja, limits}).find("lower limit above the upper"), std::string::npos);
  TreeJoint unknown = jb;
  unknown.mimic = Mimic{"nothing", 1.0, 0.0};
  EXPECT_NE(error(base, {ja, unknown}).find("mimics 'nothing', which is not a joint"),
            std::string::npos);
  TreeJoint a_cycle = ja, b_cycle = jb;
  a_cycle.mimic = Mimic{"jb", 1.0, 0.0};
  b_cycle.mimic = Mimic{"ja", 1.0, 0.0};
  EXPECT_NE(error(base, {a_cycle, b_cycle}).find("mimics form a cycle"), std::string::npos);
  EXPECT_NE(error(Links({"base", "base"}), {}).find("link 'base' twice"), std::string::npos);
  const KinematicTree ok(base, {ja, jb});
  EXPECT_THROW(ok.JointPositions(Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(ok.LinkIndex("c"), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
