#include "tools/recover_report.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tools/engine/output_file.hpp"
#include "tools/html.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string Pair(double before, double after, int digits) {
  return Num(before, digits) + " &rarr; " + Num(after, digits);
}

std::string Names(const std::vector<ParameterId>& ids) {
  std::string s;
  for (const ParameterId& id : ids) s += (s.empty() ? "" : ", ") + ParameterName(id);
  return s;
}

// What the verdict made of one parameter.
std::string ParameterVerdict(const ParameterResult& p) {
  const std::string coupled = Names(p.estimate.coupled_with);
  if (!p.estimate.identifiable) {
    return "not identifiable" + (coupled.empty() ? "" : ": seen through " + coupled);
  }
  if (p.judgement.judged) {
    return p.judgement.within_tolerance ? "<span class=\"pass\">ok</span>"
                                        : "<span class=\"fail\">OFF</span>";
  }
  if (!coupled.empty()) return "not judged: absorbs " + coupled;
  if (!p.judgement.truth) {
    return p.judgement.determined
               ? "not judged: no truth (determined: std err within the tolerance)"
               : "not judged: no truth (undetermined: std err over the tolerance)";
  }
  if (!p.judgement.determined) {
    return "not judged: undetermined (standard error over the tolerance)";
  }
  return "not judged: takes up unexplained error";
}

