// The forsense3d capture folder (docs/capture-format.md): capture.json and frames.csv parsed and
// checked, the frames listed (their PNGs are decoded by ReadDepthFrame, capture.cpp).
#include "forsense3d/io/capture_folder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "forsense3d/io/json_file.hpp"
#include "forsense3d/io/text.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace forsense3d {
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

}  // namespace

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

}  // namespace forsense3d
