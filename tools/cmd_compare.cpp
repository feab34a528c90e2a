// forsense3d compare CAPTURE... --out DIR: accuracy of every method against truth.json.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "drawing.hpp"
#include "forsense3d/eval/compare.hpp"
#include "forsense3d/eval/compare_report.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d::tools {
namespace {

namespace fs = std::filesystem;

struct CompareCliOptions {
  std::vector<std::string> inputs;
  std::string out;
  MethodCliOptions methods{"all"};
  bool quiet = false;
  bool no_plots = false;
};

/// One thing to compare: a capture to measure, or an earlier measure output to read.
struct Input {
  std::string capture;  ///< capture folder
  std::string results;  ///< results.json of an earlier `measure`; empty to measure now
};

/// Expands the command-line inputs: a capture, a recording file (its truth in
/// PATH.truth.json), a measure output, or a folder of captures (such as `synth --suite`
/// writes). Returns false after printing an error.
bool Expand(const std::string& path, std::vector<Input>* out) {
  if (fs::exists(fs::path(path) / "capture.json") || fs::is_regular_file(path)) {
    out->push_back({path, ""});
    return true;
  }
  if (fs::exists(fs::path(path) / "results.json")) {
    out->push_back({"", (fs::path(path) / "results.json").string()});
    return true;
  }
  if (fs::exists(fs::path(path) / "suite.json")) {
    // A suite: exactly the captures its index lists (not stale ones left in the folder).
    const std::string index = (fs::path(path) / "suite.json").string();
    std::string text;
    if (!ReadTextFile(index, index, &text)) return false;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      PrintError(index + ": not valid JSON: " + e.what());
      return false;
    }
    if (!j.contains("captures") || !j["captures"].is_array()) {
      PrintError(index + ": has no \"captures\" list");
      return false;
    }
    for (const auto& name : j["captures"])
      if (name.is_string())
        out->push_back({(fs::path(path) / name.get<std::string>()).string(), ""});
    return true;
  }
  if (fs::is_directory(path)) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_directory() && fs::exists(e.path() / "capture.json"))
        found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    for (const std::string& f : found) out->push_back({f, ""});
    if (!found.empty()) return true;
  }
  PrintError(path +
             ": neither a capture (capture.json), a recording, a measure output (results.json) "
             "nor a "
             "folder of captures");
  return false;
}

/// The input's capture, truth and (for an earlier measure output) measurement; false, with
/// the reason said, when it cannot be compared.
bool OpenForComparison(const Input& in, CaptureForComparison* c) {
  std::string capture_path = in.capture;
  try {
    if (!in.results.empty()) c->measurement = ReadMeasurementResults(in.results, &capture_path);
    if (capture_path.empty()) {
      PrintError(in.results + ": names no capture (skipped)");
      return false;
    }
    c->capture = OpenRecording(capture_path);
    if (c->capture.truth_path.empty()) {
      PrintError(capture_path + ": has no truth.json (skipped)");
      return false;
    }
    c->truth = ReadTruth(c->capture.truth_path);
  } catch (const CaptureError& e) {
    PrintError(std::string(e.what()) + " (skipped)");
    return false;
  }
  c->name = capture_path;
  return true;
}

/// A folder name under DIR/measure for the capture: its own name, made unique.
std::string MeasureFolderName(const std::string& capture_path,
                              std::map<std::string, int>* used_names) {
  std::string name = fs::path(capture_path).filename().string();
  if (name.empty()) name = fs::path(capture_path).parent_path().filename().string();
  if ((*used_names)[name]++ > 0) {
    const std::string base = name;
    for (int k = (*used_names)[base]; used_names->count(name); ++k)
      name = base + "-" + std::to_string(k);
    (*used_names)[name] = 1;
  }
  return name;
}

/// Measures the capture now, DBH where its reference measured it (1.3 m for some references),
/// and keeps the measurement under DIR/measure so that a later compare can read it back.
void MeasureForComparison(const CompareCliOptions& opt,
                          const MeasureOptions& options,
                          std::map<std::string, int>* used_names,
                          CaptureForComparison* c) {
  MeasureOptions here = options;
  const TreeTruth* t = c->truth.trees.empty() ? nullptr : &c->truth.trees.front();
  if (t && std::isfinite(t->dbh_height_m) && opt.methods.dbh_height_m == 1.4)
    SetDbhHeight(t->dbh_height_m, &here);
  c->measurement = MeasureCapture(c->capture, here);
  for (const FrameRow& r : c->measurement.frames)
    if (r.status == MeasureStatus::kUnreadableFrame &&
        r.method == c->measurement.frames.front().method)
      PrintError(r.detail + " (frame skipped)");
  WriteMeasurement(
      (fs::path(opt.out) / "measure" / MeasureFolderName(c->name, used_names)).string(),
      c->name,
      c->measurement,
      here);
}

