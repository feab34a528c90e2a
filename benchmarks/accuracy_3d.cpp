// Accuracy of the point-cloud method on synthetic frames with known truth.
//
//   build/benchmarks/accuracy_3d [--frames N] [--seed S] [--csv FILE] [--max-ellipticity E]
//                                [--band-half-height M] [--upsample] [--explain I]
//
// Random single frames: D455 848x480 (portrait and landscape) and iPhone LiDAR (portrait),
// surface distances 0.5-5 m (iPhone 0.25-5 m), camera pitch and roll up to 25 degrees,
// diameters 10-90 cm, sensor noise, taper, bark, lean up to 3 degrees and mild ellipticity
// (e <= 0.02). Each frame is measured with chord + paper LUT, chord + ray-exact LUT, and the
// circle fit; the tables give MAE, RMSE and bias (cm) per height, per sensor and per distance.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "forsense3d/core/random.hpp"
#include "forsense3d/io/preview.hpp"
#include "forsense3d/measure/frame.hpp"
#include "forsense3d/synth/generate.hpp"

using namespace forsense3d;

namespace {

struct Sample {
  std::string sensor;
  double distance_m = 0, d_true[3] = {0, 0, 0};
  double tilt_deg = 0;
  // Per method (0 paper, 1 ray, 2 circle) and height: the estimate, NaN when not ok.
  double est[3][3];
  std::string status_ray, status_paper;
  // The ray-exact breast-height section's width estimates (docs/measurement.md).
  double dbh_tangent_weight = NAN, dbh_edge_sigma_px = NAN, dbh_tangent_sigma_px = NAN;
  int dbh_edge_lines = 0;
  std::string height_reference;
  double dbh_width_px = NAN;
};

struct Stats {
  int n = 0;
  double sum = 0, sum_abs = 0, sum_sq = 0;
  void Add(double e) {
    ++n;
    sum += e;
    sum_abs += std::abs(e);
    sum_sq += e * e;
  }
};

double g_max_ellipticity = 0.02;
bool g_landscape_d455 = false;  // --landscape-d455
bool g_background = false;

synth::Scene RandomScene(
    Random& rng, int index, std::string* sensor_label, double* surface_m, double* tilt) {
  synth::Scene s;
  s.seed = 1000 + static_cast<uint64_t>(index);
  synth::StemSpec st;
  st.dbh_m = rng.Uniform(0.10, 0.90);
  st.taper_cm_per_m = rng.Uniform(0.5, 1.5);
  st.bark.amplitude_m = rng.Uniform(0.001, 0.003);
  st.bark.ridges = static_cast<int>(rng.Uniform(16, 40));
  st.ellipticity = rng.Uniform(0.0, g_max_ellipticity);
  st.ellipse_azimuth_deg = rng.Uniform(0, 180);
  st.lean_deg = rng.Uniform(0, 3);
  st.lean_azimuth_deg = rng.Uniform(0, 360);
  st.height_m = 10.0;
  s.stems.push_back(st);
  s.ground.roughness_m = 0.01;
  s.ground.slope_deg = rng.Uniform(0, 5);
  s.ground.slope_azimuth_deg = rng.Uniform(0, 360);
  const int kind = index % 3;
  const bool iphone = kind == 2;
  s.camera.sensor = iphone ? "iphone-lidar" : "d455-848x480";
  s.camera.portrait = kind != 1;
  *sensor_label = iphone ? "iphone" : kind == 0 ? "d455-portrait" : "d455-landscape";
  *surface_m = rng.Uniform(iphone ? 0.25 : 0.5, 5.0);
  s.camera.distance_m = *surface_m + st.dbh_m / 2;
  s.camera.height_m = rng.Uniform(1.2, 1.6);
  s.camera.pitch_deg = rng.Uniform(-25, 25);
  s.camera.roll_deg = rng.Uniform(-25, 25);
  s.camera.azimuth_deg = rng.Uniform(0, 360);
  if (g_landscape_d455) {
    // The foreign captures' losses: landscape D455 frames 2-4 m from the stem, the camera
    // 1.2-1.6 m high, pitched 0-17 degrees up or down, not rolled.
    s.camera.sensor = "d455-848x480";
    s.camera.portrait = false;
    *sensor_label = "d455-landscape";
    *surface_m = rng.Uniform(2.0, 4.0);
    s.camera.distance_m = *surface_m + st.dbh_m / 2;
    s.camera.pitch_deg = rng.Uniform(0.0, 17.0) * (rng.Bernoulli(0.5) ? 1.0 : -1.0);
    s.camera.roll_deg = 0.0;
  }
  *tilt = std::max(std::abs(s.camera.pitch_deg), std::abs(s.camera.roll_deg));
  if (g_background) {
    // Three more stems 1.5-6 m behind the measured one and up to 2 m to either side, from
    // their own seeded stream (the measured scene stays the same): its silhouette then meets a
    // background, with mixed pixels, at every height.
    Random bg(9000 + static_cast<uint64_t>(index));
    const double az = s.camera.azimuth_deg * M_PI / 180.0;
    const Eigen::Vector2d away(-std::cos(az), -std::sin(az)), across(-std::sin(az), std::cos(az));
    for (int k = 0; k < 3; ++k) {
      synth::StemSpec b;
      b.tree_id = 2 + k;
      b.dbh_m = bg.Uniform(0.10, 0.50);
      b.taper_cm_per_m = 1.0;
      b.height_m = 10.0;
      b.position_m = (bg.Uniform(1.5, 6.0) + st.dbh_m / 2) * away + bg.Uniform(-2.0, 2.0) * across;
      s.stems.push_back(b);
    }
  }
  return s;
}

const char* kMethods[3] = {"chord+paper LUT", "chord+ray LUT", "circle fit"};
const char* kHeights[3] = {"D0.3", "DBH", "D2.7"};

void PrintTable(const char* title,
                const std::vector<Sample>& samples,
                const std::function<std::string(const Sample&)>& group) {
  std::map<std::string, Stats> st[3][3];
  std::map<std::string, int> total, ok;
  for (const Sample& s : samples) {
    const std::string g = group(s);
    ++total[g];
    ok[g] += s.status_ray == "ok";
    for (int m = 0; m < 3; ++m)
      for (int h = 0; h < 3; ++h)
        if (std::isfinite(s.est[m][h])) st[m][h][g].Add(s.est[m][h] - s.d_true[h]);
  }
  std::printf("\n%s\n", title);
  std::printf("| group | frames | ok (ray) | height | method | n | MAE cm | RMSE cm | bias cm |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [g, n] : total)
    for (int h = 0; h < 3; ++h)
      for (int m = 0; m < 3; ++m) {
        const Stats& x = st[m][h][g];
        if (x.n == 0) continue;
        std::printf("| %s | %d | %d | %s | %s | %d | %.2f | %.2f | %+.2f |\n",
                    g.c_str(),
                    n,
                    ok[g],
                    kHeights[h],
                    kMethods[m],
                    x.n,
                    x.sum_abs / x.n,
                    std::sqrt(x.sum_sq / x.n),
                    x.sum / x.n);
      }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Accuracy of the point-cloud stem measurement on synthetic frames"};
  int frames = 360;
  uint64_t seed = 2026;
  std::string csv;
  int explain = -1;
  app.add_option("--frames", frames, "Number of frames (a third per sensor setup)");
  app.add_option("--explain",
                 explain,
                 "Print the stages of this frame index and write its "
                 "depth to explain.png");
  app.add_option("--seed", seed, "Seed of the random scenes");
  app.add_option("--csv", csv, "Also write one row per frame here");
  app.add_option("--max-ellipticity",
                 g_max_ellipticity,
                 "Largest (a - b) / (a + b) of the stem sections (default 0.02)");
  double band_half_height_m = SectionArcParams{}.band_half_height_m;
  app.add_option("--band-half-height",
                 band_half_height_m,
                 "Half height of the section band, m (default 0.01, Eq. 17)");
  app.add_flag("--landscape-d455",
               g_landscape_d455,
               "Every frame a landscape D455 frame 2-4 m from the stem, the camera 1.2-1.6 m high, "
               "pitched 0-17 degrees (the share measured at each height is the point)");
  app.add_flag("--background",
               g_background,
               "Put three more stems behind each measured one, so that its silhouette meets a "
               "background at every height");
  SectionParams section_defaults;
  app.add_option("--edge-window-pitches",
                 section_defaults.arc.edge_window_pitches,
                 "Half height of the window the pixel edges are fitted over, in pixel pitches "
                 "(default 10; 0: the band alone)");
  app.add_option("--edge-window-max",
                 section_defaults.arc.edge_window_max_half_height_m,
                 "Largest half height of that window, m (default 0.15)");
  std::string width = ToString(section_defaults.width);
  app.add_option("--width", width, "Section width: tangents, pixel-edges or combined (default)");
  bool upsample = false;
  app.add_flag(
      "--upsample", upsample, "Measure on depth upsampled to the rgb grid (iPhone: 1920x1440)");
  CLI11_PARSE(app, argc, argv);

  Random rng(seed);
  std::vector<Sample> samples;
  const auto t0 = std::chrono::steady_clock::now();
  FrameParams ray, paper;
  section_defaults.arc.band_half_height_m = band_half_height_m;
  try {
    section_defaults.width = ParseSectionWidth(width);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  ray.section = paper.section = section_defaults;
  ray.section.model = ChordModel::kRayExact;
  paper.section.model = ChordModel::kPaper;
  ray.upsample_to_rgb = paper.upsample_to_rgb = upsample;
  for (int i = 0; i < frames; ++i) {
    Sample s;
    double surface = 0;
    const synth::Scene scene = RandomScene(rng, i, &s.sensor, &surface, &s.tilt_deg);
    s.distance_m = surface;
    const synth::CaptureSynthesizer synth(scene);
    const synth::SyntheticFrame f = synth.RenderFrame(0);
    const std::vector<TreeTruth> truth = synth.TreeTruths();
    s.d_true[0] = truth[0].d030_cm;
    s.d_true[1] = truth[0].dbh_cm;
    s.d_true[2] = truth[0].d270_cm;
    const std::optional<Intrinsics> rgb = synth.sensor().rgb;
    // One lift serves both models and the explanation.
    const LiftedFrame lifted = LiftFrameFor(f.depth, synth.intrinsics(), ray, rgb);
    const FrameMeasurement mr = MeasureFrame(lifted, f.gravity_in_camera, ray, rgb);
    const FrameMeasurement mp = MeasureFrame(lifted, f.gravity_in_camera, paper, rgb);
    s.status_ray = ToString(mr.status);
    s.status_paper = ToString(mp.status);
    for (int h = 0; h < 3; ++h) {
      const SectionResult& r = mr.sections[h];
      const SectionResult& p = mp.sections[h];
      s.est[0][h] = p.ok() ? 100.0 * p.diameter_m() : NAN;
      s.est[1][h] = r.ok() ? 100.0 * r.diameter_m() : NAN;
      s.est[2][h] = r.status == MeasureStatus::kOk ? 100.0 * r.circle.diameter_m : NAN;
    }
    const SectionResult& dbh = mr.breast_height();
    s.height_reference = ToString(mr.height_reference);
    s.dbh_width_px = dbh.width.chord_width_px;
    s.dbh_tangent_weight = dbh.width.tangent_weight;
    s.dbh_edge_sigma_px = dbh.width.edge_sigma_px;
    s.dbh_edge_lines = dbh.width.num_edge_lines;
    s.dbh_tangent_sigma_px = dbh.width.tangent_sigma_px;
    if (i == explain) {
      std::printf(
          "frame %d: %s surface %.2f m tilt %.1f lean truth %.1f status %s; ground %d px, "
          "trunk %d px (seed %d,%d), lean %.2f, gravity %s, scan %s\n",
          i,
          s.sensor.c_str(),
          s.distance_m,
          s.tilt_deg,
          truth[0].lean_deg,
          ToString(mr.status),
          mr.ground_region.mask.Count(),
          mr.trunk.mask.Count(),
          mr.trunk.seed.u_px,
          mr.trunk.seed.v_px,
          mr.lean_deg,
          ToString(mr.gravity.origin),
          mr.scan_axis == ScanAxis::kRows ? "rows" : "cols");
      for (const StripeLine& sl : mr.orientation.stripes)
        std::printf("  stripe %.1f: %d points, used %d, dir %.3f %.3f %.3f rms %.1f mm\n",
                    sl.bottom_m,
                    sl.num_points,
                    sl.used,
                    sl.direction_in_camera.x(),
                    sl.direction_in_camera.y(),
                    sl.direction_in_camera.z(),
                    1000 * sl.rms_m);
      std::printf("  gravity %.3f %.3f %.3f plane n %.3f %.3f %.3f tilt %.1f\n",
                  mr.gravity.down_in_camera.x(),
                  mr.gravity.down_in_camera.y(),
                  mr.gravity.down_in_camera.z(),
                  mr.ground.plane.normal_up.x(),
                  mr.ground.plane.normal_up.y(),
                  mr.ground.plane.normal_up.z(),
                  mr.ground.tilt_deg);
      for (int h = 0; h < 3; ++h) {
        const SectionResult& r = mr.sections[h];
        std::printf(
            "  %s true %.2f: %s d %.2f circle %.2f (cov %.0f rms %.1f mm) d~ %.2f p~ %.1f "
            "N %.1f lines %d cut %d pts %d out %d band %.3f\n",
            kHeights[h],
            s.d_true[h],
            ToString(r.status),
            100.0 * r.diameter_m(),
            100 * r.circle.diameter_m,
            r.circle.arc_coverage_deg,
            1000 * r.circle.rms_m,
            100.0 * r.chord.initial_diameter_m,
            100.0 * r.chord.mean_chord_depth_m,
            r.width.chord_width_px,
            r.arc.num_scanlines,
            r.arc.num_cut_scanlines,
            static_cast<int>(r.arc.points_in_section_m.size()),
            r.num_outliers,
            r.arc.band_half_height_m);
      }
      // The trunk runs against the render's exact stem pixels, on each scan line where they
      // differ: where the mask stops short of (or runs past) the silhouette.
      if (lifted.depth.width_px == f.depth.width_px) {  // the render's grid (not upsampled)
        const ScanGrid grid{mr.scan_axis, f.depth.width_px, f.depth.height_px};
        int same = 0;
        for (const ScanRun& r : mr.trunk_runs) {
          int first = -1, last = -1;
          for (int t = 0; t < grid.line_length(); ++t)
            if (f.exact.kind[grid.Index(r.line, t)] ==
                static_cast<uint8_t>(synth::HitKind::kStem)) {
              if (first < 0) first = t;
              last = t;
            }
          if (first == r.first && last == r.last) {
            ++same;
            continue;
          }
          std::printf("  scan line %d: trunk run %d-%d, exact stem %d-%d\n",
                      r.line,
                      r.first,
                      r.last,
                      first,
                      last);
        }
        std::printf("  scan lines whose trunk run equals the exact stem pixels: %d\n", same);
      }
      WriteDepthPreviewPng(f.depth, "explain.png");
      DepthImage mask(f.depth.width_px, f.depth.height_px);
      for (size_t k = 0; k < mask.depth_m.size(); ++k)
        mask.depth_m[k] = mr.trunk.mask.data.empty()      ? 0.0f
                          : mr.trunk.mask.data[k]         ? 1.0f
                          : mr.ground_region.mask.data[k] ? 2.0f
                                                          : 0.0f;
      WriteDepthPreviewPng(mask, "explain_mask.png");
    }
    samples.push_back(s);
    if (i % 20 == 0 || i + 1 == frames) std::fprintf(stderr, "frame %d/%d\r", i + 1, frames);
  }
  std::fprintf(stderr, "\n");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("accuracy_3d: %d frames, seed %llu, ellipticity up to %.3f, %.0f s\n",
              frames,
              static_cast<unsigned long long>(seed),
              g_max_ellipticity,
              secs);
  std::map<std::string, int> statuses;
  for (const Sample& s : samples) ++statuses[s.status_ray];
  std::printf("frame statuses (ray LUT):");
  for (const auto& [k, v] : statuses) std::printf(" %s %d", k.c_str(), v);
  std::printf("\n");
  // The truth's heights count from the ground. A frame with no ground in view measures from
  // the section its optical axis meets (height_reference camera): its own table, not the
  // others'.
  std::vector<Sample> aimed;
  {
    std::vector<Sample> grounded;
    for (const Sample& s : samples)
      (s.height_reference == "camera" ? aimed : grounded).push_back(s);
    samples.swap(grounded);
  }
  std::printf("frames with no ground in view, measured from the aimed section: %zu\n",
              aimed.size());
  PrintTable(
      "No ground in view: heights from the section on the optical axis (truth above the "
      "ground)",
      aimed,
      [](const Sample& s) { return s.sensor; });
  PrintTable("All frames", samples, [](const Sample&) { return std::string("all"); });
  PrintTable("Per sensor", samples, [](const Sample& s) { return s.sensor; });
  PrintTable("Per surface distance", samples, [](const Sample& s) {
    return s.distance_m < 1.0   ? std::string("0.25-1 m")
           : s.distance_m < 2.0 ? std::string("1-2 m")
           : s.distance_m < 3.0 ? std::string("2-3 m")
                                : std::string("3-5 m");
  });
  // The targets: DBH MAE <= 0.5 cm for D455 up to 3 m and iPhone over 0.25-5 m.
  std::vector<Sample> d455_3m, iphone;
  for (const Sample& s : samples) {
    if (s.sensor != "iphone" && s.distance_m <= 3.0) d455_3m.push_back(s);
    if (s.sensor == "iphone") iphone.push_back(s);
  }
  PrintTable(
      "Target sets (D455 up to 3 m; iPhone 0.25-5 m)",
      [&] {
        std::vector<Sample> v = d455_3m;
        v.insert(v.end(), iphone.begin(), iphone.end());
        return v;
      }(),
      [](const Sample& s) {
        return s.sensor == "iphone" ? std::string("iphone 0.25-5 m") : std::string("d455 <= 3 m");
      });
  if (!csv.empty()) {
    std::ofstream out(csv);
    out << "sensor,distance_m,tilt_deg,status_ray,status_paper";
    for (int h = 0; h < 3; ++h) out << ',' << kHeights[h] << "_true";
    for (int m = 0; m < 3; ++m)
      for (int h = 0; h < 3; ++h) out << ",m" << m << '_' << kHeights[h];
    out << ",dbh_tangent_weight,dbh_edge_lines,dbh_edge_sigma_px,dbh_tangent_sigma_px,"
           "height_reference,dbh_width_px\n";
    for (const Sample& s : samples) {
      out << s.sensor << ',' << s.distance_m << ',' << s.tilt_deg << ',' << s.status_ray << ','
          << s.status_paper;
      for (int h = 0; h < 3; ++h) out << ',' << s.d_true[h];
      for (int m = 0; m < 3; ++m)
        for (int h = 0; h < 3; ++h) out << ',' << s.est[m][h];
      out << ',' << s.dbh_tangent_weight << ',' << s.dbh_edge_lines << ',' << s.dbh_edge_sigma_px
          << ',' << s.dbh_tangent_sigma_px << ',' << s.height_reference << ',' << s.dbh_width_px
          << '\n';
    }
  }
  return 0;
}
