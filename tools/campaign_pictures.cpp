#include "tools/campaign_pictures.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/perception/model_overlay.hpp"
#include "tools/engine/output_file.hpp"
#include "tools/image_io.hpp"

namespace twinbench {
namespace {

const cv::Vec3b kFkColour(255, 40, 40), kRegisteredColour(40, 230, 60);  // RGB
constexpr double kAlpha = 0.35;

// The outline of a drawn model: its mask closed over the gaps between points, the contours
// of more than 40 px (not each stray point's).
std::vector<std::vector<cv::Point>> Outline(const cv::Mat& mask) {
  cv::Mat closed;
  cv::morphologyEx(mask, closed, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  std::vector<std::vector<cv::Point>> contours, kept;
  cv::findContours(closed, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  for (auto& c : contours) {
    if (cv::contourArea(c) > 40.0) kept.push_back(std::move(c));
  }
  return kept;
}

// `text` at the top left of `image` (RGB), white on a dark outline.
void Label(cv::Mat& image, const std::string& text) {
  const cv::Point at(6, 18);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

}  // namespace

std::vector<PosePicture> ChoosePicturePoses(const std::vector<PoseRecord>& records,
                                            RegistrationMethod method, int count) {
  std::vector<const PoseRecord*> registered;
  for (const PoseRecord& r : records) {
    const MethodRecord* m = r.Method(method);
    if (m && m->registered) registered.push_back(&r);
  }
  std::vector<PosePicture> chosen;
  const auto taken = [&](int pose) {
    return std::any_of(chosen.begin(), chosen.end(),
                       [pose](const PosePicture& p) { return p.pose == pose; });
  };
  const auto e_t = [&](const PoseRecord* r) { return r->Method(method)->registered->error.e_t_mm; };
  std::vector<const PoseRecord*> by_error = registered;
  std::stable_sort(by_error.begin(), by_error.end(),
                   [&](const PoseRecord* a, const PoseRecord* b) { return e_t(a) > e_t(b); });
  // With the truth, the last place goes to the registration furthest from it.
  const PoseRecord* worst_registration = nullptr;
  for (const PoseRecord* r : registered) {
    if (!r->truth) continue;
    const double err = r->Method(method)->registered->registration_error.e_t_mm;
    if (!worst_registration ||
        err > worst_registration->Method(method)->registered->registration_error.e_t_mm) {
      worst_registration = r;
    }
  }
  const int by_error_count = worst_registration ? count - 1 : count;
  for (const PoseRecord* r : by_error) {
    if (static_cast<int>(chosen.size()) >= by_error_count) break;
    chosen.push_back({r->pose, "largest |e_t| (" + std::to_string(chosen.size() + 1) + ")", ""});
  }
  if (worst_registration && count > 0 && !taken(worst_registration->pose)) {
    chosen.push_back({worst_registration->pose, "registration furthest from the truth", ""});
  } else if (worst_registration && count > 0) {
    for (PosePicture& p : chosen) {
      if (p.pose == worst_registration->pose) p.why += "; registration furthest from the truth";
    }
  }
  return chosen;
}

std::vector<PosePicture> WritePosePictures(const std::filesystem::path& out,
                                           const PoseSourceFactory& sources,
                                           std::vector<PosePicture> chosen,
                                           const std::vector<PoseRecord>& records,
                                           const PointCloud& model, RegistrationMethod method) {
  std::vector<PosePicture> written;
  if (chosen.empty()) return written;
  std::map<int, const PoseRecord*> by_pose;
  for (const PoseRecord& r : records) by_pose[r.pose] = &r;
  std::filesystem::create_directories(out / "pictures");
  const std::unique_ptr<PoseSource> source = sources();
  for (PosePicture& p : chosen) {
    const PoseRecord& r = *by_pose.at(p.pose);
    int misses = 0;
    const PoseAcquisition a = source->Acquire(p.pose, &misses);
    if (a.frames.empty()) continue;
    const HandView& v = a.frames.front();
    const ModelOverlay fk = DrawModelOverlay(v.frame.left_rgb, v.camera, v.R_rect_sensor, model,
                                             r.T_sensor_tcp_fk, kFkColour, kAlpha);
    const ModelOverlay reg =
        DrawModelOverlay(v.frame.left_rgb, v.camera, v.R_rect_sensor, model,
                         r.Method(method)->registered->T_sensor_tcp, kRegisteredColour, kAlpha);
    if (fk.pixels == 0 && reg.pixels == 0) continue;
    // Both drawings' pixels and a margin, at least 240 px square, inside the image.
    cv::Rect box = fk.drawn | reg.drawn;
    if (fk.pixels == 0) box = reg.drawn;
    if (reg.pixels == 0) box = fk.drawn;
    const int margin = 24;
    const int w = std::max(240, box.width + 2 * margin), h = std::max(240, box.height + 2 * margin);
    const cv::Point centre(box.x + box.width / 2, box.y + box.height / 2);
    cv::Rect crop(centre.x - w / 2, centre.y - h / 2, w, h);
    crop &= cv::Rect(0, 0, v.frame.left_rgb.cols, v.frame.left_rgb.rows);
    // Each model's outline over its translucent fill (the hand's own edges show through);
    // the registered half carries the FK outline too, so that the shift between them shows.
    cv::Mat left = fk.image.clone(), right = reg.image.clone();
    const auto fk_outline = Outline(fk.mask), reg_outline = Outline(reg.mask);
    cv::drawContours(left, fk_outline, -1, cv::Scalar(kFkColour), 1, cv::LINE_AA);
    cv::drawContours(right, fk_outline, -1, cv::Scalar(kFkColour), 1, cv::LINE_AA);
    cv::drawContours(right, reg_outline, -1, cv::Scalar(kRegisteredColour), 1, cv::LINE_AA);
    left = left(crop).clone();
    right = right(crop).clone();
    Label(left, "FK guess");
    Label(right, std::string("registered (") + MethodName(method) + "), FK outlined");
    cv::Mat picture;
    cv::hconcat(
        std::vector<cv::Mat>{left, cv::Mat(crop.height, 4, CV_8UC3, cv::Scalar::all(255)), right},
        picture);
    char name[32];
    std::snprintf(name, sizeof name, "pictures/pose_%03d.jpg", p.pose);
    cv::Mat bgr;
    cv::cvtColor(picture, bgr, cv::COLOR_RGB2BGR);
    WriteFileAtomically(out / name, EncodeJpeg(bgr, 90, (out / name).string()));
    p.file = name;
    written.push_back(p);
  }
  return written;
}

}  // namespace twinbench
