#include "core/perception/stereo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace twinbench {

const char* StereoModeName(StereoMode mode) {
  switch (mode) {
    case StereoMode::kSgbm3Way:
      return "sgbm-3way";
    case StereoMode::kSgbm:
      return "sgbm";
    case StereoMode::kHh:
      return "hh";
    case StereoMode::kCensusSgm:
      return "census-sgm";
  }
  return "unknown";
}

const char* SubpixelMethodName(SubpixelMethod method) {
  switch (method) {
    case SubpixelMethod::kCoupled:
      return "coupled";
    case SubpixelMethod::kQuadric:
      return "quadric";
    case SubpixelMethod::kWindow:
      break;
  }
  return "window";
}

namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

[[noreturn]] void Invalid(const std::string& what) {
  throw std::invalid_argument("ComputeDisparity: " + what);
}

void CheckImage(const cv::Mat& image, const char* name, const PinholeCamera& camera) {
  if (image.empty()) Invalid(std::string(name) + " image is empty");
  if (image.type() != CV_8UC3) {
    Invalid(std::string(name) + " image must be CV_8UC3 (RGB), got type " +
            std::to_string(image.type()));
  }
  if (image.cols != camera.width || image.rows != camera.height) {
    Invalid(std::string(name) + " image is " + std::to_string(image.cols) + "x" +
            std::to_string(image.rows) + ", the camera " + std::to_string(camera.width) + "x" +
            std::to_string(camera.height));
  }
}

void CheckSettings(const StereoMatcherSettings& s) {
  auto field = [](const char* name, double v, const char* expect) {
    Invalid(std::string("settings.") + name + " = " + std::to_string(v) + ", expected " + expect);
  };
  if (!(s.min_depth > 0.0) || !std::isfinite(s.min_depth)) field("min_depth", s.min_depth, "> 0");
  if (!(s.max_depth > s.min_depth) || !std::isfinite(s.max_depth)) {
    field("max_depth", s.max_depth, "> min_depth and finite");
  }
  if (s.subpixel_radius < 0 || s.subpixel_radius > 10) {
    field("subpixel_radius", s.subpixel_radius, "0 (off) to 10 px");
  }
  if (s.subpixel_iterations < 1 || s.subpixel_iterations > 20) {
    field("subpixel_iterations", s.subpixel_iterations, "1 to 20");
  }
  if (s.mode == StereoMode::kCensusSgm) {
    if (s.block_size < 3 || s.block_size > 7 || s.block_size % 2 == 0) {
      field("block_size", s.block_size, "3, 5 or 7 for the census window");
    }
    if (s.census_aggregation < 1 || s.census_aggregation > 7 || s.census_aggregation % 2 == 0) {
      field("census_aggregation", s.census_aggregation, "1, 3, 5 or 7");
    }
    // Five paths of at most 49 * 48 + P2 each must fit the 16-bit sums.
    if (s.p1 > 2000) field("p1", s.p1, "<= 2000 for census");
    if (s.p2 > 2000) field("p2", s.p2, "<= 2000 for census");
  } else if (s.block_size < 1 || s.block_size > 11 || s.block_size % 2 == 0) {
    field("block_size", s.block_size, "odd in [1, 11]");
  }
  if (s.p1 < 0) field("p1", s.p1, ">= 0");
  if (s.p2 < 0) field("p2", s.p2, ">= 0");
  if (s.p1 > 0 && s.p2 > 0 && s.p2 <= s.p1) field("p2", s.p2, "> p1");
  if (s.uniqueness_ratio < 0 || s.uniqueness_ratio > 100) {
    field("uniqueness_ratio", s.uniqueness_ratio, "in [0, 100] %");
  }
  if (s.speckle_window_size < 0) field("speckle_window_size", s.speckle_window_size, ">= 0");
  if (s.speckle_range < 0) field("speckle_range", s.speckle_range, ">= 0");
  if (!(s.discontinuity_jump >= 0.0) || !std::isfinite(s.discontinuity_jump)) {
    field("discontinuity_jump", s.discontinuity_jump, ">= 0 px");
  }
  if (s.discontinuity_radius < 1 || s.discontinuity_radius > 10) {
    field("discontinuity_radius", s.discontinuity_radius, "in [1, 10] px");
  }
  if (s.pre_filter_cap < 1 || s.pre_filter_cap > 63) {
    field("pre_filter_cap", s.pre_filter_cap, "in [1, 63]");
  }
}

// Census SGM's default penalties, in bits of Hamming distance summed over the 5x5
// aggregation box (a 5x5 census has 24 bits). Chosen on the twin's default hand view
// (tests/core/perception/stereo_test.cpp): without the box, 7 / 80 gave a median depth
// error of 0.69 mm on the hand and 1.26 mm plane noise at 0.5 m; the box with 40 / 500
// gives 0.39 mm and 0.4 mm. Larger penalties smooth more but fatten the fingers into the
// background (hand segmentation precision 0.81 at 40 / 500, 0.71 at 100 / 1000).
constexpr int kCensusP1 = 40;
constexpr int kCensusP2 = 500;

struct DisparityRange {
  int min = 0;
  int num = 0;
};

// d = f b / z (Eq. 2.6) at both ends of the depth range, rounded outward to whole pixels,
// the count rounded up to a multiple of 16 (OpenCV's requirement, kept for every mode).
DisparityRange UncheckedRangeFor(const PinholeCamera& camera, double baseline,
                                 const StereoMatcherSettings& s) {
  const double fb = camera.fx * baseline;
  DisparityRange r;
  r.min = static_cast<int>(std::floor(fb / s.max_depth));
  const int max = static_cast<int>(std::ceil(fb / s.min_depth));
  r.num = (max - r.min + 1 + 15) / 16 * 16;
  return r;
}

DisparityRange RangeFor(const PinholeCamera& camera, double baseline,
                        const StereoMatcherSettings& s) {
  const DisparityRange r = UncheckedRangeFor(camera, baseline, s);
  if (r.min + r.num >= camera.width) {
    Invalid("the depth range " + std::to_string(s.min_depth) + "-" + std::to_string(s.max_depth) +
            " m needs disparities up to " + std::to_string(r.min + r.num) +
            " px, not below the image width " + std::to_string(camera.width));
  }
  return r;
}

// Integer disparity image scaled by 16 (OpenCV's fixed point), invalid = (min - 1) * 16,
// to CV_32F pixels with invalid = -1.
cv::Mat FixedToFloat(const cv::Mat& disp16, int min_disparity) {
  cv::Mat out(disp16.size(), CV_32FC1);
  const int invalid = (min_disparity - 1) * cv::StereoMatcher::DISP_SCALE;
  for (int r = 0; r < disp16.rows; ++r) {
    const std::int16_t* in = disp16.ptr<std::int16_t>(r);
    float* o = out.ptr<float>(r);
    for (int c = 0; c < disp16.cols; ++c) {
      o[c] = in[c] <= invalid ? -1.0f : in[c] / static_cast<float>(cv::StereoMatcher::DISP_SCALE);
    }
  }
  return out;
}

