#include "tools/identify_output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/math/pose.hpp"
#include "tools/html.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

// How a parameter is shown: lengths in mm, angles in deg, compliance as the stiffness
// K = 1/c (its standard error by the delta method, SE_c / c^2).
struct Shown {
  double value = NAN, se = NAN, truth = NAN, projected = NAN;
  const char* unit = "";
};

bool IsCompliance(const TreeParameter& p) { return p.group == TreeGroup::kCompliance; }

Shown Show(const TreeEstimate& e, const EstimateTruth* t) {
  Shown s;
  const std::string& u = e.parameter.unit;
  const double truth = t && t->known ? t->value : NAN;
  const double projected = t && t->projected_known ? t->projected : NAN;
  if (IsCompliance(e.parameter)) {
    s.unit = u == "rad/Nm" ? "Nm/rad" : "N/m";
    if (e.identifiable && e.value > 0.0) {
      s.value = 1.0 / e.value;
      s.se = e.standard_error / (e.value * e.value);
    }
    s.truth = truth > 0.0 ? 1.0 / truth : NAN;
    s.projected = projected > 0.0 ? 1.0 / projected : NAN;
    return s;
  }
  const double k = u == "m" ? 1e3 : 1.0 / kDeg;
  s.unit = u == "m" ? "mm" : "deg";
  if (e.identifiable) {
    s.value = k * e.value;
    s.se = k * e.standard_error;
  }
  s.truth = k * truth;
  s.projected = k * projected;
  return s;
}

int Dropped(const RungResult& r) {
  return static_cast<int>(std::count_if(r.parameters.begin(), r.parameters.end(),
                                        [](const TreeEstimate& e) { return !e.identifiable; }));
}

