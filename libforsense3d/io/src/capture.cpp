#include "forsense3d/io/capture.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/io/json_file.hpp"
#include "forsense3d/io/text.hpp"
#include "image_codec.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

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
  }
  return "?";
}

std::optional<Eigen::Vector3d> Capture::Gravity(size_t index, GravitySource* origin) const {
  if (index < frames.size() && frames[index].gravity_in_camera) {
    if (origin) *origin = GravitySource::kFrame;
    return frames[index].gravity_in_camera;
  }
  if (source && index < frames.size())
    if (const std::optional<Eigen::Vector3d> g = source->Gravity(index)) {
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

double RequireNumber(const json& obj,
                     const char* key,
                     const std::string& where,
                     const std::string& file) {
  if (!obj.contains(key)) throw CaptureError(file, where + "." + key + " is missing");
  const json& v = obj.at(key);
  if (!v.is_number()) throw CaptureError(file, where + "." + key + " must be a number");
  return v.get<double>();
}

int RequireInt(const json& obj,
               const char* key,
               const std::string& where,
               const std::string& file) {
  const double v = RequireNumber(obj, key, where, file);
  if (!std::isfinite(v) || v != std::floor(v) || v < 1 || v > 16384)
    throw CaptureError(file,
                       where + "." + key + " must be a whole number of pixels from 1 to 16384");
  return static_cast<int>(v);
}

Intrinsics ParseIntrinsics(const json& obj, const std::string& where, const std::string& file) {
  if (!obj.is_object()) throw CaptureError(file, "\"" + where + "\" must be an object");
  Intrinsics k;
  k.width_px = RequireInt(obj, "width", where, file);
  k.height_px = RequireInt(obj, "height", where, file);
  k.fx_px = RequireNumber(obj, "fx", where, file);
  k.fy_px = RequireNumber(obj, "fy", where, file);
  k.cx_px = RequireNumber(obj, "cx", where, file);
  k.cy_px = RequireNumber(obj, "cy", where, file);
  try {
    k.Check();
  } catch (const std::invalid_argument& e) {
    throw CaptureError(file, where + " " + e.what());
  }
  return k;
}

Eigen::Vector3d ParseGravity(
    double x, double y, double z, const std::string& file, const std::string& where) {
  const Eigen::Vector3d g(x, y, z);
  if (!g.allFinite()) throw CaptureError(file, where + " must be finite");
  if (g.norm() < 1e-9) throw CaptureError(file, where + " must not be the zero vector");
  return g.normalized();
}

std::string ToLower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::optional<double> ParseCell(const std::string& cell,
                                const std::string& file,
                                int line_no,
                                const std::string& column) {
  if (cell.empty() || cell == "nan" || cell == "NaN") return std::nullopt;
  const std::optional<double> v = ParseNumber(cell);
  if (!v)
    throw CaptureError(
        file,
        "line " + std::to_string(line_no) + ": " + column + " \"" + cell + "\" is not a number");
  return v;
}

/// The pose columns of frames.csv: world_from_camera as a translation and a unit quaternion.
constexpr const char* kPoseColumns[7] = {"world_from_camera_tx",
                                         "world_from_camera_ty",
                                         "world_from_camera_tz",
                                         "world_from_camera_qw",
                                         "world_from_camera_qx",
                                         "world_from_camera_qy",
                                         "world_from_camera_qz"};

/// A row's pose: all seven cells or none; the quaternion normalised (a norm far from 1 is an
/// error).
template <typename Cell>
std::optional<CameraPoseInWorld> ParsePose(const Cell& cell, const std::string& file, int line_no) {
  std::optional<double> v[7];
  int given = 0;
  for (int i = 0; i < 7; ++i) {
    v[i] = ParseCell(cell(kPoseColumns[i]), file, line_no, kPoseColumns[i]);
    given += v[i].has_value();
  }
  if (given == 0) return std::nullopt;
  const std::string where = "line " + std::to_string(line_no) + ": world_from_camera ";
  if (given < 7) throw CaptureError(file, where + "needs all seven values or none");
  const Eigen::Quaterniond q(*v[3], *v[4], *v[5], *v[6]);
  if (!(std::abs(q.norm() - 1.0) < 1e-3))
    throw CaptureError(file, where + "quaternion is not of unit length");
  CameraPoseInWorld pose;
  pose.rotation = q.normalized().toRotationMatrix();
  pose.position_m = Eigen::Vector3d(*v[0], *v[1], *v[2]);
  return pose;
}

void ReadFramesCsv(const std::string& file, std::vector<FrameInfo>& frames) {
  std::vector<int> lines;
  std::vector<std::vector<std::string>> records = ParseCsv(ReadFileWhole(file), &lines);
  if (records.empty()) return;  // empty file: nothing to add
  for (std::vector<std::string>& record : records)
    for (std::string& field : record) field = Trim(field);
  const std::vector<std::string>& header = records.front();
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[ToLower(header[i])] = i;
  if (!col.count("frame")) throw CaptureError(file, "header has no \"frame\" column");
  const bool has_g = col.count("gravity_x") && col.count("gravity_y") && col.count("gravity_z");
  bool has_pose = true;
  for (const char* c : kPoseColumns) has_pose &= col.count(c) > 0;
  std::map<std::string, FrameInfo*> by_name;
  for (FrameInfo& f : frames) by_name[f.name] = &f;
  for (size_t r = 1; r < records.size(); ++r) {
    const int line_no = lines[r];
    const std::vector<std::string>& cells = records[r];
    auto cell = [&](const std::string& name) -> std::string {
      const size_t i = col.at(name);
      return i < cells.size() ? cells[i] : std::string();
    };
    // The frame's name, given with or without its ".png".
    const std::string name = cell("frame");
    auto it = by_name.find(name);
    if (it == by_name.end() && name.size() > 4 && ToLower(name.substr(name.size() - 4)) == ".png")
      it = by_name.find(name.substr(0, name.size() - 4));
    if (it == by_name.end()) continue;  // a row for a frame that has no depth image
    FrameInfo& f = *it->second;
    if (col.count("timestamp_s"))
      f.timestamp_s = ParseCell(cell("timestamp_s"), file, line_no, "timestamp_s");
    if (has_g) {
      const auto gx = ParseCell(cell("gravity_x"), file, line_no, "gravity_x");
      const auto gy = ParseCell(cell("gravity_y"), file, line_no, "gravity_y");
      const auto gz = ParseCell(cell("gravity_z"), file, line_no, "gravity_z");
      if (gx && gy && gz) {
        f.gravity_in_camera =
            ParseGravity(*gx, *gy, *gz, file, "line " + std::to_string(line_no) + ": gravity");
      } else if (gx || gy || gz) {
        throw CaptureError(
            file,
            "line " + std::to_string(line_no) + ": gravity needs all three components or none");
      }
    }
    if (has_pose) f.world_from_camera = ParsePose(cell, file, line_no);
  }
}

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
  const cv::Mat m = detail::DecodeImage(bytes, cv::IMREAD_UNCHANGED);
  if (m.empty() || m.channels() != 1 || m.cols != static_cast<int>(h.width) ||
      m.rows != static_cast<int>(h.height))
    throw CaptureError(file, "unreadable PNG (corrupt image data)");
  return m;
}

Capture OpenCapture(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw CaptureError(dir, "no such capture folder");
  Capture cap;
  cap.root = dir;
  const std::string json_path = (fs::path(dir) / "capture.json").string();
  if (!fs::exists(json_path, ec))
    throw CaptureError(json_path, "missing: not a forsense3d capture folder");
  const json j = detail::ReadJsonFile(json_path);
  if (!j.is_object()) throw CaptureError(json_path, "must hold a JSON object");
  if (!j.contains("format") || !j["format"].is_string())
    throw CaptureError(json_path,
                       "\"format\" is missing (expected \"" + std::string(kCaptureFormat) + "\")");
  const std::string format = j["format"].get<std::string>();
  if (format != kCaptureFormat && format.rfind(std::string(kCaptureFormat) + ".", 0) != 0)
    throw CaptureError(
        json_path,
        "unsupported format \"" + format + "\" (this reader knows \"" + kCaptureFormat + "\")");
  if (j.contains("sensor") && j["sensor"].is_string()) cap.info.sensor = j["sensor"];
  if (!j.contains("depth")) throw CaptureError(json_path, "\"depth\" is missing");
  cap.info.depth = ParseIntrinsics(j["depth"], "depth", json_path);
  const double scale = RequireNumber(j["depth"], "depth_scale", "depth", json_path);
  if (!std::isfinite(scale) || scale <= 0.0)
    throw CaptureError(json_path, "depth.depth_scale must be finite and positive");
  cap.info.depth_scale_m = scale;
  if (j["depth"].contains("max_range_m") && !j["depth"]["max_range_m"].is_null()) {
    const double r = RequireNumber(j["depth"], "max_range_m", "depth", json_path);
    if (!std::isfinite(r) || r <= 0.0)
      throw CaptureError(json_path, "depth.max_range_m must be finite and positive");
    cap.info.max_range_m = r;
  }
  if (j.contains("rgb") && !j["rgb"].is_null())
    cap.info.rgb = ParseIntrinsics(j["rgb"], "rgb", json_path);
  if (j.contains("gravity") && !j["gravity"].is_null()) {
    const json& g = j["gravity"];
    if (!g.is_array() || g.size() != 3 || !g[0].is_number() || !g[1].is_number() ||
        !g[2].is_number())
      throw CaptureError(json_path, "\"gravity\" must be an array of three numbers");
    cap.info.gravity_in_camera = ParseGravity(
        g[0].get<double>(), g[1].get<double>(), g[2].get<double>(), json_path, "\"gravity\"");
  }

  const fs::path depth_dir = fs::path(dir) / "depth";
  if (!fs::is_directory(depth_dir, ec))
    throw CaptureError(depth_dir.string(), "missing: a capture needs a depth folder");
  std::vector<fs::path> pngs;
  for (const auto& entry : fs::directory_iterator(depth_dir, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    if (ToLower(entry.path().extension().string()) == ".png") pngs.push_back(entry.path());
  }
  if (pngs.empty()) throw CaptureError(depth_dir.string(), "holds no depth frames (*.png)");
  std::sort(pngs.begin(), pngs.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename() < b.filename();
  });
  const fs::path rgb_dir = fs::path(dir) / "rgb";
  const bool has_rgb_dir = fs::is_directory(rgb_dir, ec);
  for (const fs::path& p : pngs) {
    FrameInfo f;
    f.name = p.stem().string();
    f.depth_path = p.string();
    if (has_rgb_dir) {
      for (const char* ext : {".png", ".jpg", ".jpeg", ".PNG", ".JPG", ".JPEG"}) {
        const fs::path candidate = rgb_dir / (f.name + ext);
        if (fs::is_regular_file(candidate, ec)) {
          f.rgb_path = candidate.string();
          break;
        }
      }
    }
    cap.frames.push_back(std::move(f));
  }
  const fs::path csv = fs::path(dir) / "frames.csv";
  if (fs::exists(csv, ec)) ReadFramesCsv(csv.string(), cap.frames);
  const fs::path truth = fs::path(dir) / "truth.json";
  if (fs::is_regular_file(truth, ec)) cap.truth_path = truth.string();
  return cap;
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
/// data), counted in `drops`. `saturated_m` is the saturated code in metres: the code times
/// the depth scale, as the frame's reader converted it.
void DropNoData(DepthImage& img, double max_range_m, float saturated_m, DepthDrops* drops) {
  const float max_m = static_cast<float>(max_range_m > 0.0 ? max_range_m : kDefaultMaxRangeM);
  DepthDrops d;
  for (float& z : img.depth_m) {
    if (z == 0.0f) continue;
    if (!std::isfinite(z)) {
      ++d.not_finite;
      z = 0.0f;
    } else if (z == saturated_m) {
      ++d.saturated;
      z = 0.0f;
    } else if (z > max_m) {
      ++d.beyond_range;
      z = 0.0f;
    } else if (z < 0.0f) {
      z = 0.0f;
    }
  }
  if (drops) {
    drops->saturated += d.saturated;
    drops->beyond_range += d.beyond_range;
    drops->not_finite += d.not_finite;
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
  const cv::Mat raw = detail::DecodeImage(bytes, cv::IMREAD_UNCHANGED);
  if (raw.empty()) throw CaptureError(file, "unreadable PNG (corrupt image data)");
  if (raw.type() != CV_16UC1) throw CaptureError(file, "depth PNG must be 16-bit single-channel");
  const Intrinsics& k = capture.info.depth;
  if (raw.cols != k.width_px || raw.rows != k.height_px)
    throw CaptureError(file, "depth PNG size differs from capture.json");
  DepthImage img(k.width_px, k.height_px);
  const float scale = static_cast<float>(capture.info.depth_scale_m);
  for (int v = 0; v < raw.rows; ++v) {
    const uint16_t* row = raw.ptr<uint16_t>(v);
    float* out = img.depth_m.data() + static_cast<size_t>(v) * k.width_px;
    for (int u = 0; u < raw.cols; ++u) out[u] = static_cast<float>(row[u]) * scale;
  }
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
  const cv::Mat img = detail::DecodeImage(bytes, cv::IMREAD_COLOR);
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
