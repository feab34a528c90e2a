// Speed of the 2D depth-image method (the ForSense paper) per frame, on one core, with the
// point-cloud method on the same frames in the same run for the ratio.
//
//   OMP_NUM_THREADS=1 taskset -c 0 build/benchmarks/speed_2d [--repeats N]
//
// Frames: a noisy D455 848x480 portrait frame (preset d455-single) and the same scene seen by
// the D455 at 1280x720, also portrait. Target: under 1 ms per 848x480 frame.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "forsense3d/core/allocator.hpp"
#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/method_2d.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"

using namespace forsense3d;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

}  // namespace

int main(int argc, char** argv) {
  KeepFrameBuffersAllocated();
  CLI::App app{"Speed of the 2D depth-image method per frame"};
  int repeats = 200;
  app.add_option("--repeats", repeats, "Timed runs per frame (default 200)");
  CLI11_PARSE(app, argc, argv);
  std::printf(
      "| frame | 2d ms (median) | 2d status, rows on the centre line | 3d ms (median) | 3d / 2d "
      "|\n");
  std::printf("|---|---|---|---|---|\n");
  for (const char* sensor : {"d455-848x480", "d455-1280x720"}) {
    synth::Scene scene = synth::ParseSceneJson(synth::ScenePresetByName("d455-single").json);
    scene.camera.sensor = sensor;
    const char* preset = "d455-single";
    const synth::CaptureSynthesizer s(scene);
    const synth::SyntheticFrame f = s.RenderFrame(0);
    std::vector<double> t2, t3;
    MeasureStatus status = MeasureStatus::kNotRun;
    int centre_rows = 0;
    for (int i = 0; i < repeats + 5; ++i) {
      const auto a = Clock::now();
      const Method2dResult m = MeasureFrame2d(f.depth, s.intrinsics(), f.gravity_in_camera);
      const auto b = Clock::now();
      status = m.status;
      centre_rows = m.num_centre_rows;
      if (i >= 5) t2.push_back(Ms(a, b));  // after a warm-up
    }
    const int repeats_3d = std::max(3, repeats / 20);
    for (int i = 0; i < repeats_3d + 2; ++i) {
      const auto a = Clock::now();
      const FrameMeasurement m = MeasureFrame(f.depth, s.intrinsics(), f.gravity_in_camera);
      const auto b = Clock::now();
      if (i >= 2) t3.push_back(Ms(a, b));
    }
    const double m2 = UpperMedian(t2), m3 = UpperMedian(t3);
    std::printf("| %s %dx%d | %.4f | %s, %d | %.1f | %.0f |\n",
                preset,
                s.intrinsics().width_px,
                s.intrinsics().height_px,
                m2,
                ToString(status),
                centre_rows,
                m3,
                m3 / m2);
  }
  return 0;
}
