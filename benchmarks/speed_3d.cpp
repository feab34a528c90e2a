// Speed of the per-frame point-cloud pipeline, with a per-stage breakdown, on one core.
//
//   build/benchmarks/speed_3d [--repeats N] [--frame d455|iphone|both] [--no-pcl]
//       [--baseline OTHER/speed_3d [--rounds 3]]
//
// Frames: a noisy D455 848x480 frame (preset d455-single) and an iPhone frame upsampled to
// 1920x1440 (preset iphone-single). In the same run, the stock PCL way on the same 848x480
// cloud (KD-tree normal estimation and SACSegmentation on the unorganised cloud) is timed,
// and the ratio printed. With --baseline, another build's speed_3d (the code before a change) runs
// alternately with this one, `rounds` times, and its stage medians are printed beside these.
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "forsense3d/core/allocator.hpp"
#include "forsense3d/core/robust_stats.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/presets.hpp"

using namespace forsense3d;
using Clock = std::chrono::steady_clock;

namespace {

struct Frame {
  DepthImage depth;
  Intrinsics intrinsics;
  std::optional<Intrinsics> rgb;
  Eigen::Vector3d gravity;
};

Frame Render(const char* preset) {
  const synth::CaptureSynthesizer s(synth::ParseSceneJson(synth::ScenePresetByName(preset).json));
  const synth::SyntheticFrame f = s.RenderFrame(0);
  return {f.depth, s.intrinsics(), s.sensor().rgb, f.gravity_in_camera};
}

struct StageTimes {
  std::vector<double> lift, normals, gravity, ground, trunk, orient, sections, profile, total;
  MeasureStatus status = MeasureStatus::kNotRun;

