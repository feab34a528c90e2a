// forsense3d measure CAPTURE: per-frame and per-tree stem measurements.
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/results/results_db.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d::tools {
namespace {

struct MeasureCliOptions {
  RecordingCliOptions recording;
  std::vector<std::string> inputs;
  std::string capture;  ///< the one input of a single measurement
  int jobs = 0;         ///< workers for several inputs; 0: all cores
  std::string shard;    ///< "I/N": this job's share of the inputs
  std::string out;
  MethodCliOptions methods{"3d"};
  bool upsample = false;
  bool no_align = false;
  bool grabcut = false;
  bool quiet = false;
  bool all_trees = false;
  bool no_odometry = false;
  std::string tags;            ///< a file: tags in walking order, or tag,x_m,y_m
  double area_ha = NAN;        ///< the plot's area
  std::vector<double> origin;  ///< latitude, longitude of the position frame's origin
  double heading_deg = NAN;    ///< compass bearing of the position frame's x axis
  std::string gps;             ///< a GPS track CSV
  std::string products;
  std::string write_products;
  std::string db;
  std::string volume_formula = "smalian";
  double fixed_log_length_m = 2.4;
};

std::string Fixed(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}
std::string Cm(double v) { return Fixed(v, "%.1f"); }
std::string Num3(double v) { return Fixed(v, "%.3f"); }

/// The 3d tree's form, volume and bucking plan in one line.
void PrintForm(const TreeRow& t, const CaptureMeasurement& m) {
  double value = 0.0;
  int logs = 0;
  std::string frame;
  for (const LogRow& l : m.logs)
    if (l.plan == LogPlan::kTree && l.tree_id == t.tree_id) {
      value += l.value;
      ++logs;
      frame = l.frame;
    }
  double fixed = NAN;
  for (const FrameRow& r : m.frames)
    if (r.method == Method::k3d && r.frame == frame) fixed = r.fixed_logs_value;
  std::printf(
      "  3d form: max sagitta %s cm, sweep %s cm/m; volume 0.3-2.7 m %s m3, "
      "harvestable %s m3\n",
      Cm(t.max_sagitta_cm.value).c_str(),
      Cm(t.sweep_cm_per_m.value).c_str(),
      Num3(t.span_volume_m3.value).c_str(),
      Num3(t.harvestable_m3.value).c_str());
  if (logs > 0)
    std::printf("  bucking (frame %s): %d log%s, value %.2f (fixed-length logs: %.2f)\n",
                frame.c_str(),
                logs,
                logs == 1 ? "" : "s",
                value,
                fixed);
}

/// The measurement options the command line gives; prints the error and returns false.
bool BuildOptions(const MeasureCliOptions& opt, MeasureOptions* options) {
  try {
    if (!opt.products.empty()) options->bucking = ReadBuckingParams(opt.products);
    options->frame.volume.formula = ParseVolumeFormula(opt.volume_formula);
  } catch (const std::exception& e) {
    PrintError(std::string("measure: ") + e.what());
    return false;
  }
  options->bucking.volume = options->frame.volume;
  options->fixed_log_length_m = opt.fixed_log_length_m;
  if (!ApplyMethodOptions("measure", opt.methods, options)) return false;
  options->frame.section.arc.align_to_trunk = !opt.no_align;
  options->frame.upsample_to_rgb = opt.upsample;
  options->frame.grabcut = opt.grabcut;
  options->all_trees = opt.all_trees;
  options->estimate_poses = !opt.no_odometry;
  const bool survey_options =
      !opt.tags.empty() || std::isfinite(opt.area_ha) || !opt.origin.empty() || !opt.gps.empty();
  if (survey_options && !opt.all_trees) {
    PrintError(
        "measure: --tags, --area, --origin and --gps describe a survey: they need --all-trees");
    return false;
  }
  if (!opt.tags.empty()) {
    if (!ReadTextFile(opt.tags, "measure: --tags " + opt.tags, &options->tags_text)) return false;
    if (options->tags_text.empty()) options->tags_text = "\n";  // reported as empty
  }
  options->survey.area_ha = opt.area_ha;
  if (!opt.origin.empty()) {
    if (opt.origin.size() != 2 || !std::isfinite(opt.heading_deg)) {
      PrintError(
          "measure: --origin LAT,LON needs --heading DEG (the compass bearing of the "
          "poses' x axis)");
      return false;
    }
    options->geo = GeoReference{opt.origin[0], opt.origin[1], opt.heading_deg};
  }
  if (!opt.gps.empty()) {
    if (!opt.origin.empty()) {
      PrintError("measure: give --origin/--heading or --gps, not both");
      return false;
    }
    std::string text;
    if (!ReadTextFile(opt.gps, "measure: --gps " + opt.gps, &text)) return false;
    try {
      options->gps_track = ParseGpsTrack(text);
    } catch (const std::invalid_argument& e) {
      PrintError("measure: --gps " + opt.gps + ": " + e.what());
      return false;
    }
  }
  try {
    options->Check();  // every field, before any recording is opened or worker started
    if (options->geo) options->geo->Check();
  } catch (const std::invalid_argument& e) {
    PrintError(std::string("measure: ") + e.what());
    return false;
  }
  return true;
}

/// The survey's plot statistics, rows and gaps in a few lines.
void PrintSurvey(const SurveyStats& s) {
  std::printf("survey: %d trees with a position (%s frame), QMD %s cm, basal area %.3f m2",
              s.stems,
              s.position_frame ? ToString(*s.position_frame) : "?",
              Cm(s.qmd_cm).c_str(),
              s.basal_area_m2);
  if (std::isfinite(s.stems_per_ha))
    std::printf("; %.0f stems/ha, %.2f m2/ha basal area", s.stems_per_ha, s.basal_area_m2_per_ha);
  std::printf("\n");
  for (const PlantedRow& r : s.planted_rows) {
    std::printf("  row %d: %d stems, spacing %s m, %zu gap%s",
                r.number,
                r.stems,
                Fixed(r.spacing_m, "%.2f").c_str(),
                r.gaps_m.size(),
                r.gaps_m.size() == 1 ? "" : "s");
    for (const auto& g : r.gaps_m) std::printf(" (%.2f, %.2f)", g[0], g[1]);
    std::printf("\n");
  }
  if (s.gps_fixes_used > 0)
    std::printf(
        "  placed on the GPS track: %d fixes, %.1f m rms from the camera's path; the frame's "
        "origin at %.7f, %.7f, its x axis at %.1f degrees\n",
        s.gps_fixes_used,
        s.gps_rms_m,
        s.origin_latitude_deg,
        s.origin_longitude_deg,
        s.heading_deg);
}

/// The tree table: one line per tree and method, its protocol heights, its form, and why a
/// tree with no ok frame has none.
void PrintTrees(const CaptureMeasurement& m) {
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
    for (size_t k = 0; k < t.protocol_heights_m.size(); ++k)
      std::printf("  at %.2f m: %s cm (%d frames)\n",
                  t.protocol_heights_m[k],
                  Cm(t.protocol_diameter_cm[k].value).c_str(),
                  t.protocol_diameter_cm[k].num_used);
    if (t.method == Method::k3d && t.n_frames_ok > 0) PrintForm(t, m);
    if (t.n_frames_ok > 0) continue;
    // Say why: this tree's first frame of this method.
    for (const FrameRow& r : m.frames)
      if (r.method == t.method && r.tree_id == t.tree_id) {
        std::printf("  %s: no frame could be measured in full; its first frame: %s (%s)\n",
                    ToString(t.method),
                    ToString(r.status),
                    r.detail.c_str());
        break;
      }
  }
}

/// What measuring said: the estimated poses, the frames skipped, the warnings.
void PrintMeasuringNotes(const CaptureMeasurement& m) {
  if (m.odometry)
    std::printf(
        "camera poses estimated from the depth frames (the recording has none): %d of %d "
        "steps by ICP, %d kept the last motion; path %.1f m; the stems moved the estimate by "
        "up to %.2f m\n",
        m.odometry->icp_steps,
        m.odometry->frames - 1,
        m.odometry->kept_steps,
        m.odometry->path_length_m,
        m.odometry->max_stem_correction_m);
  for (const FrameRow& r : m.frames)
    if (r.status == MeasureStatus::kUnreadableFrame && !m.frames.empty() &&
        r.method == m.frames.front().method)
      PrintError(r.detail + " (frame skipped)");
  for (const std::string& w : m.warnings) PrintWarning(w);
}

/// A survey into the database alone: each tree's rows go to the database as soon as the walk
/// has passed it, so memory does not grow with the recording. False, with the error said, when
/// the database fails (the recording is then not in it).
bool MeasureIntoDatabase(const MeasureCliOptions& opt,
                         const Capture& cap,
                         const MeasureOptions& options,
                         const std::function<void(int, int)>& on_progress,
                         const std::function<void(int, int)>& on_odometry,
                         CaptureMeasurement* m) {
  try {
    ResultsDb db = ResultsDb::Open(opt.db);
    db.BeginRecording(opt.capture, cap, OptionsToJson(options));
    *m = MeasureCapture(
        cap,
        options,
        on_progress,
        [&](CaptureMeasurement& part) { db.AddRows(part); },
        on_odometry);
    db.CommitRecording(*m);
    std::printf("wrote the recording's rows to %s\n", opt.db.c_str());
    return true;
  } catch (const DbError& e) {
    PrintError(std::string(e.what()) + " (the recording is not in the database)");
    return false;
  }
}

int RunMeasure(const MeasureCliOptions& opt) {
  MeasureOptions options;
  if (!BuildOptions(opt, &options)) return 2;
  // One recording: its frames are measured by the workers.
  options.threads =
      opt.jobs > 0 ? opt.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (!opt.write_products.empty()) {
    WriteFileAtomic(opt.write_products, BuckingParamsToJson(options.bucking));
    std::printf("wrote %s\n", opt.write_products.c_str());
  }
  Capture cap;
  if (!OpenRecordingOrSay(opt.capture, opt.recording, &cap)) return 1;
  if (opt.upsample && !cap.info.rgb) {
    PrintError(opt.capture + "/capture.json: --upsample needs rgb intrinsics, and there are none");
    return 1;
  }
  const bool show = !opt.quiet && cap.frames.size() > 1;
  const auto on_progress = [&](int done, int total) {
    if (show) PrintProgress("measuring frame", done, total);
  };
  const auto on_odometry = [&](int done, int total) {
    if (show) PrintProgress("camera poses from the depth, frame", done, total);
  };
  const bool stream = !opt.db.empty() && opt.out.empty() && options.all_trees;
  int rc = 0;
  CaptureMeasurement m;
  if (stream) {
    if (!MeasureIntoDatabase(opt, cap, options, on_progress, on_odometry, &m)) return 1;
  } else {
    m = MeasureCapture(cap, options, on_progress, {}, on_odometry);
  }
  PrintMeasuringNotes(m);
  if (!opt.out.empty()) {
    WriteMeasurement(opt.out, opt.capture, m, options);
    std::printf("wrote %s/frames.csv, trees.csv, profiles.csv, logs.csv, results.json%s%s\n",
                opt.out.c_str(),
                m.survey ? ", survey.csv" : "",
                m.stem_models.empty() ? ""
                : m.stem_models.front().in_survey_frame
                    ? " and the stem models stem_<tree>.ply, stand.ply"
                    : " and the stem model stem_<tree>.ply");
  }
  if (m.survey) PrintSurvey(*m.survey);
  if (!opt.db.empty() && !stream) {
    try {
      ResultsDb out_db = ResultsDb::Open(opt.db);
      out_db.WriteRecording(opt.capture, cap, m, OptionsToJson(options));
      std::printf("wrote the recording's rows to %s\n", opt.db.c_str());
    } catch (const DbError& e) {
      PrintError(std::string(e.what()) + " (the recording is not in the database)");
      rc = 1;
    }
  }
  PrintTrees(m);
  return rc;
}

/// "I/N" with 0 <= I < N; false when it is not.
bool ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  try {
    size_t a = 0, b = 0;
    *index = std::stoi(text.substr(0, slash), &a);
    *count = std::stoi(text.substr(slash + 1), &b);
    return a == slash && b == text.size() - slash - 1 && *count >= 1 && *index >= 0 &&
           *index < *count;
  } catch (const std::exception&) {
    return false;
  }
}