cv::Mat SgbmDisparity(const cv::Mat& left_rgb, const cv::Mat& right_rgb, DisparityRange range,
                      const StereoMatcherSettings& s) {
  cv::Mat left = left_rgb, right = right_rgb;
  if (!s.use_color) {
    cv::cvtColor(left_rgb, left, cv::COLOR_RGB2GRAY);
    cv::cvtColor(right_rgb, right, cv::COLOR_RGB2GRAY);
  }
  const int channels = left.channels();
  const int area = s.block_size * s.block_size;
  const int p1 = s.p1 > 0 ? s.p1 : 8 * channels * area;
  const int p2 = s.p2 > 0 ? s.p2 : 32 * channels * area;
  int mode = cv::StereoSGBM::MODE_SGBM_3WAY;
  if (s.mode == StereoMode::kSgbm) mode = cv::StereoSGBM::MODE_SGBM;
  if (s.mode == StereoMode::kHh) mode = cv::StereoSGBM::MODE_HH;
  auto sgbm = cv::StereoSGBM::create(range.min, range.num, s.block_size, p1, p2, s.disp12_max_diff,
                                     s.pre_filter_cap, s.uniqueness_ratio, s.speckle_window_size,
                                     s.speckle_range, mode);
  cv::Mat disp16;
  sgbm->compute(left, right, disp16);
  return FixedToFloat(disp16, range.min);
}

// Invalidates (sets to -1) the pixels whose disparity differs by more than `jump` from a
// valid disparity within `radius` px: a max and a min filter over the window.
void RemoveDiscontinuities(cv::Mat& disparity, double jump, int radius) {
  const cv::Mat valid = disparity > 0.0f;
  cv::Mat for_min = disparity.clone();
  for_min.setTo(std::numeric_limits<float>::max(), ~valid);
  const cv::Mat window =
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * radius + 1, 2 * radius + 1));
  cv::Mat hi, lo;
  cv::dilate(disparity, hi, window);  // invalid (-1) never wins the max
  cv::erode(for_min, lo, window);
  disparity.setTo(-1.0f, valid & (((hi - disparity) > jump) | ((disparity - lo) > jump)));
}

// ---------------------------------------------------------------------------------------
// Census SGM: census transform of both grey images, Hamming-distance costs, SGM
// aggregation (Hirschmueller 2008) along the five paths one top-down pass can follow
// (left to right, right to left, and from the upper-left, upper and upper-right
// neighbours, as OpenCV's MODE_SGBM), winner-takes-all with uniqueness, sub-pixel
// equiangular fit, left-right check and speckle filter. Everything lives in row buffers:
// no cost volume is stored (fresh memory is slow to fault in). The image is cut into one
// horizontal stripe per thread; a stripe starts its paths kWarmupRows above its first
// output row.
// ---------------------------------------------------------------------------------------

using Cost = std::uint16_t;  // Hamming distance summed over the aggregation window
using Acc = std::int16_t;
constexpr Acc kSentinel = 16000;  // L at d = -1 and d = D: never the minimum, no overflow
constexpr int kWarmupRows = 32;

struct CensusSgmProblem {
  const cv::Mat& grey_l;
  const cv::Mat& grey_r;
  int D, d_min, radius, aggregation;
  Acc P1, P2;
  int uniqueness_ratio, disp12_max_diff;
};

// Census of row y of a grey image: bit set where a window neighbour is darker than the
// centre. Columns closer than the window radius to a border get 0. Loops over the
// offsets outside, the columns inside, so the compiler can vectorize them.
__attribute__((always_inline)) inline void CensusRow(const cv::Mat& grey, int y, int r,
                                                     std::uint64_t* __restrict out) {
  const int W = grey.cols;
  std::fill(out, out + W, std::uint64_t{0});
  const std::uint8_t* centre = grey.ptr<std::uint8_t>(y);
  for (int dy = -r; dy <= r; ++dy) {
    const std::uint8_t* row = grey.ptr<std::uint8_t>(y + dy);
    for (int dx = -r; dx <= r; ++dx) {
      if (dx == 0 && dy == 0) continue;
      for (int x = r; x < W - r; ++x) {
        out[x] = (out[x] << 1) | static_cast<std::uint64_t>(row[x + dx] < centre[x]);
      }
    }
  }
}

// One step of one path (Hirschmueller 2008, Eq. 13):
// L(p, d) = C(p, d) + min(L(p-r, d), L(p-r, d -+ 1) + P1, min_k L(p-r, k) + P2) - min_k L(p-r, k).
// `prev` and `out` hold D + 2 values with sentinels at both ends; L is added to `sum`
// (written when kFirst). Returns min_k L(p, k).
template <bool kFirst>
__attribute__((always_inline)) inline Acc PathStep(const Cost* __restrict c,
                                                   const Acc* __restrict prev, Acc prev_min,
                                                   Acc* __restrict out, Acc* __restrict sum, int D,
                                                   Acc P1, Acc P2) {
  const Acc jump = static_cast<Acc>(prev_min + P2);
  Acc best = kSentinel;
  for (int k = 0; k < D; ++k) {
    Acc v = std::min(prev[k + 1], jump);
    v = std::min(v, static_cast<Acc>(std::min(prev[k], prev[k + 2]) + P1));
    const Acc l = static_cast<Acc>(c[k] + v - prev_min);
    out[k + 1] = l;
    sum[k] = kFirst ? l : static_cast<Acc>(sum[k] + l);
    best = std::min(best, l);
  }
  return best;
}

// Per column D + 2 path values (sentinels at both ends) and their minimum.
struct PathRow {
  std::vector<Acc> L;
  std::vector<Acc> min;
  int stride;
  PathRow(int W, int D) : L(static_cast<std::size_t>(W) * (D + 2), 0), min(W, 0), stride(D + 2) {
    for (int x = 0; x < W; ++x) L[x * stride] = L[x * stride + stride - 1] = kSentinel;
  }
  Acc* at(int x) { return L.data() + static_cast<std::size_t>(x) * stride; }
};

#define TWINBENCH_INLINE __attribute__((always_inline)) inline

// The working rows of the census SGM kernel and its steps; every step is inlined into both
// compiled kernels (AVX2 and baseline).
struct CensusSgmKernel {
  const CensusSgmProblem& p;
  const int H_, W_, D_, d_min_, r_;
  const int a_;  // radius of the box summing Hamming costs
  const int taps_;
  const std::uint8_t off_image_;
  std::vector<std::uint64_t> census_l, census_r;
  // Ring of the Hamming-cost rows y - a .. y + a, their column sums, and the box sums.
  std::vector<std::vector<std::uint8_t>> hamming;
  std::vector<Cost> column, cost;
  std::vector<Acc> sum;
  PathRow up_prev, up_cur, ul_prev, ul_cur, ur_prev, ur_cur;
  std::vector<Acc> h_a, h_b, zero;
  std::vector<std::int32_t> right_best;
  std::vector<int> left_d;
  const int x_first_;  // leftmost column whose every match is on-image
  const int invalid16_;

