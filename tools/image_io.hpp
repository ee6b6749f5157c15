#pragma once
// Image files through libpng and libjpeg (Debian's libpng-dev, libjpeg-dev) instead of
// OpenCV's imgcodecs, whose ~140 shared libraries (GDAL, GDCM, HEIF, ...) cost every process
// that links it ~0.12 s of start-up (0.25 -> 0.13 s for `twinbench --help`). The bench
// writes PNG (and JPEG for the reports' pictures) and reads PNG and JPEG, the formats of its
// outputs, its datasets and the usual camera recordings.

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>

namespace twinbench {

/// An image file that cannot be read or written: what() is "<path>: <detail>", detail()
/// the part after the path (for callers that name the file their own way).
class ImageFileError : public std::runtime_error {
 public:
  ImageFileError(const std::string& path, const std::string& detail)
      : std::runtime_error(path + ": " + detail), detail_(detail) {}
  const std::string& detail() const { return detail_; }

 private:
  std::string detail_;
};

/// Writes `image` as PNG, as cv::imwrite does: CV_8U or CV_16U with 1, 3 or 4 channels, 3
/// and 4 in OpenCV's BGR(A) order (stored as RGB(A)); zlib level 1 (fast). Throws
/// ImageFileError (and removes what was written) when it cannot.
void WritePng(const std::string& path, const cv::Mat& image);

/// `image` (CV_8UC1 grey or CV_8UC3 in OpenCV's BGR order) as the bytes of a baseline JPEG
/// at `quality` in 1..100, for the reports' pictures (a twentieth of a PNG of the same
/// rendered scene). Throws ImageFileError naming `what`.
std::string EncodeJpeg(const cv::Mat& image, int quality, const std::string& what);

/// Reads a PNG or JPEG file (told by its first bytes) as cv::imread(IMREAD_UNCHANGED) does:
/// CV_8U, or CV_16U for 16-bit PNG, with 1 channel (grey), 3 (BGR) or 4 (BGRA; grey with
/// alpha is given as BGRA); palettes and grey below 8 bits are expanded. Throws
/// ImageFileError: missing, another format, truncated or corrupt.
cv::Mat ReadImageFile(const std::string& path);

}  // namespace twinbench
