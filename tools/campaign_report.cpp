#include "tools/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "tools/engine/output_file.hpp"
#include "tools/html.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string Poses(const std::vector<int>& list) {
  if (list.empty()) return "none";
  std::string s;
  for (int p : list) s += (s.empty() ? "" : ", ") + std::to_string(p);
  return s;
}

bool Kept(const MethodResult& m, int pose) {
  const std::vector<int>& r = m.verdict.rejected_poses;
  return std::find(r.begin(), r.end(), pose) == r.end();
}

// The plotted quantity of an error tuple: |e_t| (mm) or e_theta (deg).
double Quantity(const ErrorRecord& e, bool rotation) { return rotation ? e.e_theta_deg : e.e_t_mm; }

// The truth and the tracker per pose: the tracker measures from the head's joint frame, so
// its truth leaves out the camera's extrinsic error and has its own series.
void TruthSeries(const std::vector<PoseRecord>& records, bool rotation, PlotSpec& p) {
  PlotSeries truth{"true (twin)", {}, {}, "linespoints lw 2 pt 6 lc rgb 'black'"};
  PlotSeries tracker{"tracker (Eq. 5.45)", {}, {}, "points pt 9 ps 1.3 lc rgb '#888888'"};
  PlotSeries tracker_truth{"true, head frame", {}, {}, "points pt 8 ps 1.3 lc rgb '#444444'"};
  for (const PoseRecord& r : records) {
    if (r.truth) {
      truth.x.push_back(r.pose);
      truth.y.push_back(Quantity(r.true_error, rotation));
    }
    if (r.tracker && r.tracker->measurement) {
      tracker.x.push_back(r.pose);
      tracker.y.push_back(Quantity(r.tracker->measurement->error, rotation));
      if (r.truth) {
        tracker_truth.x.push_back(r.pose);
        tracker_truth.y.push_back(
            Quantity(r.tracker->measurement->true_error_head_frame, rotation));
      }
    }
  }
  // Without the truth (a real robot's recording) its series are left out.
  if (!truth.x.empty()) p.series.push_back(truth);
  if (!tracker.x.empty()) p.series.push_back(tracker);
  if (!tracker_truth.x.empty()) p.series.push_back(tracker_truth);
}

// Per pose: one quantity of every method (kept and rejected apart), the truth and the
// tracker, and the identified error model's tuples (what the model-based bounds are the
// max of).
PlotSpec ErrorPlot(const CampaignResult& result, const std::vector<PoseRecord>& records,
                   bool rotation, const std::string& title, const std::string& unit) {
  PlotSpec p;
  p.title = title;
  p.xlabel = "pose";
  p.ylabel = unit;
  TruthSeries(records, rotation, p);
  for (const MethodResult& m : result.methods) {
    const std::string name = MethodName(m.method);
    PlotSeries kept{name, {}, {}, "points pt 7 ps 1.0"};
    PlotSeries rejected{name + " (rejected)", {}, {}, "points pt 2 ps 1.6"};
    for (const PoseRecord& r : records) {
      const MethodRecord* mr = r.Method(m.method);
      if (!mr->registered) continue;
      PlotSeries& s = Kept(m, r.pose) ? kept : rejected;
      s.x.push_back(r.pose);
      s.y.push_back(Quantity(mr->registered->error, rotation));
    }
    p.series.push_back(kept);
    if (!rejected.x.empty()) p.series.push_back(rejected);
    if (m.model) {
      PlotSeries model{name + ", identified model", {}, {}, "points pt 12 ps 1.2"};
      for (const auto& e : m.model->per_pose) {
        model.x.push_back(e.pose);
        model.y.push_back(rotation ? e.error.e_theta / kDeg : e.error.e_t * 1e3);
      }
      p.series.push_back(model);
    }
  }
  return p;
}

PlotSpec RegistrationErrorPlot(const CampaignResult& result,
                               const std::vector<PoseRecord>& records) {
  PlotSpec p;
  p.title = "error of the registered TCP against the true TCP (only the twin knows it)";
  p.xlabel = "pose";
  p.ylabel = "|t| (mm)";
  for (const MethodResult& m : result.methods) {
    PlotSeries s{MethodName(m.method), {}, {}, "points pt 7"};
    for (const PoseRecord& r : records) {
      const MethodRecord* mr = r.Method(m.method);
      if (!mr->registered) continue;
      s.x.push_back(r.pose);
      s.y.push_back(mr->registered->registration_error.e_t_mm);
    }
    p.series.push_back(s);
  }
  const double tol = result.tolerances.bound_t * 1e3;
  p.extra.push_back("set arrow from graph 0, first " + Num(tol, 4) + " to graph 1, first " +
                    Num(tol, 4) + " nohead dt 2 lc rgb 'red'");
  return p;
}