/// The inputs of this shard (--shard I/N: every Nth, sorted and without repeats); false,
/// with the error said, when --shard is malformed.
bool ShardInputs(const MeasureCliOptions& opt, std::vector<std::string>* inputs) {
  *inputs = opt.inputs;
  std::sort(inputs->begin(), inputs->end());
  inputs->erase(std::unique(inputs->begin(), inputs->end()), inputs->end());
  if (opt.shard.empty()) return true;
  int index = 0, count = 1;
  if (!ParseShard(opt.shard, &index, &count)) {
    PrintError("--shard \"" + opt.shard + "\": expected I/N with 0 <= I < N (e.g. " +
               "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)");
    return false;
  }
  std::vector<std::string> mine;
  for (size_t k = 0; k < inputs->size(); ++k)
    if (static_cast<int>(k % static_cast<size_t>(count)) == index) mine.push_back((*inputs)[k]);
  *inputs = mine;
  std::printf("shard %d/%d: %zu recording%s\n",
              index,
              count,
              inputs->size(),
              inputs->size() == 1 ? "" : "s");
  return true;
}

/// The output folders under `out`: one per recording, named by its file or folder name (made
/// unique); empty names without --out.
std::vector<std::string> OutputFolders(const std::vector<std::string>& inputs,
                                       const std::string& out) {
  std::vector<std::string> out_dirs(inputs.size());
  if (out.empty()) return out_dirs;
  std::map<std::string, int> used;
  for (size_t k = 0; k < inputs.size(); ++k) {
    std::string name = std::filesystem::path(inputs[k]).filename().string();
    if (name.empty()) name = std::filesystem::path(inputs[k]).parent_path().filename().string();
    const int n = used[name]++;
    out_dirs[k] =
        (std::filesystem::path(out) / (n ? name + "-" + std::to_string(n) : name)).string();
  }
  return out_dirs;
}

