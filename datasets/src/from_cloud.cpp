#include "forsense3d/synth/from_cloud.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "forsense3d/core/random.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/io/text.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/synth/noise.hpp"
#include "forsense3d/synth/raycast.hpp"
#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct Cylinder {
  Eigen::Vector3d start, end;
  double radius = 0.0;
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',' || c == '\t' || c == ' ' || c == '\r') {
      if (!cur.empty()) out.push_back(cur), cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

bool Number(const std::string& s, double* v) {
  const std::optional<double> n = ParseNumber(s);
  if (n) *v = *n;
  return n.has_value();
}

double DiameterAt(const std::vector<Cylinder>& stem, double z) {
  for (const Cylinder& c : stem) {
    const double lo = std::min(c.start.z(), c.end.z()), hi = std::max(c.start.z(), c.end.z());
    if (z >= lo && z <= hi) return 200.0 * c.radius;
  }
  return kNan;
}

}  // namespace

StemReference ReadQsmReference(const std::string& path, double base_z) {
  std::ifstream in(path);
  if (!in) throw CaptureError(path, "cannot be read");
  std::string line;
  std::vector<Cylinder> stem;
  StemReference ref;
  std::vector<std::string> header;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::vector<std::string> f = Split(line);
    if (f.empty()) continue;
    double first = 0.0;
    if (n == 1 && !Number(f[0], &first)) {  // rTwig: a CSV header
      header = f;
      continue;
    }
    std::vector<double> v(f.size());
    for (size_t i = 0; i < f.size(); ++i)
      if (!Number(f[i], &v[i]))
        throw CaptureError(path,
                           "line " + std::to_string(n) + ": \"" + f[i] + "\" is not a number");
    if (!header.empty()) {
      auto col = [&](const char* name) -> double {
        for (size_t i = 0; i < header.size() && i < v.size(); ++i)
          if (header[i] == name) return v[i];
        throw CaptureError(path, std::string("no column \"") + name + "\" in the header");
      };
      if (col("branchOrder") != 0.0) continue;
      stem.push_back({{col("startX"), col("startY"), col("startZ")},
                      {col("endX"), col("endY"), col("endZ")},
                      col("radius")});
      ref.source = "rTwig QSM";
    } else {
      // TreeQSM: radius length start(3) axis(3) parent extension added UnmodRadius branch ...
      if (v.size() < 13)
        throw CaptureError(
            path, "line " + std::to_string(n) + ": a TreeQSM cylinder needs at least 13 columns");
      if (v[12] != 1.0) continue;
      const Eigen::Vector3d start(v[2], v[3], v[4]), axis(v[5], v[6], v[7]);
      stem.push_back({start, start + v[1] * axis.normalized(), v[0]});
      ref.source = "TreeQSM";
    }
  }
  if (stem.empty()) throw CaptureError(path, "has no stem cylinders");
  ref.d030_cm = DiameterAt(stem, base_z + 0.3);
  ref.d130_cm = DiameterAt(stem, base_z + 1.3);
  ref.d270_cm = DiameterAt(stem, base_z + 2.7);
  return ref;
}

CloudFrame RenderCloudFrame(const SplatCloud& splats,
                            const CloudCaptureSpec& spec,
                            double azimuth_deg,
                            int index) {
  const SensorPreset& sensor = SensorByName(spec.sensor);
  const NoiseSpec noise = ResolveNoise(spec.noise, sensor);
  const double max_depth = noise.max_range_m > 0.0 ? noise.max_range_m * 1.2 + 1.0 : 30.0;
  const double az = azimuth_deg * M_PI / 180.0;
  const Eigen::Vector3d position =
      spec.stem_base_m + Eigen::Vector3d(spec.distance_m * std::cos(az),
                                         spec.distance_m * std::sin(az),
                                         spec.height_m);
  CloudFrame f;
  f.pose = CameraPose::FromAngles(
      position, azimuth_deg + 180.0, spec.pitch_deg, spec.roll_deg + (spec.portrait ? 90.0 : 0.0));
  f.exact = RenderSplats(
      splats, f.pose, sensor.depth, max_depth, spec.add_ground ? spec.stem_base_m.z() : kNan);
  Random rng = Random::Derived(spec.seed, 0x7000u + static_cast<uint64_t>(index));
  f.depth = ApplySensorNoise(f.exact.depth, sensor.depth, noise, rng);
  f.gravity_in_camera = f.pose.GravityInCamera();
  return f;
}

