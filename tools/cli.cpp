// The twinbench command line: every verb's options (CLI11) and the call of its library
// function. A bad command line exits with 2 and a short message, as a bad scenario does.
#include "tools/cli.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>
#include <utility>
#include <vector>

#include "sim/measurement_log.hpp"
#include "sim/scenario.hpp"
#include "sim/urdf_tree.hpp"
#include "tools/cloud_io.hpp"
#include "tools/commands.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/engine/identify_engine.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/file_commands.hpp"
#include "tools/identify_commands.hpp"
#include "tools/study_run.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A number in a range, with a message a person can read (CLI11's own print the limits of a
// double in full).
CLI::Validator Above(double lo, bool or_equal) {
  return CLI::Validator(
      [lo, or_equal](std::string& s) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(s, v) || !std::isfinite(v) ||
            (or_equal ? v < lo : v <= lo)) {
          char msg[96];
          std::snprintf(msg, sizeof msg, "expected a number %s %g, got '%s'", or_equal ? ">=" : ">",
                        lo, s.c_str());
          return msg;
        }
        return "";
      },
      or_equal ? "NUMBER >= 0" : "NUMBER > 0");
}
const CLI::Validator kPositive = Above(0.0, false);
const CLI::Validator kNonNegative = Above(0.0, true);

// A verb: its subcommand and what running it means.
struct Verb {
  CLI::App* command;
  std::function<int()> run;
};

CLI::Option* AddScenario(CLI::App* c, std::string& scenario) {
  return c->add_option("scenario", scenario, "Scenario YAML file")
      ->required()
      ->check(CLI::ExistingFile);
}

Verb AddRender(CLI::App& app, RenderOptions& o) {
  auto* r = app.add_subcommand(
      "render",
      "Render the twin's stereo pair for the scenario's poses; write left/right PNG, "
      "depth, labels and JSON; print the true vs nominal TCP error");
  AddScenario(r, o.scenario);
  r->add_option("--out", o.out_dir, "Output folder (default: out/<scenario name>)");
  r->add_option("--pose", o.pose, "Render only this pose index (default: all)")
      ->check(kNonNegative);
  r->add_flag("!--no-labels", o.labels, "Skip the label images");
  return {r, [&o] { return RunRender(o); }};
}

std::vector<Verb> AddBench(CLI::App& app, BenchOptions& f, RegistrationBenchOptions& r,
                           IdentifyBenchOptions& id, ReplayBenchOptions& rp,
                           PipelineBenchOptions& pl) {
  auto* b = app.add_subcommand("bench", "Benchmarks that print per-stage times");
  b->require_subcommand(1);
  auto* bf = b->add_subcommand(
      "foundation", "Stereo rendering, equilibrium, IK, identification and pose design timings");
  AddScenario(bf, f.scenario);
  bf->add_option("--repeats", f.render_repeats, "Rendered stereo pairs per setting")
      ->check(kPositive);
  bf->add_option("--ik-poses", f.ik_poses, "Random reachable IK targets")->check(kPositive);
  auto* br = b->add_subcommand(
      "registration",
      "Every registration method on a rendered stereo hand cloud against a model, beside PCL's "
      "stock ICP/GICP and Open3D: median time and error against the truth at 1 and 2 threads");
  AddScenario(br, r.scenario);
  br->add_option("--repeats", r.repeats, "Timed runs per method (median)")->check(kPositive);
  br->add_option("--threads", r.threads, "Thread counts to run")->check(kPositive);
  br->add_flag("!--no-peers", r.peers, "Skip PCL's stock classes and Open3D");
  auto* bi = b->add_subcommand(
      "identify",
      "The identify engine on a synth-log of an identify config (the issue's: "
      "scenarios/identify/panda_markers.yaml, the Panda seen by two markers): time to read, per "
      "rung to fit and to cross-validate, in all");
  bi->add_option("config", id.config, "Identify config YAML")->required()->check(CLI::ExistingFile);
  bi->add_option("--samples", id.samples, "Samples of the log")->check(CLI::Range(1, 1000000));
  bi->add_option("--threads", id.threads, "Folds fitted at once")->check(CLI::Range(1, 256));
  bi->add_option("--repeats", id.repeats, "Timed runs (median)")->check(CLI::Range(1, 100));
  auto* bp = b->add_subcommand(
      "replay",
      "The campaign live (rendering the twin), recorded as a dataset and replayed (no "
      "rendering) on the same poses: wall time, poses per second, perception and registration "
      "time per pose; the replayed records compared with the live ones");
  AddScenario(bp, rp.scenario);
  bp->add_option("--poses", rp.poses, "Poses")->check(kPositive);
  bp->add_option("--model", rp.model_dir, "build-model output folder with model_tcp.pcd");
  bp->add_option("--threads", rp.threads, "Poses in parallel (default: the cores)")
      ->check(kPositive);
  auto* pp = b->add_subcommand(
      "pipeline",
      "The campaign's per-pose chain stage by stage (acquisition, stereo, filters, each "
      "method's registration: median ms of N poses on one thread), the pose phase on 1 and 2 "
      "threads, the serial parts (target calibration, pose design, evaluation), beside the "
      "targets of 100 ms per pose, 1.8x on two threads and a 3 s campaign");
  AddScenario(pp, pl.scenario);
  pp->add_option("--poses", pl.poses, "Poses")->check(kPositive);
  pp->add_option("--model", pl.model_dir, "build-model output folder with model_tcp.pcd");
  return {{bf, [&f] { return RunBench(f); }},
          {br, [&r] { return RunRegistrationBench(r); }},
          {bi, [&id] { return RunIdentifyBench(id); }},
          {bp, [&rp] { return RunReplayBench(rp); }},
          {pp, [&pl] { return RunPipelineBench(pl); }}};
}

