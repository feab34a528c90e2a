// Drift of the poses estimated from the depth frames (walkby/odometry.hpp) against the poses
// a recording carries (a synthetic walk-by's, or a recording with odometry): the estimate is
// made with the recorded poses hidden, its first frame placed on the recorded one.
//
//   build/benchmarks/odometry_drift RECORDING [--every N] [--threads N] [--frames N]
//   [--baseline-opencv-icp-loop]
//
// Prints the path, the end and largest position errors and the heading error; with --every N,
// a line per N frames (frame, how its pose was found, position error, heading error). With
// --baseline-opencv-icp-loop the poses are first estimated with OpenCV's own ICP loop
// (OdometryParams::opencv_icp_loop) in the same process: both lines, whether every pose is the
// same to the bit, and the speed ratio (each frame's gravity read before both runs).
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <optional>
#include <thread>

#include "forsense3d/core/allocator.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/walkby/odometry.hpp"

using namespace forsense3d;

int main(int argc, char** argv) {
  KeepFrameBuffersAllocated();  // as the CLI does
  CLI::App app{"Drift of the poses estimated from the depth frames"};
  std::string path;
  int every = 0, threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  OdometryParams params;
  app.add_option("recording", path, "A recording or capture folder with camera poses")->required();
  app.add_option("--every", every, "A line per N frames (default: none)");
  app.add_option("--threads", threads, "Workers (default: all cores)");
  app.add_option("--max-depth", params.max_depth_m, "OdometryParams::max_depth_m");
  app.add_option(
      "--keyframe-distance", params.keyframe_distance_m, "OdometryParams::keyframe_distance_m");
  app.add_option("--downsample", params.downsample, "OdometryParams::downsample");
  app.add_option("--points-fraction", params.points_fraction, "OdometryParams::points_fraction");
  int frames = -1;
  app.add_option("--frames", frames, "Only the recording's first N frames (default: all)");
  bool baseline = false;
  app.add_flag("--baseline-opencv-icp-loop",
               baseline,
               "Estimate with OpenCV's own ICP loop first, in the same process, and compare");
  app.add_option("--min-constraint", params.min_constraint, "OdometryParams::min_constraint");
  app.add_option("--gravity-gain", params.gravity_gain, "OdometryParams::gravity_gain");
  app.add_option("--icp-iterations",
                 params.icp_iterations,
                 "OdometryParams::icp_iterations (per pyramid level, the finest first)")
      ->delimiter(',');
  CLI11_PARSE(app, argc, argv);

  RecordingOptions recording;
  recording.end_frame = frames;
  Capture cap = OpenRecording(path, recording);
  std::vector<std::optional<CameraPoseInWorld>> recorded;
  for (FrameInfo& f : cap.frames) {
    recorded.push_back(f.world_from_camera);
    f.world_from_camera.reset();
  }
  struct Run {
    OdometryResult result;
    double frames_per_s = 0.0;
  };
  auto estimate = [&](const OdometryParams& p) {
    Run run;
    const auto t0 = std::chrono::steady_clock::now();
    run.result = EstimateCameraPoses(cap, p, threads);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.frames_per_s = static_cast<double>(cap.frames.size()) / s;
    return run;
  };
  auto summary = [&](const char* label, const Run& run) {
    const OdometryResult& r = run.result;
    const OdometryDrift d = MeasureOdometryDrift(r.world_from_camera, recorded);
    std::printf(
        "%s%s: %zu frames, %d ICP steps (%d remapped), %d kept, %d unreadable; path %.2f m "
        "(recorded %.2f m); drift at the end %.3f m (%.2f%%), largest %.3f m, heading %+.2f deg; "
        "over 5 m stretches %.2f%% (median of %d); ICP rms %.4f m; %.0f frames/s\n",
        label,
        path.c_str(),
        cap.frames.size(),
        r.num_icp,
        r.num_remapped,
        r.num_kept,
        r.num_unreadable,
        r.path_length_m,
        d.path_length_m,
        d.end_error_m,
        d.end_error_percent(),
        d.max_error_m,
        d.end_heading_error_deg,
        d.segment_error_percent,
        d.num_segments,
        r.mean_icp_rms_m,
        run.frames_per_s);
  };
  std::optional<Run> base;
  if (baseline) {
    // The recording keeps each frame's gravity once read: read it all before either run, so
    // that neither pays for it and the ratio compares the two ICP loops.
    for (size_t i = 0; i < cap.frames.size(); ++i) (void)cap.Gravity(i);
    OdometryParams p = params;
    p.opencv_icp_loop = true;
    base = estimate(p);
    summary("OpenCV's ICP loop: ", *base);
  }
  const Run run = estimate(params);
  const OdometryResult& r = run.result;
  if (every > 0) {
    for (size_t i = 0; i < cap.frames.size(); i += static_cast<size_t>(every)) {
      std::vector<std::optional<CameraPoseInWorld>> upto(r.world_from_camera.begin(),
                                                         r.world_from_camera.begin() + i + 1);
      const OdometryDrift d = MeasureOdometryDrift(upto, recorded);
      std::printf("%6zu %-10s %8.3f m %+7.2f deg  (path %.2f m)\n",
                  i,
                  ToString(r.steps[i]),
                  d.end_error_m,
                  d.end_heading_error_deg,
                  d.path_length_m);
    }
  }
  summary(base ? "this build's ICP loop: " : "", run);
  if (base) {
    size_t differ = 0;
    for (size_t i = 0; i < cap.frames.size(); ++i) {
      const auto& a = base->result.world_from_camera[i];
      const auto& b = r.world_from_camera[i];
      if (a.has_value() != b.has_value() ||
          (a && (a->rotation != b->rotation || a->position_m != b->position_m)))
        ++differ;
    }
    std::printf("poses differing from OpenCV's loop: %zu of %zu; speed %.2fx OpenCV's loop\n",
                differ,
                cap.frames.size(),
                run.frames_per_s / base->frames_per_s);
  }
  return 0;
}