namespace {

double Percentile(std::vector<double> v, double q) {
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

/// A circle fitted (Kasa's algebraic fit) to the points within 0.5 m of `rough`, then refitted
/// three times to the points (of all `pts`) within max(3 MAD, 2 cm) of the last circle, so
/// that stems wider than the first window are found too. False when it fails or lands
/// implausibly (radius outside 1 cm - 1.5 m, centre more than 0.5 m from `rough`). `kept_out`
/// gets the points of the last fit.
bool FitRing(const std::vector<Eigen::Vector2d>& pts,
             const Eigen::Vector2d& rough,
             Eigen::Vector2d* centre_out,
             double* radius_out,
             std::vector<Eigen::Vector2d>* kept_out) {
  std::vector<Eigen::Vector2d> ring, fitted;
  for (const auto& p : pts)
    if ((p - rough).norm() <= 0.5) ring.push_back(p);
  Eigen::Vector2d centre = rough;
  double radius = 0.0;
  for (int iter = 0; iter < 4 && ring.size() >= 10; ++iter) {
    Eigen::MatrixXd a(static_cast<long>(ring.size()), 3);
    Eigen::VectorXd b(static_cast<long>(ring.size()));
    for (size_t j = 0; j < ring.size(); ++j) {
      const Eigen::Vector2d q = ring[j] - rough;
      a.row(static_cast<long>(j)) << 2.0 * q.x(), 2.0 * q.y(), 1.0;
      b(static_cast<long>(j)) = q.squaredNorm();
    }
    const Eigen::Vector3d x = a.colPivHouseholderQr().solve(b);
    const double r2 = x(2) + x(0) * x(0) + x(1) * x(1);
    if (!x.allFinite() || !(r2 > 0.0)) return false;
    centre = rough + Eigen::Vector2d(x(0), x(1));
    radius = std::sqrt(r2);
    fitted = ring;
    std::vector<double> dev;
    for (const auto& p : ring) dev.push_back(std::abs((p - centre).norm() - radius));
    const double keep = std::max(3.0 * Percentile(dev, 0.5), 0.02);
    ring.clear();
    for (const auto& p : pts)
      if (std::abs((p - centre).norm() - radius) <= keep) ring.push_back(p);
  }
  if (fitted.empty()) return false;
  if (!(radius > 0.01 && radius < 1.5 && (centre - rough).norm() < 0.5)) return false;
  *centre_out = centre;
  *radius_out = radius;
  if (kept_out) *kept_out = fitted;
  return true;
}

}  // namespace

StemSlice SliceStem(const std::vector<Eigen::Vector3d>& pts,
                    const Eigen::Vector3d& base_m,
                    double height_m) {
  StemSlice out;
  std::vector<Eigen::Vector2d> slice;
  for (const auto& p : pts)
    if (std::abs(p.z() - base_m.z() - height_m) <= 0.05) slice.emplace_back(p.x(), p.y());
  double radius = 0.0;
  if (!FitRing(slice, base_m.head<2>(), &out.centre_m, &radius, &out.ring_m)) return out;
  out.circle_diameter_cm = 200.0 * radius;
  // Convex hull (Andrew's monotone chain) of the ring's points: its perimeter / pi is what a
  // girth tape around the scanned section would give.
  std::vector<Eigen::Vector2d> q = out.ring_m;
  std::sort(q.begin(), q.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> hull(2 * q.size());
  size_t n = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    while (n >= 2 && cross(hull[n - 2], hull[n - 1], q[i]) <= 0.0) --n;
    hull[n++] = q[i];
  }
  for (size_t i = q.size() - 1, lower = n + 1; i-- > 0;) {
    while (n >= lower && cross(hull[n - 2], hull[n - 1], q[i]) <= 0.0) --n;
    hull[n++] = q[i];
  }
  double perimeter = 0.0;
  for (size_t i = 1; i < n; ++i) perimeter += (hull[i] - hull[i - 1]).norm();
  out.girth_diameter_cm = 100.0 * perimeter / M_PI;
  // Caliper widths: the extent of the ring's points across 36 directions 5 degrees apart.
  out.caliper_min_cm = HUGE_VAL;
  out.caliper_max_cm = 0.0;
  for (int k = 0; k < 36; ++k) {
    const Eigen::Vector2d dir(std::cos(k * M_PI / 36.0), std::sin(k * M_PI / 36.0));
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& p : out.ring_m) lo = std::min(lo, p.dot(dir)), hi = std::max(hi, p.dot(dir));
    out.caliper_min_cm = std::min(out.caliper_min_cm, 100.0 * (hi - lo));
    out.caliper_max_cm = std::max(out.caliper_max_cm, 100.0 * (hi - lo));
  }
  return out;
}

