#include "tools/campaign_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

void PrintDesign(const PoseDesignReport& d) {
  std::printf(
      "pose design: %d of %d candidates (%d unreachable draws) for the fitted poses, in "
      "%.0f ms;\n  predicted standard errors, random poses -> designed (all candidates):\n",
      static_cast<int>(d.fitted_poses.size()), d.reachable, d.unreachable_draws, d.ms);
  for (const PoseDesignReport::Parameter& p : d.parameters) {
    const char* unit = p.id.group == ParameterGroup::kStiffness ? "%" : ParameterUnit(p.id);
    std::printf("    %-16s %9.4f -> %9.4f (%9.4f) %-3s%s\n", ParameterName(p.id).c_str(),
                p.se_random, p.se_designed, p.se_all_candidates, unit,
                p.in_criterion ? "" : "  not in the criterion");
  }
  std::printf("  criterion (sum of (se / tolerance)^2): %.3f -> %.3f\n", d.criterion_random,
              d.criterion_designed);
}

void PrintMethod(const MethodResult& m, const ErrorBounds& truth_bounds, bool truth,
                 const VerdictTolerances& tol) {
  const MethodVerdict& v = m.verdict;
  // Without the truth its columns are not known.
  const ErrorBounds none{0, NAN, NAN, NAN, NAN, NAN, NAN};
  const ErrorBounds& tb = truth ? truth_bounds : none;
  std::printf("  %-7s %7.1f%% %9.3f %9.3f %9.3f %9.3f %10.3f %11.3f %10.0f %9s\n",
              MethodName(m.method), v.success_percent, v.bounds.max_e_t * 1e3, tb.max_e_t * 1e3,
              v.bounds.max_e_theta / kDeg, tb.max_e_theta / kDeg,
              truth ? v.median_abs_e_t_difference * 1e3 : NAN,
              truth ? v.registration_error_max_t * 1e3 : NAN, m.mean_ms, v.pass ? "pass" : "FAIL");
  if (truth) {
    std::printf(
        "          rejected %d (threshold %.3g m^2): %zu of them right; kept but off by > %.1f "
        "mm: %zu\n",
        v.rejected, v.fitness_threshold, v.rejected_but_right_poses.size(), tol.bound_t * 1e3,
        v.kept_but_wrong_poses.size());
  } else {
    std::printf("          rejected %d (threshold %.3g m^2)\n", v.rejected, v.fitness_threshold);
  }
  for (const std::string& n : v.not_judged) std::printf("          not judged: %s\n", n.c_str());
  if (m.model) {
    std::printf(
        "          model-based bounds (error model fitted to the kept poses, rank %d of %d): "
        "max |e_t| %.3f mm, max e_theta %.3f deg\n",
        m.model->rank, m.model->parameters, m.model->bounds.max_e_t * 1e3,
        m.model->bounds.max_e_theta / kDeg);
  }
  for (const std::string& r : v.reasons) std::printf("          %s\n", r.c_str());
}

}  // namespace

std::optional<TrackerCalibrationReport> CalibrationReport(const CampaignContext& c) {
  if (!c.tracker) return std::nullopt;
  const Calibrations& cal = *c.tracker;
  TrackerCalibrationReport r;
  r.hand_calibrations = static_cast<int>(cal.hand.size());
  r.hand_reference_poses = r.hand_calibrations + cal.hand_rejected;
  r.head_calibrations = static_cast<int>(cal.head.size());
  r.head_torso_angles = r.head_calibrations + static_cast<int>(cal.head_failures.size());
  r.summary = CalibrationSummary(cal);
  for (const auto& f : cal.hand_failures) r.rejected.push_back("hand: " + f.failure);
  for (std::size_t k = 0; k < cal.head_failures.size(); ++k) {
    char torso[48];
    std::snprintf(torso, sizeof torso, "head, torso %.1f deg: ", cal.head_failed_torso_deg[k]);
    r.rejected.push_back(torso + cal.head_failures[k].failure);
  }
  return r;
}

void PrintPreparation(const CampaignContext& c, bool verbose) {
  const RegistrationPipelineSettings& reg = c.settings.scenario.registration;
  std::printf("target: %s, %zu points from %s; fine stage %s, d_max %.3f m\n",
              RegistrationTargetName(c.settings.verification().target), c.target_points,
              c.settings.model_dir.string().c_str(), FineResidualName(reg.fine.residual),
              reg.fine.max_correspondence_distance);
  if (c.tracker_pending.valid()) {
    std::printf("tracker targets: calibrating alongside the poses\n");
  } else {
    PrintTrackerCalibration(c, verbose);
  }
  if (c.design) PrintDesign(*c.design);
}

void PrintTrackerCalibration(const CampaignContext& c, bool verbose) {
  if (c.tracker) {
    if (verbose) PrintCalibrationLog(*c.tracker);
    if (c.tracker->hand.empty() && c.tracker->head.empty()) {
      // Not calibrated in this run: a replay's recorded calibration.
      for (const std::string& line : c.tracker->log) std::printf("%s\n", line.c_str());
    } else {
      std::printf("tracker targets calibrated in %.1f s:\n", c.tracker_seconds);
      for (const std::string& line : CalibrationSummary(*c.tracker)) {
        std::printf("  %s\n", line.c_str());
      }
    }
  }
  if (c.tracker_failure) {
    std::fflush(stdout);
    std::fprintf(stderr, "\nwarning: %s: the campaign goes on without the tracker\n",
                 c.tracker_failure->c_str());
  }
}

