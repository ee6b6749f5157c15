#include "tools/campaign_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/html.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string Poses(const nlohmann::json& list) {
  if (list.empty()) return "none";
  std::string s;
  for (const auto& p : list) s += (s.empty() ? "" : ", ") + std::to_string(p.get<int>());
  return s;
}

bool Kept(const nlohmann::json& method_summary, int pose) {
  for (const auto& p : method_summary["rejected_poses"]) {
    if (p.get<int>() == pose) return false;
  }
  return true;
}

// Per pose: one quantity of every method (kept and rejected apart), the truth and the
// tracker; `key` is "e_t_mm" or "e_theta_deg".
PlotSpec ErrorPlot(const nlohmann::json& summary, const std::vector<nlohmann::json>& poses,
                   const std::string& key, const std::string& title, const std::string& unit) {
  PlotSpec p;
  p.title = title;
  p.xlabel = "pose";
  p.ylabel = unit;
  PlotSeries truth{"true (twin)", {}, {}, "linespoints lw 2 pt 6 lc rgb 'black'"};
  // The tracker measures from the head's joint frame: its truth leaves out the camera's
  // extrinsic error, so it has its own true series.
  PlotSeries tracker{"tracker (Eq. 5.45)", {}, {}, "points pt 9 ps 1.3 lc rgb '#888888'"};
  PlotSeries tracker_truth{"true, head frame", {}, {}, "points pt 8 ps 1.3 lc rgb '#444444'"};
  for (const auto& j : poses) {
    truth.x.push_back(j["pose"].get<double>());
    truth.y.push_back(j["true_error"][key].get<double>());
    if (j.contains("tracker") && j["tracker"]["seen"].get<bool>()) {
      tracker.x.push_back(j["pose"].get<double>());
      tracker.y.push_back(j["tracker"]["error"][key].get<double>());
      tracker_truth.x.push_back(j["pose"].get<double>());
      tracker_truth.y.push_back(j["tracker"]["true_error_head_frame"][key].get<double>());
    }
  }
  p.series.push_back(truth);
  if (!tracker.x.empty()) {
    p.series.push_back(tracker);
    p.series.push_back(tracker_truth);
  }
  for (const auto& [name, ms] : summary["methods"].items()) {
    PlotSeries kept{name, {}, {}, "points pt 7 ps 1.0"};
    PlotSeries rejected{name + " (rejected)", {}, {}, "points pt 2 ps 1.6"};
    for (const auto& j : poses) {
      const nlohmann::json& r = j["methods"][name];
      if (!r.contains("error")) continue;
      const int pose = j["pose"].get<int>();
      PlotSeries& s = Kept(ms, pose) ? kept : rejected;
      s.x.push_back(pose);
      s.y.push_back(r["error"][key].get<double>());
    }
    p.series.push_back(kept);
    if (!rejected.x.empty()) p.series.push_back(rejected);
    // The identified error model's tuples: what the model-based bounds are the max of.
    if (!ms["model_bounds"].is_null()) {
      PlotSeries model{name + ", identified model", {}, {}, "points pt 12 ps 1.2"};
      for (const auto& e : ms["model_bounds"]["per_pose"]) {
        model.x.push_back(e["pose"].get<double>());
        model.y.push_back(e[key].get<double>());
      }
      p.series.push_back(model);
    }
  }
  return p;
}

PlotSpec RegistrationErrorPlot(const nlohmann::json& summary,
                               const std::vector<nlohmann::json>& poses) {
  PlotSpec p;
  p.title = "error of the registered TCP against the true TCP (only the twin knows it)";
  p.xlabel = "pose";
  p.ylabel = "|t| (mm)";
  for (const auto& [name, ms] : summary["methods"].items()) {
    PlotSeries s{name, {}, {}, "points pt 7"};
    for (const auto& j : poses) {
      const nlohmann::json& r = j["methods"][name];
      if (!r.contains("registration_error")) continue;
      s.x.push_back(j["pose"].get<double>());
      s.y.push_back(r["registration_error"]["e_t_mm"].get<double>());
    }
    p.series.push_back(s);
  }
  const double tol = summary["tolerances"]["bound_mm"].get<double>();
  p.extra.push_back("set arrow from graph 0, first " + Num(tol, 4) + " to graph 1, first " +
                    Num(tol, 4) + " nohead dt 2 lc rgb 'red'");
  return p;
}

