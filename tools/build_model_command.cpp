// twinbench build-model: the hand model of Ch. 4 from the twin's view sequence. Views are
// captured (or read back), selected by the global thresholding process (Alg. 2) with the
// upper cut-off lowered automatically (Alg. 7), ordered by next-best-view (Alg. 3),
// registered by metaview registration (Alg. 4) with any method of the registration core,
// given an origin by the closing test (Eq. 4.12-4.17), and evaluated against the synthetic
// model (Eq. 4.23), by visibility consistency (Eq. 4.24-4.25) and against the truth.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/math/pose.hpp"
#include "core/model/metaview.hpp"
#include "core/model/model_builder.hpp"
#include "core/model/view_selection.hpp"
#include "core/model/visibility.hpp"
#include "core/registration/fine_registration.hpp"
#include "core/registration/pipeline.hpp"
#include "sim/model_views.hpp"
#include "tools/cloud_io.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"

namespace twinbench {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Isometry3d PoseFromJson(const nlohmann::json& j, const std::string& where) {
  const auto& m = j.at("matrix");
  if (!m.is_array() || m.size() != 16)
    throw std::runtime_error(where + ": matrix needs 16 numbers");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = m[4 * r + c].get<double>();
  }
  return T;
}

void SaveViews(const std::filesystem::path& dir, const std::vector<CapturedView>& views) {
  std::filesystem::create_directories(dir);
  nlohmann::json j = nlohmann::json::array();
  for (std::size_t k = 0; k < views.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof(name), "view_%02zu", k);
    WritePcd((dir / (std::string(name) + ".pcd")).string(), views[k].cloud);
    WritePcd((dir / (std::string(name) + "_exact.pcd")).string(), views[k].exact);
    j.push_back({{"cloud", std::string(name) + ".pcd"},
                 {"exact", std::string(name) + "_exact.pcd"},
                 {"angle_deg", views[k].angle_deg},
                 {"T_sensor_tcp_fk", PoseJson(views[k].T_sensor_tcp_fk)},
                 {"T_sensor_tcp_true", PoseJson(views[k].T_sensor_tcp_true)}});
  }
  WriteJson((dir / "views.json").string(), j);
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The signed angle of a motion about the sensor-frame axis `axis` (the turn's axis).
double SignedAngle(const Eigen::Isometry3d& T, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d w = RotationLog(T.linear());
  return w.norm() * (w.dot(axis) < 0.0 ? -1.0 : 1.0);
}

// The views: read back from an earlier run, or captured (and saved for such a rerun).
std::vector<CapturedView> ObtainViews(const BuildModelOptions& o, const Scenario& scenario,
                                      const std::filesystem::path& out) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<CapturedView> views;
  if (!o.views_dir.empty()) {
    views = LoadViews(o.views_dir);
    std::printf("views: %zu read from %s (%.1f s)\n", views.size(), o.views_dir.c_str(),
                Seconds(t0));
  } else {
    std::vector<std::string> skipped;
    views = CaptureViews(scenario, o.pose, ViewSequenceAngles(o.sequence), &skipped);
    for (const auto& s : skipped) std::printf("  view skipped: %s\n", s.c_str());
    SaveViews(out / "views", views);
    std::printf("views: %zu captured and saved to %s (%.1f s)\n", views.size(),
                (out / "views").string().c_str(), Seconds(t0));
  }
  if (views.size() < 3) throw std::runtime_error("build-model: fewer than 3 views");
  return views;
}

// The views' clouds, exact clouds, depth extrema and poses, as arrays.
struct ViewData {
  std::vector<PointCloud> clouds, exact;
  std::vector<ViewDepths> depths;
  std::vector<Eigen::Isometry3d> T_fk, T_true;
  int n = 0;
};

ViewData Unpack(const std::vector<CapturedView>& views) {
  ViewData d;
  for (const auto& v : views) {
    d.clouds.push_back(v.cloud);
    d.exact.push_back(v.exact);
    d.depths.push_back(DepthsOf(v.cloud));
    d.T_fk.push_back(v.T_sensor_tcp_fk);
    d.T_true.push_back(v.T_sensor_tcp_true);
  }
  d.n = static_cast<int>(views.size());
  return d;
}

