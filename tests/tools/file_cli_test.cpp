// The verbs on a user's own files, as a user runs them, on files the twin makes where the
// answer is known: `register` brings a rendered hand cloud's moved copy back by every kind
// of method; bad input exits with 2, a registration that does not converge with 3.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/math/pose.hpp"
#include "test_paths.hpp"
#include "tools/cloud_io.hpp"
#include "tools/run_twinbench.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;
using test::RunTwinbench;

constexpr double kDeg = M_PI / 180.0;

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

Eigen::Isometry3d MatrixFrom(const nlohmann::json& rows) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = rows[r][c].get<double>();
  }
  return T;
}

// A rendered hand cloud (build-model's first view, 8151 points in the sensor frame), moved
// by a known transform: registered back, the result is its inverse.
class RegisterCli : public ::testing::Test {
 protected:
  // Once for the suite, in the first test (RunTwinbench names its output by the test).
  void SetUp() override {
    if (!dir_.empty()) return;
    dir_ = fs::path(::testing::TempDir()) / "file_cli";
    fs::remove_all(dir_);
    ASSERT_EQ(RunTwinbench("build-model " + test::SourcePath("scenarios/default.yaml") + " --out " +
                           (dir_ / "model").string()),
              0);
    const PointCloud view = ReadCloud((dir_ / "model" / "views" / "view_00.pcd").string());
    moved_ = PoseFromXyzRpy(Eigen::Vector3d(0.012, -0.006, 0.009),
                            Eigen::Vector3d(3.0, -2.0, 4.0) * kDeg);
    WritePcd((dir_ / "moved.pcd").string(), Transformed(view, moved_), PcdData::kBinaryCompressed);
    WritePly((dir_ / "moved.ply").string(), Transformed(view, moved_), /*binary=*/true);
  }

  // The registration's error against the known answer: mm, deg.
  static std::pair<double, double> Error(const nlohmann::json& result) {
    const Eigen::Isometry3d d = MatrixFrom(result["T_target_source"]) * moved_;
    return {d.translation().norm() * 1e3, Eigen::AngleAxisd(d.linear()).angle() / kDeg};
  }

  static std::string Register(const std::string& args, const std::string& out) {
    return "register " + args + " --out " + (dir_ / out).string();
  }

  static inline fs::path dir_;
  static inline Eigen::Isometry3d moved_;
};

TEST_F(RegisterCli, EveryKindOfMethodBringsTheMovedCopyBack) {
  const std::string view = (dir_ / "model" / "views" / "view_00.pcd").string();
  const std::string moved = (dir_ / "moved.pcd").string();
  for (const char* method : {"fk-icp", "point-to-plane", "gicp", "fpfh"}) {
    std::string printed;
    ASSERT_EQ(RunTwinbench(Register(moved + " " + view + " --method " + method, method), &printed),
              0)
        << printed;
    const nlohmann::json r = ReadJson(dir_ / method / "result.json");
    const auto [t_mm, r_deg] = Error(r);
    RecordProperty(std::string(method) + "_error_mm", std::to_string(t_mm));
    EXPECT_LT(t_mm, 0.05) << method;
    EXPECT_LT(r_deg, 0.01) << method;
    EXPECT_TRUE(r["converged"].get<bool>());
    EXPECT_GT(r["inlier_fraction"].get<double>(), 0.99) << method;
    EXPECT_LT(r["inlier_rmse_m"].get<double>(), 1e-4) << method;
    EXPECT_EQ(r["source_points"], 8151);
    // The aligned source lies on the target.
    const PointCloud aligned = ReadCloud((dir_ / method / "aligned.pcd").string());
    const PointCloud target = ReadCloud(view);
    ASSERT_EQ(aligned.size(), target.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < aligned.size(); ++i) {
      worst = std::max(worst, double((aligned.points[i] - target.points[i]).norm()));
    }
    EXPECT_LT(worst, 1e-4) << method;
  }
  // The known answer as --init (x y z m, r p y deg): the fine stage starts where it ends.
  const Eigen::Isometry3d inv = moved_.inverse();
  const Eigen::Vector3d rpy = RpyFromRotation(inv.linear()) / kDeg;
  std::string init;
  for (double v : {inv.translation().x(), inv.translation().y(), inv.translation().z(), rpy.x(),
                   rpy.y(), rpy.z()}) {
    init += " " + std::to_string(v);
  }
  ASSERT_EQ(
      RunTwinbench(Register((dir_ / "moved.ply").string() + " " + view + " --init" + init, "init")),
      0);
  const nlohmann::json r = ReadJson(dir_ / "init" / "result.json");
  EXPECT_LT(Error(r).first, 0.05);
  EXPECT_TRUE(fs::exists(dir_ / "init" / "aligned.ply"));  // the source's format
}

TEST_F(RegisterCli, NotConvergedExitsThreeAndBadInputTwo) {
  const std::string view = (dir_ / "model" / "views" / "view_00.pcd").string();
  const std::string moved = (dir_ / "moved.pcd").string();
  std::ofstream(dir_ / "one_iteration.yaml") << "registration:\n  fine:\n    max_iterations: 1\n";
  std::string printed;
  EXPECT_EQ(RunTwinbench(
                Register(moved + " " + view + " --config " + (dir_ / "one_iteration.yaml").string(),
                         "one"),
                &printed),
            3)
      << printed;
  EXPECT_NE(printed.find("NOT converged"), std::string::npos) << printed;
  EXPECT_FALSE(ReadJson(dir_ / "one" / "result.json")["converged"].get<bool>());
  // Bad input: each names what is wrong.
  std::ofstream(dir_ / "typo.yaml") << "registration:\n  fine:\n    max_iteration: 5\n";
  std::ofstream(dir_ / "cut.pcd") << "VERSION 0.7\nFIELDS x y z\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {moved + " " + (dir_ / "cut.pcd").string(), "cut.pcd: no DATA line"},
      {moved + " " + view + " --method icp", "--method icp: expected one of fk-icp, sift"},
      {moved + " " + view + " --init 1 0 0 0 0 2 0 0 0 0 1 0 0 0 0 1",
       "--init: the matrix's rotation is not a rotation"},
      {moved + " " + view + " --config " + (dir_ / "typo.yaml").string(),
       "registration.fine.max_iteration: unknown key"},
      {moved + " " + (dir_ / "nothing.pcd").string(), "nothing.pcd: no such file"},
  };
  for (const auto& [args, why] : cases) {
    EXPECT_EQ(RunTwinbench(Register(args, "bad"), &printed), 2) << args;
    EXPECT_NE(printed.find(why), std::string::npos) << printed;
  }
}

}  // namespace
}  // namespace twinbench
