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
  // With the truth: the registration furthest from it (the first such pose), shown in the
  // last place if not among the largest |e_t|.
  const PoseRecord* worst = nullptr;
  const auto off = [&](const PoseRecord* r) {
    return r->Method(method)->registered->registration_error.e_t_mm;
  };
  for (const PoseRecord* r : registered) {
    if (r->truth && (!worst || off(r) > off(worst))) worst = r;
  }
  const auto e_t = [&](const PoseRecord* r) { return r->Method(method)->registered->error.e_t_mm; };
  std::stable_sort(registered.begin(), registered.end(),
                   [&](const PoseRecord* a, const PoseRecord* b) { return e_t(a) > e_t(b); });
  std::vector<PosePicture> chosen;
  for (const PoseRecord* r : registered) {
    if (static_cast<int>(chosen.size()) >= count) break;
    chosen.push_back({r->pose, "largest |e_t| (" + std::to_string(chosen.size() + 1) + ")", ""});
  }
  if (worst && !chosen.empty()) {
    const auto shown = std::find_if(chosen.begin(), chosen.end(),
                                    [&](const PosePicture& p) { return p.pose == worst->pose; });
    if (shown != chosen.end()) {
      shown->why += "; the registration furthest from the truth";
    } else {
      chosen.back() = {worst->pose, "the registration furthest from the truth", ""};
    }
  }
  return chosen;
}

void PictureFrames::Offer(const PoseRecord& record, const PoseAcquisition& acquisition) {
  const MethodRecord* m = record.Method(method_);
  if (count_ <= 0 || !m || !m->registered || acquisition.frames.empty()) return;
  errors_[record.pose] = {m->registered->error.e_t_mm,
                          record.truth ? m->registered->registration_error.e_t_mm : -1.0};
  // What may still be picked: the count largest |e_t| and the largest registration error.
  std::vector<std::pair<double, int>> by_error;
  int worst = -1;
  double worst_off = -1.0;
  for (const auto& [pose, e] : errors_) {
    by_error.emplace_back(e.first, pose);
    if (e.second > worst_off) {
      worst_off = e.second;
      worst = pose;
    }
  }
  std::sort(by_error.begin(), by_error.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<int> keep = {worst};
  for (int k = 0; k < count_ && k < static_cast<int>(by_error.size()); ++k) {
    keep.push_back(by_error[k].second);
  }
  if (std::find(keep.begin(), keep.end(), record.pose) != keep.end()) {
    const HandView& v = acquisition.frames.front();
    frames_[record.pose] = {v.frame.left_rgb.clone(), v.camera, v.R_rect_sensor, v.rendered};
  }
  for (auto it = frames_.begin(); it != frames_.end();) {
    it = std::find(keep.begin(), keep.end(), it->first) == keep.end() ? frames_.erase(it)
                                                                      : std::next(it);
  }
}

const PictureFrames::Frame* PictureFrames::Find(int pose) const {
  const auto it = frames_.find(pose);
  return it == frames_.end() ? nullptr : &it->second;
}

std::vector<PosePicture> WritePosePictures(const std::filesystem::path& out,
                                           const PoseSourceFactory& sources,
                                           const PictureFrames* kept,
                                           std::vector<PosePicture> chosen,
                                           const std::vector<PoseRecord>& records,
                                           const PointCloud& model, RegistrationMethod method) {
  std::vector<PosePicture> written;
  if (chosen.empty()) return written;
  std::map<int, const PoseRecord*> by_pose;
  for (const PoseRecord& r : records) by_pose[r.pose] = &r;
  std::filesystem::create_directories(out / "pictures");
  // Made only for a pose not kept (a resumed one) or kept with too little of its image.
  std::unique_ptr<PoseSource> source;
  for (PosePicture& p : chosen) {
    const PoseRecord& r = *by_pose.at(p.pose);
    PictureFrames::Frame f;
    auto acquire = [&] {
      if (!source) source = sources();
      int misses = 0;
      const PoseAcquisition a = source->Acquire(p.pose, &misses);
      if (a.frames.empty()) return false;
      const HandView& v = a.frames.front();
      f = {v.frame.left_rgb, v.camera, v.R_rect_sensor, v.rendered};
      return true;
    };
    if (const PictureFrames::Frame* k = kept ? kept->Find(p.pose) : nullptr) {
      f = *k;
    } else if (!acquire()) {
      continue;
    }
    auto draw = [&](ModelOverlay& fk, ModelOverlay& reg) {
      fk = DrawModelOverlay(f.left_rgb, f.camera, f.R_rect_sensor, model, r.T_sensor_tcp_fk,
                            kFkColour, kAlpha);
      reg = DrawModelOverlay(f.left_rgb, f.camera, f.R_rect_sensor, model,
                             r.Method(method)->registered->T_sensor_tcp, kRegisteredColour, kAlpha);
    };
    ModelOverlay fk, reg;
    draw(fk, reg);
    if (fk.pixels == 0 && reg.pixels == 0) continue;
    // Both drawings' pixels and a margin, at least 240 px square, inside the image.
    cv::Rect box = fk.drawn | reg.drawn;
    if (fk.pixels == 0) box = reg.drawn;
    if (reg.pixels == 0) box = fk.drawn;
    const int margin = 24;
    const int w = std::max(240, box.width + 2 * margin), h = std::max(240, box.height + 2 * margin);
    const cv::Point centre(box.x + box.width / 2, box.y + box.height / 2);
    cv::Rect crop(centre.x - w / 2, centre.y - h / 2, w, h);
    crop &= cv::Rect(0, 0, f.left_rgb.cols, f.left_rgb.rows);
    // A frame the campaign rendered in its stereo region only, which the picture overruns:
    // the pose rendered again whole (the same draws and noise, so the same image inside).
    if (!f.rendered.empty() && (crop & f.rendered) != crop) {
      if (!acquire()) continue;
      draw(fk, reg);
    }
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
