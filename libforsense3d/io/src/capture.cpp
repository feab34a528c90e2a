// A capture's frames read to metres (a capture folder's PNGs, or a recording's through its
// FrameSource), the no-data codes dropped; the PNG header checked before decoding.
#include "forsense3d/io/capture.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/io/text.hpp"
#include "image_codec.hpp"

namespace forsense3d {

CaptureError::CaptureError(std::string file, std::string problem)
    : std::runtime_error(file + ": " + problem),
      file_(std::move(file)),
      problem_(std::move(problem)) {}

constexpr EnumName<GravitySource> kGravitySourceNames[] = {
    {GravitySource::kFrame, "frames.csv"},
    {GravitySource::kCapture, "capture.json"},
    {GravitySource::kNone, "none"},
};

const char* ToString(GravitySource source) { return NameOf(kGravitySourceNames, source); }

std::string FormatDescription(const Capture& capture) {
  switch (capture.format) {
    case RecordingFormat::kCapture:
      return "capture";
    case RecordingFormat::kRos1Bag:
      return "ROS 1 bag";
    case RecordingFormat::kStrayScanner:
      return "Stray Scanner folder";
    case RecordingFormat::kTum:
      return "TUM RGB-D folder";
    case RecordingFormat::kRosbag2:
      return capture.storage == Rosbag2Storage::kMcap ? "rosbag2 (MCAP)" : "rosbag2 (sqlite3)";
    case RecordingFormat::kMcap:
      return "MCAP";
    case RecordingFormat::kScanner3d:
      return "3D Scanner App folder";
  }
  return "?";
}

std::optional<Eigen::Vector3d> Capture::Gravity(size_t index, GravitySource* origin) const {
  if (index < frames.size() && frames[index].gravity_in_camera) {
    if (origin) *origin = GravitySource::kFrame;
    return frames[index].gravity_in_camera;
  }
  if (source && index < frames.size())
    if (std::optional<Eigen::Vector3d> g = source->Gravity(index)) {
      if (origin) *origin = GravitySource::kFrame;
      return g;
    }
  if (info.gravity_in_camera) {
    if (origin) *origin = GravitySource::kCapture;
    return info.gravity_in_camera;
  }
  if (origin) *origin = GravitySource::kNone;
  return std::nullopt;
}

namespace {
struct PngHeader {
  uint32_t width = 0;
  uint32_t height = 0;
  int bit_depth = 0;
  int colour_type = 0;
};

uint32_t BigEndian32(const unsigned char* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

PngHeader ParsePngHeader(const std::string& bytes, const std::string& file) {
  static const unsigned char kSig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() < 33 || std::memcmp(bytes.data(), kSig, 8) != 0)
    throw CaptureError(file, "unreadable PNG (not a PNG file or truncated header)");
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  if (std::memcmp(p + 12, "IHDR", 4) != 0) throw CaptureError(file, "unreadable PNG (no IHDR)");
  PngHeader h;
  h.width = BigEndian32(p + 16);
  h.height = BigEndian32(p + 20);
  h.bit_depth = p[24];
  h.colour_type = p[25];
  return h;
}

const char* ColourTypeName(int t) {
  switch (t) {
    case 0:
      return "greyscale";
    case 2:
      return "RGB";
    case 3:
      return "palette";
    case 4:
      return "greyscale+alpha";
    case 6:
      return "RGBA";
  }
  return "unknown colour type";
}

void ValidateHeader(const PngHeader& h, const Intrinsics& k, const std::string& file) {
  if (h.colour_type != 0)
    throw CaptureError(file,
                       std::string("depth PNG must be single-channel greyscale, found ") +
                           ColourTypeName(h.colour_type));
  if (h.bit_depth != 16)
    throw CaptureError(file,
                       "depth PNG must be 16-bit, found " + std::to_string(h.bit_depth) + "-bit");
  if (static_cast<int>(h.width) != k.width_px || static_cast<int>(h.height) != k.height_px)
    throw CaptureError(file,
                       "depth PNG is " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                           " but capture.json says " + std::to_string(k.width_px) + "x" +
                           std::to_string(k.height_px));
}

}  // namespace

RgbImage detail::ReadColourFile(const std::string& file, int width_px, int height_px) {
  const std::string bytes = ReadFileWhole(file);
  uint32_t w = 0, h = 0;
  if (!EncodedImageSize(bytes, &w, &h))
    throw CaptureError(file, "not a PNG or JPEG image (or its header is cut short)");
  auto wrong_size = [&](int64_t iw, int64_t ih) {
    return CaptureError(file,
                        "colour image is " + std::to_string(iw) + "x" + std::to_string(ih) +
                            ", the recording's are " + std::to_string(width_px) + "x" +
                            std::to_string(height_px));
  };
  if (static_cast<int64_t>(w) != width_px || static_cast<int64_t>(h) != height_px)
    throw wrong_size(w, h);
  const cv::Mat img = DecodeImage(bytes, detail::DecodeAs::kBgr);
  if (img.empty()) throw CaptureError(file, "unreadable colour image");
  if (img.cols != width_px || img.rows != height_px) throw wrong_size(img.cols, img.rows);
  return RgbFromBgr(img);
}

cv::Mat detail::ReadGreyPng(const std::string& file, int bit_depth) {
  const std::string bytes = ReadFileWhole(file);
  const PngHeader h = ParsePngHeader(bytes, file);
  if (h.colour_type != 0)
    throw CaptureError(file,
                       std::string("must be a single-channel greyscale PNG, found ") +
                           ColourTypeName(h.colour_type));
  if (h.bit_depth != bit_depth)
    throw CaptureError(file,
                       "must be a " + std::to_string(bit_depth) + "-bit PNG, found " +
                           std::to_string(h.bit_depth) + "-bit");
  if (h.width == 0 || h.height == 0 || h.width > 16384 || h.height > 16384)
    throw CaptureError(
        file, "a PNG of " + std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels");
  cv::Mat m = detail::DecodeImage(bytes, detail::DecodeAs::kUnchanged);
  if (m.empty() || m.channels() != 1 || m.cols != static_cast<int>(h.width) ||
      m.rows != static_cast<int>(h.height))
    throw CaptureError(file, "unreadable PNG (corrupt image data)");
  return m;
}

void CheckDepthFrameHeader(const Capture& capture, size_t index) {
  if (capture.source) {  // a recording's frames are checked by decoding them
    ReadDepthFrame(capture, index);
    return;
  }
  const std::string& file = capture.frames.at(index).depth_path;
  std::ifstream in(file, std::ios::binary);
  if (!in) throw CaptureError(file, "cannot be read");
  std::string head(64, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  ValidateHeader(ParsePngHeader(head, file), capture.info.depth, file);
}

std::optional<Eigen::Vector3d> FrameSource::Gravity(size_t) const { return std::nullopt; }

RgbImage FrameSource::ReadRgb(size_t) const {
  throw CaptureError("", "the recording has no colour stream");
}

namespace {

/// The saturated code, non-finite values and depth beyond the maximum range set to 0 (no
/// data), counted in `drops`; a negative depth is set to 0 uncounted. `saturated_m` is the
/// saturated code in metres: the code times the depth scale, as the frame's reader converted
/// it. Each pixel's tests are combined without a branch, so that the loop vectorises: a depth
/// of 0 is none of the counted kinds unless the saturated code is 0 m, and stays 0.
void DropNoData(DepthImage& img, double max_range_m, float saturated_m, DepthDrops* drops) {
  const float max_m = static_cast<float>(max_range_m > 0.0 ? max_range_m : kDefaultMaxRangeM);
  uint32_t not_finite = 0, saturated = 0, beyond_range = 0;
  float* const z = img.depth_m.data();
  const size_t n = img.depth_m.size();
  for (size_t i = 0; i < n; ++i) {
    const float d = z[i];
    const uint32_t some = d != 0.0f;  // NaN too
    const uint32_t finite = std::abs(d) <= std::numeric_limits<float>::max();
    const uint32_t is_saturated = finite & some & (d == saturated_m);
    const uint32_t is_beyond = finite & some & (is_saturated ^ 1u) & (d > max_m);
    not_finite += finite ^ 1u;
    saturated += is_saturated;
    beyond_range += is_beyond;
    // A finite depth is kept unless it is saturated, beyond the range or negative.
    const uint32_t keep = finite & (is_saturated ^ 1u) & (is_beyond ^ 1u) & (d >= 0.0f);
    z[i] = keep ? d : 0.0f;
  }
  if (drops) {
    drops->saturated += saturated;
    drops->beyond_range += beyond_range;
    drops->not_finite += not_finite;
  }
}

}  // namespace

DepthImage ReadDepthFrame(const Capture& capture, size_t index, DepthDrops* drops) {
  if (capture.source) {
    DepthImage d = capture.source->ReadDepth(index);
    const Intrinsics& k = capture.info.depth;
    if (d.width_px != k.width_px || d.height_px != k.height_px)
      throw CaptureError(capture.frames.at(index).depth_path,
                         "depth image of " + std::to_string(d.width_px) + " x " +
                             std::to_string(d.height_px) + " pixels, the camera info says " +
                             std::to_string(k.width_px) + " x " + std::to_string(k.height_px));
    DropNoData(
        d,
        capture.info.max_range_m,
        static_cast<float>(kSaturatedDepthCode) * static_cast<float>(capture.info.depth_scale_m),
        drops);
    return d;
  }
  const std::string& file = capture.frames.at(index).depth_path;
  const std::string bytes = ReadFileWhole(file);
  ValidateHeader(ParsePngHeader(bytes, file), capture.info.depth, file);
  // The header says a 16-bit grey image of the capture's size: its rows decoded straight to
  // metres, without a 16-bit copy of the frame.
  const Intrinsics& k = capture.info.depth;
  DepthImage img(k.width_px, k.height_px);
  const float scale = static_cast<float>(capture.info.depth_scale_m);
  if (!detail::DecodeGrey16Png(bytes, k.width_px, k.height_px, scale, img.depth_m.data()))
    throw CaptureError(file, "unreadable PNG (corrupt image data)");
  // The same product as each pixel's: the saturated code compares exactly.
  DropNoData(img, capture.info.max_range_m, static_cast<float>(kSaturatedDepthCode) * scale, drops);
  return img;
}

RgbImage ReadRgbFrame(const Capture& capture, size_t index) {
  const FrameInfo& f = capture.frames.at(index);
  if (capture.source) {
    if (f.rgb_path.empty()) throw CaptureError(capture.root, "no colour image for frame " + f.name);
    return capture.source->ReadRgb(index);
  }
  if (f.rgb_path.empty())
    throw CaptureError(capture.root + "/rgb", "no colour image for frame " + f.name);
  const std::string bytes = ReadFileWhole(f.rgb_path);
  uint32_t w = 0, h = 0;
  if (!detail::EncodedImageSize(bytes, &w, &h))
    throw CaptureError(f.rgb_path, "not a PNG or JPEG image (or its header is cut short)");
  if (w == 0 || h == 0 || w > 16384 || h > 16384)
    throw CaptureError(f.rgb_path,
                       "a colour image of " + std::to_string(w) + "x" + std::to_string(h) +
                           " pixels (at most 16384 a side)");
  const cv::Mat img = detail::DecodeImage(bytes, detail::DecodeAs::kBgr);
  if (img.empty()) throw CaptureError(f.rgb_path, "unreadable colour image");
  if (capture.info.rgb &&
      (img.cols != capture.info.rgb->width_px || img.rows != capture.info.rgb->height_px))
    throw CaptureError(f.rgb_path,
                       "colour image is " + std::to_string(img.cols) + "x" +
                           std::to_string(img.rows) + " but capture.json says " +
                           std::to_string(capture.info.rgb->width_px) + "x" +
                           std::to_string(capture.info.rgb->height_px));
  return detail::RgbFromBgr(img);
}

}  // namespace forsense3d
