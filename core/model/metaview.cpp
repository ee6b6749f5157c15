#include "core/model/metaview.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "core/math/pose.hpp"
#include "core/perception/filters.hpp"

namespace twinbench {
namespace {

PointCloud Grid(const PointCloud& c, double leaf) {
  return leaf > 0.0 ? VoxelGrid(c, VoxelGridSettings{leaf}) : c;
}

// Points and colours only: pixel indices of different views mean nothing in a model, and
// normals are re-estimated by whoever needs them.
PointCloud Bare(PointCloud c) {
  c.pixels.clear();
  c.normals.clear();
  return c;
}

}  // namespace

MetaviewResult MetaviewRegistration(const std::vector<PointCloud>& views,
                                    const std::vector<int>& order, const PairwiseRegistrar& reg,
                                    const std::vector<Eigen::Isometry3d>& fk_motions,
                                    const MetaviewSettings& settings) {
  const int n = static_cast<int>(views.size());
  if (order.empty()) throw std::invalid_argument("MetaviewRegistration: the order is empty");
  if (!fk_motions.empty() && static_cast<int>(fk_motions.size()) != n) {
    throw std::invalid_argument("MetaviewRegistration: one FK motion per view is needed");
  }
  std::vector<bool> seen(n, false);
  for (const int k : order) {
    if (k < 0 || k >= n) {
      throw std::invalid_argument("MetaviewRegistration: view index " + std::to_string(k) +
                                  " out of range");
    }
    if (seen[k]) {
      throw std::invalid_argument("MetaviewRegistration: view " + std::to_string(k) +
                                  " repeated in the order");
    }
    seen[k] = true;
  }
  const auto t0 = std::chrono::steady_clock::now();
  MetaviewResult r;
  r.H.assign(n, Eigen::Isometry3d::Identity());
  r.registered.assign(n, false);
  r.registered[order[0]] = true;
  r.model = Grid(Bare(views[order[0]]), settings.model_leaf);
  for (std::size_t s = 1; s < order.size(); ++s) {
    const int j = order[s];
    int m = order[0];
    for (int k = 0; k < n; ++k) {
      if (r.registered[k] && std::abs(k - j) < std::abs(m - j)) m = k;
    }
    Eigen::Isometry3d guess = r.H[m];
    if (!fk_motions.empty()) guess = r.H[m] * fk_motions[m].inverse() * fk_motions[j];
    RegistrationResult step = reg(views[j], r.model, guess);
    if (step.converged) {
      r.H[j] = step.T_target_source;
      r.registered[j] = true;
      PointCloud merged = r.model;
      Append(merged, Bare(Transformed(views[j], r.H[j])));
      r.model = Grid(merged, settings.model_leaf);
    }
    r.steps.push_back(std::move(step));
  }
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<Eigen::Isometry3d> SyntheticMotions(const std::vector<Eigen::Isometry3d>& T_sensor_tcp,
                                                int reference) {
  if (reference < 0 || reference >= static_cast<int>(T_sensor_tcp.size())) {
    throw std::invalid_argument("SyntheticMotions: reference view out of range");
  }
  std::vector<Eigen::Isometry3d> S;
  for (const auto& T : T_sensor_tcp) S.push_back(T_sensor_tcp[reference] * T.inverse());
  return S;
}

std::vector<Eigen::Isometry3d> OriginEstimates(const std::vector<Eigen::Isometry3d>& H,
                                               const std::vector<Eigen::Isometry3d>& T_sensor_tcp,
                                               const std::vector<int>& views) {
  std::vector<Eigen::Isometry3d> E;
  for (const int k : views) E.push_back(H.at(k) * T_sensor_tcp.at(k));
  return E;
}

PointCloud MergeViews(const std::vector<PointCloud>& clouds,
                      const std::vector<Eigen::Isometry3d>& motions, const std::vector<int>& views,
                      double leaf) {
  PointCloud merged;
  for (const int k : views) Append(merged, Bare(Transformed(clouds.at(k), motions.at(k))));
  return Grid(merged, leaf);
}

}  // namespace twinbench
