// twinbench campaign: the verification campaign of Ch. 6-7 on the twin, a front end over
// tools/engine/campaign_engine.hpp. Each pose's record is appended to poses.jsonl as soon as
// it is done; a resume keeps the poses already there.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "tools/campaign_output.hpp"
#include "tools/campaign_pictures.hpp"
#include "tools/campaign_report.hpp"
#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/engine/pose_log.hpp"
#include "tools/engine/schema.hpp"

namespace twinbench {
namespace {

// A resume against a campaign made otherwise would mix poses of two campaigns: refused.
// Writes this campaign's fingerprint (campaign.json).
void CheckResume(const CampaignSettings& s, const CampaignOptions& o) {
  const std::filesystem::path fingerprint_file = s.out_dir / "campaign.json";
  const std::filesystem::path jsonl = s.out_dir / "poses.jsonl";
  const nlohmann::json fingerprint = CampaignFingerprint(s);
  if (o.resume && std::filesystem::exists(fingerprint_file)) {
    nlohmann::json before;
    try {
      before = ParseJsonFile(fingerprint_file.string());
    } catch (const RecordError& e) {
      throw std::runtime_error(std::string(e.what()) + "; " + o.rerun_hint);
    }
    if (const auto key = FingerprintMismatch(before, fingerprint)) {
      throw std::runtime_error(s.out_dir.string() + ": its poses were made with another " + *key +
                               " than this run's; " + o.rerun_hint + " (or use another --out)");
    }
  } else if (o.resume && std::filesystem::exists(jsonl)) {
    throw std::runtime_error(
        s.out_dir.string() +
        ": poses without a campaign.json (an older campaign): " + o.rerun_hint);
  }
  WriteJsonFile(fingerprint_file, fingerprint);
}

// The pose indices of the campaign not done yet.
std::vector<int> PendingPoses(int poses, const std::map<int, PoseRecord>& done) {
  std::vector<int> pending;
  for (int i = 0; i < poses; ++i) {
    if (!done.count(i)) pending.push_back(i);
  }
  return pending;
}

}  // namespace

CampaignRun RunCampaignJob(const CampaignOptions& o) {
  // A replay: the recorded samples are the campaign's poses, read before anything is written.
  std::optional<DatasetInfo> dataset;
  std::vector<SkippedSample> skipped;
  CampaignOverrides overrides = o.overrides;
  if (!o.dataset_dir.empty()) {
    dataset = ReadDatasetInfo(o.dataset_dir);
    // Every sample checked before anything is written (the bad ones skipped when asked);
    // without the truth (a real robot's recording: no truth.json, or not in every sample)
    // the evaluation judges what it can.
    const DatasetCheck check =
        CheckDatasetSamples(*dataset, DatasetNominal(*dataset), o.skip_bad_samples);
    skipped = check.skipped;
    for (const SkippedSample& k : skipped) {
      std::fprintf(stderr, "warning: skipped a bad sample: %s\n", k.reason.c_str());
    }
    if (!skipped.empty()) {
      std::printf("%s: %zu bad sample%s skipped (--skip-bad-samples), %zu replayed\n",
                  dataset->dir.string().c_str(), skipped.size(), skipped.size() == 1 ? "" : "s",
                  dataset->poses.size());
    }
    const int with_truth = check.with_truth;
    if (with_truth < static_cast<int>(dataset->poses.size())) {
      std::printf("%s: %d of %zu samples have the truth: the campaign is evaluated without it\n",
                  dataset->dir.string().c_str(), with_truth, dataset->poses.size());
    }
    overrides.poses = dataset->poses.back() + 1;
  }
  CampaignSettings settings =
      ResolveCampaignSettings(o.scenario, overrides, o.out_dir, o.model_dir);
  if (dataset) {
    settings.dataset = std::filesystem::absolute(dataset->dir).lexically_normal().string();
    // The recording's robot, not the scenario's: its URDF, nominal model and stiffness.
    UseDatasetRobot(*dataset, settings.scenario, settings.robot);
  }
  const VerificationConfig& vc = settings.verification();
  const std::filesystem::path out = settings.out_dir;
  std::filesystem::create_directories(out);
  std::printf("twinbench campaign %s -> %s (%d poses%s, methods", settings.scenario.path.c_str(),
              out.string().c_str(), dataset ? static_cast<int>(dataset->poses.size()) : vc.poses,
              dataset ? (" replayed from " + dataset->dir.string()).c_str() : "");
  for (RegistrationMethod m : vc.methods) std::printf(" %s", MethodName(m));
  std::printf(")\n");
  const PointCloud target = LoadRegistrationTarget(settings, [&] {
    std::printf("no hand model at %s: building it first\n", settings.model_dir.string().c_str());
  });
  CheckResume(settings, o);
  // summary.json says the campaign is finished: it goes before a pose is added and comes
  // back last, after errors.csv and the report, so that a run killed or stopped by a full
  // disk on the way leaves no summary for `recover --campaign` to take as finished.
  std::filesystem::remove(out / "summary.json");

  // Resume: the poses already in poses.jsonl are kept and not redone; a torn last line (a
  // crash while it was written) is cut off and its pose redone.
  PoseLog log(out / "poses.jsonl", o.resume);
  if (log.torn_bytes() > 0) {
    std::printf("resume: cut off a torn last line of %s (%zu bytes); its pose is redone\n",
                log.file().string().c_str(), log.torn_bytes());
  }
  std::map<int, PoseRecord> done = o.resume ? ReadPoseLog(log.file()) : std::map<int, PoseRecord>{};
  if (o.resume) std::printf("resume: %zu poses already done\n", done.size());
  std::vector<int> pending = PendingPoses(vc.poses, done);
  if (dataset) {
    pending.clear();
    for (int i : dataset->poses) {
      if (!done.count(i)) pending.push_back(i);
    }
  }

  if (dataset) {
    // Real cameras: undistorted and rectified before matching; how well, on the first sample.
    if (const std::optional<StereoRectification> rect = DatasetRectification(*dataset)) {
      const RectificationCheck check = CheckDatasetRectification(*dataset, *rect);
      std::printf(
          "cameras rectified (distortion %s / %s): rectified f %.2f px, baseline %.5f m; "
          "row offsets of %d ORB matches on pose %d: median %.2f px, p95 %.2f px (as "
          "recorded: median %.2f px, p95 %.2f px)\n",
          dataset->left.distortion_model.c_str(), dataset->right.distortion_model.c_str(),
          rect->camera.fx, rect->baseline, check.after.matches, check.pose, check.after.median_dy,
          check.after.p95_dy, check.before.median_dy, check.before.p95_dy);
    }
  }
  // The tracker's targets are calibrated on a thread of their own while the poses run.
  CampaignContext context = PrepareCampaign(settings, target, !pending.empty() && !dataset,
                                            /*alongside=*/true);
  if (dataset && vc.tracker && dataset->tracker_calibration) {
    // The recording's tracker calibration (the live campaign calibrates its own).
    Calibrations cal;
    cal.T_headtarget_J = dataset->tracker_calibration->first;
    cal.T_handtarget_tcp = dataset->tracker_calibration->second;
    cal.log.push_back("tracker targets: the calibration recorded in " +
                      (dataset->dir / "dataset.yaml").string());
    context.tracker = std::move(cal);
  }
  PrintPreparation(context, o.verbose);
  // The images of the poses the report's pictures may show, kept as the poses finish.
  const RegistrationMethod first_method = vc.methods.front();
  PictureFrames frames(first_method, o.pictures);
  const int threads = CampaignThreads(o.threads, pending.size());
  std::printf("%zu pose%s to process on %d thread%s\n", pending.size(),
              pending.size() == 1 ? "" : "s", threads, threads == 1 ? "" : "s");
  const auto on_pose = [&](const PoseRecord& r, const PoseProgress& p) {
    log.Append(r);
    done.emplace(r.pose, r);
    if (p.acquisition) frames.Offer(r, *p.acquisition);
    PrintPoseProgress(r, p, vc.methods.front());
  };
  const PoseRunStats stats =
      dataset ? RunCampaignPoses(context, DatasetSources(*dataset), pending, o.threads, on_pose)
              : RunCampaignPoses(context, pending, o.threads, on_pose);
  if (context.tracker_pending.valid()) {
    FinishTrackerCalibration(context);
    PrintTrackerCalibration(context, o.verbose);
  }

  CampaignRun run{settings, {}, {}};
  for (auto& [i, r] : done) run.records.push_back(std::move(r));
  run.result = EvaluateCampaign(run.records, settings);
  run.result.run = {stats.wall_s, stats.processed, stats.threads};
  run.result.pose_design = context.design;
  run.result.skipped_samples = skipped;
  if (run.result.tracker) {
    run.result.tracker->calibration_failure = context.tracker_failure;
    // A replay made no calibration (it used the recorded one): none to report.
    if (!dataset) run.result.tracker->calibration = CalibrationReport(context);
  }
  WriteErrorsCsv(out / "errors.csv", run.result, run.records);
  // The report's pictures: the model drawn at FK and where the first method put it, on the
  // images kept from the run (a resumed pose's acquired again: the same images, its draws
  // depending on its index only).
  std::filesystem::remove_all(out / "pictures");
  std::vector<PosePicture> pictures;
  if (o.pictures > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    pictures = WritePosePictures(out, dataset ? DatasetSources(*dataset) : TwinSources(context),
                                 &frames, ChoosePicturePoses(run.records, first_method, o.pictures),
                                 run.records, target, first_method);
    std::printf("%zu picture%s of the worst poses in %.2f s (pictures/)\n", pictures.size(),
                pictures.size() == 1 ? "" : "s",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  WriteCampaignReport(out, run.result, run.records, settings.scenario, pictures);
  WriteJsonFile(out / "summary.json", ToJson(run.result));
  PrintCampaignResult(run.result, vc.methods, stats, out);
  return run;
}

int RunRecord(const RecordOptions& o) {
  CampaignOverrides overrides;
  overrides.poses = o.poses;
  const CampaignSettings settings =
      ResolveCampaignSettings(o.scenario, overrides, o.out_dir, o.model_dir);
  const VerificationConfig& vc = settings.verification();
  const std::filesystem::path out = o.out_dir.empty() ? settings.out_dir.parent_path() / "dataset"
                                                      : std::filesystem::path(o.out_dir);
  std::printf("twinbench record %s -> %s (%d poses, %d frames each)\n",
              settings.scenario.path.c_str(), out.string().c_str(), vc.poses, vc.frames_per_pose);
  const PointCloud target = LoadRegistrationTarget(settings, [&] {
    std::printf("no hand model at %s: building it first\n", settings.model_dir.string().c_str());
  });
  const CampaignContext context = PrepareCampaign(settings, target, true);
  PrintPreparation(context, false);
  DatasetInfo info = TwinDatasetInfo(context, out,
                                     "twinbench record " + settings.scenario.path + " (seed " +
                                         std::to_string(settings.scenario.seed) + ")");
  std::filesystem::remove_all(out / "samples");
  WriteDatasetInfo(info);
  std::vector<int> poses;
  for (int i = 0; i < vc.poses; ++i) poses.push_back(i);
  // Real cameras, simulated: the twin's ideal images as a distorted pair whose right camera
  // is turned, declared in dataset.yaml (replayed, they are rectified back).
  if (!o.distortion.empty() && o.distortion.size() != 5 && o.distortion.size() != 8) {
    throw std::invalid_argument("record: --distortion takes 5 or 8 coefficients");
  }
  Eigen::Vector3d rot = Eigen::Vector3d::Zero();
  if (o.right_rotation_deg.size() == 3) {
    rot =
        Eigen::Vector3d(o.right_rotation_deg[0], o.right_rotation_deg[1], o.right_rotation_deg[2]);
  }
  const bool distort = !o.distortion.empty() || !rot.isZero(0.0);
  const CalibratedCamera raw{info.left.intrinsics, o.distortion};
  const Eigen::Matrix3d R_right =
      (Eigen::AngleAxisd(rot.x() * M_PI / 180, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(rot.y() * M_PI / 180, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(rot.z() * M_PI / 180, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  if (distort) {
    info.rectified = false;
    for (DatasetCamera* c : {&info.left, &info.right}) {
      c->distortion = o.distortion;
      c->distortion_model = o.distortion.empty()       ? "none"
                            : o.distortion.size() == 5 ? "plumb_bob"
                                                       : "rational";
    }
    info.T_left_right.linear() = R_right;
    WriteDatasetInfo(info);
  }
  // The rig's remap tables, made once (the ideal camera is the twin's).
  const DistortionMap left_map =
      distort ? MakeDistortionMap(info.left.intrinsics, raw, Eigen::Matrix3d::Identity())
              : DistortionMap{};
  const DistortionMap right_map =
      distort ? MakeDistortionMap(info.left.intrinsics, raw, R_right) : DistortionMap{};
  const PoseRunStats stats = AcquireCampaignPoses(
      context, poses, o.threads, [&](const PoseAcquisition& acquired, const PoseProgress& p) {
        PoseAcquisition a = acquired;
        if (distort) {
          for (HandView& v : a.frames) {
            v.frame.left_rgb = DistortImage(v.frame.left_rgb, left_map);
            v.frame.right_rgb = DistortImage(v.frame.right_rgb, right_map);
          }
        }
        WriteDatasetSample(info, a, /*truth=*/true);
        std::printf("  pose %3d recorded (%d/%d, %.1f s)\n", a.pose, p.done, p.total, p.elapsed_s);
        std::fflush(stdout);
      });
  std::printf("recorded %d poses in %.1f s on %d threads: %s\n", stats.processed, stats.wall_s,
              stats.threads, out.string().c_str());
  return 0;
}

int RunCampaign(const CampaignOptions& o) {
  const CampaignRun run = RunCampaignJob(o);
  return (o.verify && !run.result.pass) ? 3 : 0;
}

}  // namespace twinbench