double VisibleScanCoverage(const StemSlice& slice, double azimuth_deg) {
  if (!std::isfinite(slice.circle_diameter_cm)) return kNan;
  // 10-degree sectors over the half the camera sees, less 20 degrees at each edge.
  constexpr int kBins = 14;
  bool hit[kBins] = {};
  for (const auto& p : slice.ring_m) {
    const Eigen::Vector2d d = p - slice.centre_m;
    const double a = std::remainder(std::atan2(d.y(), d.x()) * 180.0 / M_PI - azimuth_deg, 360.0);
    if (!(std::abs(a) < 70.0)) continue;
    hit[std::min(kBins - 1, static_cast<int>((a + 70.0) / 10.0))] = true;
  }
  int n = 0;
  for (bool b : hit) n += b;
  return static_cast<double>(n) / kBins;
}

Eigen::Vector3d EstimateStemBase(const std::vector<Eigen::Vector3d>& pts) {
  if (pts.empty()) throw std::invalid_argument("EstimateStemBase: no points");
  std::vector<double> z;
  z.reserve(pts.size());
  for (const auto& p : pts) z.push_back(p.z());
  // The lowest points, robust to a few strays below the ground.
  const double z_low = Percentile(z, 0.01);
  // The stem where it is easiest to find: 1.0-1.6 m up, the median of the slice's points,
  // then of those within shrinking radii of it (branches and neighbours fall away).
  std::vector<Eigen::Vector2d> slice;
  for (const auto& p : pts)
    if (p.z() >= z_low + 1.0 && p.z() <= z_low + 1.6) slice.emplace_back(p.x(), p.y());
  if (slice.size() < 10) {
    // A short cloud: the points near the bottom instead.
    slice.clear();
    for (const auto& p : pts)
      if (p.z() >= z_low + 0.1 && p.z() <= z_low + 0.4) slice.emplace_back(p.x(), p.y());
  }
  if (slice.empty()) throw std::invalid_argument("EstimateStemBase: no points near the bottom");
  auto median_xy = [](const std::vector<Eigen::Vector2d>& q,
                      const Eigen::Vector2d& c,
                      double radius) -> Eigen::Vector2d {
    std::vector<double> xs, ys;
    for (const auto& p : q)
      if ((p - c).norm() <= radius) xs.push_back(p.x()), ys.push_back(p.y());
    if (xs.empty()) return c;
    return {Percentile(xs, 0.5), Percentile(ys, 0.5)};
  };
  Eigen::Vector2d c = median_xy(slice, Eigen::Vector2d::Zero(), HUGE_VAL);
  for (double radius : {0.5, 0.3, 0.2}) c = median_xy(slice, c, radius);
  // The median of a ring scanned more on one side leans to that side: the centre is that of a
  // trimmed circle fit.
  Eigen::Vector2d centre = c;
  double radius = 0.0;
  if (FitRing(slice, c, &centre, &radius, nullptr)) c = centre;
  // The ground: the lowest point within 1.2 m of the stem that has at least 10 others within
  // 5 cm (strays below the ground have none).
  std::vector<Eigen::Vector3d> near;
  for (const auto& p : pts)
    if ((Eigen::Vector2d(p.x(), p.y()) - c).norm() <= 1.2) near.push_back(p);
  std::sort(near.begin(), near.end(), [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return a.z() < b.z();
  });
  double z_base = z_low;
  for (size_t i = 0; i < near.size(); ++i) {
    int close = 0;
    for (size_t j = i + 1; j < near.size() && near[j].z() - near[i].z() <= 0.05 && close < 10; ++j)
      if ((near[j] - near[i]).norm() <= 0.05) ++close;
    if (close >= 10) {
      z_base = near[i].z();
      break;
    }
  }
  return {c.x(), c.y(), z_base};
}

