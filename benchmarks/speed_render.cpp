// Time to draw one frame's full set of pictures (scene_3d, three arcs, masks, overlay_2d).
//
//   build/benchmarks/speed_render [--repeats N]
//
// Frames: the d455-single and iphone-single presets' first frames, measured with both methods;
// the pictures go to a temporary folder. Target: under 2 s per frame.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/method_2d.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/viz/frame_pictures.hpp"
#include "forsense3d/viz/headless.hpp"

using namespace forsense3d;

int main(int argc, char** argv) {
  CLI::App app{"Time to draw one frame's pictures"};
  int repeats = 5;
  app.add_option("--repeats", repeats, "Timed runs per frame (default 5)");
  CLI11_PARSE(app, argc, argv);
  const viz::DisplayStatus d = viz::EnsureDisplay();
  if (!d.ok) {
    std::fprintf(stderr, "speed_render: %s\n", d.message.c_str());
    return 1;
  }
  const std::string dir =
      (std::filesystem::temp_directory_path() / "forsense3d-speed-render").string();
  std::printf(
      "| frame | pictures | median ms | slowest ms | target 2000 ms |\n|---|---|---|---|---|\n");
  for (const char* preset : {"d455-single", "iphone-single"}) {
    const synth::CaptureSynthesizer s(synth::ParseSceneJson(synth::ScenePresetByName(preset).json));
    const synth::SyntheticFrame f = s.RenderFrame(0);
    const LiftedFrame lifted = LiftFrame(f.depth, s.intrinsics());
    const FrameMeasurement m3 = MeasureFrame(lifted, f.gravity_in_camera);
    const Method2dResult m2 = MeasureFrame2d(f.depth, s.intrinsics(), f.gravity_in_camera);
    viz::FrameView v;
    v.name = preset;
    v.lifted = &lifted;
    v.depth_2d = &f.depth;
    v.intrinsics_2d = s.intrinsics();
    v.measurement_3d = &m3;
    v.measurement_2d = &m2;
    std::vector<double> ms;
    size_t files = 0;
    for (int i = 0; i < repeats; ++i) {
      const viz::FramePicturesResult r = viz::WriteFramePictures(v, dir);
      ms.push_back(r.time_ms);
      files = r.files.size();
    }
    std::sort(ms.begin(), ms.end());
    std::printf("| %s %dx%d | %zu | %.0f | %.0f | %s |\n",
                preset,
                s.intrinsics().width_px,
                s.intrinsics().height_px,
                files,
                ms[ms.size() / 2],
                ms.back(),
                ms[ms.size() / 2] < 2000.0 ? "met" : "missed");
  }
  std::filesystem::remove_all(dir);
  return 0;
}