void PrintPoseProgress(const PoseRecord& r, const PoseProgress& p, RegistrationMethod first) {
  const MethodRecord* m = r.Method(first);
  const double est_mm = m && m->registered ? m->registered->error.e_t_mm : NAN;
  const double rate = p.done / p.elapsed_s;
  char truth[48] = "";
  if (r.truth) std::snprintf(truth, sizeof truth, " (true %.2f)", r.true_error.e_t_mm);
  std::printf("  [%d/%d] pose %d: %s |e_t| %.2f mm%s, %.2f poses/s, ETA %.0f s\n", p.done, p.total,
              r.pose, MethodName(first), est_mm, truth, rate, (p.total - p.done) / rate);
  std::fflush(stdout);
}

void PrintCampaignResult(const CampaignResult& r, const std::vector<RegistrationMethod>& order,
                         const PoseRunStats& stats, const std::filesystem::path& out) {
  std::printf("\n%d poses (%d processed now in %.1f s, %.2f s per pose; %d unreachable draws)\n",
              r.poses, stats.processed, stats.wall_s,
              stats.processed ? stats.wall_s / stats.processed : 0.0, stats.unreachable_draws);
  if (!r.skipped_samples.empty()) {
    std::printf("%zu bad sample%s skipped (not in the success rate or the bounds):",
                r.skipped_samples.size(), r.skipped_samples.size() == 1 ? "" : "s");
    for (const SkippedSample& k : r.skipped_samples) std::printf(" pose %d", k.pose);
    std::printf("\n");
  }
  if (r.truth) {
    std::printf("true bounds: max |e_t| %.3f mm, max e_theta %.3f deg\n",
                r.true_bounds.max_e_t * 1e3, r.true_bounds.max_e_theta / kDeg);
  } else {
    std::printf(
        "no truth (the recording has no truth.json): the true bounds, what the rejection "
        "got wrong and the registration's own error are not known; the bounds are judged "
        "against the tracker's where it saw the poses\n");
  }
  std::printf("\n  %-7s %8s %9s %9s %9s %9s %9s %10s %10s %9s\n", "method", "success", "max e_t",
              "true", "max e_th", "true", "med |de_t|", "reg err max", "mean ms", "verdict");
  for (RegistrationMethod m : order) {
    PrintMethod(*r.Method(m), r.true_bounds, r.truth, r.tolerances);
  }
  if (r.tracker) {
    const TrackerSummary& t = *r.tracker;
    if (r.truth) {
      std::printf(
          "\ntracker (Eq. 5.45-5.46, head joint frame): %d of %d poses seen; max |e_t| %.3f mm "
          "(true %.3f on the same poses), max e_theta %.3f deg (true %.3f); tracker TCP vs the "
          "true TCP max %.3f mm / %.3f deg\n",
          t.seen, r.poses, t.bounds.max_e_t * 1e3, t.true_bounds.max_e_t * 1e3,
          t.bounds.max_e_theta / kDeg, t.true_bounds.max_e_theta / kDeg, t.vs_truth_max_mm,
          t.vs_truth_max_deg);
    } else {
      std::printf(
          "\ntracker (Eq. 5.45-5.46, head joint frame): %d of %d poses seen; max |e_t| "
          "%.3f mm, max e_theta %.3f deg\n",
          t.seen, r.poses, t.bounds.max_e_t * 1e3, t.bounds.max_e_theta / kDeg);
    }
    if (t.calibration_failure) {
      std::printf("tracker not used: %s\n", t.calibration_failure->c_str());
    }
  }
  std::printf(
      "\nverdict: %s (bounds within %.1f mm / %.2f deg of the %s ones, success >= %.0f "
      "%%); results in %s (report.html)\n",
      r.pass ? "pass" : "FAIL", r.tolerances.bound_t * 1e3, r.tolerances.bound_theta / kDeg,
      r.truth ? "true" : "tracker's (widened by its own error)", r.tolerances.min_success_percent,
      out.string().c_str());
}

void WriteErrorsCsv(const std::filesystem::path& file, const CampaignResult& result,
                    const std::vector<PoseRecord>& records) {
  std::vector<std::vector<double>> rows;
  for (std::size_t m = 0; m < result.methods.size(); ++m) {
    const MethodResult& mr = result.methods[m];
    const std::vector<int>& rejected = mr.verdict.rejected_poses;
    for (const PoseRecord& p : records) {
      const MethodRecord* r = p.Method(mr.method);
      const std::optional<RegisteredTcp>& reg = r->registered;
      const bool kept = std::find(rejected.begin(), rejected.end(), p.pose) == rejected.end();
      rows.push_back({double(m), double(p.pose), reg ? reg->error.e_t_mm : NAN,
                      reg ? reg->error.e_theta_deg : NAN, p.true_error.e_t_mm,
                      p.true_error.e_theta_deg, reg ? reg->registration_error.e_t_mm : NAN,
                      reg ? reg->registration_error.e_theta_deg : NAN, r->fitness,
                      kept ? 1.0 : 0.0});
    }
  }
  WriteCsv(file.string(),
           {"method", "pose", "e_t_mm", "e_theta_deg", "true_e_t_mm", "true_e_theta_deg",
            "registration_error_mm", "registration_error_deg", "fitness", "kept"},
           rows);
}

}  // namespace twinbench
