#include "forsense3d/io/stray_writer.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "arkit_depth.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/convert.hpp"
#include "image_codec.hpp"
#include "recording_readers.hpp"
#include "video.hpp"

namespace forsense3d {

namespace fs = std::filesystem;

namespace {

std::string Name(int k) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", k);
  return buf;
}

}  // namespace

StrayWriteResult WriteStrayScannerFolder(const Capture& cap,
                                         const std::string& dir,
                                         bool overwrite) {
  StrayWriteResult out;
  StagingDirectory staging(dir, overwrite);
  const fs::path root(staging.path());
  fs::create_directories(root / "depth");
  fs::create_directories(root / "confidence");
  // The colour camera's size: the intrinsics are given at it.
  const detail::ArkitColourCamera colour = detail::ArkitColourCameraFor(cap.info);
  const int rgb_w = colour.width_px, rgb_h = colour.height_px;
  char line[256];
  std::snprintf(line,
                sizeof(line),
                "%.17g,0,%.17g\n0,%.17g,%.17g\n0,0,1\n",
                colour.k[0],
                colour.k[2],
                colour.k[1],
                colour.k[3]);
  WriteFileAtomic((root / "camera_matrix.csv").string(), line);

  // ARKit's world: the capture's up (against the posed frames' gravity) turned to +y.
  out.arkit_from_world = detail::ArkitFromWorld(cap);

  std::string odometry = "timestamp, frame, x, y, z, qx, qy, qz, qw\n";
  const std::string video = (root / "rgb.mp4").string();
  detail::Mp4Writer writer(video, rgb_w, rgb_h, 30.0, dir + "/rgb.mp4");
  const cv::Mat black(rgb_h, rgb_w, CV_8UC3, cv::Scalar(0, 0, 0));
  int next_number = 0;  // the folder's frame numbers: the frames written, in order
  const bool colour_fits = colour.fits;
  out.frames = ForEachReadableFrame(cap, colour_fits, [&](const FrameForWriting& f) {
    const size_t i = f.index;
    const DepthImage& d = f.depth;
    const int n = next_number++;
    cv::Mat mm, conf;
    detail::ArkitDepthPngs(d, &mm, &conf);
    const std::string name = Name(n);
    if (!detail::WriteImageFile((root / "depth" / (name + ".png")).string(), mm) ||
        !detail::WriteImageFile((root / "confidence" / (name + ".png")).string(), conf))
      throw std::runtime_error(dir + "/depth/" + name + ".png: cannot be written");
    cv::Mat frame = black;
    if (f.rgb) {
      cv::Mat rgb_mat(
          f.rgb->height_px, f.rgb->width_px, CV_8UC3, const_cast<uint8_t*>(f.rgb->rgb.data()));
      cv::cvtColor(rgb_mat, frame, cv::COLOR_RGB2BGR);
    }
    writer.Write(frame);
    const auto& pose = cap.frames[i].world_from_camera;
    if (!pose) return;
    const Eigen::Matrix3d r = out.arkit_from_world * pose->rotation * detail::ArkitFromCamera();
    const Eigen::Vector3d p = out.arkit_from_world * pose->position_m;
    const Eigen::Quaterniond q(r);
    const double t = cap.frames[i].timestamp_s ? *cap.frames[i].timestamp_s : n / 30.0;
    std::snprintf(line,
                  sizeof(line),
                  "%.9f, %d, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g, %.17g\n",
                  t,
                  n,
                  p.x(),
                  p.y(),
                  p.z(),
                  q.x(),
                  q.y(),
                  q.z(),
                  q.w());
    odometry += line;
    ++out.posed_frames;
  });
  writer.Close();
  if (out.frames.written == 0)
    throw CaptureError(dir, "no frame of the capture could be read; nothing written");
  WriteFileAtomic((root / "odometry.csv").string(), odometry);
  staging.Commit();
  return out;
}

}  // namespace forsense3d
