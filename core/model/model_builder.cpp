#include "core/model/model_builder.hpp"

#include <stdexcept>
#include <string>

#include "core/math/pose.hpp"
#include "core/registration/fine_registration.hpp"

namespace twinbench {

ModelBuildResult BuildModel(const std::vector<PointCloud>& views,
                            const std::vector<Eigen::Isometry3d>& T_sensor_tcp_fk,
                            const PairwiseRegistrar& registrar,
                            const ModelBuildSettings& settings) {
  if (views.size() < 3) throw std::invalid_argument("BuildModel: fewer than 3 views");
  if (T_sensor_tcp_fk.size() != views.size()) {
    throw std::invalid_argument("BuildModel: one FK pose per view is needed");
  }
  if (!(settings.cut_off_step > 0.0 && settings.cut_off_step < 1.0)) {
    throw std::invalid_argument("BuildModel: cut_off_step must lie in (0, 1)");
  }
  std::vector<ViewDepths> depths;
  for (const auto& v : views) depths.push_back(DepthsOf(v));
  ModelBuildResult r;
  ThresholdingSettings th = settings.thresholding;
  for (;; th.fraction *= settings.cut_off_step) {
    ModelBuildAttempt a;
    a.fraction = th.fraction;
    a.selection = SelectViews(depths, th);
    if (a.selection.order.size() < 3) break;
    const std::vector<Eigen::Isometry3d> S =
        SyntheticMotions(T_sensor_tcp_fk, a.selection.order[0]);
    a.metaview = MetaviewRegistration(views, a.selection.order, registrar, S, settings.metaview);
    for (const int k : a.selection.order) {
      if (!a.metaview.registered[k]) continue;
      a.used.push_back(k);
      a.worst_deviation =
          std::max(a.worst_deviation, RotationAngle((S[k].inverse() * a.metaview.H[k]).linear()));
    }
    const PointCloud synthetic = MergeViews(views, S, a.used, settings.synthetic_leaf);
    a.vs_synthetic = CompareVisibility(a.metaview.model, synthetic, settings.visibility);
    a.passed = a.vs_synthetic.inconsistent_percent <= settings.max_inconsistent_percent;
    r.attempts.push_back(std::move(a));
    if (r.attempts.back().passed) break;
  }
  if (r.attempts.empty()) {
    throw std::runtime_error("BuildModel: the view selection leaves fewer than 3 views");
  }
  const ModelBuildAttempt& kept = r.attempts.back();
  r.passed = kept.passed;
  r.best_view = kept.selection.order[0];
  r.S = SyntheticMotions(T_sensor_tcp_fk, r.best_view);
  r.origin_estimates = OriginEstimates(kept.metaview.H, T_sensor_tcp_fk, kept.used);
  r.origin = AveragePoses(r.origin_estimates);
  r.model_sensor = kept.metaview.model;
  r.model_tcp = Transformed(r.model_sensor, r.origin.inverse());
  r.synthetic = MergeViews(views, r.S, kept.used, settings.synthetic_leaf);
  return r;
}

DesignOrigin OriginFromDesign(const PointCloud& model_sensor, const PointCloud& design_tcp,
                              const Eigen::Isometry3d& guess, double max_correspondence,
                              int num_threads) {
  FineRegistrationSettings f;
  f.residual = FineResidual::kGeneralized;
  f.max_correspondence_distance = max_correspondence;
  f.num_threads = num_threads;
  DesignOrigin d;
  d.fit = RegisterFine(model_sensor, design_tcp, guess.inverse(), f);
  d.origin = d.fit.T_target_source.inverse();
  return d;
}

}  // namespace twinbench
