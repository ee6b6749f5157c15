// The bench's PNG writer and PNG / JPEG reader against OpenCV's imgcodecs (linked here
// only): the same pixels both ways, for every type the bench writes; malformed files.
#include "tools/image_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace twinbench {
namespace {

namespace fs = std::filesystem;

fs::path Dir() {
  const fs::path d = fs::path(::testing::TempDir()) / "image_io_test";
  fs::create_directories(d);
  return d;
}

cv::Mat Random(int type, int seed) {
  cv::Mat m(37, 53, type);  // odd sizes: no row is a multiple of anything
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256);
  return m;
}

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(ImageIo, PngRoundTripsAndAgreesWithOpenCv) {
  int seed = 1;
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    const cv::Mat image = Random(type, seed++);
    const std::string ours = (Dir() / ("ours_" + std::to_string(type) + ".png")).string();
    WritePng(ours, image);
    EXPECT_TRUE(Same(ReadImageFile(ours), image)) << "type " << type;
    EXPECT_TRUE(Same(cv::imread(ours, cv::IMREAD_UNCHANGED), image)) << "type " << type;
    const std::string theirs = (Dir() / ("opencv_" + std::to_string(type) + ".png")).string();
    ASSERT_TRUE(cv::imwrite(theirs, image));
    EXPECT_TRUE(Same(ReadImageFile(theirs), image)) << "type " << type;
  }
  // A view into a larger image (rows not contiguous) is written as the view.
  const cv::Mat big = Random(CV_8UC3, 99);
  const cv::Mat view = big(cv::Rect(3, 4, 20, 10));
  const std::string file = (Dir() / "view.png").string();
  WritePng(file, view);
  EXPECT_TRUE(Same(ReadImageFile(file), view));
}

TEST(ImageIo, JpegAsOpenCvDecodesIt) {
  for (const int type : {CV_8UC1, CV_8UC3}) {
    // Smooth content, as a camera's (random pixels are all artefacts at any quality).
    cv::Mat image(48, 64, type);
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        for (int k = 0; k < image.channels(); ++k) {
          image.ptr<uchar>(r)[c * image.channels() + k] =
              static_cast<uchar>(r + c + 40 * k);  // no wrap: <= 191
        }
      }
    }
    const std::string file = (Dir() / ("jpeg_" + std::to_string(type) + ".jpg")).string();
    ASSERT_TRUE(cv::imwrite(file, image, {cv::IMWRITE_JPEG_QUALITY, 95}));
    const cv::Mat ours = ReadImageFile(file), theirs = cv::imread(file, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(ours.type(), theirs.type());
    EXPECT_TRUE(Same(ours, theirs)) << "type " << type;
    EXPECT_LT(cv::norm(ours, image, cv::NORM_L1) / image.total() / image.channels(), 3.0);
  }
}

TEST(ImageIo, MalformedFilesAreErrorsNamingTheFile) {
  const fs::path d = Dir();
  auto expect_error = [](const std::string& file, const std::string& why) {
    try {
      ReadImageFile(file);
      ADD_FAILURE() << file << " was read";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file + ": ", 0), 0u) << what;
      EXPECT_NE(what.find(why), std::string::npos) << what;
    }
  };
  expect_error((d / "none.png").string(), "cannot open the image");
  std::ofstream(d / "empty.png");
  expect_error((d / "empty.png").string(), "the file is empty");
  std::ofstream(d / "text.png") << "not an image at all";
  expect_error((d / "text.png").string(), "not a PNG or JPEG image");
  const cv::Mat image = Random(CV_8UC3, 5);
  ASSERT_TRUE(cv::imwrite((d / "tiff.tif").string(), image));
  expect_error((d / "tiff.tif").string(), "not a PNG or JPEG image");
  for (const char* name : {"cut.png", "cut.jpg"}) {
    const fs::path file = d / name;
    ASSERT_TRUE(cv::imwrite(file.string(), image));
    for (const double keep : {0.9, 0.5, 0.1}) {
      ASSERT_TRUE(cv::imwrite(file.string(), image));
      fs::resize_file(file, static_cast<std::uintmax_t>(keep * fs::file_size(file)));
      expect_error(file.string(), "not a readable");
    }
  }
  // A PNG whose data is damaged (a byte of its pixel data flipped: the CRC fails).
  const fs::path flipped = d / "flipped.png";
  WritePng(flipped.string(), image);
  {
    std::fstream f(flipped, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(flipped) / 2));
    f.put('\x5a');
  }
  expect_error(flipped.string(), "not a readable PNG image");
}

