// twinbench: verification of a humanoid robot's arm kinematics by 3D registration, on a
// simulated twin. main() parses arguments and calls the library; nothing else.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "sim/scenario.hpp"
#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "twinbench: a digital-twin test bench that verifies a humanoid robot's arm kinematics "
      "by 3D registration of stereo point clouds of its hand"};
  app.require_subcommand(1);

  twinbench::RenderOptions render;
  auto* r = app.add_subcommand(
      "render",
      "Render the twin's stereo pair for the scenario's poses; write left/right PNG, "
      "depth, labels and JSON; print the true vs nominal TCP error");
  r->add_option("scenario", render.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  r->add_option("--out", render.out_dir, "Output folder (default: out/<scenario name>)");
  r->add_option("--pose", render.pose, "Render only this pose index (default: all)")
      ->check(CLI::NonNegativeNumber);
  r->add_flag("!--no-labels", render.labels, "Skip the label images");

  twinbench::BenchOptions bench;
  auto* b = app.add_subcommand("bench", "Benchmarks that print per-stage times");
  b->require_subcommand(1);
  auto* bf = b->add_subcommand("foundation", "Stereo rendering, equilibrium and IK timings");
  bf->add_option("scenario", bench.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  bf->add_option("--repeats", bench.render_repeats, "Rendered stereo pairs per setting")
      ->check(CLI::PositiveNumber);
  bf->add_option("--ik-poses", bench.ik_poses, "Random reachable IK targets")
      ->check(CLI::PositiveNumber);

  twinbench::RegistrationBenchOptions reg_bench;
  auto* br = b->add_subcommand(
      "registration",
      "Every registration method on a rendered stereo hand cloud against a model, beside PCL's "
      "stock ICP/GICP and Open3D: median time and error against the truth at 1 and 2 threads");
  br->add_option("scenario", reg_bench.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  br->add_option("--repeats", reg_bench.repeats, "Timed runs per method (median)")
      ->check(CLI::PositiveNumber);
  br->add_option("--threads", reg_bench.threads, "Thread counts to run")
      ->check(CLI::PositiveNumber);
  br->add_flag("!--no-peers", reg_bench.peers, "Skip PCL's stock classes and Open3D");

  twinbench::FeatureEvalOptions feature;
  auto* fe = app.add_subcommand(
      "feature-eval",
      "Feature evaluation framework (Sec. 3.1): matching percentage vs correspondence threshold "
      "for SIFT, FPFH, SHOT, CSHOT over leaf sizes, radii and noise; CSV and gnuplot plots");
  fe->add_option("scenario", feature.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  fe->add_option("--out", feature.out_dir, "Output folder (default: out/<scenario>/feature_eval)");
  fe->add_option("--keypoint-spacing", feature.keypoint_spacing,
                 "Evaluate one point per cube of this edge (m); 0 = every point");
  fe->add_option("--threads", feature.threads, "Threads")->check(CLI::PositiveNumber);
  fe->add_flag("--quick", feature.quick, "3 leaf sizes x 3 radii instead of 6 x 5");

  twinbench::PerceptionEvalOptions perception;
  auto* pe = app.add_subcommand(
      "perception-eval",
      "Stereo depth error by range (vs Eq. 2.7), invalid pixels, Table 2.2, hand segmentation "
      "precision/recall against the labels, per-stage times");
  pe->add_option("scenario", perception.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  pe->add_option("--out", perception.out_dir, "Output folder");
  pe->add_option("--repeats", perception.repeats, "Timed runs (median)")
      ->check(CLI::PositiveNumber);

  twinbench::CalibStudyOptions calib;
  auto* cs = app.add_subcommand(
      "calib-study",
      "Simulation study of the tracker-target calibration (Sec. 5.2): CoR, AoR and frame "
      "errors vs measurements and noise, beside the thesis's figures; CSV and plots");
  cs->add_option("--out", calib.out_dir, "Output folder (default: out/calib_study)");
  cs->add_option("--trials", calib.trials, "Seeded trials per cell")->check(CLI::PositiveNumber);
  cs->add_option("--seed", calib.seed, "Seed");

  twinbench::TrackerCalibOptions tcal;
  auto* tc = app.add_subcommand(
      "tracker-calib",
      "Calibrates the twin's tracker targets to hand and head (Sec. 5.2.4, Alg. 6) over arm "
      "configurations and torso positions; deviations like Tables 5.1/5.2 and errors vs the "
      "true mounts");
  tc->add_option("scenario", tcal.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  tc->add_option("--out", tcal.out_dir, "Output folder (default: out/<scenario>/tracker_calib)");
  tc->add_option("--configs", tcal.configs, "Arm configurations for the hand")
      ->check(CLI::PositiveNumber);
  tc->add_option("--torso-positions", tcal.torso_positions, "Torso positions for the head (1-12)")
      ->check(CLI::Range(1, 12));
  tc->add_option("--frames", tcal.frames_per_pose, "Tracker frames averaged per pose")
      ->check(CLI::PositiveNumber);

  twinbench::TrackerErrorsOptions terr;
  auto* te = app.add_subcommand(
      "tracker-errors",
      "Tracker-based TCP error identification (Sec. 5.3, Eq. 5.45-5.46): random poses at the 5 "
      "robot positions of Table 5.3, beside the twin's true errors");
  te->add_option("scenario", terr.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  te->add_option("--out", terr.out_dir, "Output folder (default: out/<scenario>/tracker_errors)");
  te->add_option("--poses", terr.poses, "Random poses per position")->check(CLI::PositiveNumber);
  te->add_option("--configs", terr.configs, "Hand calibrations averaged")
      ->check(CLI::PositiveNumber);
  te->add_option("--torso-positions", terr.torso_positions, "Head calibrations averaged (1-12)")
      ->check(CLI::Range(1, 12));
  te->add_option("--frames", terr.frames_per_pose, "Tracker frames averaged per pose")
      ->check(CLI::PositiveNumber);

  twinbench::BuildModelOptions model;
  auto* bm = app.add_subcommand(
      "build-model",
      "Builds the hand model from the twin's view sequence (Ch. 4): view selection with the "
      "automatic cut-off (Alg. 2, 3, 7), metaview registration, origin by the closing test, "
      "evaluation against the synthetic model and the truth");
  bm->add_option("scenario", model.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  bm->add_option("--method", model.method, "fk-icp, sift, fpfh, shot or cshot")
      ->check(CLI::IsMember({"fk-icp", "sift", "fpfh", "shot", "cshot"}));
  bm->add_option("--sequence", model.sequence, "upright (19 views) or sideways (37 views)")
      ->check(CLI::IsMember({"upright", "sideways"}));
  bm->add_option("--model", model.model,
                 "auto (the larger subset), inner (max-depth series) or outer (min-depth series)")
      ->check(CLI::IsMember({"auto", "inner", "outer"}));
  bm->add_option("--views", model.views_dir, "Read the views saved by an earlier run from here")
      ->check(CLI::ExistingDirectory);
  bm->add_option("--pose", model.pose, "Scenario pose the hand turns about")
      ->check(CLI::NonNegativeNumber);
  bm->add_option("--max-correspondence-mm", model.max_correspondence_mm,
                 "Fine stage correspondence limit between a view and the model (mm)")
      ->check(CLI::PositiveNumber);
  bm->add_option("--origin", model.origin,
                 "Origin written with the model: design (registered to the hand's design "
                 "geometry) or closing-test (Eq. 4.12, carries the FK error)")
      ->check(CLI::IsMember({"design", "closing-test"}));
  bm->add_option("--design-correspondence-mm", model.design_correspondence_mm,
                 "Correspondence limit of the model-to-design fit (mm)")
      ->check(CLI::PositiveNumber);
  bm->add_option("--fine", model.fine, "Fine stage: gicp, point-to-point or point-to-plane")
      ->check(CLI::IsMember({"gicp", "point-to-point", "point-to-plane"}));
  bm->add_option("--consistency-tolerance-mm", model.consistency_tolerance_mm,
                 "A model pixel is consistent within this range of the synthetic model's (mm)")
      ->check(CLI::PositiveNumber);
  bm->add_option("--max-inconsistent", model.max_inconsistent_percent,
                 "Visibility check (Alg. 7): inconsistent z-buffer pixels allowed, percent")
      ->check(CLI::Range(0.0, 100.0));
  bm->add_option("--out", model.out_dir, "Output folder");

  twinbench::CampaignOptions camp;
  auto* cp = app.add_subcommand(
      "campaign",
      "Verification campaign (Ch. 6-7): random poses, the full error-identification pipeline "
      "per method, fitness rejection, bounds (Eq. 7.1) against the twin's true bounds, verdict");
  cp->add_option("scenario", camp.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  cp->add_option("--out", camp.out_dir, "Output folder (default: out/<scenario>/campaign)");
  cp->add_option("--model", camp.model_dir, "build-model output folder with model_tcp.pcd");
  cp->add_option("--methods", camp.methods,
                 "Methods: fk-icp sift fpfh shot cshot (default: the scenario's verification)")
      ->check(CLI::IsMember({"fk-icp", "sift", "fpfh", "shot", "cshot"}));
  cp->add_option("--target", camp.target,
                 "Register to the built model (model) or the hand's design geometry (design)")
      ->check(CLI::IsMember({"model", "design"}));
  cp->add_option("--bounds", camp.bounds,
                 "Bounds the verdict judges: model (the identified error model at every pose) "
                 "or max (Eq. 7.1 on the measured tuples); default: the scenario's")
      ->check(CLI::IsMember({"model", "max"}));
  cp->add_option("--poses", camp.poses, "Random poses (default: the scenario's verification)")
      ->check(CLI::PositiveNumber);
  cp->add_option("--threads", camp.threads,
                 "Poses processed in parallel, each with its own twin and renderer (default: "
                 "the machine's cores); the results do not depend on it")
      ->check(CLI::PositiveNumber);
  cp->add_flag("--resume", camp.resume, "Keep the poses already in poses.jsonl");
  cp->add_flag("--verify", camp.verify, "Exit with 3 when the verdict fails");
  cp->add_option("--tolerance-mm", camp.tolerance_mm, "Verdict: bound tolerance (mm)")
      ->check(CLI::PositiveNumber);
  cp->add_option("--tolerance-deg", camp.tolerance_deg, "Verdict: bound tolerance (deg)")
      ->check(CLI::PositiveNumber);

  twinbench::DepthSweepOptions sweep;
  auto* ds = app.add_subcommand(
      "depth-sweep",
      "The TCP along the sensor's line of sight 0.20-0.60 m in 2 cm steps (Sec. 6.3): each "
      "method's registration error against the truth, and the stable range");
  ds->add_option("scenario", sweep.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  ds->add_option("--out", sweep.out_dir, "Output folder (default: out/<scenario>/depth_sweep)");
  ds->add_option("--model", sweep.model_dir, "build-model output folder");

  twinbench::RecoverOptions rec;
  auto* rc = app.add_subcommand(
      "recover",
      "Attribute a campaign's TCP errors to joints (body Jacobian, Ch. 8) and identify the "
      "scenario's chosen parameters (joint offsets, stiffness, docking, extrinsics, link "
      "lengths) from the registration, the tracker and the truth, against the injected truth");
  rc->add_option("scenario", rec.scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
  rc->add_option("--out", rec.out_dir, "Output folder (default: out/<scenario>/recover)");
  rc->add_option("--campaign", rec.campaign_dir,
                 "A finished campaign folder to read (default: run the scenario's campaign, "
                 "resuming out/<scenario>/campaign)");
  rc->add_option("--threads", rec.threads, "Threads of the campaign it runs")
      ->check(CLI::PositiveNumber);
  rc->add_flag("--fresh", rec.fresh, "Run the scenario's campaign anew instead of resuming it");
  rc->add_flag("--verify", rec.verify,
               "Exit with 3 when the verdict fails: a judged parameter outside the scenario's "
               "tolerance, the held-out error too large, or the model's adequacy not what "
               "identification.expect says");

  CLI11_PARSE(app, argc, argv);
  try {
    if (*r) return twinbench::RunRender(render);
    if (*bf) return twinbench::RunBench(bench);
    if (*br) return twinbench::RunRegistrationBench(reg_bench);
    if (*fe) return twinbench::RunFeatureEval(feature);
    if (*pe) return twinbench::RunPerceptionEval(perception);
    if (*cs) return twinbench::RunCalibStudy(calib);
    if (*tc) return twinbench::RunTrackerCalib(tcal);
    if (*te) return twinbench::RunTrackerErrors(terr);
    if (*bm) return twinbench::RunBuildModel(model);
    if (*cp) return twinbench::RunCampaign(camp);
    if (*ds) return twinbench::RunDepthSweep(sweep);
    if (*rc) return twinbench::RunRecover(rec);
  } catch (const twinbench::ScenarioError& e) {
    std::fprintf(stderr, "twinbench: scenario error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinbench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
