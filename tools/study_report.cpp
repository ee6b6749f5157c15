// The study's report.html (tools/study_run.hpp): the verdicts' confusion tables, the bounds
// against the truth, each estimate's error and interval coverage, with gnuplot's histograms,
// coverage bars and a normal QQ plot of the z-scores.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "tools/engine/output_file.hpp"
#include "tools/html.hpp"
#include "tools/plot.hpp"
#include "tools/study_run.hpp"

namespace twinbench {
namespace {

namespace fs = std::filesystem;

// A histogram series of `v` on `bins` bins over [lo, hi].
PlotSeries Histogram(const std::string& title, const std::vector<double>& v, double lo, double hi,
                     int bins) {
  PlotSeries s;
  s.title = title;
  s.style = "histeps lw 2";
  const double w = (hi - lo) / bins;
  std::vector<double> counts(bins, 0.0);
  for (double x : v) {
    const int b = std::clamp(static_cast<int>((x - lo) / w), 0, bins - 1);
    counts[b] += 1.0;
  }
  for (int b = 0; b < bins; ++b) {
    s.x.push_back(lo + (b + 0.5) * w);
    s.y.push_back(counts[b]);
  }
  return s;
}

PlotSpec HistogramPlot(const std::string& title, const std::string& xlabel,
                       const std::vector<std::pair<std::string, const std::vector<double>*>>& sets,
                       std::optional<double> tolerance) {
  PlotSpec p;
  p.title = title;
  p.xlabel = xlabel;
  p.ylabel = "twins";
  p.enhanced = false;
  double lo = 0.0, hi = 0.0;
  std::size_t n = 0;
  for (const auto& [name, v] : sets) {
    for (double x : *v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    n = std::max(n, v->size());
  }
  if (tolerance) {
    lo = std::min(lo, -1.2 * *tolerance);
    hi = std::max(hi, 1.2 * *tolerance);
  }
  if (hi <= lo) hi = lo + 1.0;
  const int bins = std::clamp(static_cast<int>(2 * std::sqrt(static_cast<double>(n))), 5, 40);
  for (const auto& [name, v] : sets) {
    if (!v->empty()) p.series.push_back(Histogram(name, *v, lo, hi, bins));
  }
  if (tolerance) {
    p.extra.push_back("set arrow from " + std::to_string(-*tolerance) + ", graph 0 to " +
                      std::to_string(-*tolerance) + ", graph 1 nohead dt 2 lc rgb '#b00'");
    p.extra.push_back("set arrow from " + std::to_string(*tolerance) + ", graph 0 to " +
                      std::to_string(*tolerance) + ", graph 1 nohead dt 2 lc rgb '#b00'");
  }
  p.extra.push_back("set yrange [0:*]");
  return p;
}

PlotSpec CoveragePlot(const StudySummary& s, const std::string& job) {
  PlotSpec p;
  p.title = job + ": coverage of the reported 95 % intervals";
  p.xlabel = "";
  p.ylabel = "twins whose interval holds the truth (%)";
  p.enhanced = false;
  PlotSeries bars;
  bars.title = "coverage";
  bars.style = "boxes fs solid 0.5";
  int i = 0;
  std::string tics;
  for (const StudyParameterSummary& q : s.parameters) {
    if (q.checked == 0 || q.job != job) continue;
    bars.x.push_back(i);
    bars.y.push_back(100.0 * q.coverage());
    tics += (i ? ", \"" : "\"") + q.name + "\" " + std::to_string(i);
    ++i;
  }
  tics = "set xtics rotate by -90 font \"," + std::to_string(i > 30 ? 7 : 9) + "\" (" + tics + ")";
  if (i == 0) return p;
  p.series.push_back(bars);
  PlotSeries nominal;
  nominal.title = "95 %";
  nominal.style = "lines dt 2 lc rgb '#b00'";
  nominal.x = {-0.5, i - 0.5};
  nominal.y = {95.0, 95.0};
  p.series.push_back(nominal);
  p.extra = {tics, "set yrange [0:105]", "set boxwidth 0.7",
             "set xrange [-0.5:" + std::to_string(i - 0.5) + "]"};
  return p;
}

PlotSpec QqPlot(const StudySummary& s) {
  PlotSpec p;
  p.title = "z-scores (estimate - truth) / standard error against the normal";
  p.xlabel = "normal quantile";
  p.ylabel = "z";
  p.enhanced = false;
  double span = 3.0;
  for (const char* job : {"recover", "identify"}) {
    std::vector<double> z;
    for (const StudyParameterSummary& q : s.parameters) {
      if (q.job == job) z.insert(z.end(), q.z.begin(), q.z.end());
    }
    if (z.empty()) continue;
    std::sort(z.begin(), z.end());
    PlotSeries ser;
    ser.title = std::string(job) + " (" + std::to_string(z.size()) + " estimates)";
    ser.style = "points pt 7 ps 0.6";
    for (std::size_t i = 0; i < z.size(); ++i) {
      ser.x.push_back(NormalQuantile((i + 0.5) / z.size()));
      ser.y.push_back(std::clamp(z[i], -20.0, 20.0));
      span = std::max(span, std::abs(ser.x.back()));
    }
    p.series.push_back(ser);
  }
  PlotSeries line;
  line.title = "z = quantile";
  line.style = "lines dt 2 lc rgb '#444'";
  line.x = {-span, span};
  line.y = {-span, span};
  p.series.push_back(line);
  return p;
}

PlotSpec ToleranceErrorPlot(const StudySummary& s, const std::vector<TwinResult>& twins) {
  PlotSpec p;
  p.title = "each twin's estimate error in units of its tolerance";
  p.ylabel = "(estimate - truth) / tolerance";
  p.enhanced = false;
  std::map<std::string, int> at;
  std::string tics = "set xtics rotate by -90 font \",7\" (";
  int i = 0;
  for (const StudyParameterSummary& q : s.parameters) {
    if (q.judged == 0) continue;
    at[q.job + "/" + q.name] = i;
    tics += (i ? ", \"" : "\"") + q.job + " " + q.name + "\" " + std::to_string(i);
    ++i;
  }
  tics += ")";
  if (i == 0) return p;
  PlotSeries pts;
  pts.title = "twins";
  pts.style = "points pt 7 ps 0.5";
  auto add = [&](const char* job, const std::vector<TwinParameterOutcome>& v, int twin) {
    for (const TwinParameterOutcome& q : v) {
      const auto it = at.find(std::string(job) + "/" + q.name);
      if (it == at.end() || !q.judged || q.tolerance <= 0) continue;
      pts.x.push_back(it->second + 0.3 * (((twin * 37) % 11) / 10.0 - 0.5));
      pts.y.push_back(std::clamp((q.estimate - q.truth) / q.tolerance, -5.0, 5.0));
    }
  };
  for (const TwinResult& t : twins) {
    if (t.recover) add("recover", t.recover->parameters, t.twin);
    if (t.identify) add("identify", t.identify->parameters, t.twin);
  }
  p.series.push_back(pts);
  for (double y : {-1.0, 1.0}) {
    PlotSeries tol;
    tol.title = y < 0 ? "tolerance" : "";
    tol.style = "lines dt 2 lc rgb '#b00'";
    tol.x = {-0.5, i - 0.5};
    tol.y = {y, y};
    p.series.push_back(tol);
  }
  p.extra = {tics, "set xrange [-0.5:" + std::to_string(i - 0.5) + "]"};
  return p;
}

void Confusion(std::ostringstream& h, const std::string& what, const VerdictConfusion& c) {
  h << "<table><tr><th>" << Html(what)
    << "</th><th>the truth says pass</th><th>the truth says fail</th></tr>\n"
    << "<tr><td>passed without the truth</td><td>" << c.pass_right << "</td><td>" << c.pass_wrong
    << " (passed although wrong)</td></tr>\n"
    << "<tr><td>failed without the truth</td><td>" << c.fail_wrong
    << " (failed although right)</td><td>" << c.fail_right << "</td></tr>\n"
    << "</table><p>Right in " << (c.pass_right + c.fail_right) << " of " << c.total() << " twins ("
    << Num(100.0 * c.correct_fraction(), 1) << " %).</p>\n";
}

void StatsRow(std::ostringstream& h, const std::string& name, const SampleStats& s, int digits) {
  h << "<tr><td>" << Html(name) << "</td><td>" << s.count << "</td><td>" << Num(s.mean, digits)
    << "</td><td>" << Num(s.std, digits) << "</td><td>" << Num(s.p05, digits) << "</td><td>"
    << Num(s.median, digits) << "</td><td>" << Num(s.p95, digits) << "</td><td>"
    << Num(s.min, digits) << "</td><td>" << Num(s.max, digits) << "</td></tr>\n";
}

const char* kStatsHeader =
    "<tr><th></th><th>twins</th><th>mean</th><th>sd</th><th>5 %</th><th>median</th><th>95 "
    "%</th><th>min</th><th>max</th></tr>\n";

}  // namespace

void WriteStudyReport(const fs::path& out, const StudySummary& s,
                      const std::vector<TwinResult>& twins, const StudyRunInfo& run) {
  const fs::path plots = out / "plots";
  fs::create_directories(plots);
  struct Figure {
    std::string stem, caption;
    PlotSpec spec;
  };
  std::vector<Figure> figures;
  for (const StudyMethodSummary& m : s.methods) {
    figures.push_back({"bounds_t_" + m.method,
                       m.method + ": translational bound minus the true one over the twins; "
                                  "dashed: the verdict's tolerance.",
                       HistogramPlot(m.method + ": max |e_t| estimated - true", "mm",
                                     {{"Eq. 7.1", &m.max_dt_mm}, {"model-based", &m.model_dt_mm}},
                                     s.tolerances.bound_t * 1e3)});
    figures.push_back(
        {"bounds_theta_" + m.method,
         m.method + ": rotational bound minus the true one over the twins; dashed: the "
                    "verdict's tolerance.",
         HistogramPlot(m.method + ": max e_theta estimated - true", "deg",
                       {{"Eq. 7.1", &m.max_dtheta_deg}, {"model-based", &m.model_dtheta_deg}},
                       s.tolerances.bound_theta * 180.0 / M_PI)});
    figures.push_back(
        {"success_" + m.method, m.method + ": success rate (Eq. 6.17) per twin.",
         HistogramPlot(m.method + ": success rate", "%", {{"twins", &m.success}}, std::nullopt)});
  }
  const bool any_checked = std::any_of(s.parameters.begin(), s.parameters.end(),
                                       [](const StudyParameterSummary& q) { return q.checked; });
  const bool any_judged = std::any_of(s.parameters.begin(), s.parameters.end(),
                                      [](const StudyParameterSummary& q) { return q.judged; });
  if (any_checked) {
    for (const StudySummary::Pooled& p : s.pooled) {
      if (p.checked == 0) continue;
      figures.push_back({"coverage_" + p.job,
                         p.job +
                             ": per estimate, the share of twins whose reported 95 % interval "
                             "(estimate +- 1.96 standard errors) holds the truth; dashed: 95 %.",
                         CoveragePlot(s, p.job)});
    }
    figures.push_back({"qq",
                       "Normal QQ plot of every checked estimate's z-score: on the line when the "
                       "standard errors are right, steeper when they are too small.",
                       QqPlot(s)});
  }
  if (any_judged) {
    figures.push_back({"tolerance_errors",
                       "Each twin's estimate error in units of its tolerance; dashed: +-1.",
                       ToleranceErrorPlot(s, twins)});
  }
  std::vector<std::pair<std::string, PlotSpec>> specs;
  for (const Figure& f : figures) {
    if (!f.spec.series.empty()) specs.emplace_back((plots / f.stem).string(), f.spec);
  }
  Plots(specs);

  std::ostringstream h;
  h << HtmlHead("twinbench study " + s.study);
  h << "<h1>Study " << Html(fs::path(s.study).filename().string()) << "</h1>\n<p>" << s.finished
    << " of " << s.twins << " twins of <code>" << Html(s.base) << "</code> (study seed " << s.seed
    << ")";
  if (s.failed) h << ", <span class=\"fail\">" << s.failed << " failed</span>";
  h << ". This run: " << run.run_now << " twins in " << Num(run.wall_s, 1) << " s on " << run.ranks
    << " rank(s) x " << run.threads << " thread(s), " << Num(run.twins_per_minute, 2)
    << " twins/min. A twin took " << Num(s.twin_seconds.median, 1) << " s (median).</p>\n";
  for (const StudyMethodSummary& m : s.methods) {
    h << "<h2>" << Html(m.method) << ": the campaign's verdict</h2>\n<p>With the truth "
      << m.passed_with_truth << " of " << m.confusion.total()
      << " twins pass (bounds within tolerance of the true bounds, success rate enough). "
         "Without the truth, as on a real robot, the verdict judges the bounds against the "
         "tracker's:</p>\n";
    Confusion(h, "verdict", m.confusion);
    h << "<h3>Bounds minus the true bounds</h3>\n<p>Within the verdict's tolerances ("
      << Num(s.tolerances.bound_t * 1e3, 2) << " mm, "
      << Num(s.tolerances.bound_theta * 180.0 / M_PI, 2) << " deg) of the true bounds: Eq. 7.1 in "
      << m.max_within << ", model-based in " << m.model_within << " of " << m.confusion.total()
      << " twins.</p>\n<table>" << kStatsHeader;
    StatsRow(h, "Eq. 7.1 max |e_t| (mm)", m.max_t, 3);
    StatsRow(h, "Eq. 7.1 max e_theta (deg)", m.max_theta, 4);
    StatsRow(h, "model-based max |e_t| (mm)", m.model_t, 3);
    StatsRow(h, "model-based max e_theta (deg)", m.model_theta, 4);
    StatsRow(h, "success rate (%)", m.success_percent, 1);
    h << "</table>\n";
  }
  if (s.recover_confusion) {
    h << "<h2>Recover's verdict</h2>\n<p>With the truth " << s.recover_passed_with_truth << " of "
      << s.recover_twins << " twins pass.</p>\n";
    Confusion(h, "recover", *s.recover_confusion);
  }
  if (!s.parameters.empty()) {
    h << "<h2>Estimates against the truth</h2>\n<p>Checked: identifiable, with a truth, "
         "absorbing no other parameter. Judged: by the job's rules (recover: determined and the "
         "model adequate).</p>\n<table><tr><th>job</th><th>parameter</th><th>unit</th><th>"
         "checked</th><th>95 % interval holds the truth</th><th>mean error</th><th>sd</th><th>5 "
         "%</th><th>95 %</th><th>within tolerance</th></tr>\n";
    for (const StudyParameterSummary& q : s.parameters) {
      h << "<tr><td>" << Html(q.job) << "</td><td>" << Html(q.name) << "</td><td>" << Html(q.unit)
        << "</td><td>" << q.checked << "</td><td>"
        << (q.checked ? std::to_string(q.covered) + " (" + Num(100.0 * q.coverage(), 0) + " %)"
                      : "-")
        << "</td><td>" << Num(q.error.mean, 4) << "</td><td>" << Num(q.error.std, 4) << "</td><td>"
        << Num(q.error.p05, 4) << "</td><td>" << Num(q.error.p95, 4) << "</td><td>"
        << (q.judged ? std::to_string(q.within) + " of " + std::to_string(q.judged) : "-")
        << "</td></tr>\n";
    }
    h << "</table>\n<p>Every estimate of a job together:";
    for (const StudySummary::Pooled& p : s.pooled) {
      h << " " << Html(p.job) << ": the 95 % interval holds the truth in " << p.covered << " of "
        << p.checked << " (" << Num(p.checked ? 100.0 * p.covered / p.checked : 0.0, 1)
        << " %), within tolerance " << p.within << " of " << p.judged << ";";
    }
    h << "</p>\n";
  }
  for (const Figure& f : figures) {
    if (f.spec.series.empty()) continue;
    h << "<figure>" << InlineSvg(plots / (f.stem + ".svg")) << "<figcaption>" << Html(f.caption)
      << "</figcaption></figure>\n";
  }
  if (!s.failures.empty()) {
    h << "<h2>Failed twins</h2>\n<ul>\n";
    for (const auto& [twin, why] : s.failures) {
      h << "<li>twin " << twin << ": " << Html(why) << "</li>\n";
    }
    h << "</ul>\n";
  }
  h << "<p>Data: study.json, twins.jsonl (a record per twin), twins.csv, parameters.csv; each "
       "twin's scenario and campaign in twins/; plot data and gnuplot scripts in plots/.</p>\n"
       "</body></html>\n";
  WriteFileAtomically(out / "report.html", h.str());
}

}  // namespace twinbench