bool AnyPose(const IdentifyInputs& in) {
  return std::any_of(in.problem.frames.begin(), in.problem.frames.end(),
                     [](const MeasuredFrame& f) { return f.pose; });
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

nlohmann::json SummaryJson(const ResidualSummary& s) {
  nlohmann::json j = {{"blocks", s.count},
                      {"mean_mm", s.mean_t * 1e3},
                      {"max_mm", s.max_t * 1e3},
                      {"rms_mm", s.rms_t * 1e3}};
  if (s.rotation_count > 0) {
    j["rotation_blocks"] = s.rotation_count;
    j["mean_deg"] = s.mean_r / kDeg;
    j["max_deg"] = s.max_r / kDeg;
    j["rms_deg"] = s.rms_r / kDeg;
  }
  return j;
}

nlohmann::json PoseJsonOf(const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3d rpy = RpyFromRotation(T.linear()) / kDeg;
  return {{"xyz_m", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"rpy_deg", {rpy.x(), rpy.y(), rpy.z()}}};
}

std::string SummaryLine(const ResidualSummary& s, bool rotation) {
  char b[200];
  std::snprintf(b, sizeof b, "mean %7.4f  max %7.4f  RMS %7.4f mm", s.mean_t * 1e3, s.max_t * 1e3,
                s.rms_t * 1e3);
  std::string out = b;
  if (rotation && s.rotation_count > 0) {
    std::snprintf(b, sizeof b, " | mean %7.4f  max %7.4f  RMS %7.4f deg", s.mean_r / kDeg,
                  s.max_r / kDeg, s.rms_r / kDeg);
    out += b;
  }
  return out;
}

std::string Cell(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

int DigitsOf(const TreeEstimate& e) { return IsCompliance(e.parameter) ? 0 : 4; }

// The residual's translation length and rotation angle of a block (mm, deg).
std::pair<double, double> Lengths(const Eigen::Matrix<double, 6, 1>& r, bool pose) {
  return {r.head<3>().norm() * 1e3, pose ? r.tail<3>().norm() / kDeg : NAN};
}

}  // namespace

std::string CalibratedUrdfName(const IdentifyInputs& in) {
  return in.robot_name + "_calibrated.urdf";
}

void PrintIdentifyResult(const IdentifyInputs& in, const IdentifyResult& r) {
  const TreeIdentification& id = r.identification;
  const bool pose = AnyPose(in);
  std::printf("%s: %d samples (%d not seen at all, left out), %d frame measurements, %zu frames\n",
              in.log.path.c_str(), id.samples, in.log.unseen, id.blocks, in.problem.frames.size());
  if (in.base_estimated) std::printf("base: started from the data (Umeyama on the nominal FK)\n");
  for (std::size_t k = 0; k < id.rungs.size(); ++k) {
    const RungResult& rung = id.rungs[k];
    const int dropped = Dropped(rung);
    std::printf(
        "\nrung %zu '%s': %zu parameters, %zu used, %d dropped; rank %d, condition %.3g; "
        "%d iterations%s; fit %.2f s, CV %.2f s\n",
        k + 1, rung.name.c_str(), rung.parameters.size(), rung.parameters.size() - dropped, dropped,
        rung.rank, rung.condition_number, rung.iterations, rung.converged ? "" : " (NOT converged)",
        rung.seconds_fit, rung.seconds_cv);
    std::printf("  fit, all samples:   %s\n", SummaryLine(rung.fit, pose).c_str());
    if (rung.cross_validated) {
      std::printf("  CV, %d-fold held out: %s\n", in.config.settings.folds,
                  SummaryLine(rung.cv, pose).c_str());
    }
    for (const TreeEstimate& e : rung.parameters) {
      if (!e.identifiable) {
        std::printf(
            "  dropped %-24s absorbed by %s\n", e.parameter.name.c_str(),
            e.coupled_with.empty() ? "(no effect on the data)" : Join(e.coupled_with).c_str());
      }
    }
    if (!rung.outliers.empty())
      std::printf("  %zu samples dropped as outliers\n", rung.outliers.size());
  }
  const RungResult& last = id.rungs.back();
  const std::vector<EstimateTruth>* truth = r.truth.empty() ? nullptr : &r.truth.back();
  std::printf("\nrung '%s' estimates (lengths mm, angles deg, compliance as stiffness K = 1/c)%s\n",
              last.name.c_str(),
              truth ? ", beside the injected truth and the truth in the rung's terms (the rung "
                      "fitted without noise to the true model's predictions; the error is "
                      "against it)"
                    : "");
  std::printf("  %-26s %-7s %13s %11s%s\n", "parameter", "unit", "estimate", "std err",
              truth ? "          true  rung's terms       error  err/SE" : "");
  for (std::size_t i = 0; i < last.parameters.size(); ++i) {
    const TreeEstimate& e = last.parameters[i];
    const EstimateTruth* t = truth ? &(*truth)[i] : nullptr;
    const Shown s = Show(e, t);
    const int d = DigitsOf(e);
    std::printf("  %-26s %-7s %13s %11s", e.parameter.name.c_str(), s.unit,
                Cell(s.value, d).c_str(), Cell(s.se, d).c_str());
    if (t) {
      const double err = t->judged ? std::abs(s.value - s.projected) : NAN;
      std::printf(" %13s %13s %11s %7s%s", Cell(s.truth, d).c_str(), Cell(s.projected, d).c_str(),
                  Cell(err, d).c_str(), Cell(err / s.se, 1).c_str(),
                  e.identifiable ? "" : "  (dropped)");
    }
    if (IsCompliance(e.parameter) && e.identifiable && !(e.value > 0.0)) {
      std::printf("  (compliance %.3g +- %.3g %s: not positive, no stiffness)", e.value,
                  e.standard_error, e.parameter.unit.c_str());
    }
    std::printf("\n");
  }
  std::printf(
      "calibrated URDF read back: FK of the frames against the fit within %.2g m, %.2g rad\n",
      r.urdf_check_t, r.urdf_check_r);
  std::printf("identify: %.2f s\n", r.seconds);
}

nlohmann::json IdentifyJson(const IdentifyInputs& in, const IdentifyResult& r) {
  const KinematicTree& tree = *in.tree;
  nlohmann::json j;
  j["schema"] = "twinbench.identify/1";
  j["robot"] = in.robot_name;
  j["config"] = in.config.path;
  j["urdf"] = in.config.urdf_path;
  j["log"] = in.log.path;
  j["truth"] = in.truth ? in.truth->path : "";
  j["samples"] = r.identification.samples;
  j["frame_measurements"] = r.identification.blocks;
  j["samples_unseen"] = in.log.unseen;
  j["folds"] = in.config.settings.folds;
  j["seed"] = in.config.settings.seed;
  j["noise"] = {{"sigma_mm", in.config.settings.sigma_t * 1e3},
                {"sigma_deg", in.config.settings.sigma_rot / kDeg},
                {"estimated", in.config.settings.estimate_noise}};
  j["torques"] = in.config.torques == TorqueSource::kGravity ? "gravity" : "measured";
  j["base_start"] = PoseJsonOf(in.problem.base);
  j["base_start_from_data"] = in.base_estimated;
  for (std::size_t f = 0; f < in.problem.frames.size(); ++f) {
    const MeasuredFrame& m = in.problem.frames[f];
    j["frames"].push_back({{"name", m.name},
                           {"link", tree.links()[m.link].name},
                           {"type", m.pose ? "pose" : "point"},
                           {"start", PoseJsonOf(m.offset)},
                           {"calibrated_link", r.frame_links[f]}});
  }
  for (std::size_t k = 0; k < r.identification.rungs.size(); ++k) {
    const RungResult& rung = r.identification.rungs[k];
    nlohmann::json jr;
    jr["name"] = rung.name;
    for (const GroupSelection& g : rung.groups) {
      nlohmann::json names = nlohmann::json::array();
      for (int joint : g.joints) names.push_back(tree.joints()[joint].name);
      jr["groups"].push_back({{"group", TreeGroupName(g.group)}, {"joints", names}});
    }
    jr["parameters_total"] = rung.parameters.size();
    jr["parameters_dropped"] = Dropped(rung);
    jr["rank"] = rung.rank;
    jr["condition_number"] = rung.condition_number;
    jr["iterations"] = rung.iterations;
    jr["converged"] = rung.converged;
    jr["outlier_samples"] = rung.outliers;
    jr["fit"] = SummaryJson(rung.fit);
    jr["cv"] = rung.cross_validated ? SummaryJson(rung.cv) : nlohmann::json();
    for (std::size_t f = 0; f < in.problem.frames.size(); ++f) {
      nlohmann::json jf = {{"frame", in.problem.frames[f].name},
                           {"fit", SummaryJson(rung.fit_frames[f])}};
      if (rung.cross_validated) jf["cv"] = SummaryJson(rung.cv_frames[f]);
      const ChannelFit& ch = rung.channels[f];
      jf["rms_before_mm"] = ch.rms_t_before * 1e3;
      jf["rms_after_mm"] = ch.rms_t_after * 1e3;
      if (in.problem.frames[f].pose) {
        jf["rms_before_deg"] = ch.rms_rot_before / kDeg;
        jf["rms_after_deg"] = ch.rms_rot_after / kDeg;
      }
      jr["frames"].push_back(jf);
    }
    for (std::size_t i = 0; i < rung.parameters.size(); ++i) {
      const TreeEstimate& e = rung.parameters[i];
      nlohmann::json jp = {{"name", e.parameter.name},
                           {"group", TreeGroupName(e.parameter.group)},
                           {"unit", e.parameter.unit},
                           {"identifiable", e.identifiable},
                           {"value", e.value},
                           {"standard_error", e.standard_error},
                           {"coupled_with", e.coupled_with}};
      if (e.parameter.joint >= 0) jp["joint"] = tree.joints()[e.parameter.joint].name;
      if (e.parameter.frame >= 0) jp["frame"] = in.problem.frames[e.parameter.frame].name;
      if (IsCompliance(e.parameter) && e.identifiable && e.value > 0.0) {
        jp["stiffness"] = 1.0 / e.value;
        jp["stiffness_standard_error"] = e.standard_error / (e.value * e.value);
      }
      if (!r.truth.empty()) {
        const EstimateTruth& t = r.truth[k][i];
        if (t.known) jp["truth"] = t.value;
        if (t.projected_known) jp["truth_in_rung_terms"] = t.projected;
        jp["judged"] = t.judged;
      }
      jr["parameters"].push_back(jp);
    }
    jr["base"] = PoseJsonOf(rung.base);
    for (std::size_t f = 0; f < rung.frame_offsets.size(); ++f) {
      jr["frame_offsets"][in.problem.frames[f].name] = PoseJsonOf(rung.frame_offsets[f]);
    }
    jr["seconds_fit"] = rung.seconds_fit;
    jr["seconds_cv"] = rung.seconds_cv;
    j["rungs"].push_back(jr);
  }
  j["calibrated_urdf"] = {{"file", CalibratedUrdfName(in)},
                          {"rung", r.identification.rungs.back().name},
                          {"read_back_max_error_m", r.urdf_check_t},
                          {"read_back_max_error_rad", r.urdf_check_r}};
  j["seconds"] = r.seconds;
  return j;
}

namespace {

std::string ResidualsCsv(const IdentifyInputs& in, const IdentifyResult& r) {
  std::ostringstream c;
  c.precision(9);
  c << "rung,sample,sample_name,line,frame,fit_x_mm,fit_y_mm,fit_z_mm,fit_rx_deg,fit_ry_deg,"
       "fit_rz_deg,fit_t_mm,fit_r_deg,cv_x_mm,cv_y_mm,cv_z_mm,cv_rx_deg,cv_ry_deg,cv_rz_deg,"
       "cv_t_mm,cv_r_deg\n";
  auto part = [&](const Eigen::Matrix<double, 6, 1>& v, bool pose, bool have) {
    for (int i = 0; i < 6; ++i) {
      c << ',';
      if (have && (i < 3 || pose)) c << (i < 3 ? v[i] * 1e3 : v[i] / kDeg);
    }
    const auto [t, rot] = Lengths(v, pose);
    c << ',';
    if (have) c << t;
    c << ',';
    if (have && pose) c << rot;
  };
  for (std::size_t k = 0; k < r.identification.rungs.size(); ++k) {
    const RungResult& rung = r.identification.rungs[k];
    for (const BlockResidualRecord& b : rung.residuals) {
      const MeasuredFrame& f = in.problem.frames[b.frame];
      std::string name = in.log.names[b.sample];
      if (name.find_first_of(",\"") != std::string::npos) name = "\"" + name + "\"";
      c << k + 1 << ',' << b.sample << ',' << name << ',' << in.log.lines[b.sample] << ','
        << f.name;
      part(b.fit, f.pose, true);
      part(b.held_out, f.pose, rung.cross_validated);
      c << '\n';
    }
  }
  return c.str();
}

// The ladder: fit and held-out RMS per rung.
PlotSpec LadderPlot(const IdentifyResult& r, bool rotation) {
  PlotSpec p;
  p.enhanced = false;
  p.title = rotation ? "the ladder: rotational residual RMS per rung"
                     : "the ladder: translational residual RMS per rung";
  p.xlabel = "rung";
  p.ylabel = rotation ? "RMS (deg)" : "RMS (mm)";
  PlotSeries fit{"fit, all samples", {}, {}, "linespoints lw 2 pt 7"};
  PlotSeries cv{"cross-validated, held out", {}, {}, "linespoints lw 2 pt 5"};
  std::string tics = "set xtics (";
  for (std::size_t k = 0; k < r.identification.rungs.size(); ++k) {
    const RungResult& rung = r.identification.rungs[k];
    fit.x.push_back(k + 1.0);
    fit.y.push_back(rotation ? rung.fit.rms_r / kDeg : rung.fit.rms_t * 1e3);
    if (rung.cross_validated) {
      cv.x.push_back(k + 1.0);
      cv.y.push_back(rotation ? rung.cv.rms_r / kDeg : rung.cv.rms_t * 1e3);
    }
    std::string label = rung.name;
    std::replace(label.begin(), label.end(), '"', '\'');
    tics += (k ? ", \"" : "\"") + label + "\" " + std::to_string(k + 1);
  }
  p.series.push_back(fit);
  if (!cv.x.empty()) p.series.push_back(cv);
  p.extra = {tics + ")", "set logscale y", "set grid",
             "set xrange [0.7:" + std::to_string(r.identification.rungs.size() + 0.3) + "]"};
  return p;
}

// Histograms of the residual lengths of the first and the last rung (fit).
PlotSpec HistogramPlot(const IdentifyInputs& in, const IdentifyResult& r, bool rotation) {
  PlotSpec p;
  p.enhanced = false;
  p.title = rotation ? "rotational residuals of the targets" : "translational residuals";
  p.xlabel = rotation ? "residual angle (deg)" : "residual length (mm)";
  p.ylabel = "frame measurements";
  const auto& rungs = r.identification.rungs;
  std::vector<std::size_t> shown = {0};
  if (rungs.size() > 1) shown.push_back(rungs.size() - 1);
  double top = 0.0;
  std::vector<std::vector<double>> values;
  for (std::size_t k : shown) {
    values.emplace_back();
    for (const BlockResidualRecord& b : rungs[k].residuals) {
      const bool pose = in.problem.frames[b.frame].pose;
      if (rotation && !pose) continue;
      const auto [t, rot] = Lengths(b.fit, pose);
      values.back().push_back(rotation ? rot : t);
      top = std::max(top, values.back().back());
    }
  }
  const int bins = 40;
  const double width = top > 0.0 ? top / bins : 1.0;
  for (std::size_t i = 0; i < shown.size(); ++i) {
    PlotSeries s{"rung " + std::to_string(shown[i] + 1) + " '" + rungs[shown[i]].name + "'",
                 {},
                 {},
                 "steps lw 2"};
    std::vector<double> count(bins + 1, 0.0);
    for (double v : values[i]) count[std::min(bins, static_cast<int>(v / width))] += 1.0;
    for (int b = 0; b <= bins; ++b) {
      s.x.push_back(b * width);
      s.y.push_back(count[b]);
    }
    p.series.push_back(s);
  }
  p.extra = {"set grid"};
  return p;
}

// The residual of every sample, per frame, at the last rung (and the first, faint).
PlotSpec PerSamplePlot(const IdentifyInputs& in, const IdentifyResult& r) {
  PlotSpec p;
  p.enhanced = false;
  p.title = "translational residual per sample";
  p.xlabel = "sample";
  p.ylabel = "residual length (mm)";
  const auto& rungs = r.identification.rungs;
  for (std::size_t k : {std::size_t{0}, rungs.size() - 1}) {
    for (std::size_t f = 0; f < in.problem.frames.size(); ++f) {
      PlotSeries s{in.problem.frames[f].name + ", rung " + std::to_string(k + 1),
                   {},
                   {},
                   k == 0 ? "points pt 6 ps 0.5" : "points pt 7 ps 0.5"};
      for (const BlockResidualRecord& b : rungs[k].residuals) {
        if (b.frame != static_cast<int>(f)) continue;
        s.x.push_back(b.sample);
        s.y.push_back(std::max(1e-6, b.fit.head<3>().norm() * 1e3));
      }
      p.series.push_back(s);
    }
    if (rungs.size() == 1) break;
  }
  p.extra = {"set logscale y", "set key outside right"};
  return p;
}

std::string SummaryCells(const ResidualSummary& s, bool rotation) {
  std::string h = "<td>" + Num(s.mean_t * 1e3, 4) + "</td><td>" + Num(s.max_t * 1e3, 4) +
                  "</td><td>" + Num(s.rms_t * 1e3, 4) + "</td>";
  if (rotation) {
    h += "<td>" + Num(s.mean_r / kDeg, 4) + "</td><td>" + Num(s.max_r / kDeg, 4) + "</td><td>" +
         Num(s.rms_r / kDeg, 4) + "</td>";
  }
  return h;
}

std::string LadderTable(const IdentifyInputs& in, const IdentifyResult& r) {
  const bool rot = AnyPose(in);
  std::ostringstream h;
  const std::string cols = rot ? "6" : "3";
  h << "<table><tr><th rowspan=2>rung</th><th rowspan=2>parameters used / dropped</th>"
       "<th rowspan=2>rank</th><th rowspan=2>condition</th><th colspan="
    << cols << ">fit, all samples</th><th colspan=" << cols
    << ">cross-validated, held out</th></tr>\n<tr>";
  for (int i = 0; i < 2; ++i) {
    h << "<th>mean mm</th><th>max mm</th><th>RMS mm</th>";
    if (rot) h << "<th>mean deg</th><th>max deg</th><th>RMS deg</th>";
  }
  h << "</tr>\n";
  for (std::size_t k = 0; k < r.identification.rungs.size(); ++k) {
    const RungResult& rung = r.identification.rungs[k];
    const int dropped = Dropped(rung);
    h << "<tr><td>" << k + 1 << ". " << Html(rung.name) << "</td><td>"
      << rung.parameters.size() - dropped << " / " << dropped << "</td><td>" << rung.rank
      << "</td><td>" << Sci(rung.condition_number) << "</td>" << SummaryCells(rung.fit, rot);
    if (rung.cross_validated) {
      h << SummaryCells(rung.cv, rot);
    } else {
      h << "<td colspan=" << cols << ">not cross-validated</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string ParameterTable(const RungResult& rung, const std::vector<EstimateTruth>* truth) {
  std::ostringstream h;
  h << "<table><tr><th>parameter</th><th>unit</th><th>estimate</th><th>std err</th>";
  if (truth) {
    h << "<th>true</th><th>true, in the rung's terms</th><th>|error|</th><th>|error| / std "
         "err</th>";
  }
  h << "<th>note</th></tr>\n";
  for (std::size_t i = 0; i < rung.parameters.size(); ++i) {
    const TreeEstimate& e = rung.parameters[i];
    const EstimateTruth* t = truth ? &(*truth)[i] : nullptr;
    const Shown s = Show(e, t);
    const int d = DigitsOf(e);
    h << "<tr><td>" << Html(e.parameter.name) << "</td><td>" << s.unit << "</td><td>"
      << Num(s.value, d) << "</td><td>" << Num(s.se, d) << "</td>";
    if (t) {
      const double err = t->judged ? std::abs(s.value - s.projected) : NAN;
      h << "<td>" << Num(s.truth, d) << "</td><td>" << Num(s.projected, d) << "</td><td>"
        << Num(err, d) << "</td><td>" << Num(s.se > 0.0 ? err / s.se : NAN, 2) << "</td>";
    }
    std::string note;
    if (!e.identifiable) {
      note = "dropped" + (e.coupled_with.empty() ? std::string(": no effect on the data")
                                                 : ": absorbed by " + Join(e.coupled_with));
    } else if (!e.coupled_with.empty()) {
      note = "absorbs " + Join(e.coupled_with);
    }
    if (IsCompliance(e.parameter) && e.identifiable && !(e.value > 0.0)) {
      char b[160];
      std::snprintf(b, sizeof b, "%scompliance %.3g +- %.3g %s: not positive, no stiffness",
                    note.empty() ? "" : "; ", e.value, e.standard_error, e.parameter.unit.c_str());
      note += b;
    }
    h << "<td>" << Html(note) << "</td></tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string Report(const IdentifyInputs& in, const IdentifyResult& r,
                   const std::filesystem::path& plots, bool rot) {
  std::ostringstream h;
  const TreeIdentification& id = r.identification;
  h << HtmlHead("twinbench identify: " + in.robot_name);
  h << "<h1>Kinematic identification of " << Html(in.robot_name) << "</h1>\n<p>URDF <code>"
    << Html(in.config.urdf_path) << "</code>, log <code>" << Html(in.log.path) << "</code> ("
    << id.samples << " samples, " << id.blocks << " frame measurements; " << in.log.unseen
    << " samples with no frame seen left out), config <code>" << Html(in.config.path)
    << "</code>. Noise " << Num(in.config.settings.sigma_t * 1e3, 3) << " mm, "
    << Num(in.config.settings.sigma_rot / kDeg, 3) << " deg"
    << (in.config.settings.estimate_noise ? " (a start; estimated per frame)" : " (fixed)") << "; "
    << in.config.settings.folds << "-fold cross-validation, seed " << in.config.settings.seed
    << "; compliance loads: "
    << (in.config.torques == TorqueSource::kGravity ? "gravity of the URDF's inertials"
                                                    : "measured efforts")
    << ".</p>\n";
  if (in.truth) {
    h << "<p>Truth from <code>" << Html(in.truth->path) << "</code> (" << Html(in.truth->source)
      << "): each estimate beside the injected value and the truth in the rung's own terms, "
         "the rung fitted without noise to what the true model predicts at the log's samples "
         "(a parameter that absorbs a dropped one, or an error the rung does not model, takes "
         "its share). The error is against the latter.</p>\n";
  }
  h << "<h2>The ladder</h2>\n" << LadderTable(in, r);
  h << "<figure>" << InlineSvg(plots / "ladder_mm.svg")
    << "<figcaption>Residual RMS per rung over all samples and on the held-out fold: a rung "
       "that only fits noise lowers the first and not the second.</figcaption></figure>\n";
  if (rot) {
    h << "<figure>" << InlineSvg(plots / "ladder_deg.svg")
      << "<figcaption>The same for the targets' rotation.</figcaption></figure>\n";
  }
  h << "<h2>Residuals</h2>\n<figure>" << InlineSvg(plots / "histogram_mm.svg")
    << "<figcaption>Translational residuals, first and last rung.</figcaption></figure>\n";
  if (rot) {
    h << "<figure>" << InlineSvg(plots / "histogram_deg.svg")
      << "<figcaption>Rotational residuals of the 6-D targets.</figcaption></figure>\n";
  }
  h << "<figure>" << InlineSvg(plots / "per_sample.svg")
    << "<figcaption>Each sample's translational residual per frame, first (open) and last "
       "(filled) rung.</figcaption></figure>\n";
  h << "<h2>Per frame</h2>\n<table><tr><th>rung</th><th>frame</th><th>fit RMS mm</th>"
       "<th>CV RMS mm</th><th>fit RMS deg</th><th>CV RMS deg</th></tr>\n";
  for (std::size_t k = 0; k < id.rungs.size(); ++k) {
    const RungResult& rung = id.rungs[k];
    for (std::size_t f = 0; f < in.problem.frames.size(); ++f) {
      const bool pose = in.problem.frames[f].pose;
      h << "<tr><td>" << k + 1 << "</td><td>" << Html(in.problem.frames[f].name) << "</td><td>"
        << Num(rung.fit_frames[f].rms_t * 1e3, 4) << "</td><td>"
        << (rung.cross_validated ? Num(rung.cv_frames[f].rms_t * 1e3, 4) : "&ndash;") << "</td><td>"
        << (pose ? Num(rung.fit_frames[f].rms_r / kDeg, 4) : "&ndash;") << "</td><td>"
        << (pose && rung.cross_validated ? Num(rung.cv_frames[f].rms_r / kDeg, 4) : "&ndash;")
        << "</td></tr>\n";
    }
  }
  h << "</table>\n<h2>Parameters</h2>\n<p>Lengths in mm, angles in deg, compliance shown as the "
       "stiffness K = 1/c. Corrections of the URDF's nominal values; base and frames as "
       "corrections of their start.</p>\n";
  for (std::size_t k = id.rungs.size(); k-- > 0;) {
    const RungResult& rung = id.rungs[k];
    h << "<h3>rung " << k + 1 << ": " << Html(rung.name) << "</h3>\n"
      << ParameterTable(rung, r.truth.empty() ? nullptr : &r.truth[k]);
  }
  h << "<h2>Calibrated URDF</h2>\n<p><code>" << Html(CalibratedUrdfName(in))
    << "</code>: the last rung's corrections (joint origins corrected, offsets folded in, the "
       "measured frames as fixed links). Read back, its FK of the frames reproduces the fit "
       "within "
    << Sci(r.urdf_check_t) << " m and " << Sci(r.urdf_check_r) << " rad.</p>\n";
  h << "<p>Data: identify.json, residuals.csv; plot data and gnuplot scripts in plots/.</p>\n"
       "</body></html>\n";
  return h.str();
}

}  // namespace

void WriteIdentifyOutputs(const std::filesystem::path& out, const IdentifyInputs& in,
                          const IdentifyResult& r) {
  const std::filesystem::path plots = out / "plots";
  std::filesystem::create_directories(plots);
  WriteFileAtomically(out / "identify.json", IdentifyJson(in, r).dump(2) + "\n");
  WriteFileAtomically(out / "residuals.csv", ResidualsCsv(in, r));
  WriteFileAtomically(out / CalibratedUrdfName(in), r.calibrated_urdf);
  const bool rot = AnyPose(in);
  std::vector<std::pair<std::string, PlotSpec>> figures = {
      {(plots / "ladder_mm").string(), LadderPlot(r, false)},
      {(plots / "histogram_mm").string(), HistogramPlot(in, r, false)},
      {(plots / "per_sample").string(), PerSamplePlot(in, r)}};
  if (rot) {
    figures.emplace_back((plots / "ladder_deg").string(), LadderPlot(r, true));
    figures.emplace_back((plots / "histogram_deg").string(), HistogramPlot(in, r, true));
  }
  Plots(figures);
  WriteFileAtomically(out / "report.html", Report(in, r, plots, rot));
}

}  // namespace twinbench