std::vector<Verb> AddEvaluations(CLI::App& app, FeatureEvalOptions& fe, PerceptionEvalOptions& pe,
                                 CalibStudyOptions& cs) {
  auto* f = app.add_subcommand(
      "feature-eval",
      "Feature evaluation framework (Sec. 3.1): matching percentage vs correspondence threshold "
      "for SIFT, FPFH, SHOT, CSHOT over leaf sizes, radii and noise; CSV and gnuplot plots");
  AddScenario(f, fe.scenario);
  f->add_option("--out", fe.out_dir, "Output folder (default: out/<scenario>/feature_eval)");
  f->add_option("--keypoint-spacing", fe.keypoint_spacing,
                "Evaluate one point per cube of this edge (m); 0 = every point")
      ->check(kNonNegative);
  f->add_option("--threads", fe.threads, "Threads")->check(kPositive);
  f->add_flag("--quick", fe.quick, "3 leaf sizes x 3 radii instead of 6 x 5");
  auto* p = app.add_subcommand(
      "perception-eval",
      "Stereo depth error by range (vs Eq. 2.7), invalid pixels, Table 2.2, hand segmentation "
      "precision/recall against the labels, per-stage times");
  AddScenario(p, pe.scenario);
  p->add_option("--out", pe.out_dir, "Output folder");
  p->add_option("--repeats", pe.repeats, "Timed runs (median)")->check(kPositive);
  auto* c = app.add_subcommand(
      "calib-study",
      "Simulation study of the tracker-target calibration (Sec. 5.2): CoR, AoR and frame "
      "errors vs measurements and noise, beside the thesis's figures; CSV and plots");
  c->add_option("--out", cs.out_dir, "Output folder (default: out/calib_study)");
  c->add_option("--trials", cs.trials, "Seeded trials per cell")->check(kPositive);
  c->add_option("--seed", cs.seed, "Seed");
  return {{f, [&fe] { return RunFeatureEval(fe); }},
          {p, [&pe] { return RunPerceptionEval(pe); }},
          {c, [&cs] { return RunCalibStudy(cs); }}};
}

