// Image decoding, encoding and colour order shared by the capture readers and writers (private
// to the library; OpenCV stays in .cpp files and here). PNG goes through libpng and JPEG
// through libjpeg-turbo directly (image_codec.cpp): OpenCV's imgcodecs, as Debian builds it,
// loads about 120 shared libraries (GDAL and every image format's) at every command's start.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "forsense3d/core/camera.hpp"

namespace forsense3d::detail {

/// How DecodeImage returns an image.
enum class DecodeAs {
  kUnchanged,  ///< a greyscale PNG as it is stored (CV_8UC1 or CV_16UC1); anything else as kBgr
  kBgr,        ///< 8-bit B, G, R (CV_8UC3): grey repeated, 16-bit to its high byte, alpha dropped
};

/// The PNG or JPEG image encoded in `bytes`; empty when it is neither or cannot be decoded
/// (corrupt or cut short). Nothing is printed.
cv::Mat DecodeImage(const std::string& bytes, DecodeAs as);

/// A 16-bit single-channel PNG of `width_px` x `height_px` (a depth frame), each sample times
/// `scale` into `out` (that many floats, row after row), decoded row by row: the 16-bit image
/// is not held whole (an interlaced PNG's is). False when `bytes` is not such a PNG or its data
/// are corrupt or cut short; `out` may then hold some rows.
bool DecodeGrey16Png(
    const std::string& bytes, int width_px, int height_px, float scale, float* out);

/// `image` (CV_8UC1, CV_16UC1 or B, G, R CV_8UC3) as a PNG at zlib `compression` 0-9; false
/// for another type.
bool EncodePng(const cv::Mat& image, int compression, std::string* bytes);
/// `bgr` (CV_8UC3, or CV_8UC1 grey) as a baseline JPEG of `quality` 1-100, 4:2:0.
bool EncodeJpeg(const cv::Mat& bgr, int quality, std::string* bytes);
/// Writes `image` to `path`, PNG or JPEG by its extension (.png; .jpg, .jpeg), as cv::imwrite
/// did: PNG at `png_compression` (-1: the sub filter and run-length coding at level 1, for
/// speed), JPEG at quality 95; false when it cannot be encoded or written.
bool WriteImageFile(const std::string& path, const cv::Mat& image, int png_compression = -1);

/// The width and height a PNG's IHDR or a JPEG's start-of-frame marker gives, read before
/// decoding so that a small file claiming a huge image is refused unallocated; false when
/// `bytes` is neither or its header is cut short.
inline bool EncodedImageSize(const std::string& bytes, uint32_t* width, uint32_t* height) {
  auto u8 = [&](size_t i) { return static_cast<uint32_t>(static_cast<unsigned char>(bytes[i])); };
  auto be16 = [&](size_t i) { return u8(i) << 8 | u8(i + 1); };
  auto be32 = [&](size_t i) { return be16(i) << 16 | be16(i + 2); };
  if (bytes.size() >= 24 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 &&
      bytes.compare(12, 4, "IHDR") == 0) {
    *width = be32(16);
    *height = be32(20);
    return true;
  }
  if (bytes.size() < 4 || u8(0) != 0xFF || u8(1) != 0xD8) return false;
  size_t i = 2;  // JPEG: markers, each FF xx and a 2-byte length, until a start of frame
  while (i + 4 <= bytes.size()) {
    if (u8(i) != 0xFF) return false;
    const uint32_t marker = u8(i + 1);
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    const uint32_t length = be16(i + 2);
    const bool sof =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (i + 9 > bytes.size()) return false;
      *height = be16(i + 5);
      *width = be16(i + 7);
      return true;
    }
    if (length < 2) return false;
    i += 2 + length;
  }
  return false;
}

/// A single-channel greyscale PNG of `bit_depth` bits (8 or 16), its header checked before
/// decoding (signature, colour type, bit depth, at most 16384 pixels a side). Throws
/// CaptureError (io/capture.hpp) naming the file.
cv::Mat ReadGreyPng(const std::string& file, int bit_depth);

/// A recording's colour image file (PNG or JPEG) of `width_px` x `height_px`: its header's
/// size checked before decoding, so that an image of another size (or one claiming gigapixels)
/// is not decoded. Throws CaptureError naming the file.
RgbImage ReadColourFile(const std::string& file, int width_px, int height_px);

/// OpenCV's B, G, R byte order to RgbImage's R, G, B.
inline RgbImage RgbFromBgr(const cv::Mat& bgr) {
  RgbImage out(bgr.cols, bgr.rows);
  for (int v = 0; v < bgr.rows; ++v)
    for (int u = 0; u < bgr.cols; ++u) {
      const cv::Vec3b& p = bgr.at<cv::Vec3b>(v, u);
      uint8_t* o = out.at(u, v);
      o[0] = p[2];
      o[1] = p[1];
      o[2] = p[0];
    }
  return out;
}

/// RgbImage to OpenCV's B, G, R order.
inline cv::Mat BgrFromRgb(const RgbImage& image) {
  cv::Mat bgr(image.height_px, image.width_px, CV_8UC3);
  for (int v = 0; v < image.height_px; ++v)
    for (int u = 0; u < image.width_px; ++u) {
      const uint8_t* p = image.at(u, v);
      bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(p[2], p[1], p[0]);
    }
  return bgr;
}

}  // namespace forsense3d::detail
