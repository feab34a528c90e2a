// 3D Scanner App "All Data" exports (private to io/, behind OpenRecording): per frame
// frame_NNNNN.json (intrinsics, ARKit pose, time, GPS), depth_NNNNN.png (16-bit millimetres),
// conf_NNNNN.png (ARKit's confidence) and, for some frames, frame_NNNNN.jpg (the colour image).
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arkit_depth.hpp"
#include "forsense3d/io/json_file.hpp"
#include "forsense3d/io/text.hpp"
#include "image_codec.hpp"
#include "recording_readers.hpp"
#include "time_series.hpp"

namespace forsense3d::detail {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// The export's files of one frame number ("00012": the digits of its file names).
struct Scanner3dFiles {
  std::string digits;
  std::string json, depth, confidence, colour;  ///< "" where the folder has none
};

/// The frames with a depth map, by frame number: frame_N.json with depth_N.png beside it.
std::vector<Scanner3dFiles> Scanner3dFrames(const fs::path& root) {
  std::map<long, Scanner3dFiles> by_number;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 12 || name.rfind("frame_", 0) != 0 || e.path().extension() != ".json")
      continue;
    const std::string digits = name.substr(6, name.size() - 11);
    if (digits.empty() || digits.size() > 9 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const fs::path depth = root / ("depth_" + digits + ".png");
    if (!fs::is_regular_file(depth, ec)) continue;
    Scanner3dFiles f;
    f.digits = digits;
    f.json = e.path().string();
    f.depth = depth.string();
    const fs::path conf = root / ("conf_" + digits + ".png");
    const fs::path jpg = root / ("frame_" + digits + ".jpg");
    if (fs::is_regular_file(conf, ec)) f.confidence = conf.string();
    if (fs::is_regular_file(jpg, ec)) f.colour = jpg.string();
    by_number[std::stol(digits)] = f;
  }
  std::vector<Scanner3dFiles> out;
  for (auto& [number, f] : by_number) out.push_back(std::move(f));
  return out;
}

/// `n` finite numbers from a JSON array (nested arrays flattened, row by row); nullopt when
/// the field is missing or holds anything else.
std::optional<std::vector<double>> Numbers(const json& j, const char* key, size_t n) {
  if (!j.contains(key)) return std::nullopt;
  std::vector<double> v;
  auto add = [&](const json& x, auto& self) -> bool {
    if (x.is_array()) {
      for (const json& e : x)
        if (!self(e, self)) return false;
      return true;
    }
    if (!x.is_number()) return false;
    v.push_back(x.get<double>());
    return std::isfinite(v.back());
  };
  if (!add(j[key], add) || v.size() != n) return std::nullopt;
  return v;
}

std::optional<double> NumberField(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_number()) return std::nullopt;
  const double v = j[key].get<double>();
  return std::isfinite(v) ? std::optional<double>(v) : std::nullopt;
}

/// What one frame_N.json says.
struct Scanner3dFrameJson {
  std::optional<std::array<double, 4>> colour_k;  ///< fx fy cx cy at the colour size
  std::optional<CameraPoseInWorld> pose;          ///< in this project's camera axes
  std::optional<double> time_s;
  std::optional<GpsFix> gps;  ///< latitude and longitude, at time_s
};

