// forsense3d render CAPTURE [--frame NAME | --all] --out DIR: the pictures behind each number.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "drawing.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/bucking.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/measure/method_2d.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d::tools {
namespace {

struct RenderCliOptions {
  RecordingCliOptions recording;
  std::string capture;
  std::string out;
  std::string frame;
  bool all = false;
  bool upsample = false;
  std::string products;
  MethodCliOptions methods{"all"};
};

int RunRender(const RenderCliOptions& opt) {
  Capture cap;
  if (!OpenRecordingOrSay(opt.capture, opt.recording, &cap)) return 1;
  MeasureOptions options;
  if (!ApplyMethodOptions("render", opt.methods, &options)) return 2;
  try {
    if (!opt.products.empty()) options.bucking = ReadBuckingParams(opt.products);
  } catch (const std::exception& e) {
    PrintError(std::string("render: ") + e.what());
    return 2;
  }
  options.bucking.volume = options.frame.volume;
  options.frame.upsample_to_rgb = opt.upsample;
  if (opt.upsample && !cap.info.rgb) {
    PrintError(opt.capture + "/capture.json: --upsample needs rgb intrinsics, and there are none");
    return 1;
  }
  std::vector<size_t> frames;
  for (size_t i = 0; i < cap.frames.size(); ++i)
    if (opt.all || (opt.frame.empty() ? i == 0 : cap.frames[i].name == opt.frame))
      frames.push_back(i);
  if (frames.empty()) {
    PrintError(opt.capture + ": no frame named \"" + opt.frame + "\"");
    return 1;
  }
  const viz::DisplayStatus display = LoadDrawing().ensure_display();
  if (!display.ok) {
    PrintError("render: " + display.message);
    return 1;
  }
  int failed = 0;
  for (size_t n = 0; n < frames.size(); ++n) {
    const size_t i = frames[n];
    const FrameInfo& f = cap.frames[i];
    DepthImage depth;
    try {
      depth = ReadDepthFrame(cap, i);
    } catch (const CaptureError& e) {
      PrintError(std::string(e.what()) + " (frame skipped)");
      ++failed;
      continue;
    }
    const auto gravity = cap.Gravity(i);
    viz::FrameView view;
    view.name = f.name;
    RgbImage colour;
    if (cap.info.rgb && !f.rgb_path.empty()) {
      try {
        colour = ReadRgbFrame(cap, i);
        view.colour = &colour;
        view.colour_intrinsics = *cap.info.rgb;
      } catch (const CaptureError& e) {
        PrintWarning(std::string(e.what()) + " (colour.png left out)");
      }
    }
    FrameMeasurement m3;
    Method2dResult m2;
    LiftedFrame lifted;
    BuckingPlan plan;
    if (options.methods != MethodSelection::k2d) {
      lifted = LiftFrameFor(depth, cap.info.depth, options.frame, cap.info.rgb);
      m3 = MeasureFrame(lifted, gravity, options.frame, cap.info.rgb);
      view.measurement_3d = &m3;
      view.lifted = &lifted;
      plan = OptimiseBucking(m3.taper, options.bucking);
      view.plan_3d = &plan;
    }
    if (options.methods != MethodSelection::k3d) {
      m2 = MeasureFrame2d(depth, cap.info.depth, gravity, options.method_2d);
      view.measurement_2d = &m2;
      view.depth_2d = &depth;
      view.intrinsics_2d = cap.info.depth;
    }
    const std::string dir =
        frames.size() == 1 ? opt.out : (std::filesystem::path(opt.out) / f.name).string();
    viz::FramePicturesResult r;
    try {
      r = LoadDrawing().write_frame_pictures(view, dir);
    } catch (const std::exception& e) {
      PrintError("frame " + f.name + ": " + e.what() + " (frame skipped)");
      ++failed;
      continue;
    }
    std::printf("frame %s (%s): %zu pictures in %s, %.0f ms\n",
                f.name.c_str(),
                view.measurement_3d ? ToString(m3.status) : ToString(m2.status),
                r.files.size(),
                dir.c_str(),
                r.time_ms);
    for (const std::string& s : r.skipped) std::printf("  not drawn: %s\n", s.c_str());
    if (frames.size() > 1)
      PrintProgress("rendered frame", static_cast<long>(n + 1), static_cast<long>(frames.size()));
  }
  return failed == static_cast<int>(frames.size()) ? 1 : 0;
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto opt = std::make_shared<RenderCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Pictures of a frame's measurement: 3D scene, arcs, 2D overlay, masks (PNG)");
  cmd->add_option("capture", opt->capture, "Capture folder or recording (a ROS 1 bag)")->required();
  cmd->add_option("--out", opt->out, "Folder for the pictures (one subfolder per frame with --all)")
      ->required();
  cmd->add_option("--frame", opt->frame, "Frame name (default: the first frame)");
  cmd->add_flag("--all", opt->all, "Every frame");
  cmd->add_option("--method", opt->methods.method, "all (default), 3d or 2d: which pictures");
  AddMethodOptions(cmd, &opt->methods);
  cmd->add_flag("--upsample", opt->upsample, "Upsample depth to the rgb resolution first");
  cmd->add_option("--products",
                  opt->products,
                  "Log products for the bucking plan drawn in profile.png (JSON, as for measure)");
  AddRecordingOptions(cmd, &opt->recording);
  OnRun(cmd, [opt]() { return RunRender(*opt); });
}

}  // namespace forsense3d::tools