/// One recording's result, waiting to be reported in input order.
struct Measured {
  size_t k = 0;
  Capture cap;
  CaptureMeasurement m;
  bool failed = false;
};

/// Several recordings: `--jobs` workers, each measuring whole recordings; the database written
/// in input order; one line per recording; progress on stderr. Whatever one recording throws
/// costs that recording: it is reported and skipped, the others are measured.
class Batch {
 public:
  Batch(const MeasureCliOptions& opt,
        const MeasureOptions& options,
        std::vector<std::string> inputs,
        ResultsDb* db)
      : opt_(opt),
        options_(options),
        inputs_(std::move(inputs)),
        out_dirs_(OutputFolders(inputs_, opt.out)),
        db_(db),
        terminal_(isatty(fileno(stderr)) != 0 && !opt.quiet) {}

  /// A oneTBB pipeline in an arena of `jobs` workers: recordings opened, measured and their
  /// folders written in parallel; the database and the lines written in input order.
  void Run(int jobs) {
    std::thread ticker;  // the progress line on a terminal, four times a second
    if (terminal_)
      ticker = std::thread([this]() {
        while (!finished_) {
          {
            std::lock_guard<std::mutex> lock(mutex_);
            std::fprintf(stderr, "\r\033[K%s", ProgressLine().c_str());
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(250));
        }
      });
    // Only indices travel through the pipeline; each recording's result waits in a slot of
    // ours (at most `jobs` are in flight, so recording k's slot k % jobs is its own until
    // reported).
    std::vector<Measured> slots(static_cast<size_t>(jobs));
    auto slot = [&](size_t k) -> Measured& { return slots[k % static_cast<size_t>(jobs)]; };
    size_t next = 0;
    tbb::task_arena arena(jobs);
    arena.execute([&] {
      tbb::parallel_pipeline(
          static_cast<size_t>(jobs),
          tbb::make_filter<void, size_t>(tbb::filter_mode::serial_in_order,
                                         [&](tbb::flow_control& fc) {
                                           if (next >= inputs_.size()) fc.stop();
                                           return next++;
                                         }) &
              tbb::make_filter<size_t, size_t>(tbb::filter_mode::parallel,
                                               [&](size_t k) {
                                                 slot(k) = MeasureOne(k);
                                                 return k;
                                               }) &
              tbb::make_filter<size_t, void>(tbb::filter_mode::serial_in_order, [&](size_t k) {
                Measured r = std::move(slot(k));
                slot(k) = Measured{};
                ReportOne(r);
              }));
    });
    finished_ = true;
    if (ticker.joinable()) ticker.join();
    if (terminal_) std::fprintf(stderr, "\r\033[K%s\n", ProgressLine().c_str());
  }

