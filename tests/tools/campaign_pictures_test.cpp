// Which poses the campaign report pictures, and the frames kept for them while the poses
// run: whatever order the poses finish in, every pose picked at the end has its frame kept,
// and no more than count + 1 frames are held.
#include "tools/campaign_pictures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "tools/image_io.hpp"

namespace twinbench {
namespace {

PoseRecord Record(int pose, double e_t_mm, double off_mm, bool truth = true) {
  PoseRecord r;
  r.pose = pose;
  r.truth = truth;
  MethodRecord m;
  m.method = RegistrationMethod::kFkIcp;
  RegisteredTcp reg;
  reg.error.e_t_mm = e_t_mm;
  reg.registration_error.e_t_mm = off_mm;
  m.registered = reg;
  r.methods.push_back(m);
  return r;
}

PoseAcquisition Acquisition(int pose) {
  PoseAcquisition a;
  a.pose = pose;
  HandView v;
  v.frame.left_rgb = cv::Mat(2, 2, CV_8UC3, cv::Scalar::all(pose));
  a.frames.push_back(v);
  return a;
}

TEST(CampaignPictures, TheLargestErrorsAndTheWorstRegistrationArePicked) {
  std::vector<PoseRecord> records = {Record(0, 1.0, 0.1), Record(1, 4.0, 0.2), Record(2, 3.0, 0.9),
                                     Record(3, 2.0, 0.3), Record(4, 5.0, 0.1)};
  // The largest |e_t| first; the worst registration (pose 2) is among the top three.
  std::vector<PosePicture> p = ChoosePicturePoses(records, RegistrationMethod::kFkIcp, 3);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].pose, 4);
  EXPECT_EQ(p[1].pose, 1);
  EXPECT_EQ(p[2].pose, 2);
  EXPECT_NE(p[2].why.find("furthest from the truth"), std::string::npos);
  // Two: the worst registration takes the last place.
  p = ChoosePicturePoses(records, RegistrationMethod::kFkIcp, 2);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].pose, 4);
  EXPECT_EQ(p[1].pose, 2);
  // Without the truth: the largest errors only; an unregistered pose is never picked.
  for (PoseRecord& r : records) r.truth = false;
  records[4].methods[0].registered.reset();
  p = ChoosePicturePoses(records, RegistrationMethod::kFkIcp, 2);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].pose, 1);
  EXPECT_EQ(p[1].pose, 2);
  EXPECT_TRUE(ChoosePicturePoses(records, RegistrationMethod::kFkIcp, 0).empty());
  EXPECT_TRUE(ChoosePicturePoses(records, RegistrationMethod::kSift, 3).empty());
}

TEST(CampaignPictures, TheFramesKeptHoldEveryPosePickedInAnyOrder) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> e(0.0, 5.0), off(0.0, 0.5);
  std::vector<PoseRecord> records;
  for (int i = 0; i < 40; ++i) {
    const double o = off(rng), err = e(rng);  // drawn in gcc's order of the arguments
    records.push_back(Record(i, err, o));
  }
  for (int order = 0; order < 5; ++order) {
    std::vector<int> finish(records.size());
    for (std::size_t i = 0; i < finish.size(); ++i) finish[i] = static_cast<int>(i);
    std::shuffle(finish.begin(), finish.end(), rng);
    PictureFrames frames(RegistrationMethod::kFkIcp, 4);
    for (int i : finish) {
      frames.Offer(records[i], Acquisition(i));
      EXPECT_LE(frames.kept(), 5u);
    }
    for (const PosePicture& p : ChoosePicturePoses(records, RegistrationMethod::kFkIcp, 4)) {
      const PictureFrames::Frame* f = frames.Find(p.pose);
      ASSERT_NE(f, nullptr) << "pose " << p.pose << ", order " << order;
      EXPECT_EQ(f->left_rgb.at<cv::Vec3b>(0, 0)[0], p.pose);
    }
  }
}

// A source that counts its acquisitions and gives a whole grey image of level 200.
class CountingSource : public PoseSource {
 public:
  explicit CountingSource(int* calls) : calls_(calls) {}
  PoseAcquisition Acquire(int pose, int*) override {
    ++*calls_;
    PoseAcquisition a;
    a.pose = pose;
    HandView v;
    v.frame.left_rgb = cv::Mat(580, 780, CV_8UC3, cv::Scalar::all(200));
    a.frames.push_back(v);
    return a;
  }
  const RobotKinematics& Nominal() const override { return nominal_; }

 private:
  int* calls_;
  RobotKinematics nominal_;
};

// A kept frame the campaign rendered in its stereo region only is used while the picture's
// crop lies inside that region; when the crop overruns it, the pose is acquired again whole.
TEST(CampaignPictures, AFrameRenderedInItsRegionOnlyIsReplacedWhenThePictureOverrunsIt) {
  PointCloud model;  // a 4 cm square of points about the TCP
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) model.points.emplace_back(0.002f * i, 0.002f * j, 0.0f);
  }
  PoseRecord r = Record(0, 1.0, 0.1);
  r.T_sensor_tcp_fk.translation() = Eigen::Vector3d(0.0, 0.0, 0.45);
  r.methods[0].registered->T_sensor_tcp = r.T_sensor_tcp_fk;
  const std::vector<PosePicture> chosen = ChoosePicturePoses({r}, RegistrationMethod::kFkIcp, 1);
  ASSERT_EQ(chosen.size(), 1u);
  const std::filesystem::path out = std::filesystem::path(::testing::TempDir()) / "pictures_region";
  std::filesystem::remove_all(out);
  int calls = 0;
  const PoseSourceFactory sources = [&] { return std::make_unique<CountingSource>(&calls); };
  // The square spans ~65 px about the image centre; the crop is 240 px square.
  for (const auto& [rendered, expect_calls, expect_level] :
       {std::tuple{cv::Rect(0, 0, 780, 580), 0, 50},
        {cv::Rect(200, 100, 400, 380), 0, 50},
        {cv::Rect(340, 240, 100, 100), 1, 200}}) {
    calls = 0;
    PoseAcquisition kept_frame;
    kept_frame.pose = 0;
    HandView v;
    v.frame.left_rgb = cv::Mat(580, 780, CV_8UC3, cv::Scalar::all(50));
    v.rendered = rendered;
    kept_frame.frames.push_back(v);
    PictureFrames kept(RegistrationMethod::kFkIcp, 1);
    kept.Offer(r, kept_frame);
    const std::vector<PosePicture> written =
        WritePosePictures(out, sources, &kept, chosen, {r}, model, RegistrationMethod::kFkIcp);
    ASSERT_EQ(written.size(), 1u);
    EXPECT_EQ(calls, expect_calls) << rendered;
    // A corner of the picture, away from the drawings and the labels: the image used.
    const cv::Mat picture = ReadImageFile((out / written[0].file).string());
    ASSERT_FALSE(picture.empty());
    const cv::Vec3b corner = picture.at<cv::Vec3b>(picture.rows - 3, 3);
    EXPECT_NEAR(corner[0], expect_level, 3) << rendered;
  }
}

}  // namespace
}  // namespace twinbench