  void Add(const FrameTimings& t) {
    lift.push_back(t.lift_ms);
    normals.push_back(t.normals_ms);
    gravity.push_back(t.gravity_ms);
    ground.push_back(t.ground_ms);
    trunk.push_back(t.trunk_ms);
    orient.push_back(t.orientation_ms);
    sections.push_back(t.sections_ms);
    profile.push_back(t.profile_ms);
    total.push_back(t.total_ms);
  }
  std::vector<double> Medians() const {
    std::vector<double> out;
    for (const auto* v :
         {&lift, &normals, &gravity, &ground, &trunk, &orient, &sections, &profile, &total})
      out.push_back(v->empty() ? 0.0 : UpperMedian(*v));
    return out;
  }
};

/// `repeats` timed runs (after two warm-ups: first-touch page faults, the LUT build). Each is
/// handed its frame as the command line and the walk-bys hand theirs over once decoded (moved
/// in): the copy made here stands in for the decoding, which is not timed.
void Time(const Frame& f, const FrameParams& params, int repeats, StageTimes* times) {
  for (int i = 0; i < repeats + 2; ++i) {
    DepthImage decoded = f.depth;
    const FrameMeasurement m =
        MeasureFrame(std::move(decoded), f.intrinsics, f.gravity, params, f.rgb);
    times->status = m.status;
    if (i >= 2) times->Add(m.timings);
  }
}

constexpr const char* kHeader =
    "| lift | normals | gravity+classes | ground region+plane | trunk | orientation | "
    "3 sections | stem profile | total |";

void PrintRow(const char* label, const std::vector<double>& ms) {
  std::printf("|%s", label);
  for (const double v : ms) std::printf(" %.2f |", v);
  std::printf("\n");
}

/// The baseline's stage medians per frame, parsed from its printed tables (one numeric row per
/// frame, in order: D455, then iPhone). Empty when it printed none.
std::vector<std::vector<double>> RunBaseline(const std::string& exe, int repeats) {
  const std::string command = exe + " --repeats " + std::to_string(repeats) + " 2>/dev/null";
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {};
  std::vector<std::vector<double>> rows;
  char line[4096];
  while (std::fgets(line, sizeof line, pipe)) {
    if (line[0] != '|') continue;
    std::vector<double> row;
    const char* p = line + 1;
    while (*p) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) break;
      row.push_back(v);
      p = end;
      while (*p == ' ' || *p == '|') ++p;
    }
    if (row.size() == 9) rows.push_back(row);
    if (rows.size() == 2) break;
  }
  while (std::fgets(line, sizeof line, pipe)) {
  }
  pclose(pipe);
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Per-frame speed of the point-cloud pipeline"};
  int repeats = 15, rounds = 3;
  std::string frames = "both", baseline;
  bool pcl = true;
  app.add_option("--repeats", repeats, "Timed runs per frame (per round with --baseline)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--frame", frames, "Which frame: d455, iphone or both")
      ->check(CLI::IsMember({"d455", "iphone", "both"}));
  app.add_option("--baseline",
                 baseline,
                 "Another build's speed_3d (e.g. the code before a change), run alternately "
                 "with this one, its stage medians printed beside these");
  app.add_option("--rounds", rounds, "Alternations with --baseline")->check(CLI::Range(1, 100));
  app.add_flag("!--no-pcl", pcl, "Skip the stock PCL comparison");
  CLI11_PARSE(app, argc, argv);
  // Keep freed frame buffers in the heap for the next frame instead of returning them to the
  // kernel: on this machine a first touch of fresh pages costs more than the arithmetic. The
  // forsense3d command line does the same.
  KeepFrameBuffersAllocated();

  const bool want_d455 = frames != "iphone", want_iphone = frames != "d455";
  const Frame d455 = Render("d455-single");
  const Frame iphone = Render("iphone-single");
  FrameParams up;
  up.upsample_to_rgb = true;
  StageTimes mine[2];
  std::vector<std::vector<double>> theirs[2];  // per frame, one row of medians per round
  for (int round = 0; round < (baseline.empty() ? 1 : rounds); ++round) {
    if (!baseline.empty()) {
      const std::vector<std::vector<double>> rows = RunBaseline(baseline, repeats);
      if (rows.size() != 2) {
        std::fprintf(stderr, "speed_3d: %s printed no stage tables\n", baseline.c_str());
        return 2;
      }
      theirs[0].push_back(rows[0]);
      theirs[1].push_back(rows[1]);
    }
    if (want_d455) Time(d455, FrameParams{}, repeats, &mine[0]);
    if (want_iphone) Time(iphone, up, repeats, &mine[1]);
  }
  const char* names[2] = {"D455 848x480", "iPhone 256x192 upsampled to 1920x1440"};
  double total_ms[2] = {0.0, 0.0};
  for (int f = 0; f < 2; ++f) {
    if (f == 0 ? !want_d455 : !want_iphone) continue;
    const std::vector<double> med = mine[f].Medians();
    total_ms[f] = med.back();
    std::printf("\n%s (status %s), median of %zu runs, ms:\n",
                names[f],
                ToString(mine[f].status),
                mine[f].total.size());
    if (baseline.empty()) {
      std::printf("%s\n|---|---|---|---|---|---|---|---|---|\n", kHeader);
      PrintRow("", med);
      continue;
    }
    // The baseline's figure per stage: the median of its rounds' medians.
    std::vector<double> base(9, 0.0), ratio(9, 0.0);
    for (size_t s = 0; s < 9; ++s) {
      std::vector<double> v;
      for (const std::vector<double>& row : theirs[f]) v.push_back(row[s]);
      base[s] = UpperMedian(v);
      ratio[s] = med[s] > 0.0 ? base[s] / med[s] : 0.0;
    }
    std::printf("| build %s\n|---|---|---|---|---|---|---|---|---|---|\n", kHeader);
    PrintRow(" this |", med);
    PrintRow(" baseline |", base);
    PrintRow(" speedup (x) |", ratio);
  }
  if (!pcl || !want_d455) {
    std::printf(
        "\nTargets: 848x480 at most 3 ms: %s (%.2f ms); 1920x1440 at most 20 ms: %s "
        "(%.2f ms)\n",
        !want_d455           ? "not run"
        : total_ms[0] <= 3.0 ? "met"
                             : "MISSED",
        total_ms[0],
        !want_iphone          ? "not run"
        : total_ms[1] <= 20.0 ? "met"
                              : "MISSED",
        total_ms[1]);
    return 0;
  }
  const double d455_ms = total_ms[0], iphone_ms = total_ms[1];

  // The stock PCL way on the same D455 frame: KD-tree normals and RANSAC on the unorganised
  // cloud of all valid points.
  const OrganisedCloud cloud = LiftToCloud(d455.depth, d455.intrinsics);
  pcl::PointCloud<pcl::PointXYZ>::Ptr pc(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Eigen::Vector3f& p : cloud.points_in_camera)
    if (p.allFinite()) pc->points.emplace_back(p.x(), p.y(), p.z());
  pc->width = static_cast<uint32_t>(pc->points.size());
  pc->height = 1;
  std::vector<double> pcl_normals, pcl_sac;
  for (int i = 0; i < std::max(3, repeats / 5); ++i) {
    const auto t0 = Clock::now();
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    ne.setInputCloud(pc);
    ne.setSearchMethod(tree);
    ne.setKSearch(16);
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    const auto t1 = Clock::now();
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.04);
    seg.setMaxIterations(300);
    seg.setInputCloud(pc);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeffs;
    seg.segment(inliers, coeffs);
    const auto t2 = Clock::now();
    pcl_normals.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    pcl_sac.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
  }
  const double pcl_total = UpperMedian(pcl_normals) + UpperMedian(pcl_sac);
  std::printf(
      "\nStock PCL on the same D455 frame (%zu points): KD-tree normals (k = 16) %.1f ms, "
      "SACSegmentation plane %.1f ms, together %.1f ms\n",
      pc->points.size(),
      UpperMedian(pcl_normals),
      UpperMedian(pcl_sac),
      pcl_total);
  std::printf(
      "Ratio: the whole forsense3d frame pipeline takes %.3f of the time PCL needs for "
      "normals and one plane alone (%.1fx faster)\n",
      d455_ms / pcl_total,
      pcl_total / d455_ms);
  std::printf(
      "Targets: 848x480 at most 3 ms: %s (%.2f ms); 1920x1440 at most 20 ms: %s (%.2f ms)\n",
      !want_d455       ? "not run"
      : d455_ms <= 3.0 ? "met"
                       : "MISSED",
      d455_ms,
      !want_iphone        ? "not run"
      : iphone_ms <= 20.0 ? "met"
                          : "MISSED",
      iphone_ms);
  return 0;
}
