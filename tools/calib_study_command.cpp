// twinbench calib-study: the calibration simulation study of Sec. 5.2 (Fig. 5.9-5.21):
// CoR error of HSE / HSA / SFE / SFA, AoR error, frame error, with the thesis's figures
// beside ours. CSV per table and gnuplot plots.
#include <cstdio>
#include <filesystem>

#include "core/calibration/calibration_study.hpp"
#include "tools/commands.hpp"
#include "tools/plot.hpp"

namespace twinbench {

namespace {
constexpr double kDeg = M_PI / 180.0;

constexpr double kSigmasT[] = {0.001, 0.0025, 0.005};

// Centre of rotation: 4 methods x 3 patterns x 3 translation noises x rotation noise 0-5 deg.
void CorStudy(const CalibStudyOptions& o, const std::filesystem::path& out) {
  const std::pair<int, int> patterns[] = {{9, 7}, {4, 4}, {3, 3}};
  std::vector<std::vector<double>> cor_rows;
  std::printf("\ncentre of rotation, mean error (mm) [max], rotational noise 0 / 2 / 5 deg:\n");
  for (const auto& [nz, ni] : patterns) {
    for (const double st : kSigmasT) {
      PlotSpec plot;
      char title[96];
      std::snprintf(title, sizeof(title), "CoR error, %d measurements, translation noise %.1f mm",
                    nz * ni, st * 1e3);
      plot.title = title;
      plot.xlabel = "rotational noise (deg)";
      plot.ylabel = "mean CoR error (mm)";
      for (const CorMethod m : {CorMethod::kHotSpotSvd, CorMethod::kHotSpotLeastSquares,
                                CorMethod::kSphereFitEigen, CorMethod::kSphereFitCobyla}) {
        PlotSeries series;
        series.title = CorMethodName(m);
        std::printf("  %-3s %2d meas. %.1f mm:", CorMethodName(m), nz * ni, st * 1e3);
        for (int sr = 0; sr <= 5; ++sr) {
          CorStudySettings s;
          s.estimator.method = m;
          s.num_z = nz;
          s.num_inner = ni;
          s.noise.sigma_t = st;
          s.noise.sigma_r = sr * kDeg;
          s.num_trials = o.trials;
          s.seed = o.seed;
          const CorStudyResult r = RunCorStudy(s);
          series.x.push_back(sr);
          series.y.push_back(r.cor_error.mean * 1e3);
          cor_rows.push_back({double(static_cast<int>(m)), double(nz * ni), st * 1e3, double(sr),
                              r.cor_error.mean * 1e3, r.cor_error.max * 1e3, r.cor_error.bias * 1e3,
                              double(r.counts.num_failed)});
          if (sr == 0 || sr == 2 || sr == 5) {
            std::printf("  %6.3f [%6.3f]", r.cor_error.mean * 1e3, r.cor_error.max * 1e3);
          }
        }
        std::printf("\n");
        plot.series.push_back(series);
      }
      char stem[64];
      std::snprintf(stem, sizeof(stem), "cor_%d_%.1fmm", nz * ni, st * 1e3);
      Plot((out / stem).string(), plot);
    }
  }
  WriteCsv((out / "cor.csv").string(),
           {"method(0=HSE,1=HSA,2=SFE,3=SFA)", "measurements", "sigma_t_mm", "sigma_r_deg",
            "mean_mm", "max_mm", "bias_mm", "failed_trials"},
           cor_rows);
  std::printf(
      "  thesis: SFE 0.27 mm with 9 measurements at minimum noise, ~0.2 mm at real "
      "noise; hot spot grows with rotational noise\n");
}

// Axes of rotation: z and x, 19 / 10 / 6 measurements.
void AxisStudy(const CalibStudyOptions& o, const std::filesystem::path& out) {
  std::printf("\naxis of rotation, mean [max] angle error (deg), rotational noise 2 deg:\n");
  std::vector<std::vector<double>> aor_rows;
  PlotSpec aor_plot;
  aor_plot.title = "AoR error vs measurements (rotational noise 2 deg)";
  aor_plot.xlabel = "measurements per circle";
  aor_plot.ylabel = "mean axis error (deg)";
  for (const StudyAxis axis : {StudyAxis::kZ, StudyAxis::kInner}) {
    for (const double st : kSigmasT) {
      PlotSeries series;
      char title[48];
      std::snprintf(title, sizeof(title), "%s, %.1f mm", axis == StudyAxis::kZ ? "z" : "x",
                    st * 1e3);
      series.title = title;
      std::printf("  %-3s %.1f mm:", axis == StudyAxis::kZ ? "z" : "x", st * 1e3);
      for (const int n : {6, 10, 19}) {
        AxisStudySettings s;
        s.axis = axis;
        s.num_measurements = n;
        s.noise.sigma_t = st;
        s.noise.sigma_r = 2 * kDeg;
        s.num_trials = o.trials;
        s.seed = o.seed;
        const AxisStudyResult r = RunAxisStudy(s);
        series.x.push_back(n);
        series.y.push_back(r.angle_error.mean / kDeg);
        aor_rows.push_back({double(axis == StudyAxis::kZ ? 0 : 1), st * 1e3, double(n),
                            r.angle_error.mean / kDeg, r.angle_error.max / kDeg});
        std::printf("  %2d: %5.2f [%5.2f]", n, r.angle_error.mean / kDeg, r.angle_error.max / kDeg);
      }
      std::printf("\n");
      aor_plot.series.push_back(series);
    }
  }
  Plot((out / "aor").string(), aor_plot);
  WriteCsv((out / "aor.csv").string(),
           {"axis(0=z,1=x)", "sigma_t_mm", "measurements", "mean_deg", "max_deg"}, aor_rows);
  std::printf("  thesis: max 0.5 deg (z) / 0.6 deg (x)\n");
}

// The frame with 6 x 6 measurements.
void FrameStudy(const CalibStudyOptions& o, const std::filesystem::path& out) {
  std::printf(
      "\nframe, 6 x 6 = 36 measurements: translation mean [max] (mm), rotation mean "
      "[max] (deg), mounting (mm / deg):\n");
  struct Level {
    double st, sr;
    const char* thesis;
  };
  const Level levels[] = {{0.0002, 0.1, "(the twin's tracker default)"},
                          {0.0005, 0.5, ""},
                          {0.001, 1, "thesis 0.067 mm"},
                          {0.0025, 2, "thesis 0.25 mm / 0.4 deg"},
                          {0.005, 5, "thesis 0.5 mm / 0.4 deg"}};
  std::vector<std::vector<double>> frame_rows;
  for (const Level& l : levels) {
    FrameStudySettings s;
    s.noise.sigma_t = l.st;
    s.noise.sigma_r = l.sr * kDeg;
    s.num_trials = o.trials;
    s.seed = o.seed;
    const FrameStudyResult r = RunFrameStudy(s);
    std::printf(
        "  %.1f mm / %.1f deg: %6.3f [%6.3f] mm  %6.3f [%6.3f] deg   mounting %6.3f mm "
        "%6.3f deg  %s\n",
        l.st * 1e3, l.sr, r.translation.mean * 1e3, r.translation.max * 1e3, r.rotation.mean / kDeg,
        r.rotation.max / kDeg, r.mounting_translation.mean * 1e3, r.mounting_rotation.mean / kDeg,
        l.thesis);
    frame_rows.push_back({l.st * 1e3, l.sr, r.translation.mean * 1e3, r.translation.max * 1e3,
                          r.rotation.mean / kDeg, r.rotation.max / kDeg,
                          r.mounting_translation.mean * 1e3, r.mounting_rotation.mean / kDeg,
                          r.translation.bias * 1e3});
  }
  WriteCsv((out / "frame.csv").string(),
           {"sigma_t_mm", "sigma_r_deg", "t_mean_mm", "t_max_mm", "r_mean_deg", "r_max_deg",
            "mounting_t_mm", "mounting_r_deg", "t_bias_mm"},
           frame_rows);
}

}  // namespace

int RunCalibStudy(const CalibStudyOptions& o) {
  const std::filesystem::path out = o.out_dir.empty() ? std::filesystem::path("out/calib_study")
                                                      : std::filesystem::path(o.out_dir);
  std::filesystem::create_directories(out);
  std::printf("twinbench calib-study -> %s (%d trials per cell, seed %u)\n", out.string().c_str(),
              o.trials, o.seed);
  CorStudy(o, out);
  AxisStudy(o, out);
  FrameStudy(o, out);
  std::printf("\nwrote CSV and PNG/SVG plots to %s\n", out.string().c_str());
  return 0;
}

}  // namespace twinbench
