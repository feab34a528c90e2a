// Accuracy of walk-by surveys (measure --all-trees) on synthetic walk-bys (synth/walkby.hpp):
// D455 past two planted rows and an iPhone past one, in turn, with the recordings' poses, each
// written from its capture folder as the device would record it (the D455 as a RealSense bag,
// the iPhone as a Stray Scanner folder) and measured from there.
// Per walk and in all: true trees found once, missed, duplicated and extra; the walking
// order; DBH MAE of the per-frame median against the calipers and the tape; the fused
// outline against the tape beside the per-frame median on the same trees; positions and
// spacing against the truth.
//
//   build/benchmarks/walkby_accuracy --dir DIR [--walks 4] [--fps 30] [--trees 8] [--seed 1]
//                                    [--forks 0.3]
//
// With --forks, that share of the planting positions holds a tree forked below breast height
// (two stems, two trees of one fork group); the forked stems found and flagged are counted.
//
// The walk-bys are written to DIR/walk-NN (kept, and reused by a later run with the same
// parameters), with DIR/walk-NN.bag or DIR/walk-NN.stray beside each.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "forsense3d/core/allocator.hpp"
#include "forsense3d/eval/survey_score.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"
#include "forsense3d/io/stray_writer.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/walkby.hpp"
#include "forsense3d/walkby/measure_capture.hpp"
#include "forsense3d/walkby/odometry.hpp"
#include "forsense3d/walkby/survey.hpp"

using namespace forsense3d;

namespace {

/// The counts of `s` added to `all` (trees found, missed, duplicated, extra; the order).
void AddCounts(SurveyScore& all, const SurveyScore& s) {
  all.truth_trees += s.truth_trees;
  all.matched += s.matched;
  all.missed += s.missed;
  all.duplicates += s.duplicates;
  all.extra += s.extra;
  all.in_order = all.in_order && s.in_order;
  all.truth_forked += s.truth_forked;
  all.forked_flagged += s.forked_flagged;
  all.false_forks += s.false_forks;
}

}  // namespace