std::vector<Verb> AddTracker(CLI::App& app, TrackerCalibOptions& tc, TrackerErrorsOptions& te) {
  auto* c = app.add_subcommand(
      "tracker-calib",
      "Calibrates the twin's tracker targets to hand and head (Sec. 5.2.4, Alg. 6) over arm "
      "configurations and torso positions; deviations like Tables 5.1/5.2 and errors vs the "
      "true mounts");
  AddScenario(c, tc.scenario);
  c->add_option("--out", tc.out_dir, "Output folder (default: out/<scenario>/tracker_calib)");
  c->add_option("--configs", tc.configs, "Arm configurations for the hand")->check(kPositive);
  c->add_option("--torso-positions", tc.torso_positions, "Torso positions for the head (1-12)")
      ->check(CLI::Range(1, 12));
  c->add_option("--frames", tc.frames_per_pose, "Tracker frames averaged per pose")
      ->check(kPositive);
  auto* e = app.add_subcommand(
      "tracker-errors",
      "Tracker-based TCP error identification (Sec. 5.3, Eq. 5.45-5.46): random poses at the 5 "
      "robot positions of Table 5.3, beside the twin's true errors");
  AddScenario(e, te.scenario);
  e->add_option("--out", te.out_dir, "Output folder (default: out/<scenario>/tracker_errors)");
  e->add_option("--poses", te.poses, "Random poses per position")->check(kPositive);
  e->add_option("--configs", te.configs, "Hand calibrations averaged")->check(kPositive);
  e->add_option("--torso-positions", te.torso_positions, "Head calibrations averaged (1-12)")
      ->check(CLI::Range(1, 12));
  e->add_option("--frames", te.frames_per_pose, "Tracker frames averaged per pose")
      ->check(kPositive);
  return {{c, [&tc] { return RunTrackerCalib(tc); }}, {e, [&te] { return RunTrackerErrors(te); }}};
}

Verb AddBuildModel(CLI::App& app, BuildModelOptions& o) {
  auto* bm = app.add_subcommand(
      "build-model",
      "Builds the hand model from the twin's view sequence (Ch. 4): view selection with the "
      "automatic cut-off (Alg. 2, 3, 7), metaview registration, origin by the closing test, "
      "evaluation against the synthetic model and the truth");
  AddScenario(bm, o.scenario);
  bm->add_option("--method", o.method, "fk-icp, sift, fpfh, shot or cshot")
      ->check(CLI::IsMember({"fk-icp", "sift", "fpfh", "shot", "cshot"}));
  bm->add_option("--sequence", o.sequence, "upright (19 views) or sideways (37 views)")
      ->check(CLI::IsMember({"upright", "sideways"}));
  bm->add_option("--model", o.model,
                 "auto (the larger subset), inner (max-depth series) or outer (min-depth series)")
      ->check(CLI::IsMember({"auto", "inner", "outer"}));
  bm->add_option("--views", o.views_dir, "Read the views saved by an earlier run from here")
      ->check(CLI::ExistingDirectory);
  bm->add_option("--pose", o.pose, "Scenario pose the hand turns about")->check(kNonNegative);
  bm->add_option("--max-correspondence-mm", o.max_correspondence_mm,
                 "Fine stage correspondence limit between a view and the model (mm)")
      ->check(kPositive);
  bm->add_option("--origin", o.origin,
                 "Origin written with the model: design (registered to the hand's design "
                 "geometry) or closing-test (Eq. 4.12, carries the FK error)")
      ->check(CLI::IsMember({"design", "closing-test"}));
  bm->add_option("--design-correspondence-mm", o.design_correspondence_mm,
                 "Correspondence limit of the model-to-design fit (mm)")
      ->check(kPositive);
  bm->add_option("--fine", o.fine, "Fine stage: gicp, point-to-point or point-to-plane")
      ->check(CLI::IsMember({"gicp", "point-to-point", "point-to-plane"}));
  bm->add_option("--consistency-tolerance-mm", o.consistency_tolerance_mm,
                 "A model pixel is consistent within this range of the synthetic model's (mm)")
      ->check(kPositive);
  bm->add_option("--max-inconsistent", o.max_inconsistent_percent,
                 "Visibility check (Alg. 7): inconsistent z-buffer pixels allowed, percent")
      ->check(CLI::Range(0.0, 100.0));
  bm->add_option("--out", o.out_dir, "Output folder");
  return {bm, [&o] { return RunBuildModel(o); }};
}

// The campaign's options as given; their overrides are typed once parsed.
struct CampaignArgs {
  CampaignOptions options;
  std::vector<std::string> methods;
  std::string target, bounds;
  double tolerance_mm = 0.0, tolerance_deg = 0.0;

