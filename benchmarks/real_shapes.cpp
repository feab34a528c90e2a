// Real stem shapes: each real scan in ../shared/data/real rendered into virtual depth cameras
// and measured by both methods.
//
//   build/benchmarks/real_shapes [--data DIR] [--csv FILE] [--splat-max-radius M] [--flat-splats]
//
// Per stem: 8 azimuths x 3 distances (1, 2, 3 m from the stem base's vertical) x 2 sensors
// (D455 848x480 and iPhone LiDAR, both in portrait), the camera 1.3 m above the stem base and
// level. Sections at 0.3, 1.3 and 2.7 m (the references are at 1.3 m); the 2D method takes its
// middle row as 1.3 m. Prints per stem, method, sensor and distance the mean and standard
// deviation over the azimuths (the spread a surveyor walking around the tree would see), and
// per stem and method over all frames, beside the QSM reference where there is one and the
// scan's own section at 1.3 m (synth::SliceStem). A last column keeps only the frames whose
// camera faces a side of the stem the scan covers (synth::VisibleScanCoverage >= 0.8): the
// others look through a gap in the scan.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "forsense3d/core/allocator.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/measure/method_2d.hpp"
#include "forsense3d/synth/from_cloud.hpp"
#include "forsense3d/synth/sensors.hpp"

using namespace forsense3d;

namespace {

struct Stem {
  const char* name;
  const char* cloud;
  const char* reference;  ///< QSM file, or nullptr
  bool base_given = false;
  Eigen::Vector3d base =
      Eigen::Vector3d::Zero();  ///< when given (from the QSM's first stem cylinder)
};

struct Stats {
  std::vector<double> v;
  void Add(double x) {
    if (std::isfinite(x)) v.push_back(x);
  }
  double Mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / static_cast<double>(v.size());
  }
  double Sd() const {
    if (v.size() < 2) return NAN;
    const double m = Mean();
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / static_cast<double>(v.size() - 1));
  }
};

std::string MeanSd(const Stats& s, int digits) {
  if (s.v.empty()) return "-";
  char b[64];
  if (s.v.size() < 2)
    std::snprintf(b, sizeof(b), "%.*f", digits, s.Mean());
  else
    std::snprintf(b, sizeof(b), "%.*f +/- %.*f", digits, s.Mean(), digits, s.Sd());
  return b;
}

// Frames where the scan covers at least this much of the side facing the camera at 1.3 m
// (synth::VisibleScanCoverage) show bark there, not a gap in the scan.
constexpr double kMinCoverage = 0.8;

// "mean +/- SD (n)": how many frames a figure rests on.
std::string Counted(const Stats& s, int digits) {
  if (s.v.empty()) return "-";
  return MeanSd(s, digits) + " (" + std::to_string(s.v.size()) + ")";
}