int main(int argc, char** argv) {
  KeepFrameBuffersAllocated();  // as the CLI does
  CLI::App app{"Accuracy of walk-by surveys on synthetic walk-bys"};
  std::string dir;
  int walks = 4, trees = 8;
  double fps = 30.0, max_ovality = 0.12, forks = 0.0;
  uint64_t seed = 1;
  app.add_option("--dir", dir, "Folder for the walk-bys (written once, then reused)")->required();
  app.add_option("--walks", walks, "Walk-bys, D455 and iPhone in turn (default 4)");
  app.add_option("--fps", fps, "Frames per second (default 30)");
  app.add_option("--trees", trees, "Planting positions per row (default 8)");
  app.add_option("--max-ovality", max_ovality, "Largest (Dmax - Dmin) / Dmean (default 0.12)");
  app.add_option("--seed", seed, "First walk's seed (default 1)");
  app.add_option("--forks", forks, "Share of planting positions with a forked tree (default 0)")
      ->check(CLI::Range(0.0, 0.5));
  CLI11_PARSE(app, argc, argv);

  std::printf("%-8s %-6s %4s %6s %5s %5s %5s %5s %5s %8s %8s %8s %8s %8s %8s\n",
              "walk",
              "sensor",
              "rows",
              "frames",
              "true",
              "found",
              "miss",
              "dup",
              "extra",
              "order",
              "dbh_mae",
              "tape_mae",
              "outline",
              "pos_max",
              "spacing");
  SurveyScore all;
  double dbh_sum = 0, tape_sum = 0, out_sum = 0, med_sum = 0, pos_sum = 0, sp_sum = 0,
         out_cal_sum = 0;
  int pos_n = 0;
  SurveyScore odo_all;  // the D455 walks on estimated poses
  double odo_sp_sum = 0, odo_drift_sum = 0, odo_path_sum = 0, odo_segment_sum = 0;
  int odo_walks = 0;
  for (int w = 0; w < walks; ++w) {
    synth::WalkbyParams p;
    p.seed = seed + static_cast<uint64_t>(w);
    const bool d455 = w % 2 == 0;
    p.sensor = d455 ? "d455-848x480" : "iphone-lidar";
    p.rows = d455 ? 2 : 1;
    p.positions_per_row = d455 ? trees : trees + 2;
    p.max_distance_m = d455 ? 4.0 : 3.0;
    p.fps = fps;
    p.max_ovality = max_ovality;
    p.fork_fraction = forks;
    char name[32];
    std::snprintf(name, sizeof(name), "walk-%02d", w);
    p.name = name;
    const synth::Scene scene = synth::WalkbyScene(p);
    const std::string path = (std::filesystem::path(dir) / name).string();
    const std::string json = synth::SceneToJson(scene);
    bool fresh = true;
    if (std::filesystem::exists(path + "/scene.json")) {
      std::FILE* f = std::fopen((path + "/scene.json").c_str(), "rb");
      std::string old;
      char buf[4096];
      size_t n = 0;
      while (f && (n = std::fread(buf, 1, sizeof(buf), f)) > 0) old.append(buf, n);
      if (f) std::fclose(f);
      fresh = old != json;
    }
    if (fresh) {
      std::fprintf(stderr, "writing %s (%d frames)\n", path.c_str(), scene.walk.num_frames);
      synth::WriteSyntheticCapture(scene, json, path, /*overwrite=*/true);
    }
    // The D455 walk-bys are measured from RealSense bags, the iPhone ones from Stray Scanner
    // folders, as `convert` writes them from the capture (with the poses).
    const CaptureTruth truth = ReadTruth(path + "/truth.json");
    const Capture folder = OpenCapture(path);
    std::string recording = path + (d455 ? ".bag" : ".stray");
    CameraPoseInWorld truth_from_measured;
    if (d455) {
      if (fresh || !std::filesystem::exists(recording)) {
        Ros1BagWriter bag(recording);
        WriteCaptureAsBag(folder, bag);
        bag.Close();
      }
    } else {
      const StrayWriteResult r = WriteStrayScannerFolder(folder, recording, /*overwrite=*/true);
      truth_from_measured.rotation = r.arkit_from_world.transpose();
    }
    const Capture cap = OpenRecording(recording);
    MeasureOptions options;
    options.all_trees = true;
    options.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const auto t0 = std::chrono::steady_clock::now();
    const CaptureMeasurement m = MeasureCapture(cap, options);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SurveyScore sc = ScoreSurvey(truth, m.trees, 0.5, truth_from_measured);
    std::printf(
        "%-8s %-6s %4d %6zu %5d %5d %5d %5d %5d %8s %8.2f %8.2f %4.2f/%4.2f %8.3f %8.3f  (%.0f "
        "fps)\n",
        name,
        d455 ? "d455" : "iphone",
        p.rows,
        cap.frames.size(),
        sc.truth_trees,
        sc.matched,
        sc.missed,
        sc.duplicates,
        sc.extra,
        sc.in_order ? "yes" : "NO",
        sc.dbh_mae_cm,
        sc.dbh_tape_mae_cm,
        sc.outline_tape_mae_cm,
        sc.median_tape_mae_cm,
        sc.position_max_m,
        sc.spacing_mae_m,
        static_cast<double>(cap.frames.size()) / s);
    if (sc.truth_forked > 0 || sc.false_forks > 0)
      std::printf("%-8s forks: %d of %d forked stems found and flagged, %d flagged wrongly\n",
                  name,
                  sc.forked_flagged,
                  sc.truth_forked,
                  sc.false_forks);
    std::fflush(stdout);
    AddCounts(all, sc);
    all.n_dbh += sc.n_dbh;
    dbh_sum += sc.dbh_mae_cm * sc.n_dbh;
    tape_sum += sc.dbh_tape_mae_cm * sc.n_dbh;
    all.n_outline += sc.n_outline;
    out_sum += sc.outline_tape_mae_cm * sc.n_outline;
    med_sum += sc.median_tape_mae_cm * sc.n_outline;
    out_cal_sum += sc.outline_caliper_mae_cm * sc.n_outline;
    all.position_max_m = std::max(all.position_max_m, sc.position_max_m);
    pos_sum += sc.position_mean_m * sc.matched;
    pos_n += sc.matched;
    sp_sum += sc.spacing_mae_m * sc.n_spacings;
    all.n_spacings += sc.n_spacings;
    if (!d455) continue;
    // The same D455 bag without its poses, as a RealSense camera records it: poses estimated
    // from the depth frames (walkby/odometry.hpp), their drift against the recorded ones,
    // and the survey on them (the trees placed on the truth's by a rigid motion about the
    // vertical, then matched within 0.5 m).
    Capture bare = cap;
    for (FrameInfo& f : bare.frames) f.world_from_camera.reset();
    std::vector<std::optional<CameraPoseInWorld>> recorded;
    for (const FrameInfo& f : cap.frames) recorded.push_back(f.world_from_camera);
    const auto t1 = std::chrono::steady_clock::now();
    const CaptureMeasurement mo = MeasureCapture(bare, options);
    const double so = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    if (!mo.odometry) {
      std::printf("%-8s odometry: not run\n", name);
      continue;
    }
    const OdometrySummary& odo = *mo.odometry;  // the poses MeasureCapture estimated
    const OdometryDrift drift = MeasureOdometryDrift(odo.world_from_camera, recorded);
    CameraPoseInWorld truth_from_odometry;
    for (size_t i = 0; i < odo.world_from_camera.size(); ++i)
      if (odo.world_from_camera[i] && recorded[i]) {
        truth_from_odometry = *recorded[i];
        break;
      }
    const SurveyScore so_sc =
        ScoreSurvey(truth, mo.trees, 0.5, AlignSurveyToTruth(mo.trees, truth, truth_from_odometry));
    std::printf(
        "%-8s odometry: drift %.3f m at the end (%.2f%% of %.1f m; %.2f%% over 5 m), max %.3f "
        "m, heading %+.1f deg; %d/%d ICP steps, stems shifted it up to %.3f m; trees %d/%d found "
        "once, "
        "%d missed, %d dup, %d extra, order %s; spacing error %.3f m over %d, positions mean "
        "%.3f max %.3f m; DBH MAE %.2f cm  (%.0f fps)\n",
        name,
        drift.end_error_m,
        drift.end_error_percent(),
        drift.path_length_m,
        drift.segment_error_percent,
        drift.max_error_m,
        drift.end_heading_error_deg,
        odo.icp_steps,
        static_cast<int>(cap.frames.size()) - 1,
        odo.max_stem_correction_m,
        so_sc.matched,
        so_sc.truth_trees,
        so_sc.missed,
        so_sc.duplicates,
        so_sc.extra,
        so_sc.in_order ? "yes" : "NO",
        so_sc.spacing_mae_m,
        so_sc.n_spacings,
        so_sc.position_mean_m,
        so_sc.position_max_m,
        so_sc.dbh_mae_cm,
        static_cast<double>(cap.frames.size()) / so);
    std::fflush(stdout);
    AddCounts(odo_all, so_sc);
    odo_sp_sum += so_sc.spacing_mae_m * so_sc.n_spacings;
    odo_all.n_spacings += so_sc.n_spacings;
    odo_drift_sum += drift.end_error_m;
    odo_path_sum += drift.path_length_m;
    odo_segment_sum += drift.segment_error_percent;
    ++odo_walks;
  }
  std::printf("\nall: %d true trees, %d found once, %d missed, %d duplicated, %d extra; order %s\n",
              all.truth_trees,
              all.matched,
              all.missed,
              all.duplicates,
              all.extra,
              all.in_order ? "kept" : "BROKEN");
  if (all.truth_forked > 0 || all.false_forks > 0)
    std::printf(
        "forks: %d of %d stems of forked trees found and flagged forked; %d trees "
        "flagged forked wrongly\n",
        all.forked_flagged,
        all.truth_forked,
        all.false_forks);
  if (all.n_dbh > 0)
    std::printf(
        "DBH MAE (per-frame median, %d trees): %.2f cm against the calipers, %.2f against "
        "the tape\n",
        all.n_dbh,
        dbh_sum / all.n_dbh,
        tape_sum / all.n_dbh);
  if (all.n_outline > 0)
    std::printf(
        "against the tape (%d trees with an outline): fused outline %.2f cm, per-frame "
        "median %.2f cm; the outline against the calipers %.2f cm\n",
        all.n_outline,
        out_sum / all.n_outline,
        med_sum / all.n_outline,
        out_cal_sum / all.n_outline);
  if (pos_n > 0)
    std::printf("positions: mean %.3f m, max %.3f m; spacing error %.3f m over %d neighbours\n",
                pos_sum / pos_n,
                all.position_max_m,
                all.n_spacings ? sp_sum / all.n_spacings : 0.0,
                all.n_spacings);
  if (odo_path_sum > 0)
    std::printf(
        "estimated poses (D455 walks without their poses): drift %.3f m over %.1f m walked "
        "(%.2f%%; %.2f%% over 5 m stretches, mean of the walks' medians); %d/%d true trees found "
        "once, %d missed, %d duplicated, %d extra, order %s; "
        "spacing error %.3f m over %d neighbours\n",
        odo_drift_sum,
        odo_path_sum,
        100.0 * odo_drift_sum / odo_path_sum,
        odo_segment_sum / std::max(1, odo_walks),
        odo_all.matched,
        odo_all.truth_trees,
        odo_all.missed,
        odo_all.duplicates,
        odo_all.extra,
        odo_all.in_order ? "kept" : "BROKEN",
        odo_all.n_spacings ? odo_sp_sum / odo_all.n_spacings : 0.0,
        odo_all.n_spacings);
  return 0;
}