// Registration of one view to the model, by the chosen method: view to view (or to the
// growing model) in one pass, as Ch. 4; the refinement pass is the campaign's, for a cloud
// against a finished model.
RegistrationPipelineSettings ViewRegistration(const Scenario& scenario,
                                              const BuildModelOptions& o) {
  RegistrationPipelineSettings reg = scenario.registration;
  reg.fine.max_correspondence_distance = o.max_correspondence_mm * 1e-3;
  reg.fine.refine_distance = 0.0;
  for (const FineResidual r : kFineResiduals) {
    if (o.fine == FineResidualName(r)) reg.fine.residual = r;
  }
  reg.fine.num_threads = reg.sift.num_threads = 2;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 2;
  return reg;
}

// Baseline: plain sequential pair-wise registration, view k to view k-1 (Fig. 4.2).
struct Baseline {
  double worst = 0.0;  ///< rad, worst |H_k vs S_k|
  VisibilityConsistency vis;
};

Baseline SequentialBaseline(const ViewData& d, const PairwiseRegistrar& registrar,
                            const VisibilitySettings& vis) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Eigen::Isometry3d> H_seq(d.n, Eigen::Isometry3d::Identity());
  const std::vector<Eigen::Isometry3d> S_seq = SyntheticMotions(d.T_fk, 0);
  for (int k = 1; k < d.n; ++k) {
    const Eigen::Isometry3d guess_rel = S_seq[k - 1].inverse() * S_seq[k];
    const RegistrationResult r = registrar(d.clouds[k], d.clouds[k - 1], guess_rel);
    H_seq[k] = H_seq[k - 1] * r.T_target_source;
  }
  std::vector<int> all(d.n);
  for (int k = 0; k < d.n; ++k) all[k] = k;
  Baseline b;
  b.vis = CompareVisibility(MergeViews(d.clouds, H_seq, all, 0.001),
                            MergeViews(d.clouds, S_seq, all, 0.001), vis);
  for (int k = 0; k < d.n; ++k) {
    b.worst = std::max(b.worst, RotationAngle((S_seq[k].inverse() * H_seq[k]).linear()));
  }
  std::printf(
      "\nbaseline, sequential pair-wise over all %d views (%.1f s): worst |H_k vs S_k| "
      "%.2f deg, inconsistent %.1f %%, out of bounds %.1f %%, z-buffer RMS %.2f mm\n",
      d.n, Seconds(t0), b.worst / kDeg, b.vis.inconsistent_percent, b.vis.out_of_bounds_percent,
      b.vis.zbuffer_rms * 1e3);
  return b;
}

void PrintCutOff(const ModelBuildResult& result, const BuildModelOptions& o) {
  std::printf(
      "\nautomatic cut-off (Alg. 7): pass when <= %.1f %% of the model's z-buffer pixels "
      "are inconsistent with the synthetic model's (absent there, or > %.1f mm off)\n",
      o.max_inconsistent_percent, o.consistency_tolerance_mm);
  std::printf("  %-9s %-6s %6s %-28s %8s %8s %9s %9s\n", "cut-off", "series", "views", "order",
              "incons %", "out %", "zRMS mm", "worst deg");
  for (const ModelBuildAttempt& a : result.attempts) {
    std::string order;
    for (const int k : a.selection.order) order += (order.empty() ? "" : ",") + std::to_string(k);
    if (order.size() > 28) order = order.substr(0, 25) + "...";
    std::printf("  %5.0f %%   %-6s %6zu %-28s %8.1f %8.1f %9.3f %9.3f%s\n", 100 * a.fraction,
                a.selection.used_max ? "max" : "min", a.used.size(), order.c_str(),
                a.vs_synthetic.inconsistent_percent, a.vs_synthetic.out_of_bounds_percent,
                a.vs_synthetic.zbuffer_rms * 1e3, a.worst_deviation / kDeg,
                a.passed ? "  pass" : "");
  }
  if (!result.passed) std::printf("  no cut-off passed; the last attempt is kept and reported\n");
}

