// forsense3d report RESULTS_DIR --out report.html: a survey's report (viz/survey_report.hpp)
// from what `measure --out` wrote, with each tree's pictures from a pictures folder.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "drawing.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/text.hpp"
#include "forsense3d/results/results_db.hpp"
#include "forsense3d/results/results_io.hpp"

namespace forsense3d::tools {
namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string results, out, pictures, title, recording;
};

/// A results database's recording (`recording`, or its only one): its trees and survey.
void ReadFromDatabase(const ReportOptions& opt, viz::SurveyReportInput& in) {
  const ResultsDb db = ResultsDb::Open(opt.results);
  std::string recording = opt.recording;
  if (recording.empty()) {
    const std::vector<DbRecording> all = db.Recordings();
    if (all.size() != 1) {
      std::string list;
      for (const DbRecording& r : all) list += "\n  " + r.path;
      throw std::invalid_argument(opt.results + " holds " + std::to_string(all.size()) +
                                  " recordings: name one with --recording" + list);
    }
    recording = all.front().path;
  }
  in.source = "Measured from " + recording + " (" + opt.results + ")";
  in.trees = ParseTreesCsv(db.TableCsv("trees", recording), opt.results + ": trees");
  const std::vector<std::vector<std::string>> survey = ParseCsv(db.TableCsv("survey", recording));
  if (survey.size() > 1) in.survey_table = survey;
}

/// A results folder: trees.csv, survey.csv where there is one, results.json's capture.
void ReadFromFolder(const ReportOptions& opt, viz::SurveyReportInput& in) {
  const fs::path dir(opt.results);
  std::string capture;
  ReadMeasurementResults((dir / "results.json").string(), &capture);
  in.source = "Measured from " + capture + " (" + opt.results + ")";
  in.trees = ReadTreesCsv((dir / "trees.csv").string());
  if (const auto survey = ReadFileIfPresent((dir / "survey.csv").string()))
    in.survey_table = ParseCsv(*survey);
}

/// Each tree's pictures: PICTURES/<tree id>/*.png (profile.png and scene_3d.png first), for the
/// trees of the table.
void AddPictures(const std::string& dir, viz::SurveyReportInput& in) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (const TreeRow& t : in.trees) {
    const fs::path tree_dir = fs::path(dir) / t.tree_id;
    if (!fs::is_directory(tree_dir, ec) || in.pictures.count(t.tree_id)) continue;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(tree_dir, ec))
      if (e.path().extension() == ".png") names.push_back(e.path().filename().string());
    auto rank = [](const std::string& n) {
      return n == "profile.png" ? 0 : n == "scene_3d.png" ? 1 : 2;
    };
    std::sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
      return rank(a) != rank(b) ? rank(a) < rank(b) : a < b;
    });
    for (const std::string& n : names)
      in.pictures[t.tree_id].emplace_back(n, ReadFileWhole((tree_dir / n).string()));
  }
}

int RunReport(const ReportOptions& opt) {
  viz::SurveyReportInput in;
  int pictures = 0;
  try {
    const fs::path dir(opt.results);
    std::error_code ec;
    const bool folder = fs::is_directory(dir, ec);
    if (folder)
      ReadFromFolder(opt, in);
    else if (fs::is_regular_file(dir, ec))
      ReadFromDatabase(opt, in);
    else
      throw CaptureError(opt.results,
                         "no such results folder (measure --out DIR) or database (measure --db)");
    if (!opt.title.empty()) in.title = opt.title;
    if (!opt.pictures.empty() || folder)
      AddPictures(opt.pictures.empty() ? (dir / "pictures").string() : opt.pictures, in);
    for (const auto& [id, files] : in.pictures) pictures += static_cast<int>(files.size());
    WriteFileAtomic(opt.out, LoadDrawing().survey_report_html(in));
  } catch (const std::exception& e) {
    PrintError(e.what());
    return 1;
  }
  std::printf("wrote %s: %zu trees, %d pictures\n", opt.out.c_str(), in.trees.size(), pictures);
  return 0;
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto opt = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "A survey's report: one self-contained HTML file with the stand's figures, a sortable "
      "tree table, a map, histograms and each tree's pictures");
  cmd->add_option("results",
                  opt->results,
                  "A results folder (measure --out DIR) or database (measure --db FILE)")
      ->required();
  cmd->add_option("--recording",
                  opt->recording,
                  "A database's recording, by its path (db info lists them); default: its only "
                  "one");
  cmd->add_option("--out", opt->out, "The HTML file to write")->required();
  cmd->add_option("--pictures",
                  opt->pictures,
                  "Each tree's pictures, DIR/<tree id>/*.png (render --out DIR/<tree id>); "
                  "default: RESULTS/pictures");
  cmd->add_option("--title", opt->title, "The report's title (default: forsense3d survey)");
  OnRun(cmd, [opt]() { return RunReport(*opt); });
}

}  // namespace forsense3d::tools