  explicit CensusSgmKernel(const CensusSgmProblem& problem)
      : p(problem),
        H_(p.grey_l.rows),
        W_(p.grey_l.cols),
        D_(p.D),
        d_min_(p.d_min),
        r_(p.radius),
        a_(p.aggregation),
        taps_(2 * a_ + 1),
        off_image_(static_cast<std::uint8_t>(((2 * r_ + 1) * (2 * r_ + 1) - 1) / 2)),
        census_l(W_),
        census_r(W_),
        hamming(taps_, std::vector<std::uint8_t>(static_cast<std::size_t>(W_) * D_)),
        column(static_cast<std::size_t>(W_) * D_),
        cost(static_cast<std::size_t>(W_) * D_),
        sum(static_cast<std::size_t>(W_) * D_),
        up_prev(W_, D_),
        up_cur(W_, D_),
        ul_prev(W_, D_),
        ul_cur(W_, D_),
        ur_prev(W_, D_),
        ur_cur(W_, D_),
        h_a(D_ + 2),
        h_b(D_ + 2),
        zero(D_ + 2, 0),
        right_best(W_),
        left_d(W_),
        x_first_(d_min_ + D_ - 1 + r_ + a_),
        invalid16_((d_min_ - 1) * cv::StereoMatcher::DISP_SCALE) {
    zero[0] = zero[D_ + 1] = kSentinel;
  }

  // Hamming costs of image row yy; half the bits where the match would leave the image.
  // (The steps copy members to locals: a store through a byte pointer could alias them.)
  TWINBENCH_INLINE void HammingRow(int yy, std::uint8_t* out) {
    const int W = W_, D = D_, d_min = d_min_;
    const std::uint8_t off_image = off_image_;
    std::uint64_t* const cl_row = census_l.data();
    std::uint64_t* const cr_row = census_r.data();
    CensusRow(p.grey_l, yy, r_, cl_row);
    CensusRow(p.grey_r, yy, r_, cr_row);
    for (int x = 0; x < W; ++x) {
      std::uint8_t* c = out + static_cast<std::size_t>(x) * D;
      const int k_on = std::clamp(x - d_min + 1, 0, D);  // k < k_on: x - d_min - k >= 0
      const std::uint64_t cl = cl_row[x];
      const std::uint64_t* cr = cr_row + (x - d_min);
      for (int k = 0; k < k_on; ++k) {
        c[k] = static_cast<std::uint8_t>(__builtin_popcountll(cl ^ cr[-k]));
      }
      for (int k = k_on; k < D; ++k) c[k] = off_image;
    }
  }

  // Box sum of the Hamming costs over (2a + 1)^2 pixels.
  TWINBENCH_INLINE void BoxSum(int y, bool first) {
    const int W = W_, D = D_, a = a_, taps = taps_;
    for (int yy = first ? y - a : y + a; yy <= y + a; ++yy)
      HammingRow(yy, hamming[yy % taps].data());
    Cost* const column_sum = column.data();
    const std::size_t n = column.size();
    std::fill(column_sum, column_sum + n, Cost{0});
    for (int t = 0; t < taps; ++t) {
      const std::uint8_t* h = hamming[t].data();
      for (std::size_t i = 0; i < n; ++i) column_sum[i] = static_cast<Cost>(column_sum[i] + h[i]);
    }
    Cost* const box = cost.data();
    for (int x = 0; x < W; ++x) {
      Cost* c = box + static_cast<std::size_t>(x) * D;
      std::fill(c, c + D, Cost{0});
      for (int dx = -a; dx <= a; ++dx) {
        const Cost* col = column_sum + static_cast<std::size_t>(std::clamp(x + dx, 0, W - 1)) * D;
        for (int k = 0; k < D; ++k) c[k] = static_cast<Cost>(c[k] + col[k]);
      }
    }
  }

  // Paths from the row above: straight up (writes the sum), upper-left, upper-right.
  TWINBENCH_INLINE void VerticalPaths(bool first) {
    const int W = W_, D = D_;
    const Cost* const box = cost.data();
    Acc* const total = sum.data();
    for (int x = 0; x < W; ++x) {
      const Cost* c = box + static_cast<std::size_t>(x) * D;
      Acc* s = total + static_cast<std::size_t>(x) * D;
      up_cur.min[x] =
          PathStep<true>(c, first ? zero.data() : up_prev.at(x), first ? Acc{0} : up_prev.min[x],
                         up_cur.at(x), s, D, p.P1, p.P2);
      const bool ul_starts = first || x == 0;
      ul_cur.min[x] =
          PathStep<false>(c, ul_starts ? zero.data() : ul_prev.at(x - 1),
                          ul_starts ? Acc{0} : ul_prev.min[x - 1], ul_cur.at(x), s, D, p.P1, p.P2);
      const bool ur_starts = first || x == W - 1;
      ur_cur.min[x] =
          PathStep<false>(c, ur_starts ? zero.data() : ur_prev.at(x + 1),
                          ur_starts ? Acc{0} : ur_prev.min[x + 1], ur_cur.at(x), s, D, p.P1, p.P2);
    }
    std::swap(up_prev, up_cur);
    std::swap(ul_prev, ul_cur);
    std::swap(ur_prev, ur_cur);
  }

  // Paths along the row, both ways.
  TWINBENCH_INLINE void HorizontalPaths() {
    const int W = W_, D = D_;
    const Cost* const box = cost.data();
    Acc* const total = sum.data();
    for (int dir = 0; dir < 2; ++dir) {
      Acc* prev = h_a.data();
      Acc* cur = h_b.data();
      std::copy(zero.begin(), zero.end(), prev);
      cur[0] = cur[D + 1] = kSentinel;
      Acc prev_min = 0;
      for (int j = 0; j < W; ++j) {
        const int x = dir == 0 ? j : W - 1 - j;
        prev_min = PathStep<false>(box + static_cast<std::size_t>(x) * D, prev, prev_min, cur,
                                   total + static_cast<std::size_t>(x) * D, D, p.P1, p.P2);
        std::swap(prev, cur);
      }
    }
  }

  // Winner-takes-all for the left image and, for the left-right check, the right image.
  // A cost and its disparity index packed as (cost << 8) | k: one min finds both.
  TWINBENCH_INLINE void WinnerTakesAll(std::int16_t* out) {
    const int W = W_, D = D_, d_min = d_min_, r = r_, x_first = x_first_;
    const int uniqueness = p.uniqueness_ratio;
    std::fill(right_best.begin(), right_best.end(), std::numeric_limits<std::int32_t>::max());
    std::fill(left_d.begin(), left_d.end(), -1);
    const Acc* const total = sum.data();
    std::int32_t* const right = right_best.data();
    int* const left = left_d.data();
    for (int x = 0; x < W - r; ++x) {
      const Acc* s = total + static_cast<std::size_t>(x) * D;
      const int k_on = std::clamp(x - d_min + 1, 0, D);
      std::int32_t* rb = right + (x - d_min);  // rb[-k]: right pixel x - d_min - k
      for (int k = 0; k < k_on; ++k) rb[-k] = std::min(rb[-k], (std::int32_t{s[k]} << 8) | k);
      if (x < x_first) continue;
      std::int32_t packed = std::numeric_limits<std::int32_t>::max();
      for (int k = 0; k < D; ++k) packed = std::min(packed, (std::int32_t{s[k]} << 8) | k);
      const int best = packed & 0xff;
      const int best_cost = packed >> 8;
      // Uniqueness: the best cost more than one disparity away must be clearly worse.
      Acc rival = kSentinel;
      for (int k = 0; k < best - 1; ++k) rival = std::min(rival, s[k]);
      for (int k = best + 2; k < D; ++k) rival = std::min(rival, s[k]);
      if (rival * (100 - uniqueness) <= best_cost * 100) continue;
      left[x] = best;
      // Sub-pixel: equiangular (V) fit, which suits the V-shaped minimum of Hamming costs
      // (a parabola pulls the estimate toward whole pixels).
      double sub = best;
      if (best > 0 && best < D - 1) {
        const int lo = s[best - 1] - best_cost, hi = s[best + 1] - best_cost;
        const int steeper = std::max(lo, hi);
        if (steeper > 0) sub += 0.5 * (lo - hi) / steeper;
      }
      out[x] =
          static_cast<std::int16_t>(std::lround((d_min + sub) * cv::StereoMatcher::DISP_SCALE));
    }
  }