  CampaignOptions Resolved() const {
    CampaignOptions o = options;
    for (const std::string& m : methods) o.overrides.methods.push_back(*ParseMethod(m));
    if (!target.empty()) {
      o.overrides.target =
          target == "design" ? RegistrationTarget::kDesign : RegistrationTarget::kModel;
    }
    if (!bounds.empty()) {
      o.overrides.bounds = bounds == "max" ? BoundEstimator::kMax : BoundEstimator::kModel;
    }
    o.overrides.tolerance_t = tolerance_mm * 1e-3;
    o.overrides.tolerance_theta = tolerance_deg * kDeg;
    return o;
  }
};

Verb AddCampaign(CLI::App& app, CampaignArgs& a) {
  CampaignOptions& o = a.options;
  auto* cp = app.add_subcommand(
      "campaign",
      "Verification campaign (Ch. 6-7): random poses, the full error-identification pipeline "
      "per method, fitness rejection, bounds (Eq. 7.1) against the twin's true bounds, verdict");
  AddScenario(cp, o.scenario);
  cp->add_option("--out", o.out_dir, "Output folder (default: out/<scenario>/campaign)");
  cp->add_option("--model", o.model_dir, "build-model output folder with model_tcp.pcd");
  cp->add_option("--methods", a.methods,
                 "Methods: fk-icp sift fpfh shot cshot (default: the scenario's verification)")
      ->check(CLI::IsMember({"fk-icp", "sift", "fpfh", "shot", "cshot"}));
  cp->add_option("--target", a.target,
                 "Register to the built model (model) or the hand's design geometry (design)")
      ->check(CLI::IsMember({"model", "design"}));
  cp->add_option("--bounds", a.bounds,
                 "Bounds the verdict judges: model (the identified error model at every pose) "
                 "or max (Eq. 7.1 on the measured tuples); default: the scenario's")
      ->check(CLI::IsMember({"model", "max"}));
  cp->add_option("--poses", o.overrides.poses,
                 "Random poses (default: the scenario's verification)")
      ->check(kPositive);
  cp->add_option("--threads", o.threads,
                 "Poses processed in parallel, each with its own twin and renderer (default: "
                 "the machine's cores); the results do not depend on it")
      ->check(kPositive);
  cp->add_option("--dataset", o.dataset_dir,
                 "Replay a recorded dataset (twinbench record, or a robot's) instead of rendering "
                 "the twin: its samples are the poses")
      ->check(CLI::ExistingDirectory);
  cp->add_flag("--skip-bad-samples", o.skip_bad_samples,
               "With --dataset: skip a bad sample with a warning (listed in summary.json and the "
               "report) instead of stopping with exit 2")
      ->needs("--dataset");
  cp->add_option("--pictures", o.pictures,
                 "Poses the report shows with the hand model drawn at the FK guess and at the "
                 "registered pose (the largest errors; 0: none)")
      ->check(CLI::NonNegativeNumber);
  cp->add_flag("--resume", o.resume, "Keep the poses already in poses.jsonl");
  cp->add_flag("--verify", o.verify, "Exit with 3 when the verdict fails");
  cp->add_flag("--verbose", o.verbose, "Print every tracker target calibration");
  cp->add_option("--tolerance-mm", a.tolerance_mm, "Verdict: bound tolerance (mm)")
      ->check(kPositive);
  cp->add_option("--tolerance-deg", a.tolerance_deg, "Verdict: bound tolerance (deg)")
      ->check(kPositive);
  return {cp, [&a] { return RunCampaign(a.Resolved()); }};
}