void CloudCaptureSpec::Check() const {
  if (cloud_path.empty()) throw std::invalid_argument("from-cloud: no cloud file given");
  SensorByName(sensor);
  if (!(distance_m > 0.1 && distance_m < 30.0))
    throw std::invalid_argument("from-cloud: distance_m must be in (0.1, 30) m");
  if (!(height_m > 0.05 && height_m < 10.0))
    throw std::invalid_argument("from-cloud: height_m must be in (0.05, 10) m");
  if (azimuths_deg.empty()) throw std::invalid_argument("from-cloud: no azimuths");
  if (!(std::abs(pitch_deg) < 80.0))
    throw std::invalid_argument("from-cloud: pitch must be below 80 degrees");
  if (!std::isfinite(roll_deg)) throw std::invalid_argument("from-cloud: roll must be finite");
  if (!stem_base_m.allFinite()) throw std::invalid_argument("from-cloud: stem base must be finite");
  splat.Check();
}

namespace {

/// A number, or null when it is not finite.
nlohmann::json NumOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

/// from_cloud.json: how the virtual capture was made (the cloud, the camera, the splats), the
/// scan's own section 1.3 m up (not a reference: what the cloud says) and per frame how much
/// of the side facing the camera the scan covers there (VisibleScanCoverage).
std::string FromCloudJson(const CloudCaptureSpec& spec,
                          const PointCloudData& cloud,
                          const SplatCloud& splats,
                          const StemSlice& slice,
                          const std::vector<double>& coverage,
                          const StemReference* ref) {
  nlohmann::json j;
  j["cloud"] = spec.cloud_path;
  j["points"] = cloud.points_m.size();
  j["stem_base_m"] = {spec.stem_base_m.x(), spec.stem_base_m.y(), spec.stem_base_m.z()};
  j["stem_base_estimated"] = spec.stem_base_estimated;
  j["sensor"] = spec.sensor;
  j["portrait"] = spec.portrait;
  j["distance_m"] = spec.distance_m;
  j["height_m"] = spec.height_m;
  j["azimuths_deg"] = spec.azimuths_deg;
  j["pitch_deg"] = spec.pitch_deg;
  j["roll_deg"] = spec.roll_deg;
  j["seed"] = spec.seed;
  j["splat"] = {{"neighbours", spec.splat.neighbours},
                {"radius_factor", spec.splat.radius_factor},
                {"max_radius_m", spec.splat.max_radius_m},
                {"max_radius_relative", spec.splat.max_radius_relative},
                {"max_radius_used_m", splats.max_radius_m},
                {"curved", spec.splat.curved},
                {"patch_neighbours", spec.splat.patch_neighbours},
                {"max_curvature_factor", spec.splat.max_curvature_factor},
                {"max_offset_factor", spec.splat.max_offset_factor},
                {"cull_back_faces", spec.splat.cull_back_faces},
                {"median_spacing_m", splats.median_spacing_m}};
  j["ground_plane_added"] = spec.add_ground;
  j["scan_slice_1.3m"] = {{"circle_diameter_cm", NumOrNull(slice.circle_diameter_cm)},
                          {"girth_diameter_cm", NumOrNull(slice.girth_diameter_cm)},
                          {"caliper_min_cm", NumOrNull(slice.caliper_min_cm)},
                          {"caliper_max_cm", NumOrNull(slice.caliper_max_cm)}};
  nlohmann::json cov = nlohmann::json::array();
  for (double c : coverage) cov.push_back(NumOrNull(c));
  j["scan_coverage_facing_camera_1.3m"] = cov;
  j["reference"] = spec.reference_path;
  if (ref) j["reference_source"] = ref->source;
  return j.dump(2) + "\n";
}

/// The truth of the virtual capture's one tree: the QSM reference's diameters where there is
/// one (DBH at 1.3 m), else none; its base.
TreeTruth CloudTreeTruth(const CloudCaptureSpec& spec, const StemReference* ref) {
  TreeTruth t;
  t.tree_id = "1";
  t.d030_cm = ref ? ref->d030_cm : kNan;
  t.dbh_cm = ref ? ref->d130_cm : kNan;
  t.dbh_height_m = ref ? 1.3 : 1.4;
  t.d270_cm = ref ? ref->d270_cm : kNan;
  t.straightness_3d = kNan;
  t.lean_deg = kNan;
  t.base_x_m = spec.stem_base_m.x();
  t.base_y_m = spec.stem_base_m.y();
  t.base_z_m = spec.stem_base_m.z();
  return t;
}

}  // namespace

