// Speed of the per-frame point-cloud pipeline, with a per-stage breakdown, on one core.
//
//   build/benchmarks/speed_3d [--repeats N]
//
// Frames: a noisy D455 848x480 frame (preset d455-single) and an iPhone frame upsampled to
// 1920x1440 (preset iphone-single). In the same run, the stock PCL way on the same 848x480
// cloud (KD-tree normal estimation and SACSegmentation on the unorganised cloud) is timed,
// and the ratio printed.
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

void Report(
    const char* name, const Frame& f, const FrameParams& params, int repeats, double* total_ms) {
  std::vector<double> lift, normals, gravity, ground, trunk, orient, sections, profile, total;
  MeasureStatus status = MeasureStatus::kNotRun;
  for (int i = 0; i < repeats + 2; ++i) {
    const FrameMeasurement m = MeasureFrame(f.depth, f.intrinsics, f.gravity, params, f.rgb);
    status = m.status;
    if (i < 2) continue;  // warm-up: first-touch page faults, the LUT build
    lift.push_back(m.timings.lift_ms);
    normals.push_back(m.timings.normals_ms);
    gravity.push_back(m.timings.gravity_ms);
    ground.push_back(m.timings.ground_ms);
    trunk.push_back(m.timings.trunk_ms);
    orient.push_back(m.timings.orientation_ms);
    sections.push_back(m.timings.sections_ms);
    profile.push_back(m.timings.profile_ms);
    total.push_back(m.timings.total_ms);
  }
  *total_ms = UpperMedian(total);
  std::printf("\n%s (status %s), median of %d runs, ms:\n", name, ToString(status), repeats);
  std::printf(
      "| lift | normals | gravity+classes | ground region+plane | trunk | orientation | "
      "3 sections | stem profile | total |\n|---|---|---|---|---|---|---|---|---|\n");
  std::printf("| %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
              UpperMedian(lift),
              UpperMedian(normals),
              UpperMedian(gravity),
              UpperMedian(ground),
              UpperMedian(trunk),
              UpperMedian(orient),
              UpperMedian(sections),
              UpperMedian(profile),
              UpperMedian(total));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Per-frame speed of the point-cloud pipeline"};
  int repeats = 15;
  app.add_option("--repeats", repeats, "Timed runs per frame");
  CLI11_PARSE(app, argc, argv);
  // Keep freed frame buffers in the heap for the next frame instead of returning them to the
  // kernel: on this machine a first touch of fresh pages costs more than the arithmetic. The
  // forsense3d command line does the same.
  KeepFrameBuffersAllocated();

  const Frame d455 = Render("d455-single");
  const Frame iphone = Render("iphone-single");
  double d455_ms = 0, iphone_ms = 0;
  Report("D455 848x480", d455, FrameParams{}, repeats, &d455_ms);
  FrameParams up;
  up.upsample_to_rgb = true;
  Report("iPhone 256x192 upsampled to 1920x1440", iphone, up, repeats, &iphone_ms);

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
  std::printf("Targets: 848x480 under 10 ms: %s (%.2f ms); 1920x1440 under 60 ms: %s (%.2f ms)\n",
              d455_ms < 10 ? "met" : "MISSED",
              d455_ms,
              iphone_ms < 60 ? "met" : "MISSED",
              iphone_ms);
  return 0;
}