std::vector<Verb> AddFileVerbs(CLI::App& app, RegisterOptions& o, StereoOptions& so,
                               CalibrateTargetOptions& co, TargetLogOptions& to,
                               FilesBenchOptions& fo) {
  auto* r = app.add_subcommand(
      "register",
      "Register two point clouds from files (PCD ascii / binary / binary_compressed, PLY, XYZ "
      "text) by one of the thesis's methods or a fine residual alone: the transform target <- "
      "source, fitness, RMSE, inliers, convergence; exit 0 converged, 3 not, 2 bad input");
  r->add_option("SOURCE", o.source, "The cloud to move")->required();
  r->add_option("TARGET", o.target, "The cloud to move it onto")->required();
  r->add_option("--method", o.method,
                "fk-icp, sift, fpfh, shot, cshot (a coarse stage, then the fine one), or "
                "point-to-point, point-to-plane, gicp (the fine stage alone with that residual; "
                "default: fk-icp, the fine stage from --init with the config's residual)");
  r->add_option("--init", o.init,
                "The initial guess target <- source: 16 numbers (4x4, row-major) or 6 (x y z m, "
                "roll pitch yaw deg); default identity")
      ->expected(6, 16);
  r->add_option("--config", o.config,
                "A YAML file with registration: settings (the scenario's keys; a scenario file "
                "will do)")
      ->check(CLI::ExistingFile);
  r->add_option("--out", o.out_dir, "Output folder (default: out/register)");
  r->add_option("--threads", o.threads, "Threads of the fine stage (default: the cores)")
      ->check(kPositive);
  auto* bench = app.get_subcommand("bench");
  auto* bf = bench->add_subcommand(
      "files",
      "register end to end on two clouds read from files (default 50k points) beside the "
      "library call on the clouds in memory, and every format's write and read speed");
  bf->add_option("CLOUD", fo.cloud,
                 "A point cloud file the clouds are made from (e.g. a built "
                 "model's model_tcp.pcd)")
      ->required()
      ->check(CLI::ExistingFile);
  bf->add_option("--points", fo.points, "Points per cloud")->check(kPositive);
  bf->add_option("--repeats", fo.repeats, "Timed runs (median)")->check(kPositive);
  bf->add_option("--out", fo.out_dir, "Folder for the files (default: out/bench_files)");
  auto* st = app.add_subcommand(
      "stereo",
      "The perception chain on a stereo pair from files: rectified first when the camera file "
      "declares distortion or an unrectified rig, disparity, depth and cloud (16-bit PNGs, "
      "false-colour previews, PCD / PLY), the perception: filters");
  st->add_option("LEFT", so.left, "Left image (PNG etc., 8- or 16-bit, grey or colour)")
      ->required();
  st->add_option("RIGHT", so.right, "Right image")->required();
  st->add_option("--camera", so.camera,
                 "Camera file: image_size and cameras (left, right, right_in_left, rectified) "
                 "as in a dataset.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  st->add_option("--config", so.config,
                 "A YAML file with perception: settings (the scenario's keys; a scenario file "
                 "will do)")
      ->check(CLI::ExistingFile);
  st->add_option("--out", so.out_dir, "Output folder (default: out/stereo)");
  auto* ct = app.add_subcommand(
      "calibrate-target",
      "The tracker target calibration of Sec. 5.2 on a recording of a target while one joint "
      "turns (its axis) or two turn through a grid: centre of rotation by HSE, HSA, SFE and SFA, "
      "axes of rotation, the joint frame (Alg. 6) and the target's mounting, with residuals and "
      "spreads");
  ct->add_option("LOG", co.log, "Calibration log CSV (README \"Target calibration logs\")")
      ->required()
      ->check(CLI::ExistingFile);
  ct->add_option("--frame", co.frame, "The target's columns' name")->required();
  ct->add_option("--joints", co.joints,
                 "The joint that turns (a hinge: its axis), or the two: outer (z), inner (Alg. 6)")
      ->required()
      ->expected(1, 2);
  ct->add_option("--inner-axis", co.inner_axis,
                 "The inner joint's axis in the joint frame: x (a hand), y (a pan-tilt head)");
  ct->add_option("--method", co.method,
                 "The CoR the frame is built on: HSE, HSA, SFE, SFA (default: the config's "
                 "calibration.cor_method, SFE)");
  ct->add_option("--config", co.config,
                 "A YAML file with calibration: settings (the scenario's keys; a scenario file "
                 "will do)")
      ->check(CLI::ExistingFile);
  ct->add_option("--truth", co.truth, "target-log's truth.json, to compare with")
      ->check(CLI::ExistingFile);
  ct->add_option("--out", co.out_dir, "Output folder (default: out/calibrate_target)");
  auto* tl = app.add_subcommand(
      "target-log",
      "The twin's tracker target calibration grids (hand, head) as calibration logs, with "
      "truth.json (the true mountings and the twin's own estimates), for calibrate-target");
  AddScenario(tl, to.scenario);
  tl->add_option("--out", to.out_dir, "Output folder (default: out/<scenario>/target_log)");
  return {{r, [&o] { return RunRegister(o); }},
          {st, [&so] { return RunStereo(so); }},
          {ct, [&co] { return RunCalibrateTarget(co); }},
          {tl, [&to] { return RunTargetLog(to); }},
          {bf, [&fo] { return RunFilesBench(fo); }}};
}

