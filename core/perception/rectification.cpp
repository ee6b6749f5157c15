#include "core/perception/rectification.hpp"

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace twinbench {
namespace {

cv::Mat K(const PinholeCamera& c) {
  return (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

cv::Mat D(const CalibratedCamera& c) {
  const std::size_t n = c.distortion.size();
  if (n != 0 && n != 4 && n != 5 && n != 8) {
    throw std::invalid_argument(
        "rectification: expected 0, 4, 5 or 8 distortion coefficients, got " + std::to_string(n));
  }
  cv::Mat d(1, static_cast<int>(std::max<std::size_t>(n, 5)), CV_64F, cv::Scalar(0));
  for (std::size_t k = 0; k < n; ++k) d.at<double>(0, static_cast<int>(k)) = c.distortion[k];
  return d;
}

cv::Mat Mat3(const Eigen::Matrix3d& R) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = R(r, c);
  }
  return m;
}

Eigen::Matrix3d Eigen3(const cv::Mat& m) {
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = m.at<double>(r, c);
  }
  return R;
}

}  // namespace

StereoRectification MakeStereoRectification(const CalibratedCamera& left,
                                            const CalibratedCamera& right,
                                            const Eigen::Isometry3d& T_left_right) {
  const cv::Size size(left.intrinsics.width, left.intrinsics.height);
  if (size.width < 2 || size.height < 2 || right.intrinsics.width != size.width ||
      right.intrinsics.height != size.height) {
    throw std::invalid_argument("rectification: both cameras need the same image size");
  }
  // OpenCV's R, T take the left camera's points into the right's: p_r = R p_l + T.
  const Eigen::Isometry3d T_right_left = T_left_right.inverse();
  if (!(T_right_left.translation().norm() > 0.0)) {
    throw std::invalid_argument("rectification: the cameras must not coincide");
  }
  const cv::Mat R = Mat3(T_right_left.linear());
  const cv::Mat T = (cv::Mat_<double>(3, 1) << T_right_left.translation().x(),
                     T_right_left.translation().y(), T_right_left.translation().z());
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K(left.intrinsics), D(left), K(right.intrinsics), D(right), size, R, T, R1, R2,
                    P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0, size);
  StereoRectification out;
  out.camera.width = size.width;
  out.camera.height = size.height;
  out.camera.fx = P1.at<double>(0, 0);
  out.camera.fy = P1.at<double>(1, 1);
  out.camera.cx = P1.at<double>(0, 2);
  out.camera.cy = P1.at<double>(1, 2);
  out.baseline = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  out.R_rect_sensor = Eigen3(R1);
  if (!(out.baseline > 0.0)) {
    throw std::invalid_argument("rectification: the right camera must lie to the left camera's +x");
  }
  cv::initUndistortRectifyMap(K(left.intrinsics), D(left), R1, P1, size, CV_32FC1, out.left_x,
                              out.left_y);
  cv::initUndistortRectifyMap(K(right.intrinsics), D(right), R2, P2, size, CV_32FC1, out.right_x,
                              out.right_y);
  return out;
}

void Rectify(const StereoRectification& r, const cv::Mat& left, const cv::Mat& right,
             cv::Mat* left_rect, cv::Mat* right_rect) {
  cv::remap(left, *left_rect, r.left_x, r.left_y, cv::INTER_LANCZOS4, cv::BORDER_CONSTANT);
  cv::remap(right, *right_rect, r.right_x, r.right_y, cv::INTER_LANCZOS4, cv::BORDER_CONSTANT);
}

RectificationError MeasureRectification(const cv::Mat& left_rect, const cv::Mat& right_rect) {
  cv::Mat gl, gr;
  auto grey = [](const cv::Mat& in, cv::Mat& out) {
    if (in.channels() == 3) {
      cv::cvtColor(in, out, cv::COLOR_RGB2GRAY);
    } else {
      out = in;
    }
  };
  grey(left_rect, gl);
  grey(right_rect, gr);
  cv::Ptr<cv::ORB> orb = cv::ORB::create(2000);
  std::vector<cv::KeyPoint> kl, kr;
  cv::Mat dl, dr;
  orb->detectAndCompute(gl, cv::noArray(), kl, dl);
  orb->detectAndCompute(gr, cv::noArray(), kr, dr);
  RectificationError e;
  if (dl.empty() || dr.empty()) return e;
  cv::BFMatcher matcher(cv::NORM_HAMMING, /*crossCheck=*/true);
  std::vector<cv::DMatch> matches;
  matcher.match(dl, dr, matches);
  std::vector<double> dy;
  for (const cv::DMatch& m : matches) {
    const cv::Point2f a = kl[m.queryIdx].pt, b = kr[m.trainIdx].pt;
    // A rectified match lies on the same row, the right one at a smaller x (positive
    // disparity); a gross mismatch (over 20 px off its row) is no rectification error.
    if (m.distance > 40 || a.x < b.x || std::abs(a.y - b.y) > 20.0f) continue;
    dy.push_back(std::abs(a.y - b.y));
  }
  e.matches = static_cast<int>(dy.size());
  if (dy.empty()) return e;
  std::sort(dy.begin(), dy.end());
  e.median_dy = dy[dy.size() / 2];
  e.p95_dy = dy[std::min(dy.size() - 1, static_cast<std::size_t>(0.95 * dy.size()))];
  return e;
}

DistortionMap MakeDistortionMap(const PinholeCamera& ideal, const CalibratedCamera& raw,
                                const Eigen::Matrix3d& R_ideal_raw) {
  const int w = raw.intrinsics.width, h = raw.intrinsics.height;
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<std::size_t>(w) * h);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) pixels.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  // Each raw pixel's ray, undistorted, turned into the ideal camera and projected by it.
  std::vector<cv::Point2f> in_ideal;
  cv::undistortPoints(pixels, in_ideal, K(raw.intrinsics), D(raw), Mat3(R_ideal_raw), K(ideal));
  DistortionMap m;
  m.x.create(h, w, CV_32FC1);
  m.y.create(h, w, CV_32FC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const cv::Point2f& p = in_ideal[static_cast<std::size_t>(v) * w + u];
      m.x.at<float>(v, u) = p.x;
      m.y.at<float>(v, u) = p.y;
    }
  }
  return m;
}

cv::Mat DistortImage(const cv::Mat& image, const DistortionMap& map) {
  cv::Mat out;
  cv::remap(image, out, map.x, map.y, cv::INTER_LANCZOS4, cv::BORDER_CONSTANT);
  return out;
}

}  // namespace twinbench
