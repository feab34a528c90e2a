// forsense3d convert INPUT --out OUTPUT: a recording (or capture) to a capture folder, or a
// capture (or recording) to a RealSense-SDK-layout ROS 1 bag.
#include <CLI/CLI.hpp>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"

namespace forsense3d::tools {
namespace {

struct ConvertOptions {
  RecordingCliOptions recording;
  std::string input, out, to, compression = "lz4";
  bool overwrite = false, quiet = false;
};

constexpr double kStandardGravity = 9.80665;

/// The bag's topics: device 0's depth sensor 0 and accelerometer on sensor 2, as the
/// RealSense SDK records a D400.
constexpr const char* kDepthTopic = "/device_0/sensor_0/Depth_0/image/data";
constexpr const char* kInfoTopic = "/device_0/sensor_0/Depth_0/info/camera_info";
constexpr const char* kUnitsTopic = "/device_0/sensor_0/option/Depth Units/value";
constexpr const char* kAccelTopic = "/device_0/sensor_2/Accel_0/imu/data";
/// The camera poses where the capture has them (geometry_msgs/PoseStamped, the depth camera's
/// optical frame in the poses' world frame; docs/recordings.md).
constexpr const char* kPoseTopic = "/camera/pose";

uint64_t FrameTimeNs(const Capture& cap, size_t i) {
  // Frames without a time are spaced at 30 fps from 1 s.
  const double t =
      cap.frames[i].timestamp_s ? *cap.frames[i].timestamp_s : 1.0 + static_cast<double>(i) / 30.0;
  // A bag's times start at 1 ns (ros::TIME_MIN).
  return t > 1e-9 ? static_cast<uint64_t>(std::llround(t * 1e9)) : 1;
}

int ToBag(const Capture& cap, const ConvertOptions& opt) {
  if (std::filesystem::exists(opt.out) && !opt.overwrite) {
    PrintError(opt.out + " exists (use --overwrite to replace it)");
    return 1;
  }
  Ros1BagWriterParams p;
  p.compression = opt.compression;
  try {
    p.Check();
  } catch (const std::invalid_argument&) {
    PrintError("--compression must be none, bz2 or lz4");
    return 2;
  }
  int written = 0, failed = 0;
  bool poses = false;
  try {
    Ros1BagWriter w(opt.out, p);
    const Intrinsics& k = cap.info.depth;
    RosCameraInfo info;
    info.width = static_cast<uint32_t>(k.width_px);
    info.height = static_cast<uint32_t>(k.height_px);
    info.distortion_model = "plumb_bob";
    info.d = {0, 0, 0, 0, 0};
    info.k = {k.fx_px, 0, k.cx_px, 0, k.fy_px, k.cy_px, 0, 0, 1};
    const uint64_t t0 = cap.frames.empty() ? 0 : FrameTimeNs(cap, 0);
    w.WriteFloat32(kUnitsTopic, t0, static_cast<float>(cap.info.depth_scale_m));
    w.WriteCameraInfo(kInfoTopic, t0, info);
    const double scale = cap.info.depth_scale_m;
    // The poses first: small messages that share the first chunks, so that a reader gets them
    // all without decompressing the images.
    for (size_t i = 0; i < cap.frames.size(); ++i)
      if (const auto& pose = cap.frames[i].world_from_camera) {
        poses = true;
        RosPose msg;
        msg.header.stamp_ns = FrameTimeNs(cap, i);
        msg.header.frame_id = "world";
        msg.position_m = pose->position_m;
        const Eigen::Quaterniond q(pose->rotation);
        msg.orientation_xyzw = Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
        w.WritePose(kPoseTopic, msg.header.stamp_ns, msg);
      }
    for (size_t i = 0; i < cap.frames.size(); ++i) {
      DepthImage d;
      try {
        d = ReadDepthFrame(cap, i);
      } catch (const CaptureError& e) {
        PrintError(std::string(e.what()) + " (frame skipped)");
        ++failed;
        continue;
      }
      const uint64_t t = FrameTimeNs(cap, i);
      // The accelerometer reads the reaction to gravity, in the depth sensor's axes.
      if (const auto g = cap.Gravity(i)) {
        RosImu imu;
        imu.header.stamp_ns = t;
        imu.header.frame_id = "Accel_0";
        imu.linear_acceleration = -kStandardGravity * g->normalized();
        w.WriteImu(kAccelTopic, t, imu);
      }
      RosImage im;
      im.header.stamp_ns = t;
      im.header.frame_id = "Depth_0";
      im.width = static_cast<uint32_t>(d.width_px);
      im.height = static_cast<uint32_t>(d.height_px);
      im.encoding = "mono16";
      im.step = 2 * im.width;
      im.data.resize(static_cast<size_t>(im.step) * im.height);
      for (size_t j = 0; j < d.depth_m.size(); ++j) {
        const double q = d.depth_m[j] > 0.0f ? std::round(d.depth_m[j] / scale) : 0.0;
        const uint16_t v = q >= 1.0 && q <= 65535.0 ? static_cast<uint16_t>(q) : 0;
        im.data[2 * j] = static_cast<uint8_t>(v & 0xff);
        im.data[2 * j + 1] = static_cast<uint8_t>(v >> 8);
      }
      w.WriteImage(kDepthTopic, t, im);
      ++written;
      if (!opt.quiet && cap.frames.size() > 1)
        PrintProgress(
            "writing frame", static_cast<long>(i + 1), static_cast<long>(cap.frames.size()));
    }
    w.Close();
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  if (!cap.truth_path.empty()) {
    std::error_code ec;
    std::filesystem::copy_file(cap.truth_path,
                               opt.out + ".truth.json",
                               std::filesystem::copy_options::overwrite_existing,
                               ec);
    if (ec) PrintError(opt.out + ".truth.json: cannot be written: " + ec.message());
  }
  std::printf("wrote %s: %d depth frames (RealSense SDK layout, %s)%s\n",
              opt.out.c_str(),
              written,
              opt.compression.c_str(),
              cap.truth_path.empty() ? "" : ", and its truth beside it (.truth.json)");
  if (poses) std::printf("  with the camera poses on %s (geometry_msgs/PoseStamped)\n", kPoseTopic);
  if (cap.info.rgb)
    std::fprintf(stderr,
                 "forsense3d: warning: the colour images are not written (the SDK layout's colour "
                 "is not registered to the depth view)\n");
  return failed > 0 && written == 0 ? 1 : 0;
}

int ToCapture(const Capture& cap, const ConvertOptions& opt) {
  int written = 0, failed = 0;
  try {
    CaptureWriter w(opt.out, cap.info, opt.overwrite);
    for (size_t i = 0; i < cap.frames.size(); ++i) {
      const FrameInfo& f = cap.frames[i];
      DepthImage d;
      try {
        d = ReadDepthFrame(cap, i);
      } catch (const CaptureError& e) {
        PrintError(std::string(e.what()) + " (frame skipped)");
        ++failed;
        continue;
      }
      FrameToWrite fw;
      fw.name = f.name;
      fw.depth = &d;
      fw.timestamp_s = f.timestamp_s;
      // The frame's own gravity (a recording's may be read only now), not the capture's.
      GravitySource origin = GravitySource::kNone;
      const std::optional<Eigen::Vector3d> g = cap.Gravity(i, &origin);
      if (origin == GravitySource::kFrame) fw.gravity_in_camera = g;
      fw.world_from_camera = f.world_from_camera;
      w.AddFrame(fw);
      if (!f.rgb_path.empty() && cap.info.rgb) {
        try {
          w.AddRgbFrame(f.name, ReadRgbFrame(cap, i));
        } catch (const CaptureError& e) {
          PrintError(std::string(e.what()) + " (colour image left out)");
        }
      }
      ++written;
      if (!opt.quiet && cap.frames.size() > 1)
        PrintProgress(
            "writing frame", static_cast<long>(i + 1), static_cast<long>(cap.frames.size()));
    }
    if (!cap.truth_path.empty()) {
      std::ifstream in(cap.truth_path);
      std::string text((std::istreambuf_iterator<char>(in)), {});
      w.AddTextFile("truth.json", text);
    }
    if (written == 0) {
      PrintError(opt.input + ": no frame could be read; nothing written");
      return 1;
    }
    w.Commit();
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  std::printf("wrote %s: %d frames (capture folder)%s\n",
              opt.out.c_str(),
              written,
              failed > 0 ? ", some skipped (listed above)" : "");
  return 0;
}

int RunConvert(const ConvertOptions& opt) {
  std::string to = opt.to;
  if (to.empty()) {
    const std::string ext = std::filesystem::path(opt.out).extension().string();
    to = ext == ".bag" ? "bag" : "capture";
  }
  if (to != "bag" && to != "capture") {
    PrintError("--to must be capture or bag");
    return 2;
  }
  Capture cap;
  if (!OpenRecordingOrSay(opt.input, opt.recording, &cap)) return 1;
  return to == "bag" ? ToBag(cap, opt) : ToCapture(cap, opt);
}

}  // namespace

void AddConvertCommand(CLI::App& app) {
  auto opt = std::make_shared<ConvertOptions>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert a recording to a capture folder (poses, gravity and the depth scale kept), or a "
      "capture to a RealSense-SDK-layout ROS 1 bag");
  cmd->add_option("input", opt->input, "Capture folder or recording (a ROS 1 bag)")->required();
  cmd->add_option("--out", opt->out, "Output: a capture folder, or a .bag file")->required();
  cmd->add_option(
      "--to", opt->to, "capture or bag (default: bag when --out ends in .bag, else capture)");
  cmd->add_option("--compression", opt->compression, "Bag chunks: lz4 (default), bz2 or none");
  cmd->add_flag("--overwrite", opt->overwrite, "Replace the output if it exists");
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  AddRecordingOptions(cmd, &opt->recording);
  OnRun(cmd, [opt]() { return RunConvert(*opt); });
}

}  // namespace forsense3d::tools
