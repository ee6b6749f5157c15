// What the recover verb prints and writes besides recover.json and the report.
#include "tools/recover_output.hpp"

#include <cmath>
#include <cstdio>

#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string Names(const std::vector<ParameterId>& ids) {
  std::string s;
  for (const ParameterId& id : ids) s += (s.empty() ? "" : ", ") + ParameterName(id);
  return s;
}

void PrintParameter(const ParameterResult& p, bool adequate) {
  const IdentifiedParameter& e = p.estimate;
  const ParameterJudgement& j = p.judgement;
  const double truth = j.truth ? *j.truth : NAN;
  const std::string coupled = Names(e.coupled_with);
  const std::string name = ParameterName(e.id);
  if (!e.identifiable) {
    std::printf("  %-18s %12s %10s %12.4f %10s %8s %s  not identifiable%s%s\n", name.c_str(), "-",
                "-", truth, "-", "", ParameterUnit(e.id), coupled.empty() ? "" : ", seen through ",
                coupled.c_str());
    return;
  }
  std::string note = coupled.empty() ? "" : "  absorbs " + coupled;
  if (j.undetermined) note = "  undetermined: std err over the tolerance";
  if (!adequate && coupled.empty() && j.truth) {
    char text[96];
    std::snprintf(text, sizeof text, "  off by %.4f: takes up unexplained error",
                  std::abs(e.value - truth));
    note = text;
  }
  std::printf("  %-18s %12.4f %10.4f %12.4f %10.4f %8s %s%s\n", name.c_str(), e.value,
              e.standard_error, truth, j.tolerance,
              !j.judged            ? "-"
              : j.within_tolerance ? "ok"
                                   : "OFF",
              ParameterUnit(e.id), note.c_str());
}

void PrintFit(const SourceFit& f, const RecoverResult& r, const CampaignResult& campaign,
              double outlier_sigmas) {
  std::printf(
      "  rank %d of %d, condition number %.3g, %d iterations%s in %.0f ms; RMS fit residual %.3f "
      "-> %.3f mm, %.3f -> %.3f deg\n",
      f.rank, f.chosen, f.condition_number, f.iterations, f.converged ? "" : " (not converged)",
      f.ms, f.rms_t_before * 1e3, f.rms_t_after * 1e3, f.rms_rot_before / kDeg,
      f.rms_rot_after / kDeg);
  for (const auto& o : f.outliers) {
    std::printf("  pose %d dropped as a gross outlier: its residual is %.1f sigmas (limit %.1f)\n",
                o.pose, o.sigmas, outlier_sigmas);
  }
  std::printf("  held out: mean |e_t| against the measurement %.3f -> %.3f mm",
              f.held_out_measurement_before * 1e3, f.held_out_measurement_after * 1e3);
  if (f.vs_truth) {
    std::printf(", against the truth %.3f -> %.3f mm\n", f.vs_truth->before * 1e3,
                f.vs_truth->after * 1e3);
  } else {
    std::printf(" (no truth to check against)\n");
  }
  if (f.vs_tracker) {
    std::printf(
        "  against the tracker at the %zu poses it saw (its nominal sensor frame): mean |e_t| "
        "%.3f -> %.3f mm\n",
        f.vs_tracker->per_pose.size(), f.vs_tracker->before * 1e3, f.vs_tracker->after * 1e3);
  }
  if (f.noise) {
    const Vector6d& sd = f.noise->sigma;
    std::printf(
        "  noise estimated from the fit (%s, %d re-weightings), sigma in the TCP frame: %.3f "
        "%.3f %.3f mm, %.3f %.3f %.3f deg\n",
        f.noise->full_covariance ? "full 6x6 covariance" : "diagonal", f.noise->reweightings,
        sd[0] * 1e3, sd[1] * 1e3, sd[2] * 1e3, sd[3] / kDeg, sd[4] / kDeg, sd[5] / kDeg);
  }
  const bool adequate = !r.adequacy || r.adequacy->adequate;
  if (r.adequacy && f.measurement_spread) {
    std::printf(
        "  the measurement's own error (spread about its mean, the twin's truth): %.3f mm, %.3f "
        "deg; unexplained by the model (its fit to the truth): %.3f mm, %.3f deg%s\n",
        f.measurement_spread->t * 1e3, f.measurement_spread->rot / kDeg, r.adequacy->rms_t * 1e3,
        r.adequacy->rms_rot / kDeg, adequate ? "" : ": the model cannot express the errors");
  }
  std::printf("  %-18s %12s %10s %12s %10s %8s\n", "parameter", "estimate", "std err", "true",
              "tolerance", "");
  for (const ParameterResult& p : f.parameters) PrintParameter(p, adequate);
  if (!f.undetermined.empty()) {
    std::printf("  not judged, undetermined (standard error over the tolerance): %s\n",
                Names(f.undetermined).c_str());
  }
  if (campaign.truth) {
    std::printf(
        "  model-based bounds (the identified model at all %d poses): max |e_t| %.3f mm (true "
        "%.3f), max e_theta %.3f deg (true %.3f)\n",
        campaign.poses, f.model_max_e_t * 1e3, campaign.true_bounds.max_e_t * 1e3,
        f.model_max_e_theta / kDeg, campaign.true_bounds.max_e_theta / kDeg);
  } else {
    std::printf(
        "  model-based bounds (the identified model at all %d poses): max |e_t| %.3f mm, max "
        "e_theta %.3f deg\n",
        campaign.poses, f.model_max_e_t * 1e3, f.model_max_e_theta / kDeg);
  }
}