/// DIR/accuracy.csv, matched.csv and report.md, and the tables printed.
void WriteReports(const Comparison& cmp,
                  const std::vector<CaptureForComparison>& captures,
                  int skipped,
                  const std::string& out) {
  const std::string tables = FormatComparisonTables(cmp);
  int frames = 0;
  for (const CaptureForComparison& c : captures)
    frames += static_cast<int>(c.capture.frames.size());
  char head[256];
  std::snprintf(head,
                sizeof(head),
                "# forsense3d compare: %zu captures, %d frames%s\n",
                captures.size(),
                frames,
                skipped ? (", " + std::to_string(skipped) + " inputs skipped").c_str() : "");
  WriteFileAtomic((fs::path(out) / "accuracy.csv").string(), AccuracyCsv(cmp));
  WriteFileAtomic((fs::path(out) / "matched.csv").string(), MatchedCsv(cmp));
  WriteFileAtomic((fs::path(out) / "report.md").string(), std::string(head) + tables);
  std::printf(
      "%s%s\nwrote %s/accuracy.csv, matched.csv, report.md\n", head, tables.c_str(), out.c_str());
}

/// DIR/plots, offscreen (a display started where there is none).
void WritePlots(const Comparison& cmp, const std::string& out) {
  const viz::DisplayStatus display = LoadDrawing().ensure_display();
  if (!display.ok) {
    PrintError("compare: no plots: " + display.message);
    return;
  }
  const viz::ComparePlotsResult plots =
      LoadDrawing().write_compare_plots(cmp, (fs::path(out) / "plots").string());
  std::printf("wrote %zu plots to %s/plots in %.1f s\n",
              plots.plots.size(),
              out.c_str(),
              plots.time_ms / 1000.0);
}

int RunCompare(const CompareCliOptions& opt) {
  MeasureOptions options;
  if (!ApplyMethodOptions("compare", opt.methods, &options)) return 2;
  std::vector<Input> inputs;
  for (const std::string& p : opt.inputs)
    if (!Expand(p, &inputs)) return 1;
  const bool method_flags = opt.methods.model != "ray" || opt.methods.max_gap_2d_px != 0 ||
                            opt.methods.reject_cut_2d || opt.methods.method != "all";
  if (method_flags && std::any_of(inputs.begin(), inputs.end(), [](const Input& in) {
        return !in.results.empty();
      }))
    std::fprintf(stderr,
                 "forsense3d: note: earlier measure outputs are compared as they were measured; "
                 "--method, --model and the 2d options apply only to captures measured now\n");
  std::vector<CaptureForComparison> captures;
  std::map<std::string, int> used_names;
  int skipped = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    CaptureForComparison c;
    if (!OpenForComparison(inputs[i], &c)) {
      ++skipped;
      continue;
    }
    if (inputs[i].results.empty()) MeasureForComparison(opt, options, &used_names, &c);
    captures.push_back(std::move(c));
    if (!opt.quiet)
      PrintProgress("compared capture", static_cast<long>(i + 1), static_cast<long>(inputs.size()));
  }
  if (captures.empty()) {
    PrintError("compare: no capture with truth.json to compare");
    return 1;
  }
  const Comparison cmp = CompareWithTruth(captures);
  WriteReports(cmp, captures, skipped, opt.out);
  if (!opt.no_plots) WritePlots(cmp, opt.out);
  return 0;
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto opt = std::make_shared<CompareCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Accuracy of the methods against truth.json, per height, distance and tilt");
  cmd->add_option("inputs",
                  opt->inputs,
                  "Captures with truth.json, folders of captures (synth --suite), or earlier "
                  "measure outputs (folders with results.json)")
      ->required();
  cmd->add_option("--out", opt->out, "Write accuracy.csv, matched.csv, report.md and measure/ here")
      ->required();
  cmd->add_option(
      "--method", opt->methods.method, "all (default), 2d or 3d: the methods to measure with");
  AddMethodOptions(cmd, &opt->methods);
  cmd->add_flag("--quiet", opt->quiet, "No progress output");
  cmd->add_flag("--no-plots", opt->no_plots, "Do not draw DIR/plots/*.png");
  OnRun(cmd, [opt]() { return RunCompare(*opt); });
}

}  // namespace forsense3d::tools