// The model's origin: the closing test's (Eq. 4.12) carries the FK error of the best view's
// pose; beside it the model registered (GICP) to the hand's design geometry in its TCP
// frame, which needs no FK at all.
struct Origin {
  PointCloud design;
  DesignOrigin from_design;
  bool use_design = false;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
  PoseError vs_fk, vs_true, design_vs_true, fk_error;
};

Origin ChooseOrigin(const Scenario& scenario, const BuildModelOptions& o,
                    const std::vector<CapturedView>& views, const ViewData& d,
                    const ModelBuildResult& result) {
  const auto t0 = std::chrono::steady_clock::now();
  const int b = result.best_view;
  Origin r;
  std::vector<double> used_angles;
  for (const int k : result.kept().used) used_angles.push_back(views[k].angle_deg);
  r.design = DesignHandModel(scenario, o.pose, used_angles, 0.001);
  r.from_design = OriginFromDesign(result.model_sensor, r.design, result.origin,
                                   o.design_correspondence_mm * 1e-3);
  const double design_s = Seconds(t0);
  r.use_design = o.origin == "design" && r.from_design.fit.converged;
  r.origin = r.use_design ? r.from_design.origin : result.origin;
  r.vs_fk = ComputePoseError(result.origin, d.T_fk[b]);      // the synthetic model's
  r.vs_true = ComputePoseError(result.origin, d.T_true[b]);  // the twin's TCP_0
  r.design_vs_true = ComputePoseError(r.from_design.origin, d.T_true[b]);
  r.fk_error = ComputePoseError(d.T_fk[b], d.T_true[b]);
  std::printf(
      "\norigin: closing test %.3f mm / %.3f deg from the true TCP_0 (the best view's FK "
      "error: %.3f mm / %.3f deg); registered to the design hand (%zu points, %.1f s, %s) "
      "%.3f mm / %.3f deg; the model is written with the %s origin\n",
      r.vs_true.e_t * 1e3, r.vs_true.e_theta / kDeg, r.fk_error.e_t * 1e3,
      r.fk_error.e_theta / kDeg, r.design.size(), design_s,
      r.from_design.fit.converged ? "converged" : "not converged", r.design_vs_true.e_t * 1e3,
      r.design_vs_true.e_theta / kDeg, r.use_design ? "design" : "closing-test");
  return r;
}

// Tables 4.3-4.4: H_k against S_k for every registered view, beside the truth.
struct MotionTable {
  std::vector<std::vector<double>> rows;
  double mean = 0.0, max = 0.0;  ///< deg
};

MotionTable MotionsAgainstSynthetic(const std::vector<CapturedView>& views, const ViewData& d,
                                    const ModelBuildResult& result) {
  const ModelBuildAttempt& best = result.kept();
  const int b = result.best_view;
  const std::vector<Eigen::Isometry3d>& S = result.S;
  const std::vector<Eigen::Isometry3d> S_true = SyntheticMotions(d.T_true, b);
  const Eigen::Vector3d axis = d.T_fk[b].linear().col(2);
  std::printf("\nTable 4.3 / 4.4 (view %d is the best view):\n  %-5s %8s %10s %10s %10s %10s\n", b,
              "view", "angle", "S_k deg", "H_k deg", "|dev| deg", "true deg");
  MotionTable t;
  double sum = 0.0;
  for (const int k : best.selection.order) {
    if (k == b || !best.metaview.registered[k]) continue;
    const double s = SignedAngle(S[k], axis) / kDeg,
                 h = SignedAngle(best.metaview.H[k], axis) / kDeg;
    const double dev = RotationAngle((S[k].inverse() * best.metaview.H[k]).linear()) / kDeg;
    const double tr = RotationAngle((S_true[k].inverse() * best.metaview.H[k]).linear()) / kDeg;
    sum += dev;
    t.max = std::max(t.max, dev);
    std::printf("  %-5d %8.0f %10.4f %10.4f %10.4f %10.4f\n", k, views[k].angle_deg, s, h, dev, tr);
    t.rows.push_back({double(k), views[k].angle_deg, s, h, dev, tr});
  }
  t.mean = t.rows.empty() ? 0.0 : sum / t.rows.size();
  std::printf(
      "  deviation |H_k vs S_k|: mean %.3f deg, max %.3f deg (thesis inner model: 0.88 / "
      "2.2 deg)\n",
      t.mean, t.max);
  return t;
}

