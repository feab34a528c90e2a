#include "forsense3d/io/scanner3d_writer.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "arkit_depth.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "image_codec.hpp"
#include "recording_readers.hpp"

namespace forsense3d {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kEarthRadiusM = 6371008.8;  // as the survey's geo-referencing
constexpr double kDeg = M_PI / 180.0;

std::string Digits(int n) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%05d", n);
  return buf;
}

void WritePng(const fs::path& path, const cv::Mat& m, const std::string& dir) {
  if (!detail::WriteImageFile(path.string(), m))
    throw std::runtime_error(dir + "/" + path.filename().string() + ": cannot be written");
}

}  // namespace

Scanner3dWriteResult WriteScanner3dFolder(const Capture& cap,
                                          const std::string& dir,
                                          bool overwrite,
                                          const Scanner3dWriteParams& params) {
  if (params.colour_every < 1)
    throw std::invalid_argument("Scanner3dWriteParams: colour_every must be at least 1");
  Scanner3dWriteResult out;
  StagingDirectory staging(dir, overwrite);
  const fs::path root(staging.path());
  // The colour camera, at whose size the intrinsics are given.
  const detail::ArkitColourCamera colour = detail::ArkitColourCameraFor(cap.info);
  const int rgb_w = colour.width_px, rgb_h = colour.height_px;
  const json intrinsics = {
      colour.k[0], 0.0, colour.k[2], 0.0, colour.k[1], colour.k[3], 0.0, 0.0, 1.0};
  out.arkit_from_world = detail::ArkitFromWorld(cap);
  const bool colour_fits = colour.fits;
  const cv::Mat black(rgb_h, rgb_w, CV_8UC3, cv::Scalar(0, 0, 0));
  json first_fix;
  int next_number = 0;
  out.frames = ForEachReadableFrame(cap, colour_fits, [&](const FrameForWriting& f) {
    const int n = next_number++;
    const std::string digits = Digits(n);
    const DepthImage& d = f.depth;
    cv::Mat mm, conf;
    detail::ArkitDepthPngs(d, &mm, &conf);
    WritePng(root / ("depth_" + digits + ".png"), mm, dir);
    WritePng(root / ("conf_" + digits + ".png"), conf, dir);
    if (n % params.colour_every == 0) {
      cv::Mat bgr = black;
      if (f.rgb) {
        cv::Mat rgb(
            f.rgb->height_px, f.rgb->width_px, CV_8UC3, const_cast<uint8_t*>(f.rgb->rgb.data()));
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      }
      if (!detail::WriteImageFile((root / ("frame_" + digits + ".jpg")).string(), bgr))
        throw std::runtime_error(dir + "/frame_" + digits + ".jpg: cannot be written");
    }
    const FrameInfo& info = cap.frames[f.index];
    json j = {{"frame_index", n},
              {"time", info.timestamp_s ? *info.timestamp_s : n / 30.0},
              {"intrinsics", intrinsics}};
    if (const auto& pose = info.world_from_camera) {
      const Eigen::Matrix3d r = out.arkit_from_world * pose->rotation * detail::ArkitFromCamera();
      const Eigen::Vector3d p = out.arkit_from_world * pose->position_m;
      json t = json::array();
      for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col)
          t.push_back(row == 3 ? (col == 3 ? 1.0 : 0.0) : col == 3 ? p[row] : r(row, col));
      j["cameraPoseARFrame"] = t;
      ++out.posed_frames;
      if (params.gps_origin_deg) {
        const double lat0 = (*params.gps_origin_deg)[0], lon0 = (*params.gps_origin_deg)[1];
        const Eigen::Vector3d& w = pose->position_m;  // x east, y north
        j["latitude"] = lat0 + w.y() / kEarthRadiusM / kDeg;
        j["longitude"] = lon0 + w.x() / (kEarthRadiusM * std::cos(lat0 * kDeg)) / kDeg;
        j["altitude"] = w.z();
        j["horizontalAccuracy"] = 0.0;
        if (first_fix.is_null()) first_fix = {j["latitude"], j["longitude"], w.z()};
        ++out.gps_frames;
      }
    }
    WriteFileAtomic((root / ("frame_" + digits + ".json")).string(), j.dump(2));
  });
  if (out.frames.written == 0)
    throw CaptureError(dir, "no frame of the capture could be read; nothing written");
  json info = {{"title", fs::path(dir).filename().string()},
               {"frames", out.frames.written},
               {"device", cap.info.sensor}};
  if (!first_fix.is_null()) {
    info["gpsLatitude"] = first_fix[0];
    info["gpsLongitude"] = first_fix[1];
    info["gpsAltitude"] = first_fix[2];
  }
  WriteFileAtomic((root / "info.json").string(), info.dump(2));
  staging.Commit();
  return out;
}

}  // namespace forsense3d
