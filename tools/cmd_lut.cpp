// forsense3d lut --query D_TILDE_CM P_TILDE_CM: the chord lookup table by hand.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "commands.hpp"
#include "forsense3d/measure/chord.hpp"

namespace forsense3d::tools {
namespace {

struct LutOptions {
  std::vector<double> query;
  std::string model = "ray";
  bool info = false;
};

int RunLut(const LutOptions& opt) {
  const ChordModel model = ParseChordModel(opt.model);
  const auto t0 = std::chrono::steady_clock::now();
  const ChordLut& lut = ChordLut::Default(model, ChordLut::DefaultCacheDir());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (opt.info || opt.query.empty()) {
    const ChordLutParams& p = lut.params();
    std::printf(
        "model %s: d %.1f-%.1f cm (m1 %d), p %.1f-%.1f cm (n1 %d); table %d x %d over "
        "d~ %.2f-%.2f cm, p~ %.2f-%.2f cm; built in %.0f ms\n",
        ToString(model),
        p.d_min_cm,
        p.d_max_cm,
        p.m1,
        p.p_min_cm,
        p.p_max_cm,
        p.n1,
        p.m2,
        p.n2,
        lut.d_tilde_min(),
        lut.d_tilde_max(),
        lut.p_tilde_min(),
        lut.p_tilde_max(),
        ms);
  }
  if (opt.query.empty()) return 0;
  const double dt = opt.query[0], pt = opt.query[1];
  const ChordLutQuery q = lut.Query(dt, pt);
  if (!q.in_range) {
    PrintError("lut: d~ = " + std::to_string(dt) + " cm, p~ = " + std::to_string(pt) +
               " cm is outside the table");
    return 1;
  }
  const ChordObservation exact = InvertChordExact(dt, pt, model);
  std::printf("%.2f\n", q.d_cm);
  std::fprintf(stderr,
               "d = %.3f cm from the LUT (%s model); exact inversion %.3f cm, p = %.2f cm\n",
               q.d_cm,
               ToString(model),
               exact.d_tilde,
               exact.p_tilde);
  return 0;
}

}  // namespace

void AddLutCommand(CLI::App& app) {
  auto opt = std::make_shared<LutOptions>();
  CLI::App* cmd = app.add_subcommand(
      "lut",
      "Query the chord lookup table (Xiang, Fei and Zhang, Sensors 2025, 25, 5060, Table 1)");
  cmd->add_option("--query", opt->query, "D_TILDE_CM P_TILDE_CM")->expected(2);
  cmd->add_option("--model", opt->model, "ray (default) or paper");
  cmd->add_flag("--info", opt->info, "Describe the table");
  OnRun(cmd, [opt]() { return RunLut(*opt); });
}

}  // namespace forsense3d::tools