// Table 4.7 and the distance to the exact hand.
VisibilityConsistency PrintModelQuality(const BuildModelOptions& o, const ViewData& d,
                                        const ModelBuildResult& result, const Origin& origin,
                                        const VisibilitySettings& vis, double build_s) {
  const ModelBuildAttempt& best = result.kept();
  const PointCloud true_model =
      MergeViews(d.exact, SyntheticMotions(d.T_true, result.best_view), best.used, 0.001);
  const VisibilityConsistency vis_true = CompareVisibility(best.metaview.model, true_model, vis);
  std::printf(
      "\nTable 4.7 (%s): 3D RMS %.3f mm, z-buffer MSE %.4f mm^2 (RMS %.3f mm, median "
      "%.3f mm), out of bounds %.2f %%, origin error %.3f mm / %.3f deg, time %.1f s\n",
      o.method.c_str(), best.vs_synthetic.rms_3d * 1e3, best.vs_synthetic.zbuffer_mse * 1e6,
      best.vs_synthetic.zbuffer_rms * 1e3, best.vs_synthetic.zbuffer_median * 1e3,
      best.vs_synthetic.out_of_bounds_percent, origin.vs_fk.e_t * 1e3, origin.vs_fk.e_theta / kDeg,
      build_s);
  std::printf(
      "  thesis inner model: 3D RMS 0.003 mm, z-buffer MSE 0.50-0.64 mm, out of bounds "
      "8.3-11.5 %%, origin error 3.3-3.4 mm, 0.3-52 h\n");
  std::printf(
      "against the truth: distance from the model to the exact hand median %.3f mm, RMS %.3f "
      "mm (z-buffer RMS %.3f mm, out of bounds %.1f %%)\n",
      vis_true.median_3d * 1e3, vis_true.rms_3d * 1e3, vis_true.zbuffer_rms * 1e3,
      vis_true.out_of_bounds_percent);
  return vis_true;
}

// model.json: what was built, its origins and its quality.
nlohmann::json ModelJson(const Scenario& scenario, const BuildModelOptions& o, const ViewData& d,
                         const ModelBuildResult& result, const Origin& origin,
                         const MotionTable& motions, const VisibilityConsistency& vis_true,
                         const Baseline& baseline, std::size_t model_points, double build_s) {
  const ModelBuildAttempt& best = result.kept();
  nlohmann::json j;
  j["scenario"] = scenario.path;
  j["method"] = o.method;
  j["sequence"] = o.sequence;
  j["model"] = o.model;
  j["views"] = d.n;
  j["best_view"] = result.best_view;
  j["order"] = best.selection.order;
  j["registered"] = best.used;
  j["cut_off_fraction"] = best.fraction;
  j["passed_visibility_check"] = result.passed;
  j["series"] = best.selection.used_max ? "max" : "min";
  j["origin_T_sensor_tcp"] = PoseJson(origin.origin);
  j["origin_method"] = origin.use_design ? "design" : "closing-test";
  j["closing_test_origin_T_sensor_tcp"] = PoseJson(result.origin);
  j["closing_test_origin_vs_synthetic"] = ErrorJson(origin.vs_fk);
  j["closing_test_origin_vs_true"] = ErrorJson(origin.vs_true);
  j["design_origin_T_sensor_tcp"] = PoseJson(origin.from_design.origin);
  j["design_origin_vs_true"] = ErrorJson(origin.design_vs_true);
  j["design_fit_converged"] = origin.from_design.fit.converged;
  j["fk_error_best_view"] = ErrorJson(origin.fk_error);
  j["hk_vs_sk_mean_deg"] = motions.mean;
  j["hk_vs_sk_max_deg"] = motions.max;
  j["vs_synthetic"] = {{"rms_3d_mm", best.vs_synthetic.rms_3d * 1e3},
                       {"inconsistent_percent", best.vs_synthetic.inconsistent_percent},
                       {"zbuffer_mse_mm2", best.vs_synthetic.zbuffer_mse * 1e6},
                       {"out_of_bounds_percent", best.vs_synthetic.out_of_bounds_percent}};
  j["vs_true"] = {{"rms_3d_mm", vis_true.rms_3d * 1e3},
                  {"median_3d_mm", vis_true.median_3d * 1e3},
                  {"zbuffer_mse_mm2", vis_true.zbuffer_mse * 1e6},
                  {"out_of_bounds_percent", vis_true.out_of_bounds_percent}};
  j["baseline_sequential"] = {{"worst_hk_vs_sk_deg", baseline.worst / kDeg},
                              {"out_of_bounds_percent", baseline.vis.out_of_bounds_percent},
                              {"inconsistent_percent", baseline.vis.inconsistent_percent},
                              {"zbuffer_rms_mm", baseline.vis.zbuffer_rms * 1e3}};
  j["model_points"] = model_points;
  j["build_seconds"] = build_s;
  return j;
}

