// Throughput of a walk-by survey end to end: a RealSense-layout bag (depth, accelerometer and
// camera poses) read, every stem in every frame measured and tracked, and the rows streamed
// into the results database, on all cores. Each length runs in its own child process, so that
// its peak memory is its own. Target: at least 60 frames per second (twice the D455's 30 fps),
// and a peak memory that does not grow with the recording's length.
//
//   build/benchmarks/walkby_throughput --bag WALK.bag [--frames 1000,3000] [--threads N]
//       [--truth WALK/truth.json] [--hide-poses] [--icp-iterations 7,7,7,10]
//       [--points-fraction F]
//
// The bag: `forsense3d synth --walkby --rows 2 --trees 45 --min-spacing 2 --max-spacing 2.5
// --min-distance 3.5 --max-distance 3.5 --frames 3000 --seed 77 --out W && forsense3d convert W
// --out WALK.bag`
// (scripts/walkby-throughput.sh does both and runs this). With --truth, each run's survey is
// scored against the truth of its frames (on hidden poses, piecewise: ScoreSurveyPiecewise).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "forsense3d/core/allocator.hpp"
#include "forsense3d/eval/survey_score.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/measure/chord.hpp"
#include "forsense3d/results/results_db.hpp"
#include "forsense3d/walkby/measure_capture.hpp"
#include "forsense3d/walkby/odometry.hpp"
#include "forsense3d/walkby/survey.hpp"

using namespace forsense3d;

