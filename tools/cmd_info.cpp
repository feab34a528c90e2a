// forsense3d info CAPTURE: what a capture holds, and whether every frame can be read.
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/io/preview.hpp"
#include "forsense3d/io/truth.hpp"

namespace forsense3d::tools {
namespace {

struct InfoOptions {
  RecordingCliOptions recording;
  std::string capture;
  bool headers_only = false;
  std::string preview;        ///< write a colour-mapped depth PNG of one frame here
  std::string preview_frame;  ///< that frame's name; empty = the first
};

void PrintIntrinsics(const char* label, const Intrinsics& k) {
  std::printf("%-14s %dx%d  fx %.3f  fy %.3f  cx %.3f  cy %.3f\n",
              label,
              k.width_px,
              k.height_px,
              k.fx_px,
              k.fy_px,
              k.cx_px,
              k.cy_px);
}

/// A point cloud file (a tree scan): its format, size and extent.
int RunCloudInfo(const std::string& path) {
  PointCloudData c;
  try {
    c = ReadPointCloud(path);
  } catch (const CaptureError& e) {
    PrintError(e.what());
    return 1;
  }
  const Eigen::Vector3d size = c.max_m - c.min_m;
  std::printf("point cloud    %s\n", path.c_str());
  std::printf("format         %s\n", c.format.c_str());
  std::printf("points         %zu\n", c.points_m.size());
  std::printf("x              %.3f .. %.3f m (%.2f m)\n", c.min_m.x(), c.max_m.x(), size.x());
  std::printf("y              %.3f .. %.3f m (%.2f m)\n", c.min_m.y(), c.max_m.y(), size.y());
  std::printf("z              %.3f .. %.3f m (%.2f m)\n", c.min_m.z(), c.max_m.z(), size.z());
  return 0;
}

/// The capture's format, streams, sensor, intrinsics, depth scale and range, and rgb.
void PrintStreams(const Capture& cap) {
  std::printf("capture        %s\n", cap.root.c_str());
  std::printf("format         %s\n", FormatDescription(cap).c_str());
  for (const std::string& line : cap.streams) std::printf("stream         %s\n", line.c_str());
  std::printf("sensor         %s\n",
              cap.info.sensor.empty() ? "(not given)" : cap.info.sensor.c_str());
  const DeviceInfo& device = cap.info.device;
  if (!device.serial_number.empty())
    std::printf("serial number  %s\n", device.serial_number.c_str());
  if (!device.firmware_version.empty())
    std::printf("firmware       %s\n", device.firmware_version.c_str());
  PrintIntrinsics("depth", cap.info.depth);
  std::printf("depth scale    %g m per unit (code %u, %.3f m, is no data)\n",
              cap.info.depth_scale_m,
              static_cast<unsigned>(kSaturatedDepthCode),
              kSaturatedDepthCode * cap.info.depth_scale_m);
  if (cap.info.max_range_m > 0.0)
    std::printf("max range      %.3f m (the recording's): depth beyond it is no data\n",
                cap.info.max_range_m);
  else
    std::printf("max range      none stated: depth beyond %.0f m is no data\n", kDefaultMaxRangeM);
  if (cap.info.rgb)
    PrintIntrinsics("rgb", *cap.info.rgb);
  else
    std::printf("rgb            none\n");
}

/// The frames: how many, their names, times, colour images and gravity; the truth.
void PrintFrames(const Capture& cap, bool headers_only) {
  const size_t n = cap.frames.size();
  size_t with_rgb = 0, with_frame_gravity = 0, with_time = 0;
  double t0 = 1e300, t1 = -1e300;
  for (size_t i = 0; i < n; ++i) {
    const FrameInfo& f = cap.frames[i];
    with_rgb += !f.rgb_path.empty();
    GravitySource origin = GravitySource::kNone;
    if (!headers_only) cap.Gravity(i, &origin);  // a recording's may need reading
    with_frame_gravity += f.gravity_in_camera.has_value() || origin == GravitySource::kFrame;
    with_time += f.timestamp_s.has_value();
    if (f.timestamp_s) t0 = std::min(t0, *f.timestamp_s), t1 = std::max(t1, *f.timestamp_s);
  }
  std::printf("frames         %zu (%s .. %s), %zu with rgb images\n",
              n,
              cap.frames.front().name.c_str(),
              cap.frames.back().name.c_str(),
              with_rgb);
  if (with_time > 0)
    std::printf("time           %.3f .. %.3f s (%zu frames with timestamps)\n", t0, t1, with_time);
  if (with_frame_gravity > 0) {
    std::printf(
        "gravity        per frame from %s (%zu of %zu frames)%s\n",
        cap.source ? "the accelerometer" : "frames.csv",
        with_frame_gravity,
        n,
        with_frame_gravity < n && cap.info.gravity_in_camera ? ", others capture.json" : "");
  } else if (cap.info.gravity_in_camera) {
    const Eigen::Vector3d& g = *cap.info.gravity_in_camera;
    std::printf("gravity        capture.json [%.4f, %.4f, %.4f]\n", g.x(), g.y(), g.z());
  } else {
    std::printf("gravity        none given (the measuring pipeline estimates it)\n");
  }
  if (cap.truth_path.empty()) return;
  // A truth file with a problem costs its comparison, not the capture's description.
  try {
    const CaptureTruth truth = ReadTruth(cap.truth_path);
    std::printf("truth          %zu trees in truth.json\n", truth.trees.size());
  } catch (const CaptureError& e) {
    std::printf("truth          truth.json is not usable (compare skips this capture)\n");
    std::fprintf(stderr, "forsense3d: warning: %s\n", e.what());
  }
}

/// Decodes every frame (or checks its header only), each bad one said on stderr, and prints the
/// depth's range and the no-data codes dropped; the number of bad frames. The frames of a block
/// are decoded on all cores; what they found is said in the frames' order.
size_t CheckFrames(const Capture& cap, bool headers_only) {
  const size_t n = cap.frames.size();
  size_t bad = 0;
  double valid_fraction_sum = 0.0;
  DepthDrops drops;
  float zmin = 1e30f, zmax = 0.0f;
  struct Checked {
    std::string error;  ///< empty: read
    double valid_fraction = 0.0;
    float zmin = 1e30f, zmax = 0.0f;
    DepthDrops drops;
  };
  constexpr size_t kBlock = 100;
  std::vector<Checked> block;
  for (size_t first = 0; first < n; first += kBlock) {
    const size_t count = std::min(kBlock, n - first);
    block.assign(count, Checked{});
    tbb::parallel_for(size_t{0}, count, [&](size_t k) {
      Checked& c = block[k];
      try {
        if (headers_only) {
          CheckDepthFrameHeader(cap, first + k);
          return;
        }
        const DepthImage d = ReadDepthFrame(cap, first + k, &c.drops);
        c.valid_fraction =
            static_cast<double>(d.NumValid()) / static_cast<double>(d.depth_m.size());
        for (float z : d.depth_m)
          if (z > 0.0f) {
            c.zmin = std::min(c.zmin, z);
            c.zmax = std::max(c.zmax, z);
          }
      } catch (const CaptureError& e) {
        c.error = e.what();
      }
    });
    for (const Checked& c : block) {
      if (!c.error.empty()) {
        PrintError(c.error);
        ++bad;
        continue;
      }
      valid_fraction_sum += c.valid_fraction;
      zmin = std::min(zmin, c.zmin);
      zmax = std::max(zmax, c.zmax);
      drops.saturated += c.drops.saturated;
      drops.beyond_range += c.drops.beyond_range;
      drops.not_finite += c.drops.not_finite;
    }
    if (n > 100)
      PrintProgress("checking frame", static_cast<long>(first + count), static_cast<long>(n));
  }
  if (n > 100) std::fprintf(stderr, "\n");
  if (headers_only || bad >= n) return bad;
  std::printf("depth data     %.1f%% of pixels valid on average, %.3f .. %.3f m\n",
              100.0 * valid_fraction_sum / static_cast<double>(n - bad),
              zmin,
              zmax);
  if (drops.total() > 0)
    std::printf(
        "no-data codes  %ld pixels dropped: %ld saturated (code %u), %ld beyond the "
        "maximum range, %ld not finite\n",
        drops.total(),
        drops.saturated,
        static_cast<unsigned>(kSaturatedDepthCode),
        drops.beyond_range,
        drops.not_finite);
  return bad;
}

/// --preview: a colour-mapped depth picture of the frame named (the first by default).
bool WritePreview(const Capture& cap, const InfoOptions& opt) {
  const size_t n = cap.frames.size();
  size_t index = 0;
  if (!opt.preview_frame.empty()) {
    index = n;
    for (size_t i = 0; i < n; ++i)
      if (cap.frames[i].name == opt.preview_frame) index = i;
    if (index == n) {
      PrintError(opt.capture + ": no frame named " + opt.preview_frame);
      return false;
    }
  }
  try {
    WriteDepthPreviewPng(ReadDepthFrame(cap, index), opt.preview);
    std::printf(
        "preview        %s (frame %s)\n", opt.preview.c_str(), cap.frames[index].name.c_str());
  } catch (const std::exception& e) {
    PrintError(e.what());
    return false;
  }
  return true;
}

int RunInfo(const InfoOptions& opt) {
  if (IsPointCloudPath(opt.capture) && !std::filesystem::is_directory(opt.capture))
    return RunCloudInfo(opt.capture);
  Capture cap;
  if (!OpenRecordingOrSay(opt.capture, opt.recording, &cap)) return 1;
  PrintStreams(cap);
  PrintFrames(cap, opt.headers_only);
  const size_t bad = CheckFrames(cap, opt.headers_only);
  if (!opt.preview.empty() && !WritePreview(cap, opt)) return 1;
  if (bad > 0) {
    std::printf("problems       %zu of %zu frames cannot be used (listed on stderr)\n",
                bad,
                cap.frames.size());
    return 1;
  }
  std::printf("status         ok\n");
  return 0;
}

}  // namespace

void AddInfoCommand(CLI::App& app) {
  auto opt = std::make_shared<InfoOptions>();
  CLI::App* cmd = app.add_subcommand(
      "info", "Describe a capture or recording (its streams) and check that it can be read");
  cmd->add_option("capture",
                  opt->capture,
                  "Capture folder, ROS 1 bag, or a point cloud file (.las, .pcd, .ply, "
                  ".xyz/.txt)")
      ->required();
  cmd->add_flag("--headers-only",
                opt->headers_only,
                "Check only each depth PNG's header, not its image data (fast)");
  cmd->add_option("--preview",
                  opt->preview,
                  "Write a colour-mapped depth PNG of one frame (near = blue, far = red)");
  cmd->add_option("--preview-frame", opt->preview_frame, "Frame for --preview (default: first)");
  AddRecordingOptions(cmd, &opt->recording);
  OnRun(cmd, [opt]() { return RunInfo(*opt); });
}

}  // namespace forsense3d::tools
