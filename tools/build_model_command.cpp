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

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The signed angle of a motion about the sensor-frame axis `axis` (the turn's axis).
double SignedAngle(const Eigen::Isometry3d& T, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d w = RotationLog(T.linear());
  return w.norm() * (w.dot(axis) < 0.0 ? -1.0 : 1.0);
}

}  // namespace

int RunBuildModel(const BuildModelOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const std::optional<RegistrationMethod> method = ParseMethod(o.method);
  if (!method) throw std::invalid_argument("--method: unknown method '" + o.method + "'");
  const std::filesystem::path out =
      OutputDir(o.out_dir, o.scenario,
                "model_" + o.sequence + "_" + o.method + (o.model == "auto" ? "" : "_" + o.model));
  std::filesystem::create_directories(out);
  std::printf("twinbench build-model %s (%s sequence, %s) -> %s\n", scenario.path.c_str(),
              o.sequence.c_str(), o.method.c_str(), out.string().c_str());
  const auto t_all = std::chrono::steady_clock::now();

  // 1. The views.
  std::vector<CapturedView> views;
  auto t0 = std::chrono::steady_clock::now();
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
  const int n = static_cast<int>(views.size());
  std::vector<PointCloud> clouds, exact;
  std::vector<ViewDepths> depths;
  std::vector<Eigen::Isometry3d> T_fk, T_true;
  for (const auto& v : views) {
    clouds.push_back(v.cloud);
    exact.push_back(v.exact);
    depths.push_back(DepthsOf(v.cloud));
    T_fk.push_back(v.T_sensor_tcp_fk);
    T_true.push_back(v.T_sensor_tcp_true);
  }

  // 2. Registration of one view to the model, by the chosen method.
  RegistrationPipelineSettings reg = scenario.registration;
  reg.fine.max_correspondence_distance = o.max_correspondence_mm * 1e-3;
  // View to view (or to the growing model) in one pass, as Ch. 4: the refinement pass is
  // the campaign's, for a cloud against a finished model.
  reg.fine.refine_distance = 0.0;
  for (const FineResidual r : kFineResiduals) {
    if (o.fine == FineResidualName(r)) reg.fine.residual = r;
  }
  reg.fine.num_threads = reg.sift.num_threads = 2;
  reg.fpfh.num_threads = reg.shot.num_threads = reg.cshot.num_threads = 2;
  const PairwiseRegistrar registrar = [&](const PointCloud& source, const PointCloud& model,
                                          const Eigen::Isometry3d& guess) {
    const FineRegistrationTarget target(model, reg.fine);
    return RegisterWithMethod(*method, source, target, guess, reg);
  };

  // 3. Baseline: plain sequential pair-wise registration, view k to view k-1 (Fig. 4.2).
  t0 = std::chrono::steady_clock::now();
  std::vector<Eigen::Isometry3d> H_seq(n, Eigen::Isometry3d::Identity());
  const std::vector<Eigen::Isometry3d> S_seq = SyntheticMotions(T_fk, 0);
  for (int k = 1; k < n; ++k) {
    const Eigen::Isometry3d guess_rel = S_seq[k - 1].inverse() * S_seq[k];
    const RegistrationResult r = registrar(clouds[k], clouds[k - 1], guess_rel);
    H_seq[k] = H_seq[k - 1] * r.T_target_source;
  }
  std::vector<int> all(n);
  for (int k = 0; k < n; ++k) all[k] = k;
  const PointCloud seq_model = MergeViews(clouds, H_seq, all, 0.001);
  const PointCloud seq_synth = MergeViews(clouds, S_seq, all, 0.001);
  VisibilitySettings vis;
  vis.consistency_tolerance = o.consistency_tolerance_mm * 1e-3;
  const VisibilityConsistency seq_vis = CompareVisibility(seq_model, seq_synth, vis);
  double seq_worst = 0.0;
  for (int k = 0; k < n; ++k) {
    seq_worst = std::max(seq_worst, RotationAngle((S_seq[k].inverse() * H_seq[k]).linear()));
  }
  std::printf(
      "\nbaseline, sequential pair-wise over all %d views (%.1f s): worst |H_k vs S_k| "
      "%.2f deg, inconsistent %.1f %%, out of bounds %.1f %%, z-buffer RMS %.2f mm\n",
      n, Seconds(t0), seq_worst / kDeg, seq_vis.inconsistent_percent, seq_vis.out_of_bounds_percent,
      seq_vis.zbuffer_rms * 1e3);

  // 4. Alg. 7 around Alg. 2-5, then the origin (Eq. 4.12, averaged) and the TCP-frame model.
  t0 = std::chrono::steady_clock::now();
  ModelBuildSettings build;
  build.visibility = vis;
  build.max_inconsistent_percent = o.max_inconsistent_percent;
  build.thresholding.series = o.model == "inner"   ? DepthSeries::kMax
                              : o.model == "outer" ? DepthSeries::kMin
                                                   : DepthSeries::kLarger;
  const ModelBuildResult result = BuildModel(clouds, T_fk, registrar, build);
  const double build_s = Seconds(t0);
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
  const ModelBuildAttempt& best = result.kept();
  const int b = result.best_view;
  // The closing test's origin (Eq. 4.12) carries the FK error of the best view's pose.
  // Beside it: the model registered (GICP) to the hand's design geometry in its TCP frame,
  // which needs no FK at all.
  t0 = std::chrono::steady_clock::now();
  std::vector<double> used_angles;
  for (const int k : best.used) used_angles.push_back(views[k].angle_deg);
  const PointCloud design = DesignHandModel(scenario, o.pose, used_angles, 0.001);
  const DesignOrigin from_design = OriginFromDesign(result.model_sensor, design, result.origin,
                                                    o.design_correspondence_mm * 1e-3);
  const RegistrationResult& design_fit = from_design.fit;
  const Eigen::Isometry3d& origin_design = from_design.origin;
  const double design_s = Seconds(t0);
  const bool use_design = o.origin == "design" && design_fit.converged;
  const Eigen::Isometry3d origin = use_design ? origin_design : result.origin;
  const PoseError vs_fk = ComputePoseError(result.origin, T_fk[b]);      // the synthetic model's
  const PoseError vs_true = ComputePoseError(result.origin, T_true[b]);  // the twin's TCP_0
  const PoseError design_vs_true = ComputePoseError(origin_design, T_true[b]);
  const PoseError fk_error = ComputePoseError(T_fk[b], T_true[b]);
  const PointCloud model_tcp = Transformed(result.model_sensor, origin.inverse());
  std::printf(
      "\norigin: closing test %.3f mm / %.3f deg from the true TCP_0 (the best view's FK "
      "error: %.3f mm / %.3f deg); registered to the design hand (%zu points, %.1f s, %s) "
      "%.3f mm / %.3f deg; the model is written with the %s origin\n",
      vs_true.e_t * 1e3, vs_true.e_theta / kDeg, fk_error.e_t * 1e3, fk_error.e_theta / kDeg,
      design.size(), design_s, design_fit.converged ? "converged" : "not converged",
      design_vs_true.e_t * 1e3, design_vs_true.e_theta / kDeg,
      use_design ? "design" : "closing-test");

  // 6. Evaluation: H_k vs S_k (Tables 4.3-4.4), visibility vs the synthetic and true models,
  // surface error against the exact hand.
  const std::vector<Eigen::Isometry3d>& S = result.S;
  const std::vector<Eigen::Isometry3d> S_true = SyntheticMotions(T_true, b);
  const Eigen::Vector3d axis = T_fk[b].linear().col(2);
  std::printf("\nTable 4.3 / 4.4 (view %d is the best view):\n  %-5s %8s %10s %10s %10s %10s\n", b,
              "view", "angle", "S_k deg", "H_k deg", "|dev| deg", "true deg");
  std::vector<std::vector<double>> table;
  double dev_sum = 0.0, dev_max = 0.0;
  for (const int k : best.selection.order) {
    if (k == b || !best.metaview.registered[k]) continue;
    const double s = SignedAngle(S[k], axis) / kDeg,
                 h = SignedAngle(best.metaview.H[k], axis) / kDeg;
    const double dev = RotationAngle((S[k].inverse() * best.metaview.H[k]).linear()) / kDeg;
    const double tr = RotationAngle((S_true[k].inverse() * best.metaview.H[k]).linear()) / kDeg;
    dev_sum += dev;
    dev_max = std::max(dev_max, dev);
    std::printf("  %-5d %8.0f %10.4f %10.4f %10.4f %10.4f\n", k, views[k].angle_deg, s, h, dev, tr);
    table.push_back({double(k), views[k].angle_deg, s, h, dev, tr});
  }
  const double dev_mean = table.empty() ? 0.0 : dev_sum / table.size();
  std::printf(
      "  deviation |H_k vs S_k|: mean %.3f deg, max %.3f deg (thesis inner model: 0.88 / "
      "2.2 deg)\n",
      dev_mean, dev_max);
  const PointCloud true_model = MergeViews(exact, S_true, best.used, 0.001);
  const VisibilityConsistency vis_true = CompareVisibility(best.metaview.model, true_model, vis);
  std::printf(
      "\nTable 4.7 (%s): 3D RMS %.3f mm, z-buffer MSE %.4f mm^2 (RMS %.3f mm, median "
      "%.3f mm), out of bounds %.2f %%, origin error %.3f mm / %.3f deg, time %.1f s\n",
      o.method.c_str(), best.vs_synthetic.rms_3d * 1e3, best.vs_synthetic.zbuffer_mse * 1e6,
      best.vs_synthetic.zbuffer_rms * 1e3, best.vs_synthetic.zbuffer_median * 1e3,
      best.vs_synthetic.out_of_bounds_percent, vs_fk.e_t * 1e3, vs_fk.e_theta / kDeg, build_s);
  std::printf(
      "  thesis inner model: 3D RMS 0.003 mm, z-buffer MSE 0.50-0.64 mm, out of bounds "
      "8.3-11.5 %%, origin error 3.3-3.4 mm, 0.3-52 h\n");
  std::printf(
      "against the truth: distance from the model to the exact hand median %.3f mm, RMS %.3f "
      "mm (z-buffer RMS %.3f mm, out of bounds %.1f %%)\n",
      vis_true.median_3d * 1e3, vis_true.rms_3d * 1e3, vis_true.zbuffer_rms * 1e3,
      vis_true.out_of_bounds_percent);

  // 7. Outputs.
  WritePcd((out / "model_tcp.pcd").string(), model_tcp);
  WritePly((out / "model_tcp.ply").string(), model_tcp);
  WritePcd((out / "model_sensor.pcd").string(), best.metaview.model);
  WritePcd((out / "design_tcp.pcd").string(), design);
  nlohmann::json j;
  j["scenario"] = scenario.path;
  j["method"] = o.method;
  j["sequence"] = o.sequence;
  j["model"] = o.model;
  j["views"] = n;
  j["best_view"] = b;
  j["order"] = best.selection.order;
  j["registered"] = best.used;
  j["cut_off_fraction"] = best.fraction;
  j["passed_visibility_check"] = result.passed;
  j["series"] = best.selection.used_max ? "max" : "min";
  j["origin_T_sensor_tcp"] = PoseJson(origin);
  j["origin_method"] = use_design ? "design" : "closing-test";
  j["closing_test_origin_T_sensor_tcp"] = PoseJson(result.origin);
  j["closing_test_origin_vs_synthetic"] = ErrorJson(vs_fk);
  j["closing_test_origin_vs_true"] = ErrorJson(vs_true);
  j["design_origin_T_sensor_tcp"] = PoseJson(origin_design);
  j["design_origin_vs_true"] = ErrorJson(design_vs_true);
  j["design_fit_converged"] = design_fit.converged;
  j["fk_error_best_view"] = ErrorJson(fk_error);
  j["hk_vs_sk_mean_deg"] = dev_mean;
  j["hk_vs_sk_max_deg"] = dev_max;
  j["vs_synthetic"] = {{"rms_3d_mm", best.vs_synthetic.rms_3d * 1e3},
                       {"inconsistent_percent", best.vs_synthetic.inconsistent_percent},
                       {"zbuffer_mse_mm2", best.vs_synthetic.zbuffer_mse * 1e6},
                       {"out_of_bounds_percent", best.vs_synthetic.out_of_bounds_percent}};
  j["vs_true"] = {{"rms_3d_mm", vis_true.rms_3d * 1e3},
                  {"median_3d_mm", vis_true.median_3d * 1e3},
                  {"zbuffer_mse_mm2", vis_true.zbuffer_mse * 1e6},
                  {"out_of_bounds_percent", vis_true.out_of_bounds_percent}};
  j["baseline_sequential"] = {{"worst_hk_vs_sk_deg", seq_worst / kDeg},
                              {"out_of_bounds_percent", seq_vis.out_of_bounds_percent},
                              {"inconsistent_percent", seq_vis.inconsistent_percent},
                              {"zbuffer_rms_mm", seq_vis.zbuffer_rms * 1e3}};
  j["model_points"] = model_tcp.size();
  j["build_seconds"] = build_s;
  WriteJson((out / "model.json").string(), j);
  WriteCsv((out / "transformations.csv").string(),
           {"view", "angle_deg", "S_k_deg", "H_k_deg", "deviation_deg", "vs_true_deg"}, table);
  std::vector<std::vector<double>> depth_rows;
  for (int k = 0; k < n; ++k) {
    const auto pos = std::find(best.selection.order.begin(), best.selection.order.end(), k);
    const double rank =
        pos == best.selection.order.end() ? -1.0 : double(pos - best.selection.order.begin());
    depth_rows.push_back(
        {double(k), views[k].angle_deg, depths[k].min_depth, depths[k].max_depth, rank});
  }
  WriteCsv((out / "view_depths.csv").string(),
           {"view", "angle_deg", "min_depth_m", "max_depth_m", "order_rank"}, depth_rows);
  // Fig. 4.4-4.6: depth extrema per view, the cut-off and the chosen views in order.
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
  for (int k = 0; k < n; ++k) {
    pmax.x.push_back(k);
    pmax.y.push_back(depths[k].max_depth * 1e3);
    pmin.x.push_back(k);
    pmin.y.push_back(depths[k].min_depth * 1e3);
    cut.x.push_back(k);
    cut.y.push_back(used.cut_off * 1e3);
  }
  for (std::size_t r = 0; r < best.selection.order.size(); ++r) {
    const int k = best.selection.order[r];
    const double d = (best.selection.used_max ? depths[k].max_depth : depths[k].min_depth) * 1e3;
    chosen.x.push_back(k);
    chosen.y.push_back(d);
    char label[96];
    std::snprintf(label, sizeof(label), "set label \"%zu\" at %d,%.2f offset 0,1 center", r, k, d);
    plot.extra.push_back(label);
  }
  plot.series = {pmax, pmin, cut, chosen};
  Plot((out / "view_depths").string(), plot);
  std::printf("\nmodel %zu points; %.1f s in all; results in %s\n", model_tcp.size(),
              Seconds(t_all), out.string().c_str());
  return 0;
}

}  // namespace twinbench