PlotSpec FitnessPlot(const CampaignResult& result, const std::vector<PoseRecord>& records) {
  PlotSpec p;
  p.title = "fitness score per pose and the RANSAC threshold (Sec. 6.5)";
  p.xlabel = "pose";
  p.ylabel = "fitness (m^2)";
  p.extra.push_back("set logscale y");
  p.extra.push_back("set format y '10^{%L}'");
  for (const MethodResult& m : result.methods) {
    PlotSeries s{MethodName(m.method), {}, {}, "points pt 7"};
    for (const PoseRecord& r : records) {
      const double f = r.Method(m.method)->fitness;
      if (f <= 0.0) continue;
      s.x.push_back(r.pose);
      s.y.push_back(f);
    }
    p.series.push_back(s);
    char arrow[256];
    std::snprintf(arrow, sizeof arrow,
                  "set arrow from graph 0, first %.6g to graph 1, first %.6g nohead dt 2",
                  m.verdict.fitness_threshold, m.verdict.fitness_threshold);
    p.extra.push_back(arrow);
  }
  return p;
}

std::string Vector7(const ArmVector& v, double scale, int digits) {
  std::string s;
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i] * scale, digits);
  return s;
}

std::string PoseText(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d t = T.translation() * 1e3;
  const Eigen::AngleAxisd aa(T.linear());
  return "t (" + Num(t.x()) + ", " + Num(t.y()) + ", " + Num(t.z()) + ") mm, rotation " +
         Num(aa.angle() / kDeg) + " deg";
}

std::string StatsRow(const std::string& label, const ErrorBounds& b, const std::string& rest) {
  return "<tr><td>" + label + "</td><td>" + Num(b.max_e_t * 1e3) + "</td><td>" +
         Num(b.mean_e_t * 1e3) + "</td><td>" + Num(b.std_e_t * 1e3) + "</td><td>" +
         Num(b.max_e_theta / kDeg) + "</td><td>" + Num(b.mean_e_theta / kDeg) + "</td><td>" +
         Num(b.std_e_theta / kDeg) + "</td>" + rest + "</tr>\n";
}

void Header(std::ostringstream& h, const CampaignResult& r) {
  h << HtmlHead("twinbench campaign: " + r.scenario);
  h << "<h1>Verification campaign</h1>\n<p>Scenario <code>" << Html(r.scenario) << "</code>, "
    << r.poses << " poses, registered to the " << RegistrationTargetName(r.target) << " target; "
    << Num(r.run.wall_s, 1) << " s for the " << r.run.processed_now
    << " poses processed in this run on " << r.run.threads << " thread(s).</p>\n";
  if (r.pose_design) {
    const PoseDesignReport& d = *r.pose_design;
    h << "<p>Pose design (<code>verification.pose_design</code>): the " << d.fitted_poses.size()
      << " poses the identification fits were chosen from " << d.reachable
      << " reachable candidates, for the predicted standard errors in units "
         "of their tolerances (criterion "
      << Num(d.criterion_random) << " for random poses, " << Num(d.criterion_designed)
      << " designed); the others are random. The bounds below are therefore not those of "
         "random poses alone.</p>\n";
  }
}