Scanner3dFrameJson ParseFrameJson(const json& j) {
  Scanner3dFrameJson out;
  if (const auto k = Numbers(j, "intrinsics", 9); k && (*k)[0] > 0.0 && (*k)[4] > 0.0)
    out.colour_k = std::array<double, 4>{(*k)[0], (*k)[4], (*k)[2], (*k)[5]};
  if (const auto t = Numbers(j, "cameraPoseARFrame", 16)) {
    // Row-major camera-to-world in ARKit's axes (camera x right, y up, z back; world y up).
    Eigen::Matrix3d r;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) r(row, col) = (*t)[static_cast<size_t>(4 * row + col)];
    // A rotation, within the precision the app writes: else no pose.
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-3 && r.determinant() > 0.0) {
      CameraPoseInWorld p;
      p.rotation = r * ArkitFromCamera();
      p.position_m = Eigen::Vector3d((*t)[3], (*t)[7], (*t)[11]);
      out.pose = p;
    }
  }
  out.time_s = NumberField(j, "time");
  const std::optional<double> lat = NumberField(j, "latitude");
  const std::optional<double> lon = NumberField(j, "longitude");
  if (lat && lon && out.time_s && std::abs(*lat) <= 90.0 && std::abs(*lon) <= 180.0 &&
      !(*lat == 0.0 && *lon == 0.0)) {
    GpsFix f;
    f.timestamp_s = *out.time_s;
    f.latitude_deg = *lat;
    f.longitude_deg = *lon;
    out.gps = f;
  }
  return out;
}

/// The colour camera's size from the first colour image's header; 0 x 0 without one.
void ColourSize(const std::vector<Scanner3dFiles>& files, int* w, int* h) {
  for (const Scanner3dFiles& f : files) {
    if (f.colour.empty()) continue;
    uint32_t cw = 0, ch = 0;
    const std::optional<std::string> bytes = ReadFileIfPresent(f.colour);
    if (bytes && EncodedImageSize(*bytes, &cw, &ch) && cw > 0 && ch > 0 && cw <= 16384 &&
        ch <= 16384) {
      *w = static_cast<int>(cw);
      *h = static_cast<int>(ch);
    }
    return;
  }
}

/// The `info` line on where the export was made: the frames' GPS fixes, else info.json's
/// location (one point: it places no tree), else none.
std::string Scanner3dLocationLine(const fs::path& root, size_t fixes) {
  if (fixes > 0)
    return "GPS: latitude and longitude in " + std::to_string(fixes) +
           " frames (the walk-by's trees are placed on the Earth with them)";
  try {
    const std::string path = (root / "info.json").string();
    const json info = ReadJsonFile(path);
    const std::optional<double> lat = NumberField(info, "gpsLatitude");
    const std::optional<double> lon = NumberField(info, "gpsLongitude");
    if (lat && lon) {
      char line[200];
      std::snprintf(line,
                    sizeof(line),
                    "GPS: none per frame; info.json gives the scan's place, %.6f, %.6f (one "
                    "point: it cannot orient the walk)",
                    *lat,
                    *lon);
      return line;
    }
  } catch (const CaptureError&) {
    return "GPS: none per frame (info.json cannot be read)";
  }
  return "GPS: none";
}

}  // namespace