// view_depths.csv and Fig. 4.4-4.6: depth extrema per view, the cut-off and the chosen
// views in order.
void WriteViewDepths(const std::filesystem::path& out, const BuildModelOptions& o,
                     const std::vector<CapturedView>& views, const ViewData& d,
                     const ModelBuildAttempt& best) {
  std::vector<std::vector<double>> depth_rows;
  for (int k = 0; k < d.n; ++k) {
    const auto pos = std::find(best.selection.order.begin(), best.selection.order.end(), k);
    const double rank =
        pos == best.selection.order.end() ? -1.0 : double(pos - best.selection.order.begin());
    depth_rows.push_back(
        {double(k), views[k].angle_deg, d.depths[k].min_depth, d.depths[k].max_depth, rank});
  }
  WriteCsv((out / "view_depths.csv").string(),
           {"view", "angle_deg", "min_depth_m", "max_depth_m", "order_rank"}, depth_rows);
  const SeriesSelection& used =
      best.selection.used_max ? best.selection.by_max : best.selection.by_min;
  PlotSpec plot;
  plot.title = "view depths, " + o.sequence + " sequence (cut-off at " +
               std::to_string(int(std::lround(100 * best.fraction))) + " % of the range)";
  plot.xlabel = "view";
  plot.ylabel = "depth (mm)";
  PlotSeries pmax{"max depth", {}, {}}, pmin{"min depth", {}, {}},
      cut{"upper cut-off", {}, {}, "lines"},
      chosen{"chosen (label: order)", {}, {}, "points pt 7 ps 1.5"};
  for (int k = 0; k < d.n; ++k) {
    pmax.x.push_back(k);
    pmax.y.push_back(d.depths[k].max_depth * 1e3);
    pmin.x.push_back(k);
    pmin.y.push_back(d.depths[k].min_depth * 1e3);
    cut.x.push_back(k);
    cut.y.push_back(used.cut_off * 1e3);
  }
  for (std::size_t r = 0; r < best.selection.order.size(); ++r) {
    const int k = best.selection.order[r];
    const double depth =
        (best.selection.used_max ? d.depths[k].max_depth : d.depths[k].min_depth) * 1e3;
    chosen.x.push_back(k);
    chosen.y.push_back(depth);
    char label[96];
    std::snprintf(label, sizeof(label), "set label \"%zu\" at %d,%.2f offset 0,1 center", r, k,
                  depth);
    plot.extra.push_back(label);
  }
  plot.series = {pmax, pmin, cut, chosen};
  Plot((out / "view_depths").string(), plot);
}

}  // namespace