void Verdict(std::ostringstream& h, const CampaignResult& r) {
  const VerdictTolerances& tol = r.tolerances;
  h << "<h2>Verdict: <span class=\"" << (r.pass ? "pass\">pass" : "fail\">FAIL")
    << "</span></h2>\n<p>Each method passes when its estimated bounds (the scenario's "
       "<code>verification.bound_estimator</code>: <i>model</i>, the error model identified from "
       "the kept poses and evaluated at every pose, or <i>max</i>, Eq. 7.1 on the measured "
       "tuples) lie within "
    << Num(tol.bound_t * 1e3, 2) << " mm / " << Num(tol.bound_theta / kDeg, 2)
    << " deg of the true bounds and its success rate (Eq. 6.17) is at least "
    << Num(tol.min_success_percent, 0) << " %.</p>\n<ul>\n";
  for (const MethodResult& m : r.methods) {
    h << "<li><b>" << Html(MethodName(m.method)) << "</b>: "
      << (m.verdict.pass ? "<span class=\"pass\">pass</span>" : "<span class=\"fail\">FAIL</span>");
    for (const std::string& reason : m.verdict.reasons) h << "; " << Html(reason);
    h << "</li>\n";
  }
  h << "</ul>\n";
  if (!r.skipped_samples.empty()) {
    h << "<h2>Samples skipped: " << r.skipped_samples.size() << "</h2>\n<p>The replay left out "
      << r.skipped_samples.size() << " bad sample" << (r.skipped_samples.size() == 1 ? "" : "s")
      << " of the dataset (<code>--skip-bad-samples</code>); the " << r.poses
      << " poses below are the rest. They are no failed measurements: nothing of them is in "
         "the success rate or the bounds.</p>\n<ul>\n";
    for (const SkippedSample& k : r.skipped_samples) {
      h << "<li>pose " << k.pose << ": " << Html(k.reason) << "</li>\n";
    }
    h << "</ul>\n";
  }
  if (!r.truth) {
    // A real robot's recording: say plainly what could not be checked, and why.
    h << "<h2>Checks against the truth: absent</h2>\n<p>The recording has no "
         "<code>truth.json</code> (a real robot's): the true bounds, what the rejection got "
         "wrong, the registration's own error and the tracker's error against the truth are "
         "not known, and their columns below are empty. The verdict judges what can be "
         "judged: the success rate, and the bounds against the tracker's on the poses it saw, "
         "within the tolerance widened by the tracker's own error ("
      << Num(tol.tracker_t * 1e3, 2) << " mm / " << Num(tol.tracker_theta / kDeg, 2)
      << " deg).</p>\n<ul>\n";
    for (const MethodResult& m : r.methods) {
      for (const std::string& n : m.verdict.not_judged) {
        h << "<li><b>" << Html(MethodName(m.method)) << "</b>: not judged: " << Html(n)
          << "</li>\n";
      }
    }
    h << "</ul>\n";
  }
}

// Tables 6.3-6.8, and what the rejection got wrong.
void Tables(std::ostringstream& h, const CampaignResult& r) {
  h << "<h2>Errors per method (Tables 6.3-6.8)</h2>\n<p>Over the kept poses; the true row "
       "over all poses, the tracker row over the poses it saw (its errors are in the head's "
       "joint frame, so they leave out the camera's extrinsic error).</p>\n"
    << "<table><tr><th></th><th>max |e_t| mm</th><th>mean</th><th>std</th><th>max e_theta "
       "deg</th><th>mean</th><th>std</th><th>mean fitness m^2</th><th>rejected</th><th>mean "
       "time ms</th><th>success %</th></tr>\n";
  for (const MethodResult& m : r.methods) {
    h << StatsRow(Html(MethodName(m.method)), m.verdict.bounds,
                  "<td>" + Sci(m.verdict.mean_fitness) + "</td><td>" +
                      std::to_string(m.verdict.rejected) + "</td><td>" + Num(m.mean_ms, 0) +
                      "</td><td>" + Num(m.verdict.success_percent, 1) + "</td>");
  }
  for (const MethodResult& m : r.methods) {
    if (!m.model) continue;
    h << StatsRow(Html(MethodName(m.method)) +
                      ", model-based (error model fitted to the kept poses, at every pose)",
                  m.model->bounds, "<td colspan=4></td>");
  }
  if (r.truth) h << StatsRow("true (twin)", r.true_bounds, "<td colspan=4></td>");
  if (r.tracker) {
    h << StatsRow("tracker (" + std::to_string(r.tracker->seen) + " poses seen)", r.tracker->bounds,
                  "<td colspan=4></td>");
    if (r.truth) {
      h << StatsRow("true, head frame, same poses", r.tracker->true_bounds, "<td colspan=4></td>");
    }
  }
  h << "</table>\n";
  if (!r.truth) return;  // what the rejection got wrong needs the truth
  h << "<h2>What the rejection got wrong</h2>\n<p>Right means the registered TCP lies within "
    << Num(r.tolerances.bound_t * 1e3, 2)
    << " mm of the true TCP.</p>\n<table><tr><th>method</th><th>fitness threshold "
       "m^2</th><th>rejected poses</th><th>of them for too few points</th><th>rejected although "
       "right</th><th>kept although "
       "wrong</th><th>median |e_t,est - e_t,true| mm</th><th>registration error max "
       "mm / deg</th></tr>\n";
  for (const MethodResult& m : r.methods) {
    const MethodVerdict& v = m.verdict;
    h << "<tr><td>" << Html(MethodName(m.method)) << "</td><td>" << Sci(v.fitness_threshold)
      << "</td><td>" << Poses(v.rejected_poses) << "</td><td>" << Poses(v.rejected_sparse_poses)
      << "</td><td>" << Poses(v.rejected_but_right_poses) << "</td><td>"
      << Poses(v.kept_but_wrong_poses) << "</td><td>" << Num(v.median_abs_e_t_difference * 1e3)
      << "</td><td>" << Num(v.registration_error_max_t * 1e3) << " / "
      << Num(v.registration_error_max_theta / kDeg) << "</td></tr>\n";
  }
  h << "</table>\n";
}