namespace {

struct Run {
  int frames = 0;
  double seconds = 0.0;
  int trees = 0;
  double stems_per_frame = 0.0;
  double odometry_seconds = -1.0;  ///< with --hide-poses: the poses' pass (its last progress call)
  long peak_kb = 0;
  bool scored = false;  // with --truth: the survey against it
  int truth_trees = 0, matched = 0, missed = 0, duplicates = 0, extra = 0;
  double position_mean_m = 0.0, position_max_m = 0.0;
};

/// Measures the bag's first `frames` frames into a fresh database; in the calling process.
Run MeasureBag(const std::string& bag,
               int frames,
               int threads,
               bool hide_poses,
               const OdometryParams& odometry,
               const std::string& db_path,
               const std::string& truth_path) {
  Run run;
  const auto t0 = std::chrono::steady_clock::now();
  RecordingOptions ro;
  ro.end_frame = frames;
  Capture cap = OpenRecording(bag, ro);
  std::optional<CameraPoseInWorld> first_pose;  // the truth's pose of the first frame
  if (!cap.frames.empty()) first_pose = cap.frames.front().world_from_camera;
  if (hide_poses)  // as a D455 records it: the poses are estimated from the depth frames
    for (FrameInfo& f : cap.frames) f.world_from_camera.reset();
  MeasureOptions options;
  options.all_trees = true;
  options.threads = threads;
  // The chord LUTs from the command line's cache, as `forsense3d measure` reads them (built
  // and saved there by the first run that finds none).
  options.frame.section.lut_cache_dir = ChordLut::DefaultCacheDir();
  options.odometry = odometry;
  std::filesystem::remove(db_path);
  ResultsDb db = ResultsDb::Open(db_path);
  db.BeginRecording(bag, cap, OptionsToJson(options));
  long stem_rows = 0;
  const auto measure_start = std::chrono::steady_clock::now();
  CaptureMeasurement m = MeasureCapture(
      cap,
      options,
      {},
      [&](CaptureMeasurement& part) {
        for (const FrameRow& r : part.frames) stem_rows += !r.tree_id.empty();
        db.AddRows(part);
      },
      [&](int, int) {
        run.odometry_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - measure_start).count();
      });
  for (const FrameRow& r : m.frames) stem_rows += !r.tree_id.empty();
  db.CommitRecording(m);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.frames = static_cast<int>(cap.frames.size());
  run.trees = static_cast<int>(m.trees.size());
  run.stems_per_frame = static_cast<double>(stem_rows) / std::max(run.frames, 1);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  run.peak_kb = ru.ru_maxrss;
  if (!truth_path.empty()) {
    // The truth of the frames measured; on estimated poses each run of 16 trees placed on it
    // by its own rigid motion (ScoreSurveyPiecewise).
    CaptureTruth truth = ReadTruth(truth_path);
    if (truth.frames.size() > cap.frames.size()) truth.frames.resize(cap.frames.size());
    const SurveyScore s = hide_poses && first_pose
                              ? ScoreSurveyPiecewise(truth, m.trees, *first_pose)
                              : ScoreSurvey(truth, m.trees);
    run.scored = true;
    run.truth_trees = s.truth_trees;
    run.matched = s.matched;
    run.missed = s.missed;
    run.duplicates = s.duplicates;
    run.extra = s.extra;
    run.position_mean_m = s.position_mean_m;
    run.position_max_m = s.position_max_m;
  }
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  KeepFrameBuffersAllocated();  // as the CLI does
  CLI::App app{"Throughput of a walk-by survey from a bag into the results database"};
  std::string bag;
  std::vector<int> lengths = {1000, 3000};
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--bag", bag, "The walk-by bag")->required()->check(CLI::ExistingFile);
  app.add_option("--frames", lengths, "Recording lengths measured, each in its own process")
      ->delimiter(',');
  app.add_option("--threads", threads, "Workers (default: all cores)");
  bool hide_poses = false;
  app.add_flag("--hide-poses",
               hide_poses,
               "Measure without the bag's camera poses (estimated from the depth frames, as for "
               "a D455's own recording)");
  std::string truth_path;
  OdometryParams odometry;
  app.add_option("--icp-iterations",
                 odometry.icp_iterations,
                 "With --hide-poses: the odometry's ICP iterations per pyramid level, finest first "
                 "(OdometryParams::icp_iterations; default 7,7,7,10)")
      ->delimiter(',');
  app.add_option("--points-fraction",
                 odometry.points_fraction,
                 "With --hide-poses: the share of each pyramid level's pixels the odometry's ICP "
                 "uses (OdometryParams::points_fraction)");
  app.add_option("--truth",
                 truth_path,
                 "The walk-by's truth.json: the trees in view per frame, and the survey scored "
                 "against it")
      ->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);
  if (!truth_path.empty()) {
    const CaptureTruth truth = ReadTruth(truth_path);
    for (int n : lengths) {
      long in_view = 0, three = 0, count = 0;
      for (const FrameTruth& f : truth.frames) {
        if (count == n) break;
        in_view += static_cast<long>(f.tree_ids.size());
        three += f.tree_ids.size() >= 3;
        ++count;
      }
      if (count > 0)
        std::printf("first %ld frames: %.2f trees in view on average, 3 or more in %.0f%%\n",
                    count,
                    static_cast<double>(in_view) / static_cast<double>(count),
                    100.0 * static_cast<double>(three) / static_cast<double>(count));
    }
  }
  if (hide_poses) std::printf("the bag's poses hidden: estimated from the depth frames\n");

  std::printf("%8s %9s %8s %8s %12s %8s %14s\n",
              "frames",
              "seconds",
              "fps",
              "x30fps",
              "stems/frame",
              "trees",
              "peak_memory_MB");
  for (int n : lengths) {
    int fds[2];
    if (pipe(fds) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {  // the child: one measurement, its figures down the pipe
      close(fds[0]);
      Run r;
      try {
        r = MeasureBag(bag,
                       n,
                       threads,
                       hide_poses,
                       odometry,
                       bag + ".throughput-" + std::to_string(n) + ".db",
                       truth_path);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        _exit(1);
      }
      if (write(fds[1], &r, sizeof(r)) != static_cast<ssize_t>(sizeof(r))) _exit(1);
      _exit(0);
    }
    close(fds[1]);
    Run r;
    const bool got = read(fds[0], &r, sizeof(r)) == static_cast<ssize_t>(sizeof(r));
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::printf("%8d   failed\n", n);
      continue;
    }
    std::printf("%8d %9.1f %8.1f %8.2f %12.2f %8d %14.1f\n",
                r.frames,
                r.seconds,
                r.frames / r.seconds,
                r.frames / r.seconds / 30.0,
                r.stems_per_frame,
                r.trees,
                static_cast<double>(r.peak_kb) / 1024.0);
    if (r.odometry_seconds >= 0.0)
      std::printf("         the poses from the depth took %.1f s of it (%.1f frames/s)\n",
                  r.odometry_seconds,
                  r.frames / r.odometry_seconds);
    if (r.scored)
      std::printf(
          "         against the truth%s: %d of %d true trees found once, %d missed, %d "
          "twice or more, %d reported trees matching none within 0.5 m; positions mean %.3f "
          "m, max %.3f m\n",
          hide_poses ? " (each run of 16 trees placed by its own rigid motion)" : "",
          r.matched,
          r.truth_trees,
          r.missed,
          r.duplicates,
          r.extra,
          r.position_mean_m,
          r.position_max_m);
    std::fflush(stdout);
  }
  return 0;
}
