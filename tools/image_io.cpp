#include "tools/image_io.hpp"

#include <jpeglib.h>
// jerror.h after jpeglib.h (it needs its types).
#include <jerror.h>
#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace twinbench {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// libpng's and libjpeg's errors return here by longjmp; everything the error path cleans up
// lives on the heap behind a pointer set before setjmp (so no local changes after it).
struct PngState {
  std::string error;
  png_structp png = nullptr;
  png_infop info = nullptr;
  bool writing = false;
  cv::Mat image;
  std::vector<png_bytep> rows;
  ~PngState() {
    if (writing) {
      png_destroy_write_struct(&png, info ? &info : nullptr);
    } else {
      png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    }
  }
};

void PngError(png_structp png, png_const_charp message) {
  static_cast<PngState*>(png_get_error_ptr(png))->error = message;
  png_longjmp(png, 1);
}

void PngWarning(png_structp, png_const_charp) {}  // e.g. an unknown chunk: not an error

// PNG stores 16-bit samples big-endian.
constexpr bool kLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

cv::Mat ReadPng(std::FILE* fp, const std::string& path) {
  auto s = std::make_unique<PngState>();
  s->png = png_create_read_struct(PNG_LIBPNG_VER_STRING, s.get(), PngError, PngWarning);
  if (s->png) s->info = png_create_info_struct(s->png);
  if (!s->png || !s->info) throw ImageFileError(path, "out of memory for libpng");
  if (setjmp(png_jmpbuf(s->png))) {
    throw ImageFileError(path, "not a readable PNG image (" + s->error + ")");
  }
  png_init_io(s->png, fp);
  png_read_info(s->png, s->info);
  const int colour = png_get_color_type(s->png, s->info);
  const int bits = png_get_bit_depth(s->png, s->info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(s->png);
  if (colour == PNG_COLOR_TYPE_GRAY && bits < 8) png_set_expand_gray_1_2_4_to_8(s->png);
  if (png_get_valid(s->png, s->info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(s->png);
  if (colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(s->png);
  if (bits == 16 && kLittleEndian) png_set_swap(s->png);
  png_set_bgr(s->png);
  png_set_interlace_handling(s->png);
  png_read_update_info(s->png, s->info);
  const int width = static_cast<int>(png_get_image_width(s->png, s->info));
  const int height = static_cast<int>(png_get_image_height(s->png, s->info));
  const int channels = png_get_channels(s->png, s->info);
  const int depth = png_get_bit_depth(s->png, s->info) == 16 ? CV_16U : CV_8U;
  s->image.create(height, width, CV_MAKETYPE(depth, channels));
  s->rows.resize(height);
  for (int r = 0; r < height; ++r) s->rows[r] = s->image.ptr<png_byte>(r);
  png_read_image(s->png, s->rows.data());
  png_read_end(s->png, nullptr);
  return s->image;
}

struct JpegState {
  jpeg_decompress_struct cinfo;
  jpeg_error_mgr jerr;
  std::jmp_buf jump;
  std::string error;
  bool created = false;
  cv::Mat image;
  ~JpegState() {
    if (created) jpeg_destroy_decompress(&cinfo);
  }
};

// libjpeg's error_exit for a reader's or a writer's state: the message kept, back to setjmp.
template <class State>
void JpegError(j_common_ptr cinfo) {
  auto* s = reinterpret_cast<State*>(cinfo->client_data);
  char message[JMSG_LENGTH_MAX];
  (*cinfo->err->format_message)(cinfo, message);
  s->error = message;
  std::longjmp(s->jump, 1);
}

// Warnings (level -1: corrupt or truncated data, which libjpeg would fill in) are errors
// here, an image read as valid must be the one in the file; but for stray bytes between
// markers, which some cameras write and which change no pixel.
void JpegMessage(j_common_ptr cinfo, int level) {
  if (level < 0 && cinfo->err->msg_code != JWRN_EXTRANEOUS_DATA) JpegError<JpegState>(cinfo);
}

cv::Mat ReadJpeg(std::FILE* fp, const std::string& path) {
  auto s = std::make_unique<JpegState>();
  s->cinfo.err = jpeg_std_error(&s->jerr);
  s->jerr.error_exit = JpegError<JpegState>;
  s->jerr.emit_message = JpegMessage;
  s->cinfo.client_data = s.get();
  if (setjmp(s->jump)) {
    throw ImageFileError(path, "not a readable JPEG image (" + s->error + ")");
  }
  jpeg_create_decompress(&s->cinfo);
  s->created = true;
  jpeg_stdio_src(&s->cinfo, fp);
  jpeg_read_header(&s->cinfo, TRUE);
  const bool grey = s->cinfo.jpeg_color_space == JCS_GRAYSCALE;
  if (!grey && s->cinfo.jpeg_color_space != JCS_YCbCr && s->cinfo.jpeg_color_space != JCS_RGB) {
    throw ImageFileError(path, "a CMYK or YCCK JPEG image; expected grey or colour");
  }
  s->cinfo.out_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_start_decompress(&s->cinfo);
  const int width = static_cast<int>(s->cinfo.output_width);
  const int height = static_cast<int>(s->cinfo.output_height);
  s->image.create(height, width, grey ? CV_8UC1 : CV_8UC3);
  while (s->cinfo.output_scanline < s->cinfo.output_height) {
    JSAMPROW row = s->image.ptr<JSAMPLE>(static_cast<int>(s->cinfo.output_scanline));
    jpeg_read_scanlines(&s->cinfo, &row, 1);
  }
  jpeg_finish_decompress(&s->cinfo);
  return s->image;
}

void WritePngTo(std::FILE* fp, const std::string& path, const cv::Mat& image) {
  auto s = std::make_unique<PngState>();
  s->writing = true;
  s->png = png_create_write_struct(PNG_LIBPNG_VER_STRING, s.get(), PngError, PngWarning);
  if (s->png) s->info = png_create_info_struct(s->png);
  if (!s->png || !s->info) throw ImageFileError(path, "out of memory for libpng");
  s->image = image;  // rows by pointer: a view into a larger image is written as it is
  s->rows.resize(s->image.rows);
  for (int r = 0; r < s->image.rows; ++r) s->rows[r] = s->image.ptr<png_byte>(r);
  if (setjmp(png_jmpbuf(s->png))) {
    throw ImageFileError(path, "could not write the PNG image (" + s->error + ")");
  }
  png_init_io(s->png, fp);
  static constexpr int kColour[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA,
                                     PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA};
  const bool sixteen = s->image.depth() == CV_16U;
  png_set_IHDR(s->png, s->info, static_cast<png_uint_32>(s->image.cols),
               static_cast<png_uint_32>(s->image.rows), sixteen ? 16 : 8,
               kColour[s->image.channels()], PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // As OpenCV's encoder: zlib level 1, run-length strategy, the "sub" filter (13 ms for a
  // 780 x 580 colour image here; libpng's adaptive filters took 23 ms).
  png_set_compression_level(s->png, 1);
  png_set_compression_strategy(s->png, Z_RLE);
  png_set_filter(s->png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_write_info(s->png, s->info);
  if (s->image.channels() >= 3) png_set_bgr(s->png);
  if (sixteen && kLittleEndian) png_set_swap(s->png);
  png_write_image(s->png, s->rows.data());
  png_write_end(s->png, nullptr);
}

}  // namespace

namespace {

struct JpegWriteState {
  jpeg_compress_struct cinfo;
  jpeg_error_mgr jerr;
  std::jmp_buf jump;
  std::string error;
  bool created = false;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;  // NOLINT(runtime/int): libjpeg's type
  ~JpegWriteState() {
    if (created) jpeg_destroy_compress(&cinfo);
    std::free(buffer);
  }
};

}  // namespace

std::string EncodeJpeg(const cv::Mat& image, int quality, const std::string& what) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw ImageFileError(what,
                         "could not encode JPEG: expected an 8-bit grey or BGR image, got type " +
                             std::to_string(image.type()));
  }
  if (quality < 1 || quality > 100) {
    throw ImageFileError(
        what, "could not encode JPEG: quality " + std::to_string(quality) + " is not in 1..100");
  }
  // libjpeg takes RGB rows.
  cv::Mat rgb;
  if (image.channels() == 3) {
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  } else {
    rgb = image.isContinuous() ? image : image.clone();
  }
  auto s = std::make_unique<JpegWriteState>();
  s->cinfo.err = jpeg_std_error(&s->jerr);
  s->jerr.error_exit = JpegError<JpegWriteState>;
  s->cinfo.client_data = s.get();
  if (setjmp(s->jump)) throw ImageFileError(what, "could not encode JPEG (" + s->error + ")");
  jpeg_create_compress(&s->cinfo);
  s->created = true;
  jpeg_mem_dest(&s->cinfo, &s->buffer, &s->size);
  s->cinfo.image_width = static_cast<JDIMENSION>(rgb.cols);
  s->cinfo.image_height = static_cast<JDIMENSION>(rgb.rows);
  s->cinfo.input_components = rgb.channels();
  s->cinfo.in_color_space = rgb.channels() == 3 ? JCS_RGB : JCS_GRAYSCALE;
  jpeg_set_defaults(&s->cinfo);
  jpeg_set_quality(&s->cinfo, quality, TRUE);
  jpeg_start_compress(&s->cinfo, TRUE);
  for (int r = 0; r < rgb.rows; ++r) {
    JSAMPROW row = const_cast<JSAMPROW>(rgb.ptr<unsigned char>(r));
    jpeg_write_scanlines(&s->cinfo, &row, 1);
  }
  jpeg_finish_compress(&s->cinfo);
  return std::string(reinterpret_cast<const char*>(s->buffer), s->size);
}

void WritePng(const std::string& path, const cv::Mat& image) {
  const int depth = image.depth(), channels = image.channels();
  if (image.empty() || (depth != CV_8U && depth != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4)) {
    throw ImageFileError(path,
                         "could not write the image: expected an 8- or 16-bit "
                         "image with 1, 3 or 4 channels, got type " +
                             std::to_string(image.type()) + " (" + std::to_string(image.cols) +
                             "x" + std::to_string(image.rows) + ")");
  }
  File fp(std::fopen(path.c_str(), "wb"));
  if (!fp) throw ImageFileError(path, "could not open the image for writing");
  try {
    WritePngTo(fp.get(), path, image);
    if (std::fflush(fp.get()) != 0 || std::ferror(fp.get())) {
      throw ImageFileError(path, std::string("could not write the image: ") + std::strerror(errno));
    }
    if (std::fclose(fp.release()) != 0) {
      throw ImageFileError(path, std::string("could not write the image: ") + std::strerror(errno));
    }
  } catch (...) {
    fp.reset();
    // What was written is no image (a device such as /dev/full is left alone).
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec)) std::filesystem::remove(path, ec);
    throw;
  }
}

cv::Mat ReadImageFile(const std::string& path) {
  File fp(std::fopen(path.c_str(), "rb"));
  if (!fp) throw ImageFileError(path, "cannot open the image");
  unsigned char magic[8] = {};
  const std::size_t got = std::fread(magic, 1, sizeof(magic), fp.get());
  std::rewind(fp.get());
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (got == 8 && std::memcmp(magic, kPng, 8) == 0) return ReadPng(fp.get(), path);
  if (got >= 3 && magic[0] == 0xff && magic[1] == 0xd8 && magic[2] == 0xff) {
    return ReadJpeg(fp.get(), path);
  }
  throw ImageFileError(
      path, "not a PNG or JPEG image (the bench reads those two; " +
                (got == 0 ? std::string("the file is empty") : "convert it first") + ")");
}

}  // namespace twinbench
