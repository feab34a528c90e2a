// forsense3d db merge OUT IN... | db info FILE: the results database (results/results_db.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "forsense3d/results/results_db.hpp"

namespace forsense3d::tools {
namespace {

struct DbCliOptions {
  std::string out;
  std::vector<std::string> inputs;
  std::string file;
};

int RunMerge(const DbCliOptions& opt) {
  try {
    ResultsDb db = ResultsDb::Open(opt.out);
    for (const std::string& in : opt.inputs) {
      db.Merge(in);
      std::printf("merged %s\n", in.c_str());
    }
    std::string why;
    if (!db.Consistent(&why)) {
      PrintError(opt.out + ": not consistent after the merge: " + why);
      return 1;
    }
    std::printf("%s: %zu recordings\n", opt.out.c_str(), db.Recordings().size());
  } catch (const DbError& e) {
    PrintError(e.what());
    return 1;
  }
  return 0;
}

int RunDbInfo(const DbCliOptions& opt) {
  try {
    const ResultsDb db = ResultsDb::Open(opt.file);
    const std::vector<DbRecording> recs = db.Recordings();
    std::printf(
        "%-8s %8s %8s %6s %9s  %s\n", "format", "frames", "rows", "trees", "profiles", "recording");
    for (const DbRecording& r : recs)
      std::printf("%-8.8s %8d %8d %6d %9d  %s\n",
                  r.format.c_str(),
                  r.num_frames,
                  r.num_measurements,
                  r.num_trees,
                  r.num_profiles,
                  r.path.c_str());
    std::string why;
    const bool ok = db.Consistent(&why);
    std::printf("%zu recordings; %s\n",
                recs.size(),
                ok ? "consistent" : ("NOT consistent: " + why).c_str());
    return ok ? 0 : 1;
  } catch (const DbError& e) {
    PrintError(e.what());
    return 1;
  }
}

}  // namespace

void AddDbCommand(CLI::App& app) {
  auto opt = std::make_shared<DbCliOptions>();
  CLI::App* db = app.add_subcommand("db", "The results database (SQLite): merge shards, describe");
  db->require_subcommand(1);
  CLI::App* merge = db->add_subcommand(
      "merge",
      "Merge databases (the shards of a survey) into OUT; a recording in several keeps "
      "the last one's rows");
  merge->add_option("out", opt->out, "The database to merge into (created when missing)")
      ->required();
  merge->add_option("inputs", opt->inputs, "The databases to merge")->required();
  OnRun(merge, [opt]() { return RunMerge(*opt); });
  CLI::App* info = db->add_subcommand("info", "List a database's recordings and check it");
  info->add_option("file", opt->file, "The database")->required()->check(CLI::ExistingFile);
  OnRun(info, [opt]() { return RunDbInfo(*opt); });
}

}  // namespace forsense3d::tools
