// forsense3d convert INPUT --out OUTPUT: a recording (or capture) to a capture folder, or a
// capture (or recording) to a RealSense-SDK-layout ROS 1 bag.
#include <CLI/CLI.hpp>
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
#include "forsense3d/io/stray_writer.hpp"

namespace forsense3d::tools {
namespace {

struct ConvertOptions {
  RecordingCliOptions recording;
  std::string input, out, to, compression = "lz4";
  bool overwrite = false, quiet = false;
};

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
    const BagFromCapture r = WriteCaptureAsBag(cap, w, [&](int done, int total) {
      if (!opt.quiet && total > 1) PrintProgress("writing frame", done, total);
    });
    for (const std::string& e : r.skipped) PrintError(e + " (frame skipped)");
    written = r.written;
    failed = static_cast<int>(r.skipped.size());
    poses = r.poses;
    w.Close();
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  CopyTruth(cap, opt.out + ".truth.json");
  std::printf("wrote %s: %d depth frames (RealSense SDK layout, %s)%s\n",
              opt.out.c_str(),
              written,
              opt.compression.c_str(),
              cap.truth_path.empty() ? "" : ", and its truth beside it (.truth.json)");
  if (poses) std::printf("  with the camera poses on /camera/pose (geometry_msgs/PoseStamped)\n");
  if (cap.info.rgb)
    PrintWarning(
        "the colour images are not written (the SDK layout's colour is not registered to the "
        "depth view)");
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

int ToStray(const Capture& cap, const ConvertOptions& opt) {
  try {
    const StrayWriteResult r = WriteStrayScannerFolder(cap, opt.out, opt.overwrite);
    CopyTruth(cap, opt.out + "/truth.json");
    std::printf(
        "wrote %s: %d depth frames, %d with a pose (Stray Scanner folder; poses in "
        "ARKit's y-up world)\n",
        opt.out.c_str(),
        r.frames,
        r.posed_frames);
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  return 0;
}

int RunConvert(const ConvertOptions& opt) {
  std::string to = opt.to;
  if (to.empty()) {
    const std::string ext = std::filesystem::path(opt.out).extension().string();
    to = ext == ".bag" ? "bag" : "capture";
  }
  if (to != "bag" && to != "capture" && to != "stray") {
    PrintError("--to must be capture, bag or stray");
    return 2;
  }
  Capture cap;
  if (!OpenRecordingOrSay(opt.input, opt.recording, &cap)) return 1;
  if (to == "stray") return ToStray(cap, opt);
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
  cmd->add_option("--to",
                  opt->to,
                  "capture, bag or stray (a Stray Scanner folder); default: bag when --out ends in "
                  ".bag, else capture");
  cmd->add_option("--compression", opt->compression, "Bag chunks: lz4 (default), bz2 or none");
  cmd->add_flag("--overwrite", opt->overwrite, "Replace the output if it exists");
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  AddRecordingOptions(cmd, &opt->recording);
  OnRun(cmd, [opt]() { return RunConvert(*opt); });
}

}  // namespace forsense3d::tools
