#pragma once
// The campaign report's pictures: for the poses a reader most wants to see, the left image
// with the hand model drawn at the FK guess beside the same image with it at the registered
// pose, so that one sees what the registration did.
#include <filesystem>
#include <string>
#include <vector>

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

/// At most `count` poses of `method`'s registered ones, in this order: the largest |e_t|
/// (what sets Eq. 7.1's bound), then, with the truth, the registration furthest from it.
std::vector<PosePicture> ChoosePicturePoses(const std::vector<PoseRecord>& records,
                                            RegistrationMethod method, int count);

/// Acquires each chosen pose again from `sources` (a pose's draws and noise depend on its
/// index only: the images it was measured on; a dataset's recorded images) and writes
/// out/pictures/pose_NNN.jpg: its first frame's left image, cropped to the hand, with
/// `model` (TCP frame) drawn translucent and outlined at T_sensor_tcp_fk (red, left half)
/// and at `method`'s registered T_sensor_tcp (green, right half, with the FK outline). Poses
/// whose model falls outside the image are left out. Returns the pictures written.
std::vector<PosePicture> WritePosePictures(const std::filesystem::path& out,
                                           const PoseSourceFactory& sources,
                                           std::vector<PosePicture> chosen,
                                           const std::vector<PoseRecord>& records,
                                           const PointCloud& model, RegistrationMethod method);

}  // namespace twinbench