PlotSpec FitnessPlot(const nlohmann::json& summary, const std::vector<nlohmann::json>& poses) {
  PlotSpec p;
  p.title = "fitness score per pose and the RANSAC threshold (Sec. 6.5)";
  p.xlabel = "pose";
  p.ylabel = "fitness (m^2)";
  p.extra.push_back("set logscale y");
  p.extra.push_back("set format y '10^{%L}'");
  for (const auto& [name, ms] : summary["methods"].items()) {
    PlotSeries s{name, {}, {}, "points pt 7"};
    for (const auto& j : poses) {
      const double f = j["methods"][name]["fitness"].get<double>();
      if (f <= 0.0) continue;
      s.x.push_back(j["pose"].get<double>());
      s.y.push_back(f);
    }
    p.series.push_back(s);
    char arrow[256];
    std::snprintf(arrow, sizeof arrow,
                  "set arrow from graph 0, first %.6g to graph 1, first %.6g nohead dt 2",
                  ms["fitness_threshold"].get<double>(), ms["fitness_threshold"].get<double>());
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

std::string StatsRow(const std::string& label, const nlohmann::json& b, const std::string& rest) {
  return "<tr><td>" + label + "</td><td>" + Num(b["max_e_t_mm"].get<double>()) + "</td><td>" +
         Num(b["mean_e_t_mm"].get<double>()) + "</td><td>" + Num(b["std_e_t_mm"].get<double>()) +
         "</td><td>" + Num(b["max_e_theta_deg"].get<double>()) + "</td><td>" +
         Num(b["mean_e_theta_deg"].get<double>()) + "</td><td>" +
         Num(b["std_e_theta_deg"].get<double>()) + "</td>" + rest + "</tr>\n";
}

}  // namespace

void WriteCampaignReport(const std::filesystem::path& out, const nlohmann::json& summary,
                         const std::vector<nlohmann::json>& poses, const Scenario& scenario) {
  const std::filesystem::path plots = out / "plots";
  std::filesystem::create_directories(plots);
  struct Figure {
    std::string stem, caption;
    PlotSpec spec;
  };
  const std::vector<Figure> figures = {
      {"e_t", "Translational error |e_t| per pose (like Fig. 6.16, 6.20-6.29).",
       ErrorPlot(summary, poses, "e_t_mm", "translational error |e_t| per pose", "|e_t| (mm)")},
      {"e_theta", "Rotational error e_theta per pose.",
       ErrorPlot(summary, poses, "e_theta_deg", "rotational error e_{theta} per pose",
                 "e_{theta} (deg)")},
      {"fitness", "Fitness scores; dashed: each method's rejection threshold.",
       FitnessPlot(summary, poses)},
      {"registration_error",
       "The registration's own error (registered vs true TCP); dashed: the verdict's tolerance.",
       RegistrationErrorPlot(summary, poses)},
  };
  for (const auto& f : figures) Plot((plots / f.stem).string(), f.spec);

  std::ostringstream h;
  const bool pass = summary["verdict"] == "pass";
  h << HtmlHead("twinbench campaign: " + summary["scenario"].get<std::string>());
  h << "<h1>Verification campaign</h1>\n<p>Scenario <code>"
    << Html(summary["scenario"].get<std::string>()) << "</code>, " << summary["poses"]
    << " poses, registered to the " << Html(summary["target"].get<std::string>()) << " target; "
    << Num(summary["wall_s"].get<double>(), 1) << " s for the " << summary["processed_now"]
    << " poses processed in this run on " << summary["threads"] << " thread(s).</p>\n";
  if (summary.contains("pose_design")) {
    const nlohmann::json& d = summary["pose_design"];
    h << "<p>Pose design (<code>verification.pose_design</code>): the " << d["fitted_poses"].size()
      << " poses the identification fits were chosen from " << d["reachable"]
      << " reachable candidates, for the predicted standard errors in units "
         "of their tolerances (criterion "
      << Num(d["criterion_random"].get<double>()) << " for random poses, "
      << Num(d["criterion_designed"].get<double>())
      << " designed); the others are random. The bounds below are therefore not those of "
         "random poses alone.</p>\n";
  }

  // The verdict.
  const nlohmann::json& tol = summary["tolerances"];
  h << "<h2>Verdict: <span class=\"" << (pass ? "pass\">pass" : "fail\">FAIL")
    << "</span></h2>\n<p>Each method passes when its estimated bounds (the scenario's "
       "<code>verification.bound_estimator</code>: <i>model</i>, the error model identified from "
       "the kept poses and evaluated at every pose, or <i>max</i>, Eq. 7.1 on the measured "
       "tuples) lie within "
    << Num(tol["bound_mm"].get<double>(), 2) << " mm / " << Num(tol["bound_deg"].get<double>(), 2)
    << " deg of the true bounds and its success rate (Eq. 6.17) is at least "
    << Num(tol["min_success_percent"].get<double>(), 0) << " %.</p>\n<ul>\n";
  for (const auto& [name, ms] : summary["methods"].items()) {
    h << "<li><b>" << Html(name) << "</b>: "
      << (ms["pass"].get<bool>() ? "<span class=\"pass\">pass</span>"
                                 : "<span class=\"fail\">FAIL</span>");
    for (const auto& r : ms["reasons"]) h << "; " << Html(r.get<std::string>());
    h << "</li>\n";
  }
  h << "</ul>\n";

  // Tables 6.3-6.8.
  h << "<h2>Errors per method (Tables 6.3-6.8)</h2>\n<p>Over the kept poses; the true row "
       "over all poses, the tracker row over the poses it saw (its errors are in the head's "
       "joint frame, so they leave out the camera's extrinsic error).</p>\n"
    << "<table><tr><th></th><th>max |e_t| mm</th><th>mean</th><th>std</th><th>max e_theta "
       "deg</th><th>mean</th><th>std</th><th>mean fitness m^2</th><th>rejected</th><th>mean "
       "time ms</th><th>success %</th></tr>\n";
  for (const auto& [name, ms] : summary["methods"].items()) {
    h << StatsRow(Html(name), ms["bounds"],
                  "<td>" + Sci(ms["mean_fitness"].get<double>()) + "</td><td>" +
                      std::to_string(ms["rejected"].get<int>()) + "</td><td>" +
                      Num(ms["mean_ms"].get<double>(), 0) + "</td><td>" +
                      Num(ms["success_percent"].get<double>(), 1) + "</td>");
  }
  for (const auto& [name, ms] : summary["methods"].items()) {
    if (ms["model_bounds"].is_null()) continue;
    h << StatsRow(
        Html(name) + ", model-based (error model fitted to the kept poses, at every pose)",
        ms["model_bounds"], "<td colspan=4></td>");
  }
  h << StatsRow("true (twin)", summary["true_bounds"], "<td colspan=4></td>");
  if (summary.contains("tracker")) {
    const nlohmann::json& t = summary["tracker"];
    h << StatsRow("tracker (" + std::to_string(t["seen"].get<int>()) + " poses seen)", t["bounds"],
                  "<td colspan=4></td>");
    h << StatsRow("true, head frame, same poses", t["true_bounds"], "<td colspan=4></td>");
  }
  h << "</table>\n";

  h << "<h2>What the rejection got wrong</h2>\n<p>Right means the registered TCP lies within "
    << Num(tol["bound_mm"].get<double>(), 2)
    << " mm of the true TCP.</p>\n<table><tr><th>method</th><th>fitness threshold "
       "m^2</th><th>rejected poses</th><th>of them for too few points</th><th>rejected although "
       "right</th><th>kept although "
       "wrong</th><th>median |e_t,est - e_t,true| mm</th><th>registration error max "
       "mm / deg</th></tr>\n";
  for (const auto& [name, ms] : summary["methods"].items()) {
    h << "<tr><td>" << Html(name) << "</td><td>" << Sci(ms["fitness_threshold"].get<double>())
      << "</td><td>" << Poses(ms["rejected_poses"]) << "</td><td>"
      << Poses(ms["rejected_sparse_poses"]) << "</td><td>" << Poses(ms["rejected_but_right_poses"])
      << "</td><td>" << Poses(ms["kept_but_wrong_poses"]) << "</td><td>"
      << Num(ms["median_abs_e_t_difference_mm"].get<double>()) << "</td><td>"
      << Num(ms["registration_error_max_mm"].get<double>()) << " / "
      << Num(ms["registration_error_max_deg"].get<double>()) << "</td></tr>\n";
  }
  h << "</table>\n";

  for (const auto& f : figures) {
    h << "<figure>" << InlineSvg(plots / (f.stem + ".svg")) << "<figcaption>" << Html(f.caption)
      << "</figcaption></figure>\n";
  }

  // Per pose.
  h << "<h2>Per pose</h2>\n<table><tr><th>pose</th><th>true |e_t| mm</th><th>true e_theta "
       "deg</th>";
  for (const auto& [name, ms] : summary["methods"].items()) {
    h << "<th>" << Html(name) << " |e_t|</th><th>e_theta</th><th>reg. error mm</th><th>fitness"
      << "</th>";
  }
  h << "<th>tracker |e_t|</th><th>e_theta</th><th>hand points</th></tr>\n";
  for (const auto& j : poses) {
    const int pose = j["pose"].get<int>();
    h << "<tr><td>" << pose << "</td><td>" << Num(j["true_error"]["e_t_mm"].get<double>())
      << "</td><td>" << Num(j["true_error"]["e_theta_deg"].get<double>()) << "</td>";
    for (const auto& [name, ms] : summary["methods"].items()) {
      const nlohmann::json& r = j["methods"][name];
      const bool reg = r.contains("error");
      const std::string style = Kept(ms, pose) ? "" : " style=\"color:#b00\"";
      h << "<td" << style << ">" << (reg ? Num(r["error"]["e_t_mm"].get<double>()) : "&ndash;")
        << "</td><td" << style << ">"
        << (reg ? Num(r["error"]["e_theta_deg"].get<double>()) : "&ndash;") << "</td><td>"
        << (reg ? Num(r["registration_error"]["e_t_mm"].get<double>()) : "&ndash;") << "</td><td"
        << style << ">" << Sci(r["fitness"].get<double>()) << "</td>";
    }
    const bool seen = j.contains("tracker") && j["tracker"]["seen"].get<bool>();
    h << "<td>" << (seen ? Num(j["tracker"]["error"]["e_t_mm"].get<double>()) : "&ndash;")
      << "</td><td>" << (seen ? Num(j["tracker"]["error"]["e_theta_deg"].get<double>()) : "&ndash;")
      << "</td><td>" << j["hand_points"] << "</td></tr>\n";
  }
  h << "</table>\n<p>Red: rejected by the fitness threshold.</p>\n";

  // The scenario and what was injected.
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
  h << "<p>Data: summary.json, poses.jsonl, errors.csv; plot data and gnuplot scripts in "
       "plots/.</p>\n</body></html>\n";

  const std::filesystem::path file = out / "report.html";
  std::ofstream f(file);
  if (!f) throw std::runtime_error(file.string() + ": could not open for writing");
  f << h.str();
  if (!f) throw std::runtime_error(file.string() + ": could not write");
}

}  // namespace twinbench