// The reports' pictures: a BGR image encoded as JPEG reads back (our reader and OpenCV's)
// close to itself, grey too; a wrong image or quality is an error naming what was encoded.
TEST(ImageIo, JpegEncodedReadsBackCloseToTheImage) {
  cv::Mat bgr(120, 160, CV_8UC3);
  for (int r = 0; r < bgr.rows; ++r) {
    for (int c = 0; c < bgr.cols; ++c) bgr.at<cv::Vec3b>(r, c) = cv::Vec3b(c, r, (c + r) / 2);
  }
  const std::string file = ::testing::TempDir() + "/encoded.jpg";
  const std::string bytes = twinbench::EncodeJpeg(bgr, 90, file);
  std::ofstream(file, std::ios::binary) << bytes;
  const cv::Mat ours = twinbench::ReadImageFile(file);
  ASSERT_EQ(ours.type(), CV_8UC3);
  ASSERT_EQ(ours.size(), bgr.size());
  EXPECT_LT(cv::norm(ours, bgr, cv::NORM_L1) / bgr.total() / 3, 2.0);  // a smooth image at q 90
  const cv::Mat theirs = cv::imread(file, cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0.0);
  cv::Mat grey;
  cv::extractChannel(bgr, grey, 1);
  std::ofstream(file, std::ios::binary) << twinbench::EncodeJpeg(grey, 90, file);
  EXPECT_LT(cv::norm(twinbench::ReadImageFile(file), grey, cv::NORM_L1) / grey.total(), 2.0);
  for (const auto& bad : {std::make_pair(cv::Mat(4, 4, CV_16UC3), 90), std::make_pair(bgr, 0),
                          std::make_pair(cv::Mat(), 90)}) {
    try {
      twinbench::EncodeJpeg(bad.first, bad.second, "picture.jpg");
      ADD_FAILURE() << "no error";
    } catch (const twinbench::ImageFileError& e) {
      EXPECT_NE(std::string(e.what()).find("picture.jpg: could not encode JPEG"), std::string::npos)
          << e.what();
    }
  }
}

TEST(ImageIo, WriteFailuresAreErrorsNamingTheFile) {
  const cv::Mat image = Random(CV_8UC3, 7);
  const std::string nowhere = (Dir() / "no_such_folder" / "x.png").string();
  EXPECT_THROW(WritePng(nowhere, image), std::runtime_error);
  try {
    WritePng((Dir() / "float.png").string(), cv::Mat(4, 4, CV_32FC1, cv::Scalar(1)));
    ADD_FAILURE() << "a float image was written";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("expected an 8- or 16-bit image"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(Dir() / "float.png"));
  EXPECT_THROW(WritePng((Dir() / "empty.png").string(), cv::Mat()), std::runtime_error);
  // A full disk: the error names the file, and the device is left alone.
  if (fs::exists("/dev/full")) {
    try {
      WritePng("/dev/full", Random(CV_8UC3, 8));
      ADD_FAILURE() << "a write to /dev/full succeeded";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind("/dev/full: ", 0), 0u) << e.what();
    }
    EXPECT_TRUE(fs::exists("/dev/full"));
  }
}

}  // namespace
}  // namespace twinbench
