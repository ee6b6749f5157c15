// twinbench feature-eval: the feature evaluation framework of Sec. 3.1 on the twin's
// rendered stereo hand cloud, with the sweeps of Fig. 3.4-3.8, CSV per curve and gnuplot
// plots.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/math/pose.hpp"
#include "core/registration/feature_evaluation.hpp"
#include "tools/bench_data.hpp"
#include "tools/commands.hpp"
#include "tools/outputs.hpp"
#include "tools/plot.hpp"

namespace twinbench {

namespace {

const char* FeatureName(EvaluatedFeature f) {
  switch (f) {
    case EvaluatedFeature::kFpfh:
      return "fpfh";
    case EvaluatedFeature::kShot:
      return "shot";
    case EvaluatedFeature::kCshot:
      return "cshot";
    case EvaluatedFeature::kSift:
      return "sift";
  }
  return "?";
}

double DefaultRadius(EvaluatedFeature f) { return f == EvaluatedFeature::kFpfh ? 0.02 : 0.03; }

using Curve = std::vector<MatchingRate>;

Curve Mean(const std::vector<Curve>& curves) {
  Curve mean = curves.front();
  for (auto& m : mean) m.percent = 0.0;
  for (const auto& c : curves) {
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i].percent += c[i].percent / curves.size();
  }
  return mean;
}

void Save(const std::filesystem::path& dir, const std::string& name, const Curve& c) {
  std::vector<std::vector<double>> rows;
  for (const auto& m : c) rows.push_back({m.threshold_m * 1e3, m.percent});
  WriteCsv((dir / (name + ".csv")).string(), {"threshold_mm", "matching_percent"}, rows);
}

PlotSeries Series(const std::string& title, const Curve& c) {
  PlotSeries s;
  s.title = title;
  s.style = "lines lw 2";
  for (const auto& m : c) {
    s.x.push_back(m.threshold_m * 1e3);
    s.y.push_back(m.percent);
  }
  return s;
}

PlotSpec Spec(const std::string& title) {
  PlotSpec p;
  p.title = title;
  p.xlabel = "correspondence threshold (mm)";
  p.ylabel = "matching percentage (%)";
  p.extra = {"set yrange [0:100]"};
  return p;
}

// The framework on one cloud and a known motion: one evaluation per call, printed.
struct Evaluator {
  const PointCloud& cloud;
  const Eigen::Isometry3d& T;
  const FeatureEvalOptions& o;
  const Scenario& scenario;

  Curve operator()(EvaluatedFeature f, double leaf, double radius, double noise) const {
    FeatureEvaluationSettings s;
    s.feature = f;
    s.leaf_size = leaf;
    s.feature_radius = radius;
    s.noise_sigma = noise;
    s.keypoint_spacing = o.keypoint_spacing;
    s.seed = scenario.seed;
    s.num_threads = o.threads;
    s.sift = scenario.registration.sift;
    const auto t0 = std::chrono::steady_clock::now();
    const FeatureEvaluationResult r = EvaluateFeature(cloud, T, s);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "  %-5s leaf %.1f mm radius %.0f mm noise %.1f mm: %zu points, %5.1f %% at 5 mm, "
        "%6.0f ms\n",
        FeatureName(f), leaf * 1e3, radius * 1e3, noise * 1e3, r.num_evaluated,
        r.curve[std::min<std::size_t>(r.curve.size() - 1, 5)].percent, ms);
    return r.curve;
  }
};