  /// The closing line; the exit code.
  int Summary(int jobs) const {
    const double s = Seconds();
    std::printf(
        "measured %zu recording%s (%d failed), %ld frames in %.1f s (%.1f frames/s, %d "
        "workers)%s\n",
        inputs_.size(),
        inputs_.size() == 1 ? "" : "s",
        failed_.load(),
        frames_done_.load(),
        s,
        s > 0 ? static_cast<double>(frames_done_.load()) / s : 0.0,
        jobs,
        db_ ? (", in " + opt_.db).c_str() : "");
    return failed_ > 0 ? 1 : 0;
  }

 private:
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  std::string ProgressLine() const {
    const double s = Seconds();
    const long done = frames_done_.load();
    const int rec = recordings_done_.load();
    const double fps = s > 0 ? static_cast<double>(done) / s : 0.0;
    char eta[32] = "--:--:--";
    if (rec > 0) {
      const double left = s * (static_cast<double>(inputs_.size()) / rec - 1.0);
      const long t = static_cast<long>(left);
      std::snprintf(eta, sizeof(eta), "%02ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    }
    const int width = 24;
    const int fill = static_cast<int>(width * rec / static_cast<double>(inputs_.size()));
    char line[200];
    std::snprintf(line,
                  sizeof(line),
                  "[%s%s] %d/%zu recordings, %ld frames, %.1f frames/s, ETA %s",
                  std::string(static_cast<size_t>(fill), '#').c_str(),
                  std::string(static_cast<size_t>(width - fill), '.').c_str(),
                  rec,
                  inputs_.size(),
                  done,
                  fps,
                  eta);
    return std::string(line);
  }

  void SayFailure(const std::string& in, const std::string& why) {
    ++failed_;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!why.empty()) PrintError(in + ": " + why + " (skipped)");
  }

  Measured MeasureOne(size_t k) {
    Measured r;
    r.k = k;
    const std::string& in = inputs_[k];
    try {
      bool opened;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        opened = OpenRecordingOrSay(in, opt_.recording, &r.cap);
      }
      if (!opened) throw std::runtime_error("");
      frames_total_ += static_cast<long>(r.cap.frames.size());
      int last = 0;
      r.m = MeasureCapture(r.cap, options_, [&](int done, int) {
        frames_done_ += done - last;
        last = done;
      });
      if (!out_dirs_[k].empty()) WriteMeasurement(out_dirs_[k], in, r.m, options_);
    } catch (const std::exception& e) {
      r.failed = true;
      SayFailure(in, e.what());
    } catch (...) {
      r.failed = true;
      SayFailure(in, "an exception of unknown type");
    }
    return r;
  }