Verb AddRecord(CLI::App& app, RecordOptions& o) {
  auto* r = app.add_subcommand(
      "record",
      "The campaign's acquisition on the twin written as a dataset (the same poses, seeds, noise "
      "and tracker measurements as campaign draws, with the truth), for campaign --dataset");
  AddScenario(r, o.scenario);
  r->add_option("--out", o.out_dir, "Dataset folder (default: out/<scenario>/dataset)");
  r->add_option("--poses", o.poses, "Poses (default: the scenario's verification)")
      ->check(kPositive);
  r->add_option("--model", o.model_dir, "build-model output folder with model_tcp.pcd");
  r->add_option("--threads", o.threads, "Poses rendered in parallel (default: the cores)")
      ->check(kPositive);
  r->add_option("--distortion", o.distortion,
                "Simulate real cameras: both cameras' distortion, 5 (plumb-bob k1 k2 p1 p2 k3) or "
                "8 (rational) coefficients")
      ->expected(5, 8);
  r->add_option("--right-rotation-deg", o.right_rotation_deg,
                "Simulate real cameras: the right camera turned by rx ry rz (deg)")
      ->expected(3);
  return {r, [&o] { return RunRecord(o); }};
}

std::vector<Verb> AddSweepAndRecover(CLI::App& app, DepthSweepOptions& ds, RecoverOptions& rc) {
  auto* d = app.add_subcommand(
      "depth-sweep",
      "The TCP along the sensor's line of sight 0.20-0.60 m in 2 cm steps (Sec. 6.3): each "
      "method's registration error against the truth, and the stable range");
  AddScenario(d, ds.scenario);
  d->add_option("--out", ds.out_dir, "Output folder (default: out/<scenario>/depth_sweep)");
  d->add_option("--model", ds.model_dir, "build-model output folder");
  auto* r = app.add_subcommand(
      "recover",
      "Attribute a campaign's TCP errors to joints (body Jacobian, Ch. 8) and identify the "
      "scenario's chosen parameters (joint offsets, stiffness, docking, extrinsics, link "
      "lengths) from the registration, the tracker and the truth, against the injected truth");
  AddScenario(r, rc.scenario);
  r->add_option("--out", rc.out_dir, "Output folder (default: out/<scenario>/recover)");
  r->add_option("--campaign", rc.campaign_dir,
                "A finished campaign folder to read (default: run the scenario's campaign, "
                "resuming out/<scenario>/campaign)")
      ->check(CLI::ExistingDirectory);
  r->add_option("--threads", rc.threads, "Threads of the campaign it runs")->check(kPositive);
  r->add_flag("--fresh", rc.fresh, "Run the scenario's campaign anew instead of resuming it");
  r->add_option("--dataset", rc.dataset_dir,
                "Replay a recorded dataset as the campaign it identifies from")
      ->check(CLI::ExistingDirectory);
  r->add_flag("--skip-bad-samples", rc.skip_bad_samples,
              "With --dataset: skip a bad sample with a warning instead of stopping with exit 2")
      ->needs("--dataset");
  r->add_flag("--verbose", rc.verbose, "Print every tracker target calibration");
  r->add_flag("--verify", rc.verify,
              "Exit with 3 when the verdict fails: a judged parameter outside the scenario's "
              "tolerance, the held-out error too large, or the model's adequacy not what "
              "identification.expect says");
  return {{d, [&ds] { return RunDepthSweep(ds); }}, {r, [&rc] { return RunRecover(rc); }}};
}

