// Which poses the campaign report pictures, and the frames kept for them while the poses
// run: whatever order the poses finish in, every pose picked at the end has its frame kept,
// and no more than count + 1 frames are held.
#include "tools/campaign_pictures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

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
  for (int i = 0; i < 40; ++i) records.push_back(Record(i, e(rng), off(rng)));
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

}  // namespace
}  // namespace twinbench
