// forsense3d: measure standing tree stems from depth-camera captures.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "forsense3d/core/allocator.hpp"
#include "forsense3d/core/version.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/text.hpp"

namespace forsense3d::tools {

void PrintError(const std::string& message) {
  std::cerr << "forsense3d: error: " << message << std::endl;
}

void PrintWarning(const std::string& message) {
  std::cerr << "forsense3d: warning: " << message << std::endl;
}

bool ReadTextFile(const std::string& path, const std::string& what, std::string* text) {
  try {
    *text = ReadFileWhole(path);
    return true;
  } catch (const CaptureError& e) {
    PrintError(what + ": " + e.problem());
    return false;
  }
}

void PrintProgress(const char* what, long done, long total) {
  static const bool terminal = isatty(fileno(stderr)) != 0;
  if (terminal)
    std::fprintf(stderr, "\r%s %ld/%ld%s", what, done, total, done == total ? "\n" : "");
  else
    std::fprintf(stderr, "%s %ld/%ld\n", what, done, total);
}

void AddRecordingOptions(CLI::App* cmd, RecordingCliOptions* opt) {
  cmd->add_option(
      "--format",
      opt->format,
      "Input format: capture, bag (ROS 1), rosbag2, mcap, stray (Stray Scanner folder) or tum "
      "(TUM RGB-D folder); default: detected from the input");
  cmd->add_option("--frames",
                  opt->frames,
                  "Frames A:B of the recording (from frame A up to, not including, B; either "
                  "may be left out)");
  cmd->add_option("--every", opt->every, "Every Nth of those frames")->check(CLI::PositiveNumber);
  cmd->add_option("--max-decompressed-gib",
                  opt->max_decompressed_gib,
                  "ROS 1 bags and MCAP: the most GiB one file may decompress, opening and reading "
                  "(default: 64 times its size plus 1 GiB)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-messages",
                  opt->max_messages,
                  "ROS 1 bags and MCAP: the most messages one file lists (default: 50 million); "
                  "those past it are reported as the file's damage")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--colour-within",
                  opt->colour_within_ms,
                  "ROS recordings: a depth frame takes the colour image nearest in time within "
                  "this many milliseconds (default 20); farther ones show another moment")
      ->check(CLI::Range(0.0, 3600000.0));
  cmd->add_option("--intrinsics",
                  opt->intrinsics,
                  "The depth stream's fx,fy,cx,cy in pixels at the depth image's size, for a "
                  "recording that lacks or misstates them (a TUM folder without calibration.txt)");
}

bool OpenRecordingOrSay(const std::string& path, const RecordingCliOptions& opt, Capture* cap) {
  RecordingOptions options;
  try {
    if (!opt.format.empty()) options.format = ParseRecordingFormat(opt.format);
    if (!opt.frames.empty()) ParseFrameRange(opt.frames, &options);
    options.every = opt.every;
    options.keep_low_confidence = opt.keep_low_confidence;
    options.max_decompressed_bytes =
        static_cast<uint64_t>(opt.max_decompressed_gib * static_cast<double>(1ull << 30));
    options.max_messages = opt.max_messages;
    options.colour_within_s = 1e-3 * opt.colour_within_ms;
    if (!opt.intrinsics.empty()) ParseIntrinsics(opt.intrinsics, &options);
    *cap = OpenRecording(path, options);
  } catch (const CaptureError& e) {
    PrintError(e.what());
    return false;
  } catch (const std::invalid_argument& e) {
    PrintError(e.what());
    return false;
  }
  for (const std::string& w : cap->warnings)
    std::cerr << "forsense3d: warning: " << path << ": " << w << std::endl;
  return true;
}

void OnRun(CLI::App* cmd, std::function<int()> run) {
  cmd->callback([run = std::move(run)]() {
    const int rc = run();
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

namespace {

/// The command line's commands set up and the one named run: its exit status.
int RunCommandLine(int argc, char** argv) {
  CLI::App app{
      "forsense3d: stem diameters, straightness and lean from depth-camera captures.\n"
      "Methods: Xiang, Fei and Zhang, \"Single Shot High-Accuracy Diameter at Breast Height "
      "Measurement with Smartphone Embedded Sensors\", Sensors 2025, 25, 5060 (point cloud, "
      "--method 3d), and \"Measuring tree stem diameters and straightness with depth-image "
      "computer vision\" (the ForSense system, --method 2d)."};
  app.set_version_flag("--version", VersionLine(), "Print the version and commit");
  app.require_subcommand(1);
  AddInfoCommand(app);
  AddSynthCommand(app);
  AddMeasureCommand(app);
  AddCompareCommand(app);
  AddRenderCommand(app);
  AddLutCommand(app);
  AddConvertCommand(app);
  AddDbCommand(app);
  AddReportCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace forsense3d::tools

int main(int argc, char** argv) {
  // Frame buffers are allocated and freed frame after frame: keep them in the heap rather than
  // returning them to the kernel, whose fresh pages cost a page fault each on first touch.
  forsense3d::KeepFrameBuffersAllocated();
  // Whatever escapes the commands (the commands' own setup included) is said, not an abort.
  try {
    return forsense3d::tools::RunCommandLine(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "forsense3d: error: %s\n", e.what());
  } catch (...) {
    std::fputs("forsense3d: error: an exception of unknown type\n", stderr);
  }
  return 1;
}
