#pragma once
// View selection of the extended metaview method (Sec. 4.1): per-view depth extrema, the
// global thresholding process (Alg. 2) and the next-best-view order (Alg. 3, Eq. 4.1).
//
// A view sequence turns a self-occluding object about one axis; where a part of it comes
// between the camera and the rest, a view's depth extrema jump. Alg. 2 rejects the views
// next to the global extrema of the depth series, the views above an upper cut-off, and
// the views outside the first and last local maxima; it runs on the max- and the
// min-depth series and keeps the larger subset. The view of least depth is the best view;
// each next view is the remaining one closest to the last by Eq. 4.1.

#include <cstddef>
#include <string>
#include <vector>

#include "core/perception/point_cloud.hpp"

namespace twinbench {

struct ViewDepths {
  double min_depth = 0.0;  ///< m, smallest z of the view's points (sensor frame)
  double max_depth = 0.0;  ///< m, largest z
};

/// Depth extrema of a cloud in the sensor frame. Throws std::invalid_argument on an empty
/// or malformed cloud.
ViewDepths DepthsOf(const PointCloud& cloud_sensor);

enum class UpperCutOff {
  kMean,           ///< the series' mean (the thesis's choice for the upright sequence)
  kUpperQuartile,  ///< its upper quartile (the thesis's "upper IQR", sideways sequence)
  kFraction,       ///< global min + fraction * (global max - global min) (Alg. 7)
};

/// Which depth series gives the subset: the larger subset (Alg. 2), or the inner model's
/// (max depth: the views that show the hand's inner side) or the outer model's (min depth).
enum class DepthSeries { kLarger, kMax, kMin };

struct ThresholdingSettings {
  UpperCutOff cut_off = UpperCutOff::kFraction;
  double fraction = 1.0;       ///< kFraction: 1 = the full range (nothing cut), Alg. 7's start
  int extremum_neighbors = 1;  ///< views rejected on each side of a global extremum
  DepthSeries series = DepthSeries::kLarger;
};

/// One depth series' pass of Alg. 2 (a view index is kept when true).
struct SeriesSelection {
  std::vector<bool> kept;
  int global_min = -1, global_max = -1;  ///< view indices
  double cut_off = 0.0;                  ///< m, views above are rejected
  std::vector<int> local_maxima;         ///< view indices, ascending
  std::vector<int> local_minima;
  std::size_t count() const;
};

struct ViewSelection {
  SeriesSelection by_max, by_min;
  bool used_max = true;     ///< the max-depth series gave the larger subset (ties: max)
  std::vector<int> subset;  ///< kept view indices, ascending (Alg. 2's P*)
  std::vector<int> order;   ///< registration order, best view first (Alg. 3's I*)
};

/// Alg. 2 on one series.
SeriesSelection SelectBySeries(const std::vector<double>& depth,
                               const ThresholdingSettings& settings);

/// Eq. 4.1: sqrt((d_x - d_y)^2 + (i_x - i_y)^2), depth in mm so that one view step weighs
/// as much as 1 mm of depth (the thesis leaves the units open).
double NextViewMetric(double depth_x_m, int index_x, double depth_y_m, int index_y);

/// Alg. 3: best view = least depth in `subset` (of `depth`), then greedily the remaining
/// view of least Eq. 4.1 metric to the last one chosen (ties: lower index).
std::vector<int> NextBestViewOrder(const std::vector<double>& depth,
                                   const std::vector<int>& subset);

/// Alg. 2 then Alg. 3 for a whole sequence. Throws std::invalid_argument for fewer than 3
/// views, non-finite depths, a fraction outside (0, 1] or negative extremum_neighbors.
/// The subset may be empty or a single view (nothing to register): reported, not thrown.
ViewSelection SelectViews(const std::vector<ViewDepths>& views,
                          const ThresholdingSettings& settings = {});

}  // namespace twinbench