Verb AddStudy(CLI::App& app, StudyOptions& o) {
  auto* st = app.add_subcommand(
      "study",
      "A Monte Carlo study over many twins drawn from a study file's distributions: each "
      "twin's campaign, recover and tracker-log identification, aggregated (verdicts against "
      "the truth, bounds against the true bounds, 95 % interval coverage); on threads, or "
      "under mpirun / srun on MPI ranks");
  st->add_option("study", o.study, "Study YAML (scenarios/README.md, \"Study files\")")
      ->required()
      ->check(CLI::ExistingFile);
  st->add_option("--out", o.out_dir, "Output folder (default: out/<study>/study)");
  st->add_option("--model", o.model_dir,
                 "build-model output folder (default: the base scenario's, built if missing)")
      ->check(CLI::ExistingDirectory);
  st->add_flag("--resume", o.resume,
               "Continue a killed study: the twins in twins.jsonl are kept, the rest run");
  st->add_option("--threads", o.threads,
                 "Twins side by side on this process (default: the cores; 1 per MPI rank)")
      ->check(kPositive);
  return {st, [&o] { return RunStudy(o); }};
}

struct IdentifyArgs {
  IdentifyOptions identify;
  TrackerLogOptions tracker_log;
  std::vector<double> payload_offset_m;
  SynthLogOptions synth_log;
};

std::vector<Verb> AddIdentify(CLI::App& app, IdentifyArgs& a) {
  auto* id = app.add_subcommand(
      "identify",
      "Kinematic identification of any robot from its URDF and a measurement log (joint "
      "positions, tracker markers or targets): a ladder of models, each fitted (Ceres LM) and "
      "k-fold cross-validated; identify.json, residuals.csv, report.html and the calibrated URDF");
  id->add_option("config", a.identify.config, "Identify config YAML")
      ->required()
      ->check(CLI::ExistingFile);
  id->add_option("--log", a.identify.log, "Measurement log CSV (default: the config's log)")
      ->check(CLI::ExistingFile);
  id->add_option("--truth", a.identify.truth,
                 "Truth sidecar JSON of a written log (default: the config's truth)")
      ->check(CLI::ExistingFile);
  id->add_option("--out", a.identify.out_dir, "Output folder (default: out/<config>/identify)");
  TrackerLogOptions& t = a.tracker_log;
  auto* tl = app.add_subcommand(
      "tracker-log",
      "The twin at random configurations measured by its simulated tracker: a measurement log "
      "(occlusions as empty cells), the injected truth (truth.json) and an identify config");
  AddScenario(tl, t.scenario);
  tl->add_option("--samples", t.samples, "Random configurations")->check(CLI::Range(1, 1000000));
  tl->add_option("--out", t.out_dir, "Output folder (default: out/<scenario>/tracker_log)");
  tl->add_option("--frames", t.frames, "Tracker frames averaged per configuration")
      ->check(CLI::Range(1, 1000));
  tl->add_option("--torso-range-deg", t.torso_range_deg, "Torso yaw drawn in [-range, range] (deg)")
      ->check(CLI::Range(0.0, 180.0));
  tl->add_option(
        "--payload-kg", t.payload_kg,
        "Payload per configuration drawn in [0, this] (kg; the torque sensors see it; default 20)")
      ->check(CLI::Range(0.0, 20.0));
  tl->add_option("--payload-offset-m", a.payload_offset_m,
                 "Payload position in the TCP frame (m; default 0.2 0.2 0.1)")
      ->expected(3);
  SynthLogOptions& s = a.synth_log;
  auto* sl = app.add_subcommand(
      "synth-log",
      "A measurement log of any robot from an identify config: the calibration model at drawn "
      "errors of every group of its ladder, tracker noise and occlusions; log.csv, truth.json "
      "and identify.yaml");
  sl->add_option("config", s.config, "Identify config YAML (its log is not read)")
      ->required()
      ->check(CLI::ExistingFile);
  sl->add_option("--samples", s.samples, "Samples")->check(CLI::Range(1, 1000000));
  sl->add_option("--seed", s.seed, "Seed of the errors, configurations and noise");
  sl->add_option("--noise-mm", s.noise_mm, "Tracker noise per axis (mm)")->check(kNonNegative);
  sl->add_option("--noise-deg", s.noise_deg, "Tracker noise per axis (deg)")->check(kNonNegative);
  sl->add_option("--occlusion", s.occlusion, "Probability that a frame is not seen")
      ->check(CLI::Range(0.0, 0.95));
  sl->add_option("--perturbation", s.perturbation, "Scale of the drawn errors")
      ->check(kNonNegative);
  sl->add_option("--out", s.out_dir, "Output folder (default: out/<config>/synth_log)");
  return {{id, [&a] { return RunIdentifyVerb(a.identify); }},
          {tl,
           [&a] {
             if (a.payload_offset_m.size() == 3) {
               a.tracker_log.payload_offset = Eigen::Vector3d(
                   a.payload_offset_m[0], a.payload_offset_m[1], a.payload_offset_m[2]);
             }
             return RunTrackerLog(a.tracker_log);
           }},
          {sl, [&a] { return RunSynthLog(a.synth_log); }}};
}