std::string Ref(double v) {
  if (!std::isfinite(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  KeepFrameBuffersAllocated();
  CLI::App app{"Real stem shapes rendered into virtual depth cameras, measured by both methods"};
  std::string data = std::string(FORSENSE3D_SOURCE_DIR) + "/../shared/data/real";
  std::string csv;
  app.add_option("--data", data, "Folder of the real clouds (../shared/data/real)");
  app.add_option("--csv", csv, "Also write one row per frame and method here");
  synth::SplatParams splat_params;
  bool flat = false;
  app.add_option("--splat-max-radius", splat_params.max_radius_m, "Largest splat radius, m");
  app.add_flag("--flat-splats", flat, "Flat discs instead of curved patches");
  CLI11_PARSE(app, argc, argv);
  splat_params.curved = !flat;
  const std::vector<Stem> stems = {
      {"aRchi Tree_1",
       "archi/Tree_1_point_cloud.las",
       "archi/Tree_1_TreeQSM.txt",
       true,
       {4.2516, 19.5557, 0.646}},
      {"aRchi Tree_2", "archi/Tree_2_point_cloud.las", nullptr, false, Eigen::Vector3d::Zero()},
      {"rTwig", "rtwig/cloud.txt", "rtwig/QSM.csv", true, {0.7606, -16.3568, 253.889}},
      {"TreeLS pine", "treels/pine.xyz", nullptr, false, Eigen::Vector3d::Zero()},
      {"TreeLS spruce", "treels/spruce.xyz", nullptr, false, Eigen::Vector3d::Zero()}};
  const char* sensors[2] = {"d455-848x480", "iphone-lidar"};
  const double distances[3] = {1.0, 2.0, 3.0};
  std::ofstream rows;
  if (!csv.empty()) {
    rows.open(csv);
    rows
        << "stem,method,sensor,distance_m,azimuth_deg,status,scan_coverage,d030_cm,d130_cm,d270_cm,"
           "straightness\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::printf(
      "Per stem, method, sensor and distance: mean +/- SD over 8 azimuths (cm), frames ok\n\n");
  std::printf(
      "| stem | method | sensor | distance | ok | D0.3 | D1.3 | D2.7 | straightness | D1.3 where "
      "the scan covers the side seen |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  std::string summary =
      "\nPer stem and method, all 48 frames (both sensors, 1-3 m), against the QSM reference\n\n"
      "| stem | method | ok | D0.3 | ref | D1.3 | ref | D1.3 - ref | scan slice D1.3: circle / "
      "girth / calipers | D1.3 where the scan covers the side seen | D2.7 | ref | straightness |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Stem& stem : stems) {
    const std::string cloud_path = data + "/" + stem.cloud;
    PointCloudData cloud;
    try {
      cloud = ReadPointCloud(cloud_path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "real_shapes: %s (stem skipped)\n", e.what());
      continue;
    }
    synth::CloudCaptureSpec spec;
    spec.cloud_path = cloud_path;
    spec.splat = splat_params;
    spec.stem_base_m = stem.base_given ? stem.base : synth::EstimateStemBase(cloud.points_m);
    spec.height_m = 1.3;
    synth::StemReference ref;
    ref.d030_cm = ref.d130_cm = ref.d270_cm = NAN;
    if (stem.reference)
      ref = synth::ReadQsmReference(data + "/" + stem.reference, spec.stem_base_m.z());
    const synth::SplatCloud splats = synth::MakeSplats(cloud.points_m, spec.splat);
    const synth::StemSlice slice = synth::SliceStem(cloud.points_m, spec.stem_base_m, 1.3);
    FrameParams p3;
    p3.section_heights_m = {0.3, 1.3, 2.7};
    p3.orientation.breast_height_m = 1.3;
    Method2dParams p2;
    p2.breast_height_m = 1.3;
    p2.heights_m = {0.3, 1.3, 2.7};
    std::map<std::string, Stats[4]> all;  // per method
    std::map<std::string, int> all_ok;
    std::map<std::string, Stats> all_covered;  // D1.3 where the scan covers the side seen
    for (const char* sensor : sensors)
      for (double distance : distances) {
        spec.sensor = sensor;
        spec.distance_m = distance;
        std::map<std::string, Stats[4]> st;
        std::map<std::string, int> ok;
        std::map<std::string, Stats> covered;
        for (int a = 0; a < 8; ++a) {
          const double az = 45.0 * a;
          const synth::CloudFrame f = synth::RenderCloudFrame(splats, spec, az, a);
          const Intrinsics& k = synth::SensorByName(sensor).depth;
          const FrameMeasurement m3 = MeasureFrame(f.depth, k, f.gravity_in_camera, p3);
          const Method2dResult m2 = MeasureFrame2d(f.depth, k, f.gravity_in_camera, p2);
          double v3[4], v2[4];
          for (int h = 0; h < 3; ++h) {
            v3[h] = m3.status == MeasureStatus::kOk && m3.sections[h].ok()
                        ? 100.0 * m3.sections[h].diameter_m()
                        : NAN;
            v2[h] = m2.status == MeasureStatus::kOk && m2.sections[h].status == MeasureStatus::kOk
                        ? m2.sections[h].row.diameter_cm
                        : NAN;
          }
          v3[3] = NAN;  // the point-cloud method has no straightness yet
          v2[3] = m2.status == MeasureStatus::kOk && m2.straightness_status == MeasureStatus::kOk
                      ? m2.straightness
                      : NAN;
          const double coverage = synth::VisibleScanCoverage(slice, az);
          if (coverage >= kMinCoverage) {
            covered["3d"].Add(v3[1]), all_covered["3d"].Add(v3[1]);
            covered["2d"].Add(v2[1]), all_covered["2d"].Add(v2[1]);
          }
          ok["3d"] += m3.status == MeasureStatus::kOk;
          ok["2d"] += m2.status == MeasureStatus::kOk;
          for (int q = 0; q < 4; ++q) {
            st["3d"][q].Add(v3[q]), all["3d"][q].Add(v3[q]);
            st["2d"][q].Add(v2[q]), all["2d"][q].Add(v2[q]);
          }
          if (rows)
            for (const char* m : {"3d", "2d"}) {
              const double* v = m[0] == '3' ? v3 : v2;
              rows << stem.name << ',' << m << ',' << sensor << ',' << distance << ',' << az << ','
                   << (m[0] == '3' ? ToString(m3.status) : ToString(m2.status)) << ','
                   << (std::isfinite(coverage) ? std::to_string(coverage) : "");
              for (int q = 0; q < 4; ++q)
                rows << ',' << (std::isfinite(v[q]) ? std::to_string(v[q]) : "");
              rows << '\n';
            }
        }
        for (const char* m : {"2d", "3d"}) {
          all_ok[m] += ok[m];
          std::printf("| %s | %s | %s | %.0f m | %d/8 | %s | %s | %s | %s | %s |\n",
                      stem.name,
                      m,
                      sensor,
                      distance,
                      ok[m],
                      MeanSd(st[m][0], 1).c_str(),
                      MeanSd(st[m][1], 1).c_str(),
                      MeanSd(st[m][2], 1).c_str(),
                      MeanSd(st[m][3], 3).c_str(),
                      Counted(covered[m], 1).c_str());
        }
        std::fflush(stdout);
      }
    char slice_text[96] = "-";
    if (std::isfinite(slice.circle_diameter_cm))
      std::snprintf(slice_text,
                    sizeof(slice_text),
                    "%.1f / %.1f / %.1f-%.1f",
                    slice.circle_diameter_cm,
                    slice.girth_diameter_cm,
                    slice.caliper_min_cm,
                    slice.caliper_max_cm);
    for (const char* m : {"2d", "3d"}) {
      char diff[32] = "-";
      if (std::isfinite(ref.d130_cm) && !all[m][1].v.empty())
        std::snprintf(diff, sizeof(diff), "%+.1f", all[m][1].Mean() - ref.d130_cm);
      char line[512];
      std::snprintf(line,
                    sizeof(line),
                    "| %s | %s | %d/48 | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
                    stem.name,
                    m,
                    all_ok[m],
                    MeanSd(all[m][0], 1).c_str(),
                    Ref(ref.d030_cm).c_str(),
                    MeanSd(all[m][1], 1).c_str(),
                    Ref(ref.d130_cm).c_str(),
                    diff,
                    slice_text,
                    Counted(all_covered[m], 1).c_str(),
                    MeanSd(all[m][2], 1).c_str(),
                    Ref(ref.d270_cm).c_str(),
                    MeanSd(all[m][3], 3).c_str());
      summary += line;
    }
    std::fprintf(stderr,
                 "%s: %zu points, base (%.3f, %.3f, %.3f)%s, median splat spacing %.1f mm\n",
                 stem.name,
                 cloud.points_m.size(),
                 spec.stem_base_m.x(),
                 spec.stem_base_m.y(),
                 spec.stem_base_m.z(),
                 stem.base_given ? "" : " estimated",
                 1000.0 * splats.median_spacing_m);
  }
  std::printf("%s", summary.c_str());
  std::printf("\nreal_shapes: %.0f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}