  /// The recording's line: its frames, how many are ok, and each tree's DBH.
  static std::string SummaryLine(const std::string& in, const Measured& r) {
    int ok = 0;
    for (const FrameRow& row : r.m.frames) ok += row.status == MeasureStatus::kOk;
    std::string trees;
    for (const TreeRow& t : r.m.trees)
      trees += " " + t.tree_id + " (" + ToString(t.method) + ") DBH " +
               Cm(t.Get(Quantity::kDbh).value) + " cm;";
    return in + ": " + std::to_string(r.cap.frames.size()) + " frames, " + std::to_string(ok) +
           " ok;" + trees;
  }

  void ReportOne(Measured& r) {
    const std::string& in = inputs_[r.k];
    std::string summary;
    if (!r.failed) {
      try {
        if (db_) {
          std::lock_guard<std::mutex> lock(mutex_);
          db_->WriteRecording(in, r.cap, r.m, OptionsToJson(options_));
        }
        summary = SummaryLine(in, r);
      } catch (const std::exception& e) {
        SayFailure(in, e.what());
      } catch (...) {
        SayFailure(in, "an exception of unknown type");
      }
    }
    ++recordings_done_;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!summary.empty()) {
      if (terminal_) std::fprintf(stderr, "\r\033[K");
      std::printf("%s\n", summary.c_str());
      std::fflush(stdout);
    }
    if (!opt_.quiet && !terminal_) std::fprintf(stderr, "%s\n", ProgressLine().c_str());
  }

  const MeasureCliOptions& opt_;
  const MeasureOptions& options_;
  const std::vector<std::string> inputs_;
  const std::vector<std::string> out_dirs_;
  ResultsDb* const db_;
  const bool terminal_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;  // stdout, stderr, the database
  std::atomic<long> frames_done_{0}, frames_total_{0};
  std::atomic<int> recordings_done_{0}, failed_{0};
  std::atomic<bool> finished_{false};
};