// The first line of CLI11's message: what was wrong, without the usage it appends.
std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

}  // namespace

int RunCommandLine(int argc, char** argv) {
  // Over a file size limit (ulimit -f) a write fails with EFBIG and is reported as an error
  // naming the file, instead of SIGXFSZ ending the run unannounced.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{
      "twinbench: a digital-twin test bench that verifies a humanoid robot's arm kinematics "
      "by 3D registration of stereo point clouds of its hand"};
  app.require_subcommand(1);
  RenderOptions render;
  BenchOptions bench;
  RegistrationBenchOptions reg_bench;
  IdentifyBenchOptions identify_bench;
  ReplayBenchOptions replay_bench;
  PipelineBenchOptions pipeline_bench;
  FeatureEvalOptions feature;
  PerceptionEvalOptions perception;
  CalibStudyOptions calib;
  TrackerCalibOptions tcal;
  TrackerErrorsOptions terr;
  BuildModelOptions model;
  CampaignArgs campaign;
  DepthSweepOptions sweep;
  RecoverOptions recover;
  IdentifyArgs identify;
  RecordOptions record;
  RegisterOptions register_options;
  FilesBenchOptions files_bench;
  StereoOptions stereo;
  CalibrateTargetOptions calibrate_target;
  TargetLogOptions target_log;
  StudyOptions study;
  std::vector<Verb> verbs = {AddRender(app, render)};
  for (auto& group :
       {AddBench(app, bench, reg_bench, identify_bench, replay_bench, pipeline_bench),
        AddEvaluations(app, feature, perception, calib), AddTracker(app, tcal, terr),
        std::vector<Verb>{AddBuildModel(app, model)},
        std::vector<Verb>{AddCampaign(app, campaign), AddRecord(app, record)},
        AddSweepAndRecover(app, sweep, recover), AddIdentify(app, identify),
        AddFileVerbs(app, register_options, stereo, calibrate_target, target_log, files_bench),
        std::vector<Verb>{AddStudy(app, study)}}) {
    verbs.insert(verbs.end(), group.begin(), group.end());
  }
  if (argc > 1 && argv[1][0] != '-') {
    const std::vector<CLI::App*> subs = app.get_subcommands({});
    std::string known;
    for (const CLI::App* sub : subs) known += (known.empty() ? "" : ", ") + sub->get_name();
    if (std::none_of(subs.begin(), subs.end(),
                     [&](const CLI::App* sub) { return sub->get_name() == argv[1]; })) {
      std::fprintf(stderr, "twinbench: unknown verb '%s' (the verbs: %s)\n", argv[1],
                   known.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr,
                 "twinbench: %s\n(twinbench --help lists the verbs, twinbench VERB --help "
                 "their options)\n",
                 FirstLine(e.what()).c_str());
    return 2;
  }
  try {
    for (const Verb& v : verbs) {
      if (*v.command) return v.run();
    }
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "twinbench: scenario error: %s\n", e.what());
    return 2;
  } catch (const RecordError& e) {
    std::fprintf(stderr, "twinbench: unreadable record: %s\n", e.what());
    return 2;
  } catch (const UrdfError& e) {
    std::fprintf(stderr, "twinbench: bad URDF: %s\n", e.what());
    return 2;
  } catch (const MeasurementLogError& e) {
    std::fprintf(stderr, "twinbench: bad measurement log: %s\n", e.what());
    return 2;
  } catch (const DatasetError& e) {
    std::fprintf(stderr, "twinbench: bad dataset: %s\n", e.what());
    return 2;
  } catch (const IdentifyInputError& e) {
    std::fprintf(stderr, "twinbench: input error: %s\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "twinbench: input error: %s\n", e.what());
    return 2;
  } catch (const CloudFileError& e) {
    std::fprintf(stderr, "twinbench: bad point cloud file: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "twinbench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace twinbench
