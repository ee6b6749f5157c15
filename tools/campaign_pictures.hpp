#pragma once
// The campaign report's pictures: for the poses a reader most wants to see, the left image
// with the hand model drawn at the FK guess beside the same image with it at the registered
// pose, so that one sees what the registration did.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/perception/camera.hpp"
#include "core/perception/point_cloud.hpp"
#include "core/registration/pipeline.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/pose_record.hpp"

namespace twinbench {

struct PosePicture {
  int pose = 0;
  std::string why;   ///< why this pose was picked
  std::string file;  ///< the JPEG, relative to the campaign folder (pictures/pose_NNN.jpg)
};

/// `count` of `method`'s registered poses (all when fewer): the largest |e_t| (what sets
/// Eq. 7.1's bound) and, with the truth, the registration furthest from it in the last place
/// when it is not among them.
std::vector<PosePicture> ChoosePicturePoses(const std::vector<PoseRecord>& records,
                                            RegistrationMethod method, int count);

/// The left images of the poses the pictures may show, kept as the poses finish so that
/// the pictures need no second acquisition: at any time the `count` largest |e_t| so far
/// and the registration furthest from the truth, a superset of what ChoosePicturePoses
/// picks at the end. Offer() is called one pose at a time (the campaign's callback).
class PictureFrames {
 public:
  PictureFrames(RegistrationMethod method, int count) : method_(method), count_(count) {}
  void Offer(const PoseRecord& record, const PoseAcquisition& acquisition);

  struct Frame {
    cv::Mat left_rgb;  ///< CV_8UC3
    PinholeCamera camera;
    Eigen::Matrix3d R_rect_sensor = Eigen::Matrix3d::Identity();
    cv::Rect rendered;  ///< HandView::rendered (empty: the whole image)
  };
  /// The kept frame of `pose`; nullptr when not kept.
  const Frame* Find(int pose) const;
  std::size_t kept() const { return frames_.size(); }

 private:
  RegistrationMethod method_;
  int count_;
  std::map<int, std::pair<double, double>> errors_;  ///< pose -> (|e_t|, registration error) mm
  std::map<int, Frame> frames_;
};

/// Writes out/pictures/pose_NNN.jpg for each chosen pose: its first frame's left image
/// (from `kept`, else acquired again from `sources`: a pose's draws and noise depend on its
/// index only, a dataset's images are recorded), cropped to the hand, with `model` (TCP
/// frame) drawn translucent and outlined at T_sensor_tcp_fk (red, left half) and at
/// `method`'s registered T_sensor_tcp (green, right half, with the FK outline). Poses whose
/// model falls outside the image are left out. Returns the pictures written.
std::vector<PosePicture> WritePosePictures(const std::filesystem::path& out,
                                           const PoseSourceFactory& sources,
                                           const PictureFrames* kept,
                                           std::vector<PosePicture> chosen,
                                           const std::vector<PoseRecord>& records,
                                           const PointCloud& model, RegistrationMethod method);

}  // namespace twinbench