void PrintDesign(const std::vector<DesignCheck>& rows, const PoseDesignReport& d) {
  std::printf(
      "\npose design (%d of %d candidates): standard errors predicted for random poses, for "
      "the design, and the registration's\n",
      static_cast<int>(d.fitted_poses.size()), d.candidates);
  for (const DesignCheck& c : rows) {
    const char* unit = c.id.group == ParameterGroup::kStiffness ? "%" : ParameterUnit(c.id);
    std::printf("  %-16s %9.4f %9.4f %9.4f %s (tolerance %.4f)\n", ParameterName(c.id).c_str(),
                c.se_random, c.se_designed, c.se_achieved ? *c.se_achieved : NAN, unit,
                c.tolerance);
  }
}

void PrintAttribution(const AttributionResult& a) {
  std::printf("\nattribution, %s (%zu poses): explained %% by joint offset / compliance alone\n",
              a.source.c_str(), a.poses.size());
  for (int i = 0; i < kArmDof; ++i) {
    std::printf("  joint %d: %6.1f %% (offset %.3f deg)  %6.1f %%\n", i + 1,
                100 * a.shares.offset[i], a.shares.offset_value[i] / kDeg,
                100 * a.shares.compliance[i]);
  }
}

}  // namespace

void PrintRecoverResult(const RecoverResult& r, const CampaignResult& campaign,
                        const Scenario& scenario) {
  const IdentificationConfig& ic = scenario.identification;
  if (!r.truth) {
    std::printf(
        "\nno truth in the recording: no truth source, model adequacy, judgement of the "
        "estimates or held-out check against the truth; the verdict judges the estimates' "
        "determination, the held-out poses against the measurement and the registration's fit "
        "against the tracker\n");
  }
  for (const SourceResult& s : r.sources) {
    std::printf("\n%s: %d poses to fit, %d held out\n", s.name.c_str(), s.fit_poses,
                s.held_out_poses);
    if (!s.identified) {
      IdentificationChoice choice = ic.settings.choice;
      if (s.source == MeasurementSource::kTracker) choice.Set(ParameterGroup::kExtrinsics, false);
      std::printf("  too few poses for %d parameters: not identified\n",
                  ChosenParameterCount(choice));
      continue;
    }
    PrintFit(*s.identified, r, campaign, ic.settings.outlier_sigmas);
  }
  if (r.pose_design && campaign.pose_design) PrintDesign(*r.pose_design, *campaign.pose_design);
  if (r.adequacy) {
    std::printf(
        "\nmodel adequacy (the chosen parameters fitted to the true TCPs): %.3f mm, %.3f deg "
        "unexplained (at most %.3f mm, %.3f deg): %s\n",
        r.adequacy->rms_t * 1e3, r.adequacy->rms_rot / kDeg, ic.rules.max_unexplained_t * 1e3,
        ic.rules.max_unexplained_rot / kDeg,
        r.adequacy->adequate ? "the model expresses the errors"
                             : "UNEXPLAINED residual: the errors include what the model cannot "
                               "express; its estimates are not recovered values");
  }
  for (const AttributionResult& a : r.attribution) PrintAttribution(a);
}

void WriteAttribution(const std::filesystem::path& out, const RecoverResult& r) {
  std::vector<std::vector<double>> rows;
  PlotSpec plot;
  plot.title = "share of the campaign's TCP errors one joint explains alone (Ch. 8)";
  plot.xlabel = "joint";
  plot.ylabel = "explained (%)";
  plot.extra = {"set boxwidth 0.2", "set style fill solid 0.6", "set xrange [0.5:7.5]",
                "set yrange [0:100]", "set xtics 1"};
  for (const AttributionResult& a : r.attribution) {
    const int s = a.source == "registration" ? 0 : 1;
    PlotSeries off{a.source + ": offset", {}, {}, "boxes"};
    PlotSeries com{a.source + ": compliance", {}, {}, "boxes"};
    for (int i = 0; i < kArmDof; ++i) {
      rows.push_back({double(s), double(i + 1), 100 * a.shares.offset[i],
                      a.shares.offset_value[i] / kDeg, 100 * a.shares.compliance[i]});
      off.x.push_back(i + 1 - 0.3 + 0.4 * s);
      off.y.push_back(std::max(0.0, 100 * a.shares.offset[i]));
      com.x.push_back(i + 1 - 0.1 + 0.4 * s);
      com.y.push_back(std::max(0.0, 100 * a.shares.compliance[i]));
    }
    plot.series.push_back(off);
    plot.series.push_back(com);
  }
  WriteCsv(
      (out / "attribution.csv").string(),
      {"source", "joint", "offset_explained_percent", "offset_deg", "compliance_explained_percent"},
      rows);
  if (!plot.series.empty()) Plot((out / "attribution").string(), plot);
}

}  // namespace twinbench