  // The left-right check: a left disparity whose right pixel's best match points elsewhere
  // by more than disp12_max_diff is invalid.
  TWINBENCH_INLINE void LeftRightCheck(std::int16_t* out) {
    const int W = W_, d_min = d_min_, r = r_, x_first = x_first_, invalid16 = invalid16_;
    if (p.disp12_max_diff < 0) return;
    for (int x = x_first; x < W - r; ++x) {
      if (left_d[x] < 0) continue;
      const int xr = x - d_min - left_d[x];
      if (right_best[xr] == std::numeric_limits<std::int32_t>::max() ||
          std::abs((right_best[xr] & 0xff) - left_d[x]) > p.disp12_max_diff) {
        out[x] = static_cast<std::int16_t>(invalid16);
      }
    }
  }
};

// Rows [y_out, y_end) of the fixed-point disparity (x16), the paths started kWarmupRows
// above y_out (or at the first row whose census and aggregation windows fit the image).
TWINBENCH_INLINE void CensusSgmRowsBody(const CensusSgmProblem& p, int y_out, int y_end,
                                        cv::Mat& disp16) {
  CensusSgmKernel k(p);
  const int y_begin = std::max(k.r_ + k.a_, y_out - kWarmupRows);
  const int y_stop = std::min(y_end, k.H_ - k.r_ - k.a_);
  for (int y = y_begin; y < y_stop; ++y) {
    const bool first = y == y_begin;
    k.BoxSum(y, first);
    k.VerticalPaths(first);
    k.HorizontalPaths();
    if (y < y_out) continue;
    std::int16_t* out = disp16.ptr<std::int16_t>(y);
    k.WinnerTakesAll(out);
    k.LeftRightCheck(out);
  }
}

// The kernel compiled twice: for CPUs with AVX2 and POPCNT (picked at run time; 16 lanes of
// int16 and a one-instruction Hamming distance) and for baseline x86-64.
#if defined(__x86_64__) || defined(__i386__)
__attribute__((target("avx2,popcnt"))) void CensusSgmRowsAvx2(const CensusSgmProblem& p, int y_out,
                                                              int y_end, cv::Mat& disp16) {
  CensusSgmRowsBody(p, y_out, y_end, disp16);
}
#endif
void CensusSgmRows(const CensusSgmProblem& p, int y_out, int y_end, cv::Mat& disp16) {
#if defined(__x86_64__) || defined(__i386__)
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt")) {
    CensusSgmRowsAvx2(p, y_out, y_end, disp16);
    return;
  }
#endif
  CensusSgmRowsBody(p, y_out, y_end, disp16);
}

cv::Mat CensusSgmDisparity(const cv::Mat& left_rgb, const cv::Mat& right_rgb, DisparityRange range,
                           const StereoMatcherSettings& s) {
  cv::Mat grey_l, grey_r;
  cv::cvtColor(left_rgb, grey_l, cv::COLOR_RGB2GRAY);
  cv::cvtColor(right_rgb, grey_r, cv::COLOR_RGB2GRAY);
  const CensusSgmProblem p{grey_l,
                           grey_r,
                           range.num,
                           range.min,
                           s.block_size / 2,
                           s.census_aggregation / 2,
                           static_cast<Acc>(s.p1 > 0 ? s.p1 : kCensusP1),
                           static_cast<Acc>(s.p2 > 0 ? s.p2 : kCensusP2),
                           s.uniqueness_ratio,
                           s.disp12_max_diff};
  const int invalid16 = (range.min - 1) * cv::StereoMatcher::DISP_SCALE;
  cv::Mat disp16(grey_l.size(), CV_16SC1, cv::Scalar(invalid16));
  constexpr int kStripes = 2;
  const int H = grey_l.rows;
#pragma omp parallel for num_threads(kStripes) schedule(static, 1)
  for (int i = 0; i < kStripes; ++i) {
    CensusSgmRows(p, H * i / kStripes, H * (i + 1) / kStripes, disp16);
  }
  if (s.speckle_window_size > 0) {
    cv::filterSpeckles(disp16, invalid16, s.speckle_window_size,
                       s.speckle_range * cv::StereoMatcher::DISP_SCALE);
  }
  return FixedToFloat(disp16, range.min);
}

