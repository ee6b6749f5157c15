#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "core/identification/kinematic_identification.hpp"
#include "core/identification/pose_design.hpp"
#include "core/kinematics/ik.hpp"
#include "core/math/pose.hpp"
#include "sim/stereo_renderer.hpp"
#include "sim/twin.hpp"
#include "tools/commands.hpp"
#include "tools/timing.hpp"

namespace twinbench {

namespace {

void Print(const char* what, const std::vector<double>& ms) {
  std::printf("  %-44s median %8.3f ms   min %8.3f   max %8.3f   (n = %zu)\n", what, Median(ms),
              *std::min_element(ms.begin(), ms.end()), *std::max_element(ms.begin(), ms.end()),
              ms.size());
}

// Equilibrium of the flexible joints under gravity.
void BenchEquilibrium(Twin& twin, const RobotConfiguration& commanded, int repeats,
                      std::mt19937& rng) {
  std::vector<double> eq;
  int iterations = 0;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = Clock::now();
    const HeldPose h = twin.Hold(commanded, rng);
    eq.push_back(Ms(t0, Clock::now()));
    iterations = h.equilibrium_iterations;
  }
  std::printf("equilibrium (pose 0, %d fixed-point iterations):\n", iterations);
  Print("Twin::Hold", eq);
}

// Stereo rendering, with and without shadows and the label pass.
void BenchRendering(const Scenario& scenario, Twin& twin, const RobotConfiguration& commanded,
                    int repeats, std::mt19937& rng) {
  for (const bool labels : {false, true}) {
    for (const bool shadows : {false, true}) {
      RenderSettings rs;
      rs.background = scenario.environment.background;
      rs.exposure_ms = scenario.environment.exposure_ms;
      rs.light_scale = scenario.environment.light_scale;
      rs.noise = scenario.camera_noise;
      rs.shadows = shadows;
      rs.render_labels = labels;
      const auto c0 = Clock::now();
      StereoRenderer renderer(twin.model(), rs);
      const double setup = Ms(c0, Clock::now());
      twin.Hold(commanded, rng);
      std::vector<double> ms;
      for (int k = 0; k < repeats + 1; ++k) {
        const auto t0 = Clock::now();
        renderer.Render(twin.model(), twin.data(), static_cast<std::uint64_t>(k));
        if (k > 0) ms.push_back(Ms(t0, Clock::now()));  // the first frame warms up GL
      }
      char what[128];
      std::snprintf(what, sizeof(what), "stereo pair RGB+depth%s, shadows %s",
                    labels ? " +labels" : "", shadows ? "on" : "off");
      std::printf("render (context setup %.0f ms):\n", setup);
      Print(what, ms);
    }
  }
}

// IK on reachable targets from random configurations, with random null-space seeds.
void BenchIk(const RobotKinematics& nominal, int poses, std::mt19937& rng) {
  std::vector<double> ik;
  int solved = 0;
  double worst_p = 0.0, worst_r = 0.0;
  for (int k = 0; k < poses; ++k) {
    const Eigen::Isometry3d target = ArmTcpFk(nominal, RandomArmConfiguration(nominal, rng));
    const auto t0 = Clock::now();
    const IkResult r = SolveArmIk(nominal, target, rng);
    ik.push_back(Ms(t0, Clock::now()));
    if (r.converged) {
      ++solved;
      worst_p = std::max(worst_p, r.position_error);
      worst_r = std::max(worst_r, r.rotation_error);
    }
  }
  std::printf("inverse kinematics: %d / %d solved (%.1f %%), worst residual %.2g m / %.2g rad\n",
              solved, poses, 100.0 * solved / poses, worst_p, worst_r);
  Print("SolveArmIk", ik);
}

// A random arm configuration held on the twin, its true TCP as the measurement.
IdentificationSample HeldSample(Twin& twin, const RobotConfiguration& commanded,
                                std::mt19937& rng) {
  RobotConfiguration q = commanded;
  q.arm = RandomArmConfiguration(twin.nominal(), rng);
  const HeldPose h = twin.Hold(q, rng);
  IdentificationSample s;
  s.torso_yaw = q.torso_yaw;
  s.head = q.head;
  s.motor_angles = h.measured_motor_angles;
  s.torques = h.measured_torques;
  s.T_sensor_tcp = h.T_sensor_tcp_true;
  return s;
}

struct Case {
  const char* what;
  IdentificationChoice choice;
  bool estimate_noise;
};

const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = {
      {"offsets + tcp (13), fixed sigmas",
       {ParameterGroup::kJointOffsets, ParameterGroup::kTcp},
       false},
      {"offsets + tcp (13), estimated noise",
       {ParameterGroup::kJointOffsets, ParameterGroup::kTcp},
       true},
      {"offsets+stiffness+tcp (20), estimated noise",
       {ParameterGroup::kJointOffsets, ParameterGroup::kStiffness, ParameterGroup::kTcp},
       true},
      {"all six groups (46), estimated noise", IdentificationChoice::All(), true},
  };
  return cases;
}

