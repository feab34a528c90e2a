// forsense3d convert INPUT --out OUTPUT: a recording (or capture) to a capture folder, or a
// capture (or recording) to a RealSense-SDK-layout ROS 1 bag.
#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/convert.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"
#include "forsense3d/io/scanner3d_writer.hpp"
#include "forsense3d/io/stray_writer.hpp"
#include "forsense3d/io/tum_writer.hpp"

namespace forsense3d::tools {
namespace {

struct ConvertOptions {
  RecordingCliOptions recording;
  std::string input, out, to, compression = "lz4", gps_origin;
  bool overwrite = false, quiet = false;
};

/// The frames a conversion left out, and the colour images it could not read, one line each.
void SayLeftOut(const FramesWritten& r) {
  for (const std::string& e : r.skipped) PrintError(e + " (frame skipped)");
  for (const std::string& e : r.colour_left_out) PrintError(e + " (colour image left out)");
}

/// The capture's truth.json, where it has one, copied to `path` (a failure is said, not fatal).
void CopyTruth(const Capture& cap, const std::string& path) {
  if (cap.truth_path.empty()) return;
  std::error_code ec;
  std::filesystem::copy_file(
      cap.truth_path, path, std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) PrintError(path + ": cannot be written: " + ec.message());
}

int ToBag(const Capture& cap, const ConvertOptions& opt) {
  if (std::filesystem::exists(opt.out) && !opt.overwrite) {
    PrintError(opt.out + " exists (use --overwrite to replace it)");
    return 1;
  }
  Ros1BagWriterParams p;
  try {
    p.compression = ParseBagCompression(opt.compression);
  } catch (const std::invalid_argument& e) {
    PrintError(std::string("--compression: ") + e.what());
    return 2;
  }
  int written = 0, failed = 0, colour = 0;
  bool poses = false;
  try {
    Ros1BagWriter w(opt.out, p);
    const BagFromCapture r = WriteCaptureAsBag(cap, w, [&](int done, int total) {
      if (!opt.quiet && total > 1) PrintProgress("writing frame", done, total);
    });
    SayLeftOut(r.frames);
    written = r.frames.written;
    failed = static_cast<int>(r.frames.skipped.size());
    poses = r.poses;
    colour = r.colour_frames;
    w.Close();
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  CopyTruth(cap, opt.out + ".truth.json");
  std::printf("wrote %s: %d depth frames (RealSense SDK layout, %s)%s\n",
              opt.out.c_str(),
              written,
              ToString(p.compression),
              cap.truth_path.empty() ? "" : ", and its truth beside it (.truth.json)");
  if (poses) std::printf("  with the camera poses on /camera/pose (geometry_msgs/PoseStamped)\n");
  if (colour > 0)
    std::printf("  with %d colour images on /device_0/sensor_1/Color_0/image/data\n", colour);
  return failed > 0 && written == 0 ? 1 : 0;
}

int ToCapture(const Capture& cap, const ConvertOptions& opt) {
  FramesWritten r;
  try {
    r = WriteCaptureFolder(cap, opt.out, opt.overwrite, [&](int done, int total) {
      if (!opt.quiet && total > 1) PrintProgress("writing frame", done, total);
    });
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  SayLeftOut(r);
  if (r.written == 0) {
    PrintError(opt.input + ": no frame could be read; nothing written");
    return 1;
  }
  std::printf("wrote %s: %d frames (capture folder)%s\n",
              opt.out.c_str(),
              r.written,
              r.skipped.empty() ? "" : ", some skipped (listed above)");
  return 0;
}

int ToStray(const Capture& cap, const ConvertOptions& opt) {
  try {
    const StrayWriteResult r = WriteStrayScannerFolder(cap, opt.out, opt.overwrite);
    SayLeftOut(r.frames);
    CopyTruth(cap, opt.out + "/truth.json");
    std::printf(
        "wrote %s: %d depth frames, %d with a pose (Stray Scanner folder; poses in "
        "ARKit's y-up world)\n",
        opt.out.c_str(),
        r.frames.written,
        r.posed_frames);
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  return 0;
}

int ToTum(const Capture& cap, const ConvertOptions& opt) {
  try {
    const TumWriteResult r = WriteTumFolder(cap, opt.out, opt.overwrite);
    SayLeftOut(r.frames);
    CopyTruth(cap, opt.out + "/truth.json");
    std::printf(
        "wrote %s: %d depth frames (TUM RGB-D folder), %d with a pose, %d with gravity, %d with "
        "colour%s\n",
        opt.out.c_str(),
        r.frames.written,
        r.posed_frames,
        r.gravity_frames,
        r.colour_frames,
        r.calibration ? "; intrinsics in calibration.txt" : "; intrinsics by the folder's name");
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  return 0;
}

int ToScanner3d(const Capture& cap, const ConvertOptions& opt) {
  Scanner3dWriteParams params;
  if (!opt.gps_origin.empty()) {
    std::array<double, 2> ll{};
    char extra = 0;
    if (std::sscanf(opt.gps_origin.c_str(), "%lf,%lf%c", &ll[0], &ll[1], &extra) != 2 ||
        !(std::abs(ll[0]) <= 90.0 && std::abs(ll[1]) <= 180.0)) {
      PrintError("--gps-origin \"" + opt.gps_origin +
                 "\": expected LAT,LON in degrees (latitude within 90, longitude within 180)");
      return 2;
    }
    params.gps_origin_deg = ll;
  }
  try {
    const Scanner3dWriteResult r = WriteScanner3dFolder(cap, opt.out, opt.overwrite, params);
    SayLeftOut(r.frames);
    CopyTruth(cap, opt.out + "/truth.json");
    std::printf(
        "wrote %s: %d depth frames, %d with a pose, %d with GPS (3D Scanner App export; poses in "
        "ARKit's y-up world)\n",
        opt.out.c_str(),
        r.frames.written,
        r.posed_frames,
        r.gps_frames);
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  return 0;
}

int RunConvert(const ConvertOptions& opt) {
  ConvertLayout to = ConvertLayout::kCapture;
  if (opt.to.empty()) {
    if (std::filesystem::path(opt.out).extension() == ".bag") to = ConvertLayout::kBag;
  } else {
    try {
      to = ParseConvertLayout(opt.to);
    } catch (const std::invalid_argument& e) {
      PrintError(std::string("--to: ") + e.what());
      return 2;
    }
  }
  Capture cap;
  if (!OpenRecordingOrSay(opt.input, opt.recording, &cap)) return 1;
  switch (to) {
    case ConvertLayout::kStray:
      return ToStray(cap, opt);
    case ConvertLayout::kTum:
      return ToTum(cap, opt);
    case ConvertLayout::kScanner3d:
      return ToScanner3d(cap, opt);
    case ConvertLayout::kBag:
      return ToBag(cap, opt);
    case ConvertLayout::kCapture:
      break;
  }
  return ToCapture(cap, opt);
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
      "--to",
      opt->to,
      "capture, bag, stray (a Stray Scanner folder), tum (a TUM RGB-D folder) or scanner3d (a "
      "3D Scanner App export); default: "
      "bag when --out ends in "
      ".bag, else capture");
  cmd->add_option("--compression", opt->compression, "Bag chunks: lz4 (default), bz2 or none");
  cmd->add_option("--gps-origin",
                  opt->gps_origin,
                  "--to scanner3d: give each posed frame a GPS fix, the input's world taken as x "
                  "east and y north of LAT,LON (degrees): a synthetic walk's GPS");
  cmd->add_flag("--overwrite", opt->overwrite, "Replace the output if it exists");
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  AddRecordingOptions(cmd, &opt->recording);
  OnRun(cmd, [opt]() { return RunConvert(*opt); });
}

}  // namespace forsense3d::tools