int RunBatch(const MeasureCliOptions& opt) {
  MeasureOptions options;
  if (!BuildOptions(opt, &options)) return 2;
  std::vector<std::string> inputs;
  if (!ShardInputs(opt, &inputs)) return 2;
  if (inputs.empty()) return 0;
  std::unique_ptr<ResultsDb> db;
  if (!opt.db.empty()) {
    try {
      db = std::make_unique<ResultsDb>(ResultsDb::Open(opt.db));
    } catch (const DbError& e) {
      PrintError(e.what());
      return 1;
    }
  }
  const int jobs = std::max(
      1,
      std::min<int>(opt.jobs > 0
                        ? opt.jobs
                        : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
                    static_cast<int>(inputs.size())));
  Batch batch(opt, options, std::move(inputs), db.get());
  batch.Run(jobs);
  return batch.Summary(jobs);
}

}  // namespace

void AddMeasureCommand(CLI::App& app) {
  auto opt = std::make_shared<MeasureCliOptions>();
  CLI::App* cmd = app.add_subcommand("measure", "Measure the stem diameters in a capture");
  cmd->add_option("inputs",
                  opt->inputs,
                  "Capture folders or recordings (bags, rosbag2, MCAP, Stray Scanner, TUM); "
                  "several are measured by a pool of workers")
      ->required();
  cmd->add_option(
         "--jobs",
         opt->jobs,
         "Workers: recordings at once, or one recording's frames at once (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--shard",
                  opt->shard,
                  "I/N: measure only every Nth of the sorted inputs, from the Ith (0-based; for a "
                  "scheduler's job array, e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)");
  cmd->add_option(
      "--out",
      opt->out,
      "Write frames.csv, trees.csv, profiles.csv, logs.csv, results.json and stem_<tree>.ply here");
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
  cmd->add_flag("--all-trees",
                opt->all_trees,
                "Measure every stem in view, tracked across frames by position in the world "
                "(by the recording's camera poses, or by poses estimated from the depth "
                "frames), numbered in walking order");
  cmd->add_flag("--no-odometry",
                opt->no_odometry,
                "--all-trees on a recording without camera poses: track in the camera frame "
                "instead of estimating the poses from the depth frames");
  cmd->add_option("--tags",
                  opt->tags,
                  "--all-trees: the trees' tags, one per line in walking order, or a CSV with "
                  "columns tag,x_m,y_m (positions in the poses' frame)");
  cmd->add_option("--area", opt->area_ha, "--all-trees: the plot's area, hectares (stems/ha)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--origin",
                  opt->origin,
                  "--all-trees: LAT,LON (WGS 84) of the poses' origin, for latitude and longitude "
                  "and the GeoPackage trees.gpkg")
      ->delimiter(',')
      ->expected(2);
  cmd->add_option("--heading",
                  opt->heading_deg,
                  "--all-trees with --origin: compass bearing of the poses' x axis, degrees");
  cmd->add_option("--gps",
                  opt->gps,
                  "--all-trees: a GPS track (CSV with columns timestamp_s,latitude_deg,"
                  "longitude_deg on the recording's clock): latitude and longitude from the "
                  "camera's path fitted to it, and the GeoPackage trees.gpkg");
  cmd->add_option("--products",
                  opt->products,
                  "Log products for the bucking plans (JSON; see --write-products). Default: a "
                  "2.4 m sawlog, a 1.2-2.1 m short sawlog and 1.2-3.6 m pulpwood");
  cmd->add_option("--write-products",
                  opt->write_products,
                  "Write the log products in use to this file, as a start for your own");
  cmd->add_option("--db",
                  opt->db,
                  "Also write the recording's rows to this results database (SQLite; created when "
                  "missing; a re-run replaces the recording's earlier rows)");
  cmd->add_option("--volume-formula",
                  opt->volume_formula,
                  "Section volume formula: smalian (default), huber or newton");
  cmd->add_option("--fixed-log-length",
                  opt->fixed_log_length_m,
                  "Length of the fixed logs each plan is compared with, m (default 2.4)")
      ->check(CLI::PositiveNumber);
  AddRecordingOptions(cmd, &opt->recording);
  OnRun(cmd, [opt]() {
    if (opt->inputs.size() == 1 && opt->shard.empty()) {
      MeasureCliOptions one = *opt;
      one.capture = opt->inputs.front();
      return RunMeasure(one);
    }
    return RunBatch(*opt);
  });
}

}  // namespace forsense3d::tools