// Identification (issue 7) on 30 held poses, their true TCPs as the measurement.
void BenchIdentification(const Twin& twin, const ArmVector& k_nominal,
                         const std::vector<IdentificationSample>& samples) {
  std::printf("identification (IdentifyKinematics, 30 held poses, their true TCPs):\n");
  for (const Case& c : Cases()) {
    IdentificationSettings st;
    st.choice = c.choice;
    st.estimate_noise = c.estimate_noise;
    std::vector<double> ms;
    for (int k = 0; k < 3; ++k) {
      const auto t0 = Clock::now();
      IdentifyKinematics(twin.nominal(), k_nominal, samples, st);
      ms.push_back(Ms(t0, Clock::now()));
    }
    Print(c.what, ms);
  }
}

// Pose design (verification.pose_design): 30 of 300 held candidates, offsets + stiffness +
// TCP frame (20 parameters) and all six groups (46).
void BenchDesign(const Twin& twin, const ArmVector& k_nominal,
                 const std::vector<IdentificationSample>& candidates) {
  std::printf("pose design (DesignPoses, 30 of 300 held candidates):\n");
  for (const Case& c : {Cases()[2], Cases()[3]}) {
    PoseDesignSettings ds;
    ds.choice = c.choice;
    std::vector<double> ms;
    for (int k = 0; k < 3; ++k) {
      const auto t0 = Clock::now();
      DesignPoses(twin.nominal(), k_nominal, candidates, 30, ds);
      ms.push_back(Ms(t0, Clock::now()));
    }
    char what[96];
    std::snprintf(what, sizeof what, "%d parameters", ChosenParameterCount(c.choice));
    Print(what, ms);
  }
}

}  // namespace

int RunBench(const BenchOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  Twin twin = MakeTwin(scenario);
  std::printf("twinbench bench %s\n", scenario.path.c_str());
  const RobotConfiguration commanded = CommandedConfiguration(scenario, 0, twin.nominal());
  std::mt19937 rng(scenario.seed);
  BenchEquilibrium(twin, commanded, o.equilibrium_repeats, rng);
  BenchRendering(scenario, twin, commanded, o.render_repeats, rng);
  std::mt19937 ik_rng(scenario.seed + 1);
  BenchIk(twin.nominal(), o.ik_poses, ik_rng);
  std::mt19937 id_rng(scenario.seed + 2);
  std::vector<IdentificationSample> samples;
  while (samples.size() < 30) samples.push_back(HeldSample(twin, commanded, id_rng));
  BenchIdentification(twin, scenario.stiffness.k_nominal, samples);
  std::vector<IdentificationSample> candidates = samples;
  while (candidates.size() < 300) candidates.push_back(HeldSample(twin, commanded, id_rng));
  BenchDesign(twin, scenario.stiffness.k_nominal, candidates);
  return 0;
}

}  // namespace twinbench