void PerPose(std::ostringstream& h, const CampaignResult& result,
             const std::vector<PoseRecord>& records) {
  h << "<h2>Per pose</h2>\n<table><tr><th>pose</th><th>true |e_t| mm</th><th>true e_theta "
       "deg</th>";
  for (const MethodResult& m : result.methods) {
    h << "<th>" << Html(MethodName(m.method))
      << " |e_t|</th><th>e_theta</th><th>reg. error mm</th><th>fitness</th>";
  }
  h << "<th>tracker |e_t|</th><th>e_theta</th><th>hand points</th></tr>\n";
  for (const PoseRecord& r : records) {
    h << "<tr><td>" << r.pose << "</td><td>" << Num(r.true_error.e_t_mm) << "</td><td>"
      << Num(r.true_error.e_theta_deg) << "</td>";
    for (const MethodResult& m : result.methods) {
      const MethodRecord* mr = r.Method(m.method);
      const std::optional<RegisteredTcp>& reg = mr->registered;
      const std::string style = Kept(m, r.pose) ? "" : " style=\"color:#b00\"";
      h << "<td" << style << ">" << (reg ? Num(reg->error.e_t_mm) : "&ndash;") << "</td><td"
        << style << ">" << (reg ? Num(reg->error.e_theta_deg) : "&ndash;") << "</td><td>"
        << (reg ? Num(reg->registration_error.e_t_mm) : "&ndash;") << "</td><td" << style << ">"
        << Sci(mr->fitness) << "</td>";
    }
    const TrackerTcpRecord* t =
        r.tracker && r.tracker->measurement ? &*r.tracker->measurement : nullptr;
    h << "<td>" << (t ? Num(t->error.e_t_mm) : "&ndash;") << "</td><td>"
      << (t ? Num(t->error.e_theta_deg) : "&ndash;") << "</td><td>" << r.hand_points
      << "</td></tr>\n";
  }
  h << "</table>\n<p>Red: rejected by the fitness threshold.</p>\n";
}

// The left image with the model at the FK guess and where the registration put it.
void Pictures(std::ostringstream& h, const std::filesystem::path& out, const CampaignResult& result,
              const std::vector<PoseRecord>& records, const std::vector<PosePicture>& pictures) {
  if (pictures.empty() || result.methods.empty()) return;
  const RegistrationMethod method = result.methods.front().method;
  h << "<h2>What the registration did</h2>\n<p>The left camera's image of each pose below, "
       "the hand model drawn where forward kinematics puts the hand (red, left) and where "
    << Html(MethodName(method))
    << " registered it to the hand's points (green, right), nearer parts brighter. Where "
       "the green model lies on the hand in the image, the registration found it; the shift "
       "from red to green is the error |e_t|, e_theta the campaign measured.</p>\n";
  for (const PosePicture& p : pictures) {
    const PoseRecord* r = nullptr;
    for (const PoseRecord& x : records) {
      if (x.pose == p.pose) r = &x;
    }
    if (!r || !r->Method(method) || !r->Method(method)->registered) continue;
    const RegisteredTcp& reg = *r->Method(method)->registered;
    h << "<figure>" << InlineImage(out / p.file, "pose " + std::to_string(p.pose))
      << "<figcaption>Pose " << p.pose << " (" << Html(p.why) << "): |e_t| "
      << Num(reg.error.e_t_mm) << " mm, e_theta " << Num(reg.error.e_theta_deg) << " deg";
    if (r->truth) {
      h << "; true " << Num(r->true_error.e_t_mm) << " mm, " << Num(r->true_error.e_theta_deg)
        << " deg; the registration " << Num(reg.registration_error.e_t_mm) << " mm, "
        << Num(reg.registration_error.e_theta_deg) << " deg from the true TCP";
    }
    h << "; " << r->hand_points << " hand points.</figcaption></figure>\n";
  }
}

