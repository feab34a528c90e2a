// The method options `measure` and `compare` share.
#include <CLI/CLI.hpp>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "forsense3d/measure/chord.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d::tools {

void AddMethodOptions(CLI::App* cmd, MethodCliOptions* opt) {
  cmd->add_option("--model", opt->model, "3d LUT forward model: ray (default) or paper");
  cmd->add_option(
         "--dbh-height",
         opt->dbh_height_m,
         "Height of the middle section, m (default 1.4; 1.3 where references are at 1.3 m)")
      ->check(CLI::Range(0.5, 2.5));
  cmd->add_option("--heights",
                  opt->heights,
                  "3d: also measure sections at these heights (m, comma-separated: a protocol's, "
                  "e.g. 0.3,1.3), beside 0.3, DBH and 2.7 m");
  cmd->add_option("--2d-max-gap-px",
                  opt->max_gap_2d_px,
                  "2d: bridge dropout gaps up to this many pixels in a stem row (default 0, "
                  "the paper's strictly continuous run)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--2d-reject-cut",
                opt->reject_cut_2d,
                "2d: reject rows whose stem run reaches the edge of the searched columns "
                "(the paper measures them)");
}

void SetDbhHeight(double height_m, MeasureOptions* options) {
  options->frame.section_heights_m[1] = height_m;
  options->method_2d.heights_m[1] = height_m;
}

bool ApplyMethodOptions(const std::string& command,
                        const MethodCliOptions& opt,
                        MeasureOptions* options) {
  try {
    options->methods = ParseMethodSelection(opt.method);
  } catch (const std::invalid_argument& e) {
    PrintError(command + ": --method: " + e.what());
    return false;
  }
  options->frame.section.model = ParseChordModel(opt.model);
  options->frame.section.lut_cache_dir = ChordLut::DefaultCacheDir();
  options->frame.protocol_heights_m.clear();
  if (!opt.heights.empty()) {
    std::stringstream list(opt.heights);
    std::string item;
    while (std::getline(list, item, ',')) {
      size_t used = 0;
      double h = 0.0;
      try {
        h = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size() || !(h > 0.0 && h <= 30.0)) {
        PrintError(command + ": --heights: \"" + item +
                   "\" is not a height in metres (0 < H <= 30)");
        return false;
      }
      options->frame.protocol_heights_m.push_back(h);
    }
  }
  options->method_2d.max_gap_px = opt.max_gap_2d_px;
  options->method_2d.reject_cut_runs = opt.reject_cut_2d;
  SetDbhHeight(opt.dbh_height_m, options);
  return true;
}

}  // namespace forsense3d::tools
