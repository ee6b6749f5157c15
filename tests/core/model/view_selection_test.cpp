// View selection (Alg. 2-3, Eq. 4.1) on depth series with known answers.
#include "core/model/view_selection.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace twinbench {
namespace {

std::vector<ViewDepths> FromMax(const std::vector<double>& max_mm, double min_offset_mm = 100) {
  std::vector<ViewDepths> v;
  for (const double d : max_mm) v.push_back({(d - min_offset_mm) * 1e-3, d * 1e-3});
  return v;
}

TEST(SelectBySeries, RejectsExtremaTheirNeighboursTheCutOffAndOutsideTheLocalMaxima) {
  //                            0    1    2    3    4    5    6    7    8    9   10
  const std::vector<double> d = {500, 505, 498, 495, 497, 500, 530, 560, 540, 492, 494};
  ThresholdingSettings s;  // full range: the cut-off rejects nothing
  const SeriesSelection r = SelectBySeries(d, s);
  EXPECT_EQ(r.global_max, 7);
  EXPECT_EQ(r.global_min, 9);
  EXPECT_EQ(r.local_maxima, (std::vector<int>{1, 7}));
  // Kept: between the local maxima 1 and 7, not next to 7 (6, 8) nor 9 (8, 10).
  const std::vector<bool> expected = {false, true,  true,  true,  true, true,
                                      false, false, false, false, false};
  EXPECT_EQ(r.kept, expected);
  EXPECT_DOUBLE_EQ(r.cut_off, 560);
  // The mean as the cut-off: 510.09.
  s.cut_off = UpperCutOff::kMean;
  EXPECT_NEAR(SelectBySeries(d, s).cut_off, 510.09, 0.01);
  s.cut_off = UpperCutOff::kFraction;
  s.fraction = 0.1;  // 498.8: drops 0 (500), 1 (505), 5 (500)
  const SeriesSelection low = SelectBySeries(d, s);
  EXPECT_FALSE(low.kept[1]);
  EXPECT_FALSE(low.kept[5]);
  EXPECT_TRUE(low.kept[2]);
  EXPECT_EQ(low.count(), 3u);
}

TEST(NextViewMetric, IsEq41WithDepthInMillimetres) {
  EXPECT_DOUBLE_EQ(NextViewMetric(0.500, 3, 0.503, 7), 5.0);  // sqrt(3^2 + 4^2)
  EXPECT_DOUBLE_EQ(NextViewMetric(0.5, 2, 0.5, 2), 0.0);
}

TEST(NextBestViewOrder, StartsAtTheLeastDepthAndFollowsTheNearestView) {
  const std::vector<double> d = {0.510, 0.502, 0.500, 0.501, 0.520, 0.503};
  // Best: 2. From 2: 3 (1 mm, 1 step) beats 1 (2 mm, 1 step). From 3: 5 (2 mm, 2) = 2.83
  // vs 1 (1 mm, 2) = 2.24 -> 1; from 1: 0 (8 mm, 1) vs 5 (1 mm, 4) = 4.12 -> 5; then 0 or 4:
  // from 5, 4 (17 mm, 1) vs 0 (7 mm, 5) = 8.6 -> 0, then 4.
  EXPECT_EQ(NextBestViewOrder(d, {0, 1, 2, 3, 4, 5}), (std::vector<int>{2, 3, 1, 5, 0, 4}));
  EXPECT_EQ(NextBestViewOrder(d, {0, 4}), (std::vector<int>{0, 4}));
  EXPECT_TRUE(NextBestViewOrder(d, {}).empty());
}

TEST(SelectViews, KeepsTheLargerSeriesSubsetAndOrdersIt) {
  const auto views = FromMax({500, 505, 498, 495, 497, 500, 530, 560, 540, 492, 494});
  const ViewSelection s = SelectViews(views);
  EXPECT_TRUE(s.used_max || s.by_min.count() > s.by_max.count());
  EXPECT_EQ(s.subset.size(), std::max(s.by_max.count(), s.by_min.count()));
  ASSERT_FALSE(s.order.empty());
  EXPECT_EQ(s.order.size(), s.subset.size());
}

TEST(SelectViews, TheInnerOrOuterSeriesCanBeChosen) {
  const auto views = FromMax({500, 505, 498, 495, 497, 500, 530, 560, 540, 492, 494});
  ThresholdingSettings s;
  s.series = DepthSeries::kMin;
  const ViewSelection outer = SelectViews(views, s);
  EXPECT_FALSE(outer.used_max);
  EXPECT_EQ(outer.subset.size(), outer.by_min.count());
  s.series = DepthSeries::kMax;
  EXPECT_TRUE(SelectViews(views, s).used_max);
}

TEST(SelectViews, BadInputIsAnError) {
  EXPECT_THROW(SelectViews(FromMax({500, 501})), std::invalid_argument);
  ThresholdingSettings s;
  s.fraction = 0.0;
  EXPECT_THROW(SelectViews(FromMax({500, 501, 502}), s), std::invalid_argument);
  std::vector<ViewDepths> nan = FromMax({500, 501, 502});
  nan[1].max_depth = std::nan("");
  EXPECT_THROW(SelectViews(nan), std::invalid_argument);
  EXPECT_THROW(DepthsOf(PointCloud{}), std::invalid_argument);
}

}  // namespace
}  // namespace twinbench