// The scenario and what was injected.
void InjectedErrors(std::ostringstream& h, const Scenario& scenario) {
  const KinematicErrors& e = scenario.errors;
  h << "<h2>Injected errors (the twin's truth)</h2>\n<table>"
    << "<tr><td>joint offsets (deg)</td><td>" << Vector7(e.joint_offsets, 1.0 / kDeg, 3)
    << "</td></tr>\n<tr><td>DH d errors (mm)</td><td>" << Vector7(e.d_errors, 1e3, 2)
    << "</td></tr>\n<tr><td>DH a errors (mm)</td><td>" << Vector7(e.a_errors, 1e3, 2)
    << "</td></tr>\n<tr><td>docking</td><td>" << PoseText(e.docking)
    << "</td></tr>\n<tr><td>camera extrinsics</td><td>" << PoseText(e.extrinsics)
    << "</td></tr>\n<tr><td>stiffness, nominal (Nm/rad)</td><td>"
    << Vector7(scenario.stiffness.k_nominal, 1.0, 0)
    << "</td></tr>\n<tr><td>stiffness, true (Nm/rad)</td><td>"
    << Vector7(scenario.stiffness.k_true, 1.0, 0)
    << "</td></tr>\n<tr><td>lateral stiffness (Nm/rad, 0 = rigid)</td><td>"
    << Vector7(scenario.stiffness.k_lateral, 1.0, 0) << "</td></tr>\n</table>\n";
  h << "<h2>Scenario</h2>\n<p>As read (an <code>extends:</code> chain overlaid):</p>\n<pre>"
    << Html(ResolvedScenarioYaml(scenario.path)) << "</pre>\n";
}

}  // namespace

void WriteCampaignReport(const std::filesystem::path& out, const CampaignResult& result,
                         const std::vector<PoseRecord>& records, const Scenario& scenario,
                         const std::vector<PosePicture>& pictures) {
  const std::filesystem::path plots = out / "plots";
  std::filesystem::create_directories(plots);
  struct Figure {
    std::string stem, caption;
    PlotSpec spec;
  };
  std::vector<Figure> figures = {
      {"e_t", "Translational error |e_t| per pose (like Fig. 6.16, 6.20-6.29).",
       ErrorPlot(result, records, false, "translational error |e_t| per pose", "|e_t| (mm)")},
      {"e_theta", "Rotational error e_theta per pose.",
       ErrorPlot(result, records, true, "rotational error e_{theta} per pose", "e_{theta} (deg)")},
      {"fitness", "Fitness scores; dashed: each method's rejection threshold.",
       FitnessPlot(result, records)},
  };
  // The registration's own error needs the truth.
  if (result.truth) {
    figures.push_back(
        {"registration_error",
         "The registration's own error (registered vs true TCP); dashed: the verdict's tolerance.",
         RegistrationErrorPlot(result, records)});
  }
  std::vector<std::pair<std::string, PlotSpec>> specs;
  for (const auto& f : figures) specs.emplace_back((plots / f.stem).string(), f.spec);
  Plots(specs);

  std::ostringstream h;
  Header(h, result);
  Verdict(h, result);
  Tables(h, result);
  for (const auto& f : figures) {
    h << "<figure>" << InlineSvg(plots / (f.stem + ".svg")) << "<figcaption>" << Html(f.caption)
      << "</figcaption></figure>\n";
  }
  Pictures(h, out, result, records, pictures);
  PerPose(h, result, records);
  InjectedErrors(h, scenario);
  h << "<p>Data: summary.json, poses.jsonl, errors.csv; plot data and gnuplot scripts in "
       "plots/"
    << (pictures.empty() ? "" : "; the pictures in pictures/") << ".</p>\n</body></html>\n";

  WriteFileAtomically(out / "report.html", h.str());
}

}  // namespace twinbench
