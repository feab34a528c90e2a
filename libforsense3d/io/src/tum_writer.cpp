#include "forsense3d/io/tum_writer.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

#include "forsense3d/io/atomic_write.hpp"
#include "image_codec.hpp"
#include "recording_readers.hpp"

namespace forsense3d {

namespace fs = std::filesystem;

namespace {

constexpr double kTumUnitsPerMetre = 5000.0;
constexpr double kStandardGravity = 9.81;  // m/s^2

/// A frame's time in TUM's file names and lists: seconds with six decimals.
std::string TumTime(double t_s) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6f", t_s);
  return buf;
}

/// Whether the reader would take these intrinsics from the folder's name alone.
bool ReaderFindsIntrinsics(const std::string& dir, const Intrinsics& k) {
  fs::path absolute = fs::absolute(dir).lexically_normal();
  if (absolute.filename().empty()) absolute = absolute.parent_path();
  bool named = false;
  std::string camera;
  const std::optional<std::array<double, 4>> p = detail::TumPublishedIntrinsics(
      absolute.filename().string(), k.width_px, k.height_px, &named, &camera);
  return p && (*p)[0] == k.fx_px && (*p)[1] == k.fy_px && (*p)[2] == k.cx_px && (*p)[3] == k.cy_px;
}

}  // namespace

TumWriteResult WriteTumFolder(const Capture& cap, const std::string& dir, bool overwrite) {
  TumWriteResult out;
  StagingDirectory staging(dir, overwrite);
  const fs::path root(staging.path());
  fs::create_directories(root / "depth");
  const Intrinsics& k = cap.info.depth;
  const bool with_colour = cap.info.rgb && cap.info.rgb->width_px == k.width_px &&
                           cap.info.rgb->height_px == k.height_px;
  if (with_colour) fs::create_directories(root / "rgb");
  const std::string header = "# file: '" + fs::path(dir).filename().string() + "' (forsense3d)\n";
  std::string depth_txt = "# depth maps\n" + header + "# timestamp filename\n";
  std::string rgb_txt = "# color images\n" + header + "# timestamp filename\n";
  std::string groundtruth =
      "# ground truth trajectory\n" + header + "# timestamp tx ty tz qx qy qz qw\n";
  std::string accelerometer = "# accelerometer data\n" + header + "# timestamp ax ay az\n";
  int next_number = 0;
  std::set<std::string> times;  // two frames of one time get their numbers after it
  char line[256];
  out.frames = ForEachReadableFrame(cap, with_colour, [&](const FrameForWriting& f) {
    const size_t i = f.index;
    const int n = next_number++;
    const FrameInfo& info = cap.frames[i];
    std::string t = TumTime(info.timestamp_s ? *info.timestamp_s : n / 30.0);
    if (!times.insert(t).second) times.insert(t += "_" + std::to_string(n));
    const DepthImage& d = f.depth;
    cv::Mat units(d.height_px, d.width_px, CV_16UC1);
    for (int v = 0; v < d.height_px; ++v)
      for (int u = 0; u < d.width_px; ++u) {
        const double q = std::round(d.at(u, v) * kTumUnitsPerMetre);
        units.at<uint16_t>(v, u) =
            std::isfinite(q) && q >= 1.0 && q <= 65535.0 ? static_cast<uint16_t>(q) : 0;
      }
    const std::string depth_name = "depth/" + t + ".png";
    if (!detail::WriteImageFile((root / depth_name).string(), units))
      throw std::runtime_error(dir + "/" + depth_name + ": cannot be written");
    depth_txt += t + " " + depth_name + "\n";
    if (f.rgb) {
      cv::Mat rgb(
          f.rgb->height_px, f.rgb->width_px, CV_8UC3, const_cast<uint8_t*>(f.rgb->rgb.data()));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      const std::string rgb_name = "rgb/" + t + ".png";
      if (!detail::WriteImageFile((root / rgb_name).string(), bgr))
        throw std::runtime_error(dir + "/" + rgb_name + ": cannot be written");
      rgb_txt += t + " " + rgb_name + "\n";
      ++out.colour_frames;
    }
    if (const auto& pose = info.world_from_camera) {
      const Eigen::Quaterniond q(pose->rotation);
      std::snprintf(line,
                    sizeof(line),
                    " %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                    pose->position_m.x(),
                    pose->position_m.y(),
                    pose->position_m.z(),
                    q.x(),
                    q.y(),
                    q.z(),
                    q.w());
      groundtruth += t + line;
      ++out.posed_frames;
    }
    if (const std::optional<Eigen::Vector3d> g = cap.Gravity(i)) {
      const Eigen::Vector3d a =
          kStandardGravity * detail::TumDownFromAccelerometer(g->normalized());
      std::snprintf(
          line, sizeof(line), " %.17g %.17g %.17g\n", a.x() + 0.0, a.y() + 0.0, a.z() + 0.0);
      accelerometer += t + line;
      ++out.gravity_frames;
    }
  });
  if (out.frames.written == 0)
    throw CaptureError(dir, "no frame of the capture could be read; nothing written");
  WriteFileAtomic((root / "depth.txt").string(), depth_txt);
  if (out.colour_frames > 0) WriteFileAtomic((root / "rgb.txt").string(), rgb_txt);
  if (out.posed_frames > 0) WriteFileAtomic((root / "groundtruth.txt").string(), groundtruth);
  if (out.gravity_frames > 0) WriteFileAtomic((root / "accelerometer.txt").string(), accelerometer);
  out.calibration = !ReaderFindsIntrinsics(dir, k);
  if (out.calibration) {
    std::snprintf(
        line, sizeof(line), "%.17g %.17g %.17g %.17g\n", k.fx_px, k.fy_px, k.cx_px, k.cy_px);
    WriteFileAtomic((root / "calibration.txt").string(), line);
  }
  staging.Commit();
  return out;
}

}  // namespace forsense3d
