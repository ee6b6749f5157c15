#include "tools/recover_report.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "tools/html.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

std::string Pair(const nlohmann::json& v, int digits) {
  return Num(v[0].get<double>(), digits) + " &rarr; " + Num(v[1].get<double>(), digits);
}

// One source's parameters: estimate, standard error, truth, error, tolerance and what the
// verdict made of it.
std::string ParameterTable(const nlohmann::json& params) {
  std::ostringstream h;
  h << "<table><tr><th>parameter</th><th>unit</th><th>estimate</th><th>std err</th><th>true</th>"
       "<th>|error|</th><th>tolerance</th><th>verdict</th></tr>\n";
  for (const auto& p : params) {
    const bool identifiable = p["identifiable"].get<bool>();
    const bool has_truth = !p["true"].is_null();
    const double est = p["estimate"].get<double>();
    const double truth = has_truth ? p["true"].get<double>() : NAN;
    std::string coupled;
    for (const auto& c : p["coupled_with"]) {
      coupled += (coupled.empty() ? "" : ", ") + c.get<std::string>();
    }
    std::string verdict;
    if (!identifiable) {
      verdict = "not identifiable" + (coupled.empty() ? "" : ": seen through " + coupled);
    } else if (p["judged"].get<bool>()) {
      verdict = p["within_tolerance"].get<bool>() ? "<span class=\"pass\">ok</span>"
                                                  : "<span class=\"fail\">OFF</span>";
    } else if (!coupled.empty()) {
      verdict = "not judged: absorbs " + coupled;
    } else if (!has_truth) {
      verdict = "not judged: no truth";
    } else if (!p.value("determined", true)) {
      verdict = "not judged: undetermined (standard error over the tolerance)";
    } else {
      verdict = "not judged: takes up unexplained error";
    }
    const int digits = p["unit"] == "Nm/rad" ? 0 : 4;
    h << "<tr><td>" << Html(p["name"].get<std::string>()) << "</td><td>"
      << Html(p["unit"].get<std::string>()) << "</td><td>"
      << (identifiable ? Num(est, digits) : "&ndash;") << "</td><td>"
      << (identifiable ? Num(p["standard_error"].get<double>(), digits) : "&ndash;") << "</td><td>"
      << Num(truth, digits) << "</td><td>"
      << (identifiable && has_truth ? Num(std::abs(est - truth), digits) : "&ndash;") << "</td><td>"
      << Num(p["tolerance"].get<double>(), digits) << "</td><td>" << verdict << "</td></tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

}  // namespace

void WriteRecoverReport(const std::filesystem::path& out, const nlohmann::json& report,
                        const Scenario& scenario) {
  const std::filesystem::path plots = out / "plots";
  std::filesystem::create_directories(plots);
  // The held-out poses' TCP error against the truth, before and after each source's
  // correction.
  PlotSpec held;
  held.title = "held-out poses: TCP error against the truth, before and after the correction";
  held.xlabel = "campaign pose";
  held.ylabel = "|e_t| (mm)";
  held.extra = {"set logscale y", "set key outside right"};
  bool nominal_drawn = false;
  for (const auto& [name, src] : report["sources"].items()) {
    if (!src.value("identified", false) || src["held_out_vs_truth_per_pose"].empty()) continue;
    PlotSeries before{"nominal model", {}, {}, "points pt 6"};
    PlotSeries after{name + ", corrected", {}, {}, "points"};
    for (const auto& p : src["held_out_vs_truth_per_pose"]) {
      before.x.push_back(p["pose"].get<int>());
      before.y.push_back(std::max(1e-4, p["before_mm"].get<double>()));
      after.x.push_back(p["pose"].get<int>());
      after.y.push_back(std::max(1e-4, p["after_mm"].get<double>()));
    }
    // The nominal errors of the registration's held-out poses stand for all sources'.
    if (!nominal_drawn) held.series.push_back(before);
    nominal_drawn = true;
    held.series.push_back(after);
  }
  if (!held.series.empty()) Plot((plots / "held_out").string(), held);

  std::ostringstream h;
  const bool pass = report["verdict"] == "pass";
  h << HtmlHead("twinbench recover: " + report["scenario"].get<std::string>());
  h << "<h1>Joint deflection recovery</h1>\n<p>Scenario <code>"
    << Html(report["scenario"].get<std::string>()) << "</code>, campaign <code>"
    << Html(report["campaign"].get<std::string>()) << "</code>, registration method "
    << Html(report["method"].get<std::string>()) << ". Each source's TCPs (the kept "
    << "registrations, the poses the tracker saw, the twin's truth) identify the scenario's "
    << "parameters on two thirds of its poses; the rest are held out.</p>\n";
  h << "<h2>Verdict (" << Html(report["judged_source"].get<std::string>()) << "): <span class=\""
    << (pass ? "pass\">pass" : "fail\">fail") << "</span></h2>\n";
  if (!report["reasons"].empty()) {
    h << "<ul>\n";
    for (const auto& r : report["reasons"]) h << "<li>" << Html(r.get<std::string>()) << "</li>\n";
    h << "</ul>\n";
  }
  if (report.contains("adequacy")) {
    const auto& a = report["adequacy"];
    h << "<p><b>Model adequacy</b> (the chosen parameters fitted to the true TCPs): "
      << Num(a["unexplained_rms_mm"].get<double>()) << " mm, "
      << Num(a["unexplained_rms_deg"].get<double>(), 4) << " deg RMS unexplained: "
      << (a["adequate"].get<bool>()
              ? "the model expresses the injected errors."
              : "<b>unexplained residual</b>: the injected errors include what the model "
                "cannot express, and no estimate is taken as a recovered value.")
      << " The scenario expects " << Html(a["expect"].get<std::string>()) << ".</p>\n";
  }
  h << "<h2>Sources</h2>\n<table><tr><th>source</th><th>poses fit / held out</th><th>rank</th>"
       "<th>condition</th><th>RMS fit mm</th><th>RMS fit deg</th><th>held out vs measurement "
       "mm</th><th>held out vs truth mm</th><th>measurement's own spread mm / deg</th><th>noise "
       "sigma (TCP frame) mm / deg</th><th>model bounds mm / deg</th></tr>\n";
  for (const auto& [name, src] : report["sources"].items()) {
    h << "<tr><td>" << Html(name) << "</td><td>" << src["fit_poses"] << " / "
      << src["held_out_poses"];
    if (src.contains("outlier_poses") && !src["outlier_poses"].empty()) {
      h << "<br>dropped as gross outliers: pose";
      for (const auto& o : src["outlier_poses"]) {
        h << " " << o["pose"] << " (" << Num(o["sigmas"].get<double>(), 1) << " sigmas)";
      }
    }
    h << "</td>";
    if (!src.value("identified", false)) {
      h << "<td colspan=\"9\">too few poses: not identified</td></tr>\n";
      continue;
    }
    std::string noise = "fixed sigmas";
    if (src.contains("noise_sigma_tcp_frame")) {
      const auto& n = src["noise_sigma_tcp_frame"];
      noise.clear();
      for (int k = 0; k < 3; ++k) noise += (k ? " " : "") + Num(n["t_mm"][k].get<double>());
      noise += " / ";
      for (int k = 0; k < 3; ++k) noise += (k ? " " : "") + Num(n["w_deg"][k].get<double>());
    }
    h << "<td>" << src["rank"] << " of " << src["chosen"] << "</td><td>"
      << Num(src["condition_number"].get<double>(), 1) << "</td><td>" << Pair(src["rms_fit_mm"], 3)
      << "</td><td>" << Pair(src["rms_fit_deg"], 3) << "</td><td>"
      << Pair(src["held_out_vs_measurement_mm"], 3) << "</td><td>"
      << Pair(src["held_out_vs_truth_mm"], 3) << "</td><td>"
      << Num(src["measurement_spread_mm"].get<double>()) << " / "
      << Num(src["measurement_spread_deg"].get<double>()) << "</td><td>" << noise << "</td><td>"
      << Num(src["model_bounds"]["max_e_t_mm"].get<double>()) << " / "
      << Num(src["model_bounds"]["max_e_theta_deg"].get<double>()) << "</td></tr>\n";
  }
  h << "</table>\n";
  for (const auto& [name, src] : report["sources"].items()) {
    if (!src.value("identified", false)) continue;
    h << "<h3>" << Html(name) << (src.value("judged", false) ? " (judged)" : "") << "</h3>\n"
      << ParameterTable(src["parameters"]);
  }
  if (!held.series.empty()) {
    h << "<figure>" << InlineSvg(plots / "held_out.svg")
      << "<figcaption>Held-out poses: the TCP error against the truth of the nominal model and "
         "of each source's corrected model (the TCP-frame correction, the measurement's own "
         "bias, left out).</figcaption></figure>\n";
  }
  if (report.contains("pose_design")) {
    h << "<h2>Pose design</h2>\n<p>The fitted poses were chosen from candidate poses for the "
         "parameters below (verification.pose_design); the held-out ones are random. Standard "
         "errors predicted for random poses and for the design under the assumed noise, and "
         "the registration's fit's own.</p>\n<table><tr><th>parameter</th><th>unit</th>"
         "<th>tolerance</th><th>random (predicted)</th><th>designed (predicted)</th>"
         "<th>achieved</th></tr>\n";
    for (const auto& d : report["pose_design"]) {
      const int digits = d["unit"] == "%" ? 2 : 4;
      h << "<tr><td>" << Html(d["name"].get<std::string>()) << "</td><td>"
        << Html(d["unit"].get<std::string>()) << "</td><td>"
        << Num(d["tolerance"].get<double>(), digits) << "</td><td>"
        << Num(d["se_random"].get<double>(), digits) << "</td><td>"
        << Num(d["se_designed"].get<double>(), digits) << "</td><td>"
        << (d["se_achieved"].is_null() ? "&ndash;" : Num(d["se_achieved"].get<double>(), digits))
        << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (std::filesystem::exists(out / "attribution.svg")) {
    h << "<h2>Attribution (Ch. 8)</h2>\n<figure>" << InlineSvg(out / "attribution.svg")
      << "<figcaption>Share of the campaign's 6-D TCP errors that one joint's offset or "
         "compliance explains alone, through the nominal body Jacobian.</figcaption></figure>\n";
  }
  h << "<h2>Scenario as read</h2>\n<pre>" << Html(ResolvedScenarioYaml(scenario.path))
    << "</pre>\n<p>Data: recover.json, attribution.csv; plot data and gnuplot scripts in "
       "plots/.</p>\n</body></html>\n";
  const std::filesystem::path file = out / "report.html";
  std::ofstream f(file);
  f << h.str();
  if (!f) throw std::runtime_error(file.string() + ": cannot write");
}

}  // namespace twinbench