void WriteCloudCapture(const CloudCaptureSpec& spec,
                       const std::string& dir,
                       bool overwrite,
                       const std::function<void(int, int)>& progress) {
  spec.Check();
  const PointCloudData cloud = ReadPointCloud(spec.cloud_path);
  StemReference ref;
  const bool have_ref = !spec.reference_path.empty();
  if (have_ref) ref = ReadQsmReference(spec.reference_path, spec.stem_base_m.z());
  const SplatCloud splats = MakeSplats(cloud.points_m, spec.splat);
  const SensorPreset& sensor = SensorByName(spec.sensor);
  CaptureInfo info;
  info.sensor = sensor.description + ", virtual capture of " + spec.cloud_path;
  info.depth = sensor.depth;
  info.depth_scale_m = 0.001;
  CaptureWriter writer(dir, info, overwrite);
  CaptureTruth truth;
  truth.generator = "forsense3d synth --from-cloud " + spec.cloud_path + " (" +
                    std::to_string(cloud.points_m.size()) + " points, median splat spacing " +
                    std::to_string(splats.median_spacing_m) + " m)";
  truth.trees.push_back(CloudTreeTruth(spec, have_ref ? &ref : nullptr));
  const int n = static_cast<int>(spec.azimuths_deg.size());
  const StemSlice slice = SliceStem(cloud.points_m, spec.stem_base_m, 1.3);
  std::vector<double> coverage;
  for (int i = 0; i < n; ++i) {
    coverage.push_back(VisibleScanCoverage(slice, spec.azimuths_deg[static_cast<size_t>(i)]));
    const CloudFrame f =
        RenderCloudFrame(splats, spec, spec.azimuths_deg[static_cast<size_t>(i)], i);
    const RenderedFrame& exact = f.exact;
    const DepthImage& depth = f.depth;
    const CameraPose& pose = f.pose;
    char name[16];
    std::snprintf(name, sizeof(name), "%06d", i);
    FrameToWrite w;
    w.name = name;
    w.depth = &depth;
    w.timestamp_s = i;
    w.gravity_in_camera = pose.GravityInCamera();
    writer.AddFrame(w);
    FrameTruth ft;
    ft.frame = name;
    int stem = 0;
    for (size_t p = 0; p < exact.kind.size(); ++p)
      stem += exact.kind[p] == static_cast<uint8_t>(HitKind::kStem) && depth.depth_m[p] > 0.0f;
    ft.tree_ids = {"1"};
    ft.stem_pixels = {stem};
    ft.distances_m = {spec.distance_m};
    ft.camera_height_m = spec.height_m;
    truth.frames.push_back(ft);
    if (progress) progress(i + 1, n);
  }
  writer.AddTextFile("truth.json", TruthToJson(truth));
  writer.AddTextFile(
      "from_cloud.json",
      FromCloudJson(spec, cloud, splats, slice, coverage, have_ref ? &ref : nullptr));
  writer.Commit();
}

}  // namespace forsense3d::synth