Capture OpenScanner3dRecording(const std::string& dir, const RecordingOptions& options) {
  Capture cap;
  cap.root = dir;
  cap.format = RecordingFormat::kScanner3d;
  const fs::path root(dir);
  const std::vector<Scanner3dFiles> files = Scanner3dFrames(root);
  if (files.empty())
    throw CaptureError(dir,
                       "no frame_NNNNN.json with its depth_NNNNN.png (a 3D Scanner App "
                       "export of \"All Data\" has both)");
  auto source = std::make_shared<ArkitDepthSource>();
  source->min_confidence = options.keep_low_confidence ? 0 : 1;
  source->depth_files = {files.front().depth};
  source->confidence_files = {""};
  const DepthImage first = source->ReadDepth(0);
  int rgb_w = 0, rgb_h = 0;
  ColourSize(files, &rgb_w, &rgb_h);
  source->depth_files.clear();
  source->confidence_files.clear();
  // The picked frames' JSON: a file that cannot be read leaves its frame without pose or time.
  std::optional<std::array<double, 4>> colour_k;
  int with_pose = 0, k_differs = 0, unreadable_json = 0;
  for (size_t i : PickedFrames(files.size(), options)) {
    const Scanner3dFiles& fl = files[i];
    Scanner3dFrameJson fj;
    try {
      fj = ParseFrameJson(ReadJsonFile(fl.json));
    } catch (const CaptureError& e) {
      if (unreadable_json++ == 0)
        cap.warnings.push_back(std::string(e.what()) + " (its frame has no pose)");
    }
    if (fj.colour_k && !colour_k) colour_k = fj.colour_k;
    if (fj.colour_k && std::abs((*fj.colour_k)[0] / (*colour_k)[0] - 1.0) > 0.005) ++k_differs;
    FrameInfo f;
    f.name = FrameName(std::stoul(fl.digits));
    f.depth_path = fl.depth;
    f.rgb_path = fl.colour;
    f.timestamp_s = fj.time_s;
    if (fj.pose) {
      f.world_from_camera = fj.pose;
      f.gravity_in_camera = ArkitGravityInCamera(fj.pose->rotation);
      ++with_pose;
    }
    if (fj.gps) cap.gps_track.push_back(*fj.gps);
    source->depth_files.push_back(fl.depth);
    source->confidence_files.push_back(fl.confidence);
    source->colour_files.push_back(fl.colour);
    cap.frames.push_back(f);
  }
  if (unreadable_json > 1)
    cap.warnings.push_back(std::to_string(unreadable_json) +
                           " frame_NNNNN.json files could not be read");
  if (!colour_k) throw CaptureError(dir, "no frame_NNNNN.json gives the camera's intrinsics");
  double s = 1.0;
  cap.info.depth = ArkitDepthIntrinsics(*colour_k, first.width_px, first.height_px, rgb_w, dir, &s);
  cap.info.depth_scale_m = 0.001;
  if (rgb_w > 0) {
    cap.info.rgb =
        Intrinsics{rgb_w, rgb_h, (*colour_k)[0], (*colour_k)[1], (*colour_k)[2], (*colour_k)[3]};
    source->colour_width_px = rgb_w;
    source->colour_height_px = rgb_h;
  } else {
    cap.warnings.push_back(
        "no frame_NNNNN.jpg: the colour camera's size, to which the "
        "intrinsics refer, is taken as twice its principal point");
  }
  if (k_differs > 0)
    cap.warnings.push_back(std::to_string(k_differs) +
                           " frames' intrinsics differ from the "
                           "first's by more than 0.5%; the first's are used");
  std::stable_sort(cap.gps_track.begin(),
                   cap.gps_track.end(),
                   [](const GpsFix& a, const GpsFix& b) { return a.timestamp_s < b.timestamp_s; });
  cap.source = source;
  int with_colour = 0;
  for (const FrameInfo& f : cap.frames) with_colour += !f.rgb_path.empty();
  cap.streams.push_back("depth: depth_NNNNN.png (" + std::to_string(files.size()) + " frames, " +
                        std::to_string(first.width_px) + "x" + std::to_string(first.height_px) +
                        ", millimetres)");
  cap.streams.push_back(std::string("confidence: conf_NNNNN.png, ") +
                        (options.keep_low_confidence ? "kept as it is (--keep-low-confidence)"
                                                     : "low-confidence pixels (0) dropped"));
  cap.streams.push_back("intrinsics: frame_NNNNN.json (the first), scaled by " + CsvNumber(s, 6) +
                        " to the depth map");
  cap.streams.push_back(
      "colour: frame_NNNNN.jpg (" + std::to_string(with_colour) + " of " +
      std::to_string(cap.frames.size()) + " frames" +
      (rgb_w > 0 ? ", " + std::to_string(rgb_w) + "x" + std::to_string(rgb_h) : std::string()) +
      ")");
  cap.streams.push_back("poses: cameraPoseARFrame (" + std::to_string(with_pose) + " of " +
                        std::to_string(cap.frames.size()) +
                        " frames; gravity from ARKit's world up)");
  cap.streams.push_back(Scanner3dLocationLine(root, cap.gps_track.size()));
  return cap;
}

}  // namespace forsense3d::detail