// Sub-pixel refinement (StereoMatcherSettings::subpixel_radius). With R_d(p) the right
// image resampled at p - (D(p), 0) and g(p) = dR_d / dD = -dR/dx at the same place, each
// step moves D(c) by sum_w e g / sum_w g^2 over the window w around c (e = L - R_d), the
// Gauss-Newton step for one shift common to the window. Every window pixel is resampled at
// its own disparity, so slanted surfaces are followed; invalid pixels weigh nothing. A step
// is clamped to 0.5 px; a pixel whose refined disparity left its match by more than 1 px
// keeps the match. Windows over the hand's silhouette are refined too: leaving them as
// matched (where the window's disparities span more than 1 px) brought the joint-1 bias
// of the recover scenarios back (-0.01 to -0.018 deg instead of within 0.003).
void RefineSubpixel(cv::Mat& disparity, const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                    int radius, int iterations) {
  cv::Mat grey_l, grey_r, left, right, grad;
  cv::cvtColor(left_rgb, grey_l, cv::COLOR_RGB2GRAY);
  cv::cvtColor(right_rgb, grey_r, cv::COLOR_RGB2GRAY);
  grey_l.convertTo(left, CV_32F);
  grey_r.convertTo(right, CV_32F);
  cv::Sobel(right, grad, CV_32F, 1, 0, 1, 0.5);  // central difference dR/dx
  const cv::Mat valid = disparity > 0.0f;
  cv::Mat weight;
  valid.convertTo(weight, CV_32F, 1.0 / 255.0);
  const cv::Mat matched = disparity.clone();
  cv::Mat map_x(disparity.size(), CV_32F), map_y(disparity.size(), CV_32F);
  for (int r = 0; r < disparity.rows; ++r) {
    float* my = map_y.ptr<float>(r);
    for (int c = 0; c < disparity.cols; ++c) my[c] = static_cast<float>(r);
  }
  const cv::Size box(2 * radius + 1, 2 * radius + 1);
  cv::Mat warped, warped_grad, eg, gg;
  for (int it = 0; it < iterations; ++it) {
    for (int r = 0; r < disparity.rows; ++r) {
      const float* d = disparity.ptr<float>(r);
      float* mx = map_x.ptr<float>(r);
      for (int c = 0; c < disparity.cols; ++c) mx[c] = d[c] > 0.0f ? c - d[c] : c;
    }
    cv::remap(right, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::remap(grad, warped_grad, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    const cv::Mat e = left - warped;
    const cv::Mat g = -warped_grad;
    cv::multiply(e.mul(g), weight, eg);
    cv::multiply(g.mul(g), weight, gg);
    cv::boxFilter(eg, eg, CV_32F, box, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
    cv::boxFilter(gg, gg, CV_32F, box, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
    for (int r = 0; r < disparity.rows; ++r) {
      float* d = disparity.ptr<float>(r);
      const float* m = matched.ptr<float>(r);
      const float* b = eg.ptr<float>(r);
      const float* a = gg.ptr<float>(r);
      for (int c = 0; c < disparity.cols; ++c) {
        if (!(m[c] > 0.0f) || !(a[c] > 1e-3f)) continue;
        d[c] += std::clamp(b[c] / a[c], -0.5f, 0.5f);
      }
    }
  }
  for (int r = 0; r < disparity.rows; ++r) {
    float* d = disparity.ptr<float>(r);
    const float* m = matched.ptr<float>(r);
    for (int c = 0; c < disparity.cols; ++c) {
      if (m[c] > 0.0f && std::abs(d[c] - m[c]) > 1.0f) d[c] = m[c];
    }
  }
}

// Cubic convolution (Keys, a = -1/2: Catmull-Rom) at t in [0, 1) between p0 and p1, from
// the samples pm, p0, p1, p2 one apart, with its derivative from the same kernel: the
// polynomial's coefficients of one sample interval (CubicTable), then its value and slope at
// t (any arithmetic type: WindowRow's lanes, inlined there, so into its AVX2 clone too).
struct CubicCoefficients {
  double p0, c, b, a;
};
inline CubicCoefficients CubicOf(double pm, double p0, double p1, double p2) {
  return {p0, p1 - pm, 2.0 * pm - 5.0 * p0 + 4.0 * p1 - p2, -pm + 3.0 * p0 - 3.0 * p1 + p2};
}
template <class T>
__attribute__((always_inline)) inline void CubicKernel(const T& p0, const T& c, const T& b,
                                                       const T& a, const T& t, T* value,
                                                       T* derivative) {
  *value = 0.5 * (2.0 * p0 + t * (c + t * (b + t * a)));
  *derivative = 0.5 * (c + t * (2.0 * b + t * 3.0 * a));
}

// Every row of R (CV_32F) as the cubic's coefficients of each sample interval i (between
// samples i and i + 1), for i in [-kCubicPad, cols + kCubicPad), the row's ends repeated:
// CV_64F, 4 doubles per interval. An interval further out has the same samples as the
// table's first or last, so an index clamped into the table reads what the clamped samples
// would give, and the windows' lookups are one load each, computed once for every pixel.
constexpr int kCubicPad = 2;
cv::Mat CubicTable(const cv::Mat& R) {
  const int width = R.cols;
  cv::Mat table(R.rows, (width + 2 * kCubicPad) * 4, CV_64F);
  for (int y = 0; y < R.rows; ++y) {
    const float* r = R.ptr<float>(y);
    auto* out = reinterpret_cast<CubicCoefficients*>(table.ptr<double>(y));
    for (int i = -kCubicPad; i < width + kCubicPad; ++i) {
      out[i + kCubicPad] =
          CubicOf(r[std::clamp(i - 1, 0, width - 1)], r[std::clamp(i, 0, width - 1)],
                  r[std::clamp(i + 1, 0, width - 1)], r[std::clamp(i + 2, 0, width - 1)]);
    }
  }
  return table;
}

// Window pixels farther than this from the centre's plane belong to another surface (px).
constexpr double kWindowGate = 0.75;
// Steps below this end a pixel's iterations (px).
constexpr double kWindowStepTolerance = 1e-3;
// kQuadric: the plane pass's steps before the quadric pass, the Gaussian (px) that smooths
// the refined disparities for their second derivatives, and the largest second derivative
// (px / px^2) taken for a surface's (larger ones are a silhouette's: the plane is kept).
// On recover_base (45 poses) 2.5 px gave TCP y / z 0.033 / 0.071 mm RMS against 0.040 /
// 0.075 at 2.0 and 0.037 / 0.080 at 3.5; a limit of 0.05 left z at 0.081 mm and 0.2 or
// none changed nothing (0.032-0.033 / 0.073-0.076).
constexpr int kQuadricPlaneSteps = 2;
constexpr double kQuadricSigma = 2.5;
constexpr double kQuadricMaxCurvature = 0.1;

// How far (px) OpenCV's GaussianBlur of `sigma` reads on float images: its kernel has
// cvRound(8 sigma + 1) | 1 taps.
int GaussianReach(double sigma) { return (cvRound(8.0 * sigma + 1.0) | 1) / 2; }

// How far (px) kQuadric's second pass reads the first pass's disparities around a pixel:
// the window, and the smoothing for the slope and the curvature plus their differences.
int QuadricReach(int radius) {
  return std::max(
      {radius, GaussianReach(std::max(1.0, radius / 1.5)) + 1, GaussianReach(kQuadricSigma) + 1});
}

// `map` smoothed over its valid pixels (a normalized Gaussian of `sigma` px).
cv::Mat SmoothValid(const cv::Mat& map, const cv::Mat& valid, const cv::Mat& smooth_valid,
                    double sigma) {
  cv::Mat smooth;
  cv::GaussianBlur(map.mul(valid), smooth, cv::Size(0, 0), sigma);
  return smooth / (smooth_valid + 1e-6f);
}

// Four doubles, one per pixel of a run of four along a row (GCC's vector extension: SSE2
// pairs, or AVX2 in WindowPass's AVX2 clone). Each lane does what the scalar loop did for
// its pixel, in the same order, so the result is the same bit for bit.
using Lanes = double __attribute__((vector_size(32)));
using LaneMask = long long __attribute__((vector_size(32)));
// 1.5 2^52: a double below 2^51 in magnitude added to it is rounded to an integer, which
// its low mantissa bits then hold (two's complement against kRoundMagicBits).
constexpr double kRoundMagic = 6755399441055744.0;
constexpr long long kRoundMagicBits = 0x4338000000000000LL;
constexpr int kLanes = 4;

// What WindowPass reads (below).
struct WindowPassInputs {
  const cv::Mat& base;
  const cv::Mat& matched;
  const cv::Mat& slope_map;
  const cv::Mat& curve_map;
  const cv::Mat& L;
  const cv::Mat& cubic;  ///< CubicTable of the right image's rows
  const cv::Mat& mask;
  int x_offset, width, radius, iterations;
};

// WindowPass's row y (the AVX2 clone runs where the CPU has it: the same results).
__attribute__((target_clones("avx2", "default"))) void WindowRow(const WindowPassInputs& in, int y,
                                                                 cv::Mat& out) {
  const cv::Mat &base = in.base, &matched = in.matched, &slope_map = in.slope_map;
  const cv::Mat &curve_map = in.curve_map, &L = in.L, &cubic = in.cubic, &mask = in.mask;
  const int x_offset = in.x_offset, width = in.width, radius = in.radius;
  const int iterations = in.iterations, cols = base.cols;
  const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
  const float* s_up = slope_map.ptr<float>(y - 1);
  const float* s_row = slope_map.ptr<float>(y);
  const float* s_down = slope_map.ptr<float>(y + 1);
  const float* c_up = curve_map.empty() ? nullptr : curve_map.ptr<float>(y - 1);
  const float* c_row = curve_map.empty() ? nullptr : curve_map.ptr<float>(y);
  const float* c_down = curve_map.empty() ? nullptr : curve_map.ptr<float>(y + 1);
  const float* m_row = matched.ptr<float>(y);
  const float* b_row = base.ptr<float>(y);
  float* o_row = out.ptr<float>(y);
  // At most 21 x 21 window pixels (radius <= 10), 14 kB an array: on the stack, aligned.
  Lanes window_d[21 * 21], window_l[21 * 21], window_x[21 * 21], window_s[21 * 21];
  LaneMask window_valid[21 * 21];
  // The intervals CubicTable holds; any further out reads the same samples as its ends.
  const LaneMask lo = LaneMask{} - kCubicPad, hi = LaneMask{} + (width + kCubicPad - 1);
  for (int x0 = radius; x0 < cols - radius; x0 += kLanes) {
    // The run's pixels: which to refine, and each one's surface.
    bool run[kLanes] = {}, any = false;
    Lanes d{}, sx{}, sy{}, hxx{}, hyy{}, hxy{};
    for (int k = 0; k < kLanes; ++k) {
      const int x = x0 + k;
      run[k] = x < cols - radius && m_row[x] > 0.0f && (!m || m[x]);
      any = any || run[k];
      const int xs = std::min(x, cols - radius - 1);
      sx[k] = 0.5 * (s_row[xs + 1] - s_row[xs - 1]);
      sy[k] = 0.5 * (s_down[xs] - s_up[xs]);
      // Half the second derivatives: the surface's quadratic terms.
      if (c_row) {
        const double dxx = c_row[xs + 1] - 2.0 * c_row[xs] + c_row[xs - 1];
        const double dyy = c_down[xs] - 2.0 * c_row[xs] + c_up[xs];
        const double dxy = 0.25 * (c_down[xs + 1] - c_down[xs - 1] - c_up[xs + 1] + c_up[xs - 1]);
        if (std::abs(dxx) <= kQuadricMaxCurvature && std::abs(dyy) <= kQuadricMaxCurvature &&
            std::abs(dxy) <= kQuadricMaxCurvature) {
          hxx[k] = 0.5 * dxx, hyy[k] = 0.5 * dyy, hxy[k] = dxy;
        }
      }
      d[k] = run[k] ? b_row[xs] : 1.0;
    }
    if (!any) continue;
    // The row's last run may reach past cols - radius: its lanes there read what the last
    // pixel before reads (kk below), and are dropped.
    const int lanes = std::min(kLanes, cols - radius - x0);
    // What the window reads that does not move with D: each window pixel's matched disparity
    // (and whether it is valid), grey level, column in the right image's rows, and the
    // surface's in-row terms (cross + hxx u) u.
    int w = 0;
    for (int v = -radius; v <= radius; ++v) {
      const float* l = L.ptr<float>(y + v) + x0;
      const float* dm = base.ptr<float>(y + v) + x0;
      const Lanes cross = sx + hxy * v;
      for (int u = -radius; u <= radius; ++u, ++w) {
        for (int k = 0; k < kLanes; ++k) {
          const int kk = std::min(k, lanes - 1);
          window_d[w][k] = dm[kk + u], window_l[w][k] = l[kk + u];
          window_x[w][k] = static_cast<double>(x_offset + x0 + kk + u);
        }
        window_valid[w] = window_d[w] > 0.0;
        window_s[w] = (cross + hxx * u) * u;
      }
    }
    bool done[kLanes];
    for (int k = 0; k < kLanes; ++k) done[k] = !run[k];
    for (int it = 0; it < iterations; ++it) {
      Lanes JtJ{}, Jte{};
      w = 0;
      for (int v = -radius; v <= radius; ++v) {
        const char* table = reinterpret_cast<const char*>(cubic.ptr<double>(y + v));
        const Lanes row_term = sy * v + hyy * v * v;
        for (int u = -radius; u <= radius; ++u, ++w) {
          const Lanes surface = d + window_s[w] + row_term;
          const Lanes pos = window_x[w] - surface;
          const Lanes gap = window_d[w] - surface;
          const LaneMask keep = window_valid[w] & (gap <= kWindowGate) & (gap >= -kWindowGate);
          // Cubic convolution in each lane: its interval's coefficients, the row's ends
          // repeated. floor(pos) exactly: pos rounded to the nearest integer by adding 1.5 2^52
          // (whose low mantissa bits are then that integer: a vector cast keeps the bits), one
          // less where that rounded up.
          const Lanes magic = pos + kRoundMagic;
          const Lanes nearest = magic - kRoundMagic;
          const LaneMask up = nearest > pos;  // -1 there
          const Lanes t = pos - (up ? nearest - 1.0 : nearest);
          LaneMask i = ((LaneMask)magic - kRoundMagicBits) + up;
          i = i < lo ? lo : (i > hi ? hi : i);
          const LaneMask offset = (i + kCubicPad) << 5;  // bytes: 4 doubles per interval
          // Each lane's interval {p0, c, b, a} in one load, the four transposed into lanes.
          const Lanes r0 = *reinterpret_cast<const Lanes*>(table + offset[0]);
          const Lanes r1 = *reinterpret_cast<const Lanes*>(table + offset[1]);
          const Lanes r2 = *reinterpret_cast<const Lanes*>(table + offset[2]);
          const Lanes r3 = *reinterpret_cast<const Lanes*>(table + offset[3]);
          const Lanes t0 = __builtin_shufflevector(r0, r1, 0, 4, 2, 6);
          const Lanes t1 = __builtin_shufflevector(r0, r1, 1, 5, 3, 7);
          const Lanes t2 = __builtin_shufflevector(r2, r3, 0, 4, 2, 6);
          const Lanes t3 = __builtin_shufflevector(r2, r3, 1, 5, 3, 7);
          const Lanes p0 = __builtin_shufflevector(t0, t2, 0, 1, 4, 5);
          const Lanes b = __builtin_shufflevector(t0, t2, 2, 3, 6, 7);
          const Lanes c = __builtin_shufflevector(t1, t3, 0, 1, 4, 5);
          const Lanes a = __builtin_shufflevector(t1, t3, 2, 3, 6, 7);
          Lanes value, slope;
          CubicKernel(p0, c, b, a, t, &value, &slope);
          // e(D + delta) = L - R(x - D - delta) ~ e + R'(x - D) delta
          const Lanes e = window_l[w] - value;
          const Lanes zero{};
          JtJ += keep ? slope * slope : zero;
          Jte += keep ? slope * e : zero;
        }
      }
      bool all_done = true;
      for (int k = 0; k < kLanes; ++k) {
        if (done[k]) continue;
        if (!(JtJ[k] > 1e-3)) {
          done[k] = true;
          continue;
        }
        const double step = std::clamp(-Jte[k] / JtJ[k], -0.5, 0.5);
        d[k] += step;
        done[k] = std::abs(step) < kWindowStepTolerance;
        all_done = all_done && done[k];
      }
      if (all_done) break;
    }
    for (int k = 0; k < lanes; ++k) {
      if (run[k] && std::abs(d[k] - m_row[x0 + k]) <= 1.0) o_row[x0 + k] = static_cast<float>(d[k]);
    }
  }
}

// One pass of the window refinement over the box's images (L: the left box, `cubic`: the
// CubicTable of whole rows of the right image, `x_offset` the box's first column in them): every
// pixel of `mask` (box coordinates; empty: all) valid in `matched` starts at its disparity in
// `base` and takes up to `iterations` Gauss-Newton steps of one shift for its window, the window on
// the surface D + s . (u, v) + (u, v) H (u, v)^T / 2, s the central differences of `slope_map` and
// H the second differences of `curve_map` (empty: H = 0, the plane). Window pixels whose `base`
// disparity is more than kWindowGate off that surface weigh nothing. The result goes to
// `out` where it stays within 1 px of the match. Pixels are refined four at a time, one
// per lane; a run's lanes step until all of them have stopped.
void WindowPass(const cv::Mat& base, const cv::Mat& matched, const cv::Mat& slope_map,
                const cv::Mat& curve_map, const cv::Mat& L, const cv::Mat& cubic,
                const cv::Mat& mask, int x_offset, int width, int radius, int iterations,
                int num_threads, cv::Mat& out) {
  const WindowPassInputs in{base, matched,  slope_map, curve_map, L,         cubic,
                            mask, x_offset, width,     radius,    iterations};
  const int rows = base.rows;
  // Pixels are independent: any thread count gives the same result.
#pragma omp parallel for num_threads(num_threads) schedule(dynamic, 4)
  for (int y = radius; y < rows - radius; ++y) WindowRow(in, y, out);
}

}  // namespace

void RefineDisparityWindows(cv::Mat& disparity, const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                            const cv::Mat& mask, int radius, int iterations, int num_threads,
                            SubpixelMethod method) {
  const char* what = "RefineDisparityWindows";
  if (disparity.type() != CV_32FC1 || left_rgb.type() != CV_8UC3 || right_rgb.type() != CV_8UC3 ||
      left_rgb.size() != disparity.size() || right_rgb.size() != disparity.size() ||
      (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != disparity.size()))) {
    throw std::invalid_argument(std::string(what) +
                                ": needs a CV_32FC1 disparity, CV_8UC3 images and a CV_8UC1 mask "
                                "(or none) of the same size");
  }
  if (radius < 1 || radius > 10 || iterations < 1) {
    throw std::invalid_argument(std::string(what) + ": radius " + std::to_string(radius) +
                                " and iterations " + std::to_string(iterations) +
                                ", expected 1-10 px and >= 1");
  }
  if (num_threads < 1) {
    throw std::invalid_argument(std::string(what) + ": num_threads " + std::to_string(num_threads) +
                                ", expected >= 1");
  }
  if (method == SubpixelMethod::kCoupled) {
    throw std::invalid_argument(std::string(what) +
                                ": the coupled method is not a window refinement");
  }
  const bool quadric = method == SubpixelMethod::kQuadric;
  // Work on the bounding box of the pixels to refine, grown by what the windows and the
  // smoothing read.
  const double sigma = std::max(1.0, radius / 1.5);
  const int grow = radius + static_cast<int>(std::ceil(3.0 * sigma)) + 2 +
                   (quadric ? QuadricReach(radius) + GaussianReach(kQuadricSigma) : 0);
  cv::Rect box(0, 0, disparity.cols, disparity.rows);
  if (!mask.empty()) {
    box = cv::boundingRect(mask);
    if (box.empty()) return;
    box = cv::Rect(box.x - grow, box.y - grow, box.width + 2 * grow, box.height + 2 * grow) &
          cv::Rect(0, 0, disparity.cols, disparity.rows);
  }
  cv::Mat grey_l, grey_r, L, R;
  cv::cvtColor(left_rgb(box), grey_l, cv::COLOR_RGB2GRAY);
  // Whole rows of the right image: matches lie left of the box too.
  cv::cvtColor(right_rgb.rowRange(box.y, box.y + box.height), grey_r, cv::COLOR_RGB2GRAY);
  grey_l.convertTo(L, CV_32F);
  grey_r.convertTo(R, CV_32F);
  const cv::Mat cubic = CubicTable(R);
  const cv::Mat matched = disparity(box).clone();
  const cv::Mat box_mask = mask.empty() ? cv::Mat() : mask(box);
  // The slope: of the matched disparities smoothed over the valid ones (normalized Gaussian).
  cv::Mat valid, smooth_valid;
  cv::Mat(matched > 0.0f).convertTo(valid, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(valid, smooth_valid, cv::Size(0, 0), sigma);
  const cv::Mat smooth = SmoothValid(matched, valid, smooth_valid, sigma);
  if (!quadric) {
    cv::Mat out = matched.clone();
    WindowPass(matched, matched, smooth, cv::Mat(), L, cubic, box_mask, box.x, disparity.cols,
               radius, iterations, num_threads, out);
    out.copyTo(disparity(box));
    return;
  }
  // The plane pass, on the mask grown by what the quadric pass reads of its result (so that
  // a masked pixel's result is the one refining everywhere gives)...
  cv::Mat first_mask;
  if (!box_mask.empty()) {
    const int reach = QuadricReach(radius);
    cv::dilate(box_mask, first_mask, cv::Mat::ones(2 * reach + 1, 2 * reach + 1, CV_8UC1));
  }
  cv::Mat first = matched.clone();
  WindowPass(matched, matched, smooth, cv::Mat(), L, cubic, first_mask, box.x, disparity.cols,
             radius, kQuadricPlaneSteps, num_threads, first);
  // ...then the quadric pass from it: slope and curvature of the plane pass's disparities,
  // which are free of the matcher's pixel locking; the windows start from them and are gated
  // against them.
  cv::Mat curve_valid;
  cv::GaussianBlur(valid, curve_valid, cv::Size(0, 0), kQuadricSigma);
  cv::Mat out = matched.clone();
  WindowPass(first, matched, SmoothValid(first, valid, smooth_valid, sigma),
             SmoothValid(first, valid, curve_valid, kQuadricSigma), L, cubic, box_mask, box.x,
             disparity.cols, radius, iterations, num_threads, out);
  out.copyTo(disparity(box));
}

StereoResult ComputeDisparity(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                              const PinholeCamera& camera, double baseline,
                              const StereoMatcherSettings& settings, int pad_left) {
  const auto t0 = Clock::now();
  CheckImage(left_rgb, "left", camera);
  if (pad_left < 0 || pad_left > 4096) {
    Invalid("pad_left = " + std::to_string(pad_left) + " columns, expected 0-4096");
  }
  CheckImage(right_rgb, "right", camera);
  if (!(baseline > 0.0) || !std::isfinite(baseline)) {
    Invalid("baseline = " + std::to_string(baseline) + " m, expected > 0");
  }
  if (!(camera.fx > 0.0) || !std::isfinite(camera.fx)) {
    Invalid("camera.fx = " + std::to_string(camera.fx) + " px, expected > 0");
  }
  CheckSettings(settings);
  const DisparityRange range = RangeFor(camera, baseline, settings);
  if (settings.mode == StereoMode::kCensusSgm && range.num > 256) {
    Invalid("the depth range " + std::to_string(settings.min_depth) + "-" +
            std::to_string(settings.max_depth) + " m needs " + std::to_string(range.num) +
            " disparities; census SGM searches at most 256");
  }

  StereoResult result;
  result.min_disparity = range.min;
  result.num_disparities = range.num;
  const double fb = camera.fx * baseline;
  result.max_depth = range.min > 0 ? fb / range.min : std::numeric_limits<double>::infinity();
  result.min_depth = fb / (range.min + range.num - 1);
  // Black columns on the left: the matchers then search the leftmost columns too, and
  // a column's candidates that fall off the right image meet black (a poor match).
  cv::Mat left = left_rgb, right = right_rgb;
  if (pad_left > 0) {
    cv::copyMakeBorder(left_rgb, left, 0, 0, pad_left, 0, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    cv::copyMakeBorder(right_rgb, right, 0, 0, pad_left, 0, cv::BORDER_CONSTANT,
                       cv::Scalar::all(0));
  }
  result.disparity = settings.mode == StereoMode::kCensusSgm
                         ? CensusSgmDisparity(left, right, range, settings)
                         : SgbmDisparity(left, right, range, settings);
  if (pad_left > 0) {
    result.disparity = result.disparity.colRange(pad_left, left.cols).clone();
    // A match in the padding is none: the column's point is not in the right image.
    for (int y = 0; y < result.disparity.rows; ++y) {
      float* d = result.disparity.ptr<float>(y);
      for (int x = 0; x < std::min(range.min + range.num, result.disparity.cols); ++x) {
        if (d[x] > static_cast<float>(x)) d[x] = -1.0f;
      }
    }
  }
  if (settings.subpixel_radius > 0 && settings.subpixel_method == SubpixelMethod::kCoupled) {
    RefineSubpixel(result.disparity, left_rgb, right_rgb, settings.subpixel_radius,
                   settings.subpixel_iterations);
  } else if (settings.subpixel_radius > 0) {
    RefineDisparityWindows(result.disparity, left_rgb, right_rgb, cv::Mat(),
                           settings.subpixel_radius, settings.subpixel_iterations, 2,
                           settings.subpixel_method);
    if (settings.subpixel_symmetric) {
      SymmetrizeDisparityWindows(result.disparity, left_rgb, right_rgb, cv::Mat(),
                                 settings.subpixel_radius, settings.subpixel_iterations, 2,
                                 settings.subpixel_method);
    }
  }
  if (settings.discontinuity_jump > 0.0) {
    RemoveDiscontinuities(result.disparity, settings.discontinuity_jump,
                          settings.discontinuity_radius);
  }
  result.ms = MsSince(t0);
  return result;
}

void SymmetrizeDisparityWindows(cv::Mat& disparity, const cv::Mat& left_rgb,
                                const cv::Mat& right_rgb, const cv::Mat& mask, int radius,
                                int iterations, int num_threads, SubpixelMethod method) {
  const char* what = "SymmetrizeDisparityWindows";
  if (disparity.type() != CV_32FC1 || disparity.size() != left_rgb.size() ||
      right_rgb.size() != left_rgb.size() ||
      (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != disparity.size()))) {
    throw std::invalid_argument(
        std::string(what) +
        ": needs a CV_32FC1 disparity, both images and any mask (CV_8UC1) of one size");
  }
  constexpr float kAgreement = 0.5f;  // px between the two ways' disparities
  const int rows = disparity.rows, cols = disparity.cols;
  // The right image's disparities: each left disparity at its match, the largest (nearest
  // surface) where several land; refined where a left pixel of the mask lands.
  cv::Mat right_d(rows, cols, CV_32FC1, cv::Scalar(-1.0f));
  cv::Mat right_mask(rows, cols, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    float* rd = right_d.ptr<float>(y);
    std::uint8_t* rm = right_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      if (!(d[x] > 0.0f && d[x] < cols)) continue;  // NaN, inf and beyond the row: no match
      const long xr = std::lround(x - static_cast<double>(d[x]));
      if (xr < 0 || xr >= cols) continue;
      rd[xr] = std::max(rd[xr], d[x]);
      if (!m || m[x]) rm[xr] = 255;
    }
  }
  // Mirrored, the right image is a left one: its match lies at x' - d in the mirrored left.
  cv::Mat mirrored_d, mirrored_left, mirrored_right, mirrored_mask;
  cv::flip(right_d, mirrored_d, 1);
  cv::flip(right_rgb, mirrored_left, 1);
  cv::flip(left_rgb, mirrored_right, 1);
  cv::flip(right_mask, mirrored_mask, 1);
  RefineDisparityWindows(mirrored_d, mirrored_left, mirrored_right, mirrored_mask, radius,
                         iterations, num_threads, method);
  cv::flip(mirrored_d, right_d, 1);
  for (int y = 0; y < rows; ++y) {
    float* d = disparity.ptr<float>(y);
    const std::uint8_t* m = mask.empty() ? nullptr : mask.ptr<std::uint8_t>(y);
    const float* rd = right_d.ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      if (!(d[x] > 0.0f && d[x] < cols) || (m && !m[x])) continue;
      const double xr = x - static_cast<double>(d[x]);
      const int x0 = static_cast<int>(std::floor(xr));
      if (x0 < 0 || x0 + 1 >= cols) continue;
      const float a = rd[x0], b = rd[x0 + 1];
      if (!(a > 0.0f) || !(b > 0.0f) || !(std::abs(a - d[x]) <= kAgreement) ||
          !(std::abs(b - d[x]) <= kAgreement)) {
        continue;
      }
      const double t = xr - x0;
      d[x] = static_cast<float>(0.5 * (d[x] + ((1.0 - t) * a + t * b)));
    }
  }
}

int DisparityReach(const PinholeCamera& camera, double baseline,
                   const StereoMatcherSettings& settings) {
  if (!(baseline > 0.0) || !(camera.fx > 0.0) || !(settings.max_depth > settings.min_depth) ||
      !(settings.min_depth > 0.0)) {
    throw std::invalid_argument(
        "DisparityReach: needs baseline, fx and min_depth > 0 and max_depth > min_depth");
  }
  const DisparityRange r = UncheckedRangeFor(camera, baseline, settings);
  return r.min + r.num;
}

cv::Mat DepthFromDisparity(const cv::Mat& disparity, const PinholeCamera& camera, double baseline) {
  if (disparity.type() != CV_32FC1) {
    throw std::invalid_argument("DepthFromDisparity: disparity must be CV_32FC1 (px), got type " +
                                std::to_string(disparity.type()));
  }
  if (!(baseline > 0.0) || !(camera.fx > 0.0)) {
    throw std::invalid_argument("DepthFromDisparity: baseline = " + std::to_string(baseline) +
                                " m and fx = " + std::to_string(camera.fx) + " px must be > 0");
  }
  const float fb = static_cast<float>(camera.fx * baseline);
  cv::Mat depth(disparity.size(), CV_32FC1);
  for (int r = 0; r < disparity.rows; ++r) {
    const float* d = disparity.ptr<float>(r);
    float* z = depth.ptr<float>(r);
    for (int c = 0; c < disparity.cols; ++c) {
      z[c] = std::isfinite(d[c]) && d[c] > 0.0f ? fb / d[c] : 0.0f;  // Eq. 2.6
    }
  }
  return depth;
}

StereoCloudResult StereoCloud(const cv::Mat& left_rgb, const cv::Mat& right_rgb,
                              const PinholeCamera& camera, double baseline,
                              const StereoMatcherSettings& settings, int pad_left) {
  const auto t0 = Clock::now();
  StereoCloudResult out;
  out.stereo = ComputeDisparity(left_rgb, right_rgb, camera, baseline, settings, pad_left);
  out.depth = DepthFromDisparity(out.stereo.disparity, camera, baseline);
  out.cloud = CloudFromDepth(out.depth, left_rgb, camera);
  out.ms = MsSince(t0);
  return out;
}

}  // namespace twinbench