// One source's parameters: estimate, standard error, truth, error, tolerance and verdict.
std::string ParameterTable(const std::vector<ParameterResult>& params) {
  std::ostringstream h;
  h << "<table><tr><th>parameter</th><th>unit</th><th>estimate</th><th>std err</th><th>true</th>"
       "<th>|error|</th><th>tolerance</th><th>verdict</th></tr>\n";
  for (const ParameterResult& p : params) {
    const IdentifiedParameter& e = p.estimate;
    const double truth = p.judgement.truth ? *p.judgement.truth : NAN;
    const int digits = e.id.group == ParameterGroup::kStiffness ? 0 : 4;
    h << "<tr><td>" << Html(ParameterName(e.id)) << "</td><td>" << Html(ParameterUnit(e.id))
      << "</td><td>" << (e.identifiable ? Num(e.value, digits) : "&ndash;") << "</td><td>"
      << (e.identifiable ? Num(e.standard_error, digits) : "&ndash;") << "</td><td>"
      << Num(truth, digits) << "</td><td>"
      << (e.identifiable && p.judgement.truth ? Num(std::abs(e.value - truth), digits) : "&ndash;")
      << "</td><td>" << Num(p.judgement.tolerance, digits) << "</td><td>" << ParameterVerdict(p)
      << "</td></tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

// The held-out poses' TCP error against the truth, before and after each source's
// correction; the nominal errors of the first source's held-out poses stand for all.
PlotSpec HeldOutPlot(const RecoverResult& r) {
  PlotSpec held;
  held.title = "held-out poses: TCP error against the truth, before and after the correction";
  held.xlabel = "campaign pose";
  held.ylabel = "|e_t| (mm)";
  held.extra = {"set logscale y", "set key outside right"};
  bool nominal_drawn = false;
  for (const SourceResult& s : r.sources) {
    if (!s.identified || !s.identified->vs_truth || s.identified->vs_truth->per_pose.empty()) {
      continue;
    }
    PlotSeries before{"nominal model", {}, {}, "points pt 6"};
    PlotSeries after{s.name + ", corrected", {}, {}, "points"};
    for (const auto& p : s.identified->vs_truth->per_pose) {
      before.x.push_back(p.pose);
      before.y.push_back(std::max(1e-4, p.before * 1e3));
      after.x.push_back(p.pose);
      after.y.push_back(std::max(1e-4, p.after * 1e3));
    }
    if (!nominal_drawn) held.series.push_back(before);
    nominal_drawn = true;
    held.series.push_back(after);
  }
  return held;
}

std::string Reference(const std::optional<SourceFit::ReferenceCheck>& c) {
  if (!c) return "&ndash;";
  return Pair(c->before * 1e3, c->after * 1e3, 3) + " (" + std::to_string(c->per_pose.size()) +
         " poses)";
}

void SourcesTable(std::ostringstream& h, const RecoverResult& r) {
  h << "<h2>Sources</h2>\n<table><tr><th>source</th><th>poses fit / held out</th><th>rank</th>"
       "<th>condition</th><th>RMS fit mm</th><th>RMS fit deg</th><th>held out vs measurement "
       "mm</th><th>held out vs truth mm</th><th>vs tracker mm</th><th>measurement's own spread "
       "mm / deg</th><th>noise sigma (TCP frame) mm / deg</th><th>model bounds mm / "
       "deg</th></tr>\n";
  for (const SourceResult& s : r.sources) {
    h << "<tr><td>" << Html(s.name) << "</td><td>" << s.fit_poses << " / " << s.held_out_poses;
    if (s.identified && !s.identified->outliers.empty()) {
      h << "<br>dropped as gross outliers: pose";
      for (const auto& o : s.identified->outliers) {
        h << " " << o.pose << " (" << Num(o.sigmas, 1) << " sigmas)";
      }
    }
    h << "</td>";
    if (!s.identified) {
      h << "<td colspan=\"10\">too few poses: not identified</td></tr>\n";
      continue;
    }
    const SourceFit& f = *s.identified;
    std::string noise = "fixed sigmas";
    if (f.noise) {
      noise.clear();
      for (int k = 0; k < 3; ++k) noise += (k ? " " : "") + Num(f.noise->sigma[k] * 1e3);
      noise += " / ";
      for (int k = 3; k < 6; ++k) noise += (k > 3 ? " " : "") + Num(f.noise->sigma[k] / kDeg);
    }
    h << "<td>" << f.rank << " of " << f.chosen << "</td><td>" << Num(f.condition_number, 1)
      << "</td><td>" << Pair(f.rms_t_before * 1e3, f.rms_t_after * 1e3, 3) << "</td><td>"
      << Pair(f.rms_rot_before / kDeg, f.rms_rot_after / kDeg, 3) << "</td><td>"
      << Pair(f.held_out_measurement_before * 1e3, f.held_out_measurement_after * 1e3, 3)
      << "</td><td>" << Reference(f.vs_truth) << "</td><td>" << Reference(f.vs_tracker)
      << "</td><td>"
      << (f.measurement_spread
              ? Num(f.measurement_spread->t * 1e3) + " / " + Num(f.measurement_spread->rot / kDeg)
              : "&ndash;")
      << "</td><td>" << noise << "</td><td>" << Num(f.model_max_e_t * 1e3) << " / "
      << Num(f.model_max_e_theta / kDeg) << "</td></tr>\n";
  }
  h << "</table>\n";
}

void DesignTable(std::ostringstream& h, const std::vector<DesignCheck>& rows) {
  h << "<h2>Pose design</h2>\n<p>The fitted poses were chosen from candidate poses for the "
       "parameters below (verification.pose_design); the held-out ones are random. Standard "
       "errors predicted for random poses and for the design under the assumed noise, and "
       "the registration's fit's own.</p>\n<table><tr><th>parameter</th><th>unit</th>"
       "<th>tolerance</th><th>random (predicted)</th><th>designed (predicted)</th>"
       "<th>achieved</th></tr>\n";
  for (const DesignCheck& d : rows) {
    const bool stiffness = d.id.group == ParameterGroup::kStiffness;
    const int digits = stiffness ? 2 : 4;
    h << "<tr><td>" << Html(ParameterName(d.id)) << "</td><td>"
      << Html(stiffness ? "%" : ParameterUnit(d.id)) << "</td><td>" << Num(d.tolerance, digits)
      << "</td><td>" << Num(d.se_random, digits) << "</td><td>" << Num(d.se_designed, digits)
      << "</td><td>" << (d.se_achieved ? Num(*d.se_achieved, digits) : "&ndash;") << "</td></tr>\n";
  }
  h << "</table>\n";
}

void Summary(std::ostringstream& h, const RecoverResult& r) {
  h << HtmlHead("twinbench recover: " + r.scenario);
  h << "<h1>Joint deflection recovery</h1>\n<p>Scenario <code>" << Html(r.scenario)
    << "</code>, campaign <code>" << Html(r.campaign) << "</code>, registration method "
    << Html(MethodName(r.method)) << ". Each source's TCPs (the kept "
    << "registrations, the poses the tracker saw, the twin's truth when there is one) identify "
       "the scenario's "
    << "parameters on two thirds of its poses; the rest are held out.</p>\n";
  h << "<h2>Verdict (" << Html(MeasurementSourceName(r.judged_source)) << "): <span class=\""
    << (r.pass ? "pass\">pass" : "fail\">fail") << "</span></h2>\n";
  if (!r.reasons.empty()) {
    h << "<ul>\n";
    for (const std::string& why : r.reasons) h << "<li>" << Html(why) << "</li>\n";
    h << "</ul>\n";
  }
  if (!r.truth) {
    h << "<h2>Checks against the truth: absent</h2>\n<p>The recording has no truth (no "
         "<code>truth.json</code>: a real robot's). Absent therefore: the truth as a source, "
         "the model's adequacy (the chosen parameters fitted to the true TCPs), every "
         "estimate's error against its true value, the held-out poses against the truth and "
         "the measurement's own spread. The verdict judges what can be judged: that the poses "
         "determine some estimate to its tolerance, the held-out poses against the judged "
         "source's own measurement, and the registration's corrected model against the tracker "
         "at every pose the tracker saw, within max_held_out_error_mm plus "
         "tracker_allowance_mm.</p>\n";
  }
  if (r.adequacy) {
    h << "<p><b>Model adequacy</b> (the chosen parameters fitted to the true TCPs): "
      << Num(r.adequacy->rms_t * 1e3) << " mm, " << Num(r.adequacy->rms_rot / kDeg, 4)
      << " deg RMS unexplained: "
      << (r.adequacy->adequate
              ? "the model expresses the injected errors."
              : "<b>unexplained residual</b>: the injected errors include what the model "
                "cannot express, and no estimate is taken as a recovered value.")
      << " The scenario expects " << (r.expect_recovery ? "recovery" : "unexplained") << ".</p>\n";
  }
}

}  // namespace

void WriteRecoverReport(const std::filesystem::path& out, const RecoverResult& r,
                        const Scenario& scenario) {
  const std::filesystem::path plots = out / "plots";
  std::filesystem::create_directories(plots);
  const PlotSpec held = HeldOutPlot(r);
  if (!held.series.empty()) Plot((plots / "held_out").string(), held);

  std::ostringstream h;
  Summary(h, r);
  SourcesTable(h, r);
  for (const SourceResult& s : r.sources) {
    if (!s.identified) continue;
    h << "<h3>" << Html(s.name) << (s.judged ? " (judged)" : "") << "</h3>\n"
      << ParameterTable(s.identified->parameters);
  }
  if (!held.series.empty()) {
    h << "<figure>" << InlineSvg(plots / "held_out.svg")
      << "<figcaption>Held-out poses: the TCP error against the truth of the nominal model and "
         "of each source's corrected model (the TCP-frame correction, the measurement's own "
         "bias, left out).</figcaption></figure>\n";
  }
  if (r.pose_design) DesignTable(h, *r.pose_design);
  if (std::filesystem::exists(out / "attribution.svg")) {
    h << "<h2>Attribution (Ch. 8)</h2>\n<figure>" << InlineSvg(out / "attribution.svg")
      << "<figcaption>Share of the campaign's 6-D TCP errors that one joint's offset or "
         "compliance explains alone, through the nominal body Jacobian.</figcaption></figure>\n";
  }
  h << "<h2>Scenario as read</h2>\n<pre>" << Html(ResolvedScenarioYaml(scenario.path))
    << "</pre>\n<p>Data: recover.json, attribution.csv; plot data and gnuplot scripts in "
       "plots/.</p>\n</body></html>\n";
  WriteFileAtomically(out / "report.html", h.str());
}

}  // namespace twinbench
