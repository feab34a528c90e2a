// forsense3d measure CAPTURE: per-frame and per-tree stem measurements.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/pipeline/measure_capture.hpp"
#include "forsense3d/pipeline/results_io.hpp"

namespace forsense3d::tools {
namespace {

struct MeasureCliOptions {
  std::string capture;
  std::string out;
  MethodCliOptions methods{"3d"};
  bool upsample = false;
  bool no_align = false;
  bool grabcut = false;
  bool quiet = false;
};

std::string Cm(double v) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

int RunMeasure(const MeasureCliOptions& opt) {
  Capture cap;
  if (!OpenCaptureOrSay(opt.capture, &cap)) return 1;
  MeasureOptions options;
  if (!ApplyMethodOptions("measure", opt.methods, &options)) return 2;
  options.frame.section.arc.align_to_trunk = !opt.no_align;
  options.frame.upsample_to_rgb = opt.upsample;
  options.frame.grabcut = opt.grabcut;
  if (opt.upsample && !cap.info.rgb) {
    PrintError(opt.capture + "/capture.json: --upsample needs rgb intrinsics, and there are none");
    return 1;
  }
  const bool show = !opt.quiet && cap.frames.size() > 1;
  const CaptureMeasurement m = MeasureCapture(cap, options, [&](int done, int total) {
    if (show) PrintProgress("measuring frame", done, total);
  });
  for (const FrameRow& r : m.frames)
    if (r.status == MeasureStatus::kUnreadableFrame && r.method == m.frames.front().method)
      PrintError(r.detail + " (frame skipped)");
  if (!opt.out.empty()) {
    WriteMeasurement(opt.out, opt.capture, m, options);
    std::printf("wrote %s/frames.csv, trees.csv, results.json\n", opt.out.c_str());
  }
  std::printf("%-5s %-6s %6s %6s %8s %8s %8s %12s %8s  %s\n",
              "tree",
              "method",
              "frames",
              "ok",
              "d030_cm",
              "dbh_cm",
              "d270_cm",
              "straightness",
              "lean_deg",
              "quality");
  for (const TreeRow& t : m.trees) {
    char straight[32] = "-";
    if (std::isfinite(t.straightness.value))
      std::snprintf(straight, sizeof(straight), "%.3f", t.straightness.value);
    std::printf("%-5s %-6s %6d %6d %8s %8s %8s %12s %8s  %s\n",
                t.tree_id.c_str(),
                ToString(t.method),
                t.n_frames,
                t.n_frames_ok,
                Cm(t.Get(Quantity::kD030).value).c_str(),
                Cm(t.Get(Quantity::kDbh).value).c_str(),
                Cm(t.Get(Quantity::kD270).value).c_str(),
                straight,
                Cm(t.lean_deg.value).c_str(),
                ToString(t.quality));
    if (t.n_frames_ok == 0) {
      // Say why: the first frame of this method.
      for (const FrameRow& r : m.frames)
        if (r.method == t.method) {
          std::printf("  %s: no frame could be measured; first frame: %s (%s)\n",
                      ToString(t.method),
                      ToString(r.status),
                      r.detail.c_str());
          break;
        }
    }
  }
  return 0;
}

}  // namespace

void AddMeasureCommand(CLI::App& app) {
  auto opt = std::make_shared<MeasureCliOptions>();
  CLI::App* cmd = app.add_subcommand("measure", "Measure the stem diameters in a capture");
  cmd->add_option("capture", opt->capture, "Capture folder")->required();
  cmd->add_option("--out", opt->out, "Write frames.csv, trees.csv and results.json here");
  cmd->add_option(
      "--method",
      opt->methods.method,
      "3d (point cloud, default), 2d (the depth-image method of the ForSense paper, \"Measuring "
      "tree stem diameters and straightness with depth-image computer vision\") or all (both)");
  AddMethodOptions(cmd, &opt->methods);
  cmd->add_flag("--upsample", opt->upsample, "Upsample depth to the rgb resolution first");
  cmd->add_flag("--no-align",
                opt->no_align,
                "Measure without rotating the trunk upright (the paper's comparison)");
  cmd->add_flag("--grabcut",
                opt->grabcut,
                "Refine the trunk mask with GrabCut on the colour images, where there are any");
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  OnRun(cmd, [opt]() { return RunMeasure(*opt); });
}

}  // namespace forsense3d::tools