// Fig. 3.4-3.7: a descriptor over leaf sizes (averaged over radii) and radii (averaged over
// leaf sizes), from one grid of evaluations.
void LeafAndRadiusSweep(const Evaluator& evaluate, EvaluatedFeature f,
                        const std::vector<double>& leaves, const std::vector<double>& radii,
                        const std::filesystem::path& out) {
  std::map<std::pair<int, int>, Curve> grid;
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    for (std::size_t j = 0; j < radii.size(); ++j) {
      grid[{static_cast<int>(i), static_cast<int>(j)}] = evaluate(f, leaves[i], radii[j], 0.0);
    }
  }
  PlotSpec by_leaf = Spec(std::string(FeatureName(f)) + ": leaf size (mean over radii 1-5 cm)");
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    std::vector<Curve> cs;
    for (std::size_t j = 0; j < radii.size(); ++j) cs.push_back(grid[{int(i), int(j)}]);
    const Curve m = Mean(cs);
    char name[64];
    std::snprintf(name, sizeof(name), "%s_leaf_%.1fmm", FeatureName(f), leaves[i] * 1e3);
    Save(out, name, m);
    char title[32];
    std::snprintf(title, sizeof(title), "leaf %.1f mm", leaves[i] * 1e3);
    by_leaf.series.push_back(Series(title, m));
  }
  Plot((out / (std::string(FeatureName(f)) + "_leaf")).string(), by_leaf);
  PlotSpec by_radius = Spec(std::string(FeatureName(f)) + ": search radius (mean over leaf sizes)");
  for (std::size_t j = 0; j < radii.size(); ++j) {
    std::vector<Curve> cs;
    for (std::size_t i = 0; i < leaves.size(); ++i) cs.push_back(grid[{int(i), int(j)}]);
    const Curve m = Mean(cs);
    char name[64];
    std::snprintf(name, sizeof(name), "%s_radius_%.0fmm", FeatureName(f), radii[j] * 1e3);
    Save(out, name, m);
    char title[32];
    std::snprintf(title, sizeof(title), "radius %.0f cm", radii[j] * 1e2);
    by_radius.series.push_back(Series(title, m));
  }
  Plot((out / (std::string(FeatureName(f)) + "_radius")).string(), by_radius);
}

// Fig. 3.8: noise. SIFT 1-4 mm; descriptors 5-20 % of their radius; leaf 2 mm.
void NoiseSweep(const Evaluator& evaluate, EvaluatedFeature f, const std::filesystem::path& out) {
  PlotSpec spec = Spec(std::string(FeatureName(f)) + ": Gaussian noise");
  for (int k = 0; k <= 4; ++k) {
    const double sigma = f == EvaluatedFeature::kSift ? 0.001 * k : 0.05 * k * DefaultRadius(f);
    const Curve c = evaluate(f, 0.002, DefaultRadius(f), sigma);
    char name[64];
    std::snprintf(name, sizeof(name), "%s_noise_%.1fmm", FeatureName(f), sigma * 1e3);
    Save(out, name, c);
    char title[48];
    std::snprintf(title, sizeof(title), "sigma %.1f mm", sigma * 1e3);
    spec.series.push_back(Series(title, c));
  }
  Plot((out / (std::string(FeatureName(f)) + "_noise")).string(), spec);
}

}  // namespace

int RunFeatureEval(const FeatureEvalOptions& o) {
  const Scenario scenario = LoadScenario(o.scenario);
  const std::filesystem::path out = OutputDir(o.out_dir, o.scenario, "feature_eval");
  std::filesystem::create_directories(out);
  std::printf("twinbench feature-eval %s -> %s\n", scenario.path.c_str(), out.string().c_str());
  // The rendered stereo cloud of the hand, at full density (the sweeps voxelize it).
  const PointCloud cloud = MakeStereoHandCloud(scenario, 0.0005);
  // A known rigid motion about the cloud's centroid (the framework's step 2).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) centroid += p.cast<double>();
  centroid /= static_cast<double>(cloud.size());
  const Eigen::Isometry3d T = Eigen::Translation3d(centroid + Eigen::Vector3d(0.02, -0.01, 0.015)) *
                              Eigen::AngleAxisd(0.35, Eigen::Vector3d(1, 2, -1).normalized()) *
                              Eigen::Translation3d(-centroid);
  std::printf("hand cloud: %zu points; motion 20.1 deg about (1, 2, -1) and 2.7 cm\n",
              cloud.size());
  const std::vector<double> leaves =
      o.quick ? std::vector<double>{0.0, 0.001, 0.002}
              : std::vector<double>{0.0, 0.0005, 0.001, 0.0015, 0.002, 0.0025};
  const std::vector<double> radii = o.quick ? std::vector<double>{0.01, 0.03, 0.05}
                                            : std::vector<double>{0.01, 0.02, 0.03, 0.04, 0.05};
  const Evaluator evaluate{cloud, T, o, scenario};
  for (const EvaluatedFeature f :
       {EvaluatedFeature::kFpfh, EvaluatedFeature::kShot, EvaluatedFeature::kCshot}) {
    LeafAndRadiusSweep(evaluate, f, leaves, radii, out);
  }
  for (const EvaluatedFeature f : {EvaluatedFeature::kSift, EvaluatedFeature::kFpfh,
                                   EvaluatedFeature::kShot, EvaluatedFeature::kCshot}) {
    NoiseSweep(evaluate, f, out);
  }
  std::printf("wrote CSV per curve and PNG/SVG plots to %s\n", out.string().c_str());
  return 0;
}

}  // namespace twinbench