std::vector<CapturedView> LoadViews(const std::filesystem::path& dir) {
  const std::string file = (dir / "views.json").string();
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot open");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": malformed JSON: " + e.what());
  }
  if (!j.is_array()) throw std::runtime_error(file + ": expected an array of views");
  std::vector<CapturedView> views;
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string where = file + ": [" + std::to_string(k) + "]";
    try {
      CapturedView v;
      v.angle_deg = j[k].at("angle_deg").get<double>();
      v.cloud = ReadPcd((dir / j[k].at("cloud").get<std::string>()).string());
      v.exact = ReadPcd((dir / j[k].at("exact").get<std::string>()).string());
      v.T_sensor_tcp_fk = PoseFromJson(j[k].at("T_sensor_tcp_fk"), where + ".T_sensor_tcp_fk");
      v.T_sensor_tcp_true =
          PoseFromJson(j[k].at("T_sensor_tcp_true"), where + ".T_sensor_tcp_true");
      views.push_back(std::move(v));
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
  }
  return views;
}

int RunBuildModel(const BuildModelOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const std::optional<RegistrationMethod> method = ParseMethod(o.method);
  if (!method) throw std::invalid_argument("--method: unknown method '" + o.method + "'");
  const std::filesystem::path out =
      OutputDir(o.out_dir, o.scenario,
                "model_" + o.sequence + "_" + o.method + (o.model == "auto" ? "" : "_" + o.model));
  std::filesystem::create_directories(out);
  // model_tcp.pcd is what a campaign takes for a finished model: removed first, written last.
  std::filesystem::remove(out / "model_tcp.pcd");
  std::printf("twinbench build-model %s (%s sequence, %s) -> %s\n", scenario.path.c_str(),
              o.sequence.c_str(), o.method.c_str(), out.string().c_str());
  const auto t_all = std::chrono::steady_clock::now();
  const std::vector<CapturedView> views = ObtainViews(o, scenario, out);
  const ViewData d = Unpack(views);
  const RegistrationPipelineSettings reg = ViewRegistration(scenario, o);
  const PairwiseRegistrar registrar = [&](const PointCloud& source, const PointCloud& model,
                                          const Eigen::Isometry3d& guess) {
    const FineRegistrationTarget target(model, reg.fine);
    return RegisterWithMethod(*method, source, target, guess, reg);
  };
  VisibilitySettings vis;
  vis.consistency_tolerance = o.consistency_tolerance_mm * 1e-3;
  const Baseline baseline = SequentialBaseline(d, registrar, vis);

  // Alg. 7 around Alg. 2-5, then the origin (Eq. 4.12, averaged) and the TCP-frame model.
  const auto t0 = std::chrono::steady_clock::now();
  ModelBuildSettings build;
  build.visibility = vis;
  build.max_inconsistent_percent = o.max_inconsistent_percent;
  build.thresholding.series = o.model == "inner"   ? DepthSeries::kMax
                              : o.model == "outer" ? DepthSeries::kMin
                                                   : DepthSeries::kLarger;
  const ModelBuildResult result = BuildModel(d.clouds, d.T_fk, registrar, build);
  const double build_s = Seconds(t0);
  PrintCutOff(result, o);
  const Origin origin = ChooseOrigin(scenario, o, views, d, result);
  const PointCloud model_tcp = Transformed(result.model_sensor, origin.origin.inverse());

  // Evaluation: H_k vs S_k (Tables 4.3-4.4), visibility vs the synthetic and true models,
  // surface error against the exact hand.
  const MotionTable motions = MotionsAgainstSynthetic(views, d, result);
  const VisibilityConsistency vis_true = PrintModelQuality(o, d, result, origin, vis, build_s);

  WritePly((out / "model_tcp.ply").string(), model_tcp);
  WritePcd((out / "model_sensor.pcd").string(), result.kept().metaview.model);
  WritePcd((out / "design_tcp.pcd").string(), origin.design);
  WriteJson((out / "model.json").string(),
            ModelJson(scenario, o, d, result, origin, motions, vis_true, baseline, model_tcp.size(),
                      build_s));
  WriteCsv((out / "transformations.csv").string(),
           {"view", "angle_deg", "S_k_deg", "H_k_deg", "deviation_deg", "vs_true_deg"},
           motions.rows);
  WriteViewDepths(out, o, views, d, result.kept());
  WritePcd((out / "model_tcp.pcd").string(), model_tcp);
  std::printf("\nmodel %zu points; %.1f s in all; results in %s\n", model_tcp.size(),
              Seconds(t_all), out.string().c_str());
  return 0;
}

}  // namespace twinbench
