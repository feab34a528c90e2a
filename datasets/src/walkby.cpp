#include "forsense3d/synth/walkby.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/random.hpp"
#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {

namespace {

constexpr double kDeg = M_PI / 180.0;

/// Half the horizontal field of view of the sensor as held (radians).
double HalfFieldOfView(const SensorPreset& sensor, bool portrait) {
  const Intrinsics& k = sensor.depth;
  return portrait ? std::atan(0.5 * k.height_px / k.fy_px) : std::atan(0.5 * k.width_px / k.fx_px);
}

/// One stem of the two-species mix at a planting position.
StemSpec DrawStem(Random& rng, const WalkbyParams& p) {
  StemSpec st;
  const bool large = rng.Bernoulli(0.65);
  if (large) {  // a pine-like stem: larger, tapering faster, deep bark ridges
    st.dbh_m = std::clamp(rng.Normal(0.28, 0.06), 0.14, 0.48);
    st.taper_cm_per_m = rng.Uniform(1.0, 1.6);
    st.height_m = rng.Uniform(10.0, 16.0);
    st.bark.ridges = static_cast<int>(rng.Uniform(14, 30));
  } else {  // a eucalypt-like stem: smaller, smoother
    st.dbh_m = std::clamp(rng.Normal(0.19, 0.04), 0.10, 0.32);
    st.taper_cm_per_m = rng.Uniform(0.6, 1.0);
    st.height_m = rng.Uniform(9.0, 14.0);
    st.bark.ridges = static_cast<int>(rng.Uniform(30, 60));
  }
  const double bark_max = large ? p.max_bark_m : 0.4 * p.max_bark_m;
  st.bark.amplitude_m = rng.Uniform(std::min(0.0005, bark_max), bark_max);
  st.ellipticity = 0.5 * rng.Uniform(0.0, p.max_ovality);  // ovality = 2 (a - b) / (a + b)
  st.ellipse_azimuth_deg = rng.Uniform(0.0, 180.0);
  st.lean_deg = rng.Uniform(0.0, 3.0);
  st.lean_azimuth_deg = rng.Uniform(0.0, 360.0);
  if (rng.Bernoulli(0.3)) {
    SweepSpec bow;
    bow.amplitude_m = rng.Uniform(0.01, 0.04);
    bow.azimuth_deg = rng.Uniform(0.0, 360.0);
    st.sweeps.push_back(bow);
  }
  return st;
}

/// A forked tree at `parent`'s planting position (ForkedStems): each stem 70-85% of its DBH,
/// parting at 0.4-1.0 m towards a random azimuth, sections elliptical up to the parent's.
std::array<StemSpec, 2> DrawForkedStems(Random& rng, const StemSpec& parent, int group) {
  const double fork_h = rng.Uniform(0.4, 1.0);
  const double part_az = rng.Uniform(0.0, 360.0);
  const std::array<double, 2> dbh = {std::max(0.08, parent.dbh_m * rng.Uniform(0.7, 0.85)),
                                     std::max(0.08, parent.dbh_m * rng.Uniform(0.7, 0.85))};
  std::array<StemSpec, 2> out = ForkedStems(parent, fork_h, part_az, dbh, group);
  for (StemSpec& st : out) {
    st.ellipticity = rng.Uniform(0.0, std::max(parent.ellipticity, 0.01));
    st.ellipse_azimuth_deg = rng.Uniform(0.0, 180.0);
  }
  return out;
}

}  // namespace

std::array<StemSpec, 2> ForkedStems(const StemSpec& parent,
                                    double fork_height_m,
                                    double part_azimuth_deg,
                                    const std::array<double, 2>& dbh_m,
                                    int group) {
  std::array<StemSpec, 2> out = {parent, parent};
  double radius_sum = 0.0;
  for (int k = 0; k < 2; ++k) {
    StemSpec& st = out[static_cast<size_t>(k)];
    st.dbh_m = dbh_m[static_cast<size_t>(k)];
    st.sweeps.clear();
    st.fork_group = group;
    st.fork_height_m = fork_height_m;
    radius_sum += 0.5 * st.dbh_m - 0.005 * st.taper_cm_per_m * (fork_height_m - 1.4);
  }
  const double s0 = 0.3 * radius_sum;
  const double lean = std::atan((radius_sum - s0) / (2.0 * fork_height_m)) / kDeg;
  const Eigen::Vector2d u(std::cos(part_azimuth_deg * kDeg), std::sin(part_azimuth_deg * kDeg));
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? 1.0 : -1.0;
    StemSpec& st = out[static_cast<size_t>(k)];
    st.position_m = parent.position_m + sign * 0.5 * s0 * u;
    st.lean_deg = lean;
    st.lean_azimuth_deg = std::fmod(part_azimuth_deg + (k == 0 ? 0.0 : 180.0), 360.0);
  }
  return out;
}

void WalkbyParams::Check() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("walk-by: ") + what);
  };
  SensorByName(sensor);  // throws for an unknown name
  require(rows == 1 || rows == 2, "rows must be 1 or 2");
  require(positions_per_row >= 1 && positions_per_row <= 2000, "positions_per_row must be 1-2000");
  require(min_spacing_m >= 1.0 && max_spacing_m >= min_spacing_m && max_spacing_m <= 20.0,
          "need 1 <= min_spacing_m <= max_spacing_m <= 20");
  require(row_spacing_m >= 1.0 && row_spacing_m <= 20.0, "row_spacing_m must be in [1, 20]");
  require(gap_fraction >= 0.0 && gap_fraction < 0.5, "gap_fraction must be in [0, 0.5)");
  require(fork_fraction >= 0.0 && fork_fraction <= 0.5, "fork_fraction must be in [0, 0.5]");
  require(min_distance_m >= 0.5 && max_distance_m >= min_distance_m && max_distance_m <= 15.0,
          "need 0.5 <= min_distance_m <= max_distance_m <= 15");
  require(speed_m_s > 0.05 && speed_m_s < 5.0, "speed_m_s must be in (0.05, 5)");
  require(fps > 0.0 && fps <= 120.0, "fps must be in (0, 120]");
  require(max_ovality >= 0.0 && max_ovality <= 0.3, "max_ovality must be in [0, 0.3]");
  require(max_bark_m >= 0.0 && max_bark_m < 0.03, "max_bark_m must be in [0, 0.03)");
  require(jitter_deg >= 0.0 && jitter_deg < 10.0, "jitter_deg must be in [0, 10)");
  require(bob_m >= 0.0 && bob_m < 0.2, "bob_m must be in [0, 0.2)");
}

namespace {

/// A stem at its planting position, and where a survey places it: the x of its axis at
/// breast height.
struct Planted {
  double x = 0.0;
  StemSpec stem;
};

Planted PlantedAt(const StemSpec& st) {
  return Planted{
      st.position_m.x() + 1.4 * std::tan(st.lean_deg * kDeg) * std::cos(st.lean_azimuth_deg * kDeg),
      st};
}

/// The planting positions, row by row, a stem or a gap at each (a row's ends always a stem);
/// the stems numbered in walking order. The range of the positions along the walk.
std::pair<double, double> PlantRows(const WalkbyParams& p,
                                    Random& rng,
                                    Random& fork_rng,
                                    Scene* s) {
  int fork_groups = 0;
  std::vector<Planted> planted;
  double x_min = 1e9, x_max = -1e9;
  for (int row = 1; row <= p.rows; ++row) {
    const double spacing = rng.Uniform(p.min_spacing_m, p.max_spacing_m);
    const double y_row = (row - 1) * p.row_spacing_m;
    const double x0 = row == 1 ? 0.0 : 0.5 * spacing;
    for (int k = 0; k < p.positions_per_row; ++k) {
      const Eigen::Vector2d at(x0 + k * spacing + rng.Normal(0.0, 0.1),
                               y_row + rng.Normal(0.0, 0.1));
      const bool end = k == 0 || k + 1 == p.positions_per_row;
      StemSpec st = DrawStem(rng, p);  // drawn for gaps too, so a gap does not shift the rest
      if (!end && rng.Bernoulli(p.gap_fraction)) {
        s->gaps.push_back(GapSpec{row, at});
        continue;
      }
      st.position_m = at;
      st.row = row;
      if (!end && p.fork_fraction > 0.0 && fork_rng.Bernoulli(p.fork_fraction)) {
        for (const StemSpec& fork : DrawForkedStems(fork_rng, st, ++fork_groups))
          planted.push_back(PlantedAt(fork));
      } else {
        planted.push_back(PlantedAt(st));
      }
      x_min = std::min(x_min, at.x());
      x_max = std::max(x_max, at.x());
    }
  }
  std::stable_sort(
      planted.begin(), planted.end(), [](const Planted& a, const Planted& b) { return a.x < b.x; });
  for (size_t i = 0; i < planted.size(); ++i) {
    planted[i].stem.tree_id = static_cast<int>(i) + 1;  // walking order
    s->stems.push_back(planted[i].stem);
  }
  return {x_min, x_max};
}

/// Bushes along the rows, clear of the stems and of the walking line (y from half the walking
/// distance in front of the first row to half a metre behind the last).
void AddBushes(const WalkbyParams& p,
               double distance,
               double far,
               double x_min,
               double x_max,
               Random& rng,
               Scene* s) {
  const int bushes = static_cast<int>(0.4 * (x_max - x_min + 2.0) * p.rows);
  for (int b = 0; b < bushes; ++b) {
    SphereSpec sp;
    sp.radius_m = rng.Uniform(0.08, 0.2);
    const double x = rng.Uniform(x_min - 1.0, x_max + 1.0);
    const double y = rng.Uniform(-0.5 * distance, far - distance + 0.5);
    bool clear = true;
    for (const StemSpec& st : s->stems)
      if ((st.position_m - Eigen::Vector2d(x, y)).norm() < st.dbh_m + sp.radius_m + 0.3)
        clear = false;
    if (!clear) continue;
    const double ground =
        std::tan(s->ground.slope_deg * kDeg) * (x * std::cos(s->ground.slope_azimuth_deg * kDeg) +
                                                y * std::sin(s->ground.slope_azimuth_deg * kDeg));
    sp.centre_m = Eigen::Vector3d(x, y, ground + rng.Uniform(-0.3, 0.4) * sp.radius_m);
    s->blobs.push_back(sp);
  }
}

}  // namespace

Scene WalkbyScene(const WalkbyParams& p) {
  p.Check();
  Random rng = Random::Derived(p.seed, 0x3a1cb7u);
  Random fork_rng = Random::Derived(p.seed, 0x5f0c2du);  // forks leave the other draws alone
  Scene s;
  s.name = p.name;
  s.seed = p.seed;
  s.camera.sensor = p.sensor;
  s.camera.portrait = p.portrait;
  const SensorPreset& sensor = SensorByName(p.sensor);
  const auto [x_min, x_max] = PlantRows(p, rng, fork_rng, &s);

  s.ground.slope_deg = rng.Uniform(0.0, 3.0);
  s.ground.slope_azimuth_deg = rng.Uniform(0.0, 360.0);
  s.ground.roughness_m = 0.02;
  if (p.vegetation) {
    s.clutter.undergrowth_blobs = 3;
    s.clutter.undergrowth_radius_m = 0.12;
    s.clutter.undergrowth_spread_m = 0.6;
    s.clutter.undergrowth_max_height_m = 0.35;
  }

  // The walk: along y = -distance in +x, looking across the rows.
  const double distance = rng.Uniform(p.min_distance_m, p.max_distance_m);
  const double half_fov = HalfFieldOfView(sensor, p.portrait);
  const double far = distance + (p.rows - 1) * p.row_spacing_m;
  const double margin = far * std::tan(half_fov) + 1.0;
  const double x_start = x_min - margin, x_end = x_max + margin;
  const double height = rng.Uniform(1.3, 1.5);
  s.camera.position_m = Eigen::Vector3d(x_start, -distance, height);
  s.camera.yaw_deg = 90.0 + rng.Uniform(-8.0, 8.0);
  s.camera.pitch_deg = rng.Uniform(-5.0, 5.0);
  s.walk.fps = p.fps;
  s.walk.speed_m_s = p.speed_m_s;
  s.walk.direction_deg = 0.0;
  s.walk.num_frames =
      std::max(1, static_cast<int>(std::ceil((x_end - x_start) / p.speed_m_s * p.fps)));
  s.walk.jitter_deg = p.jitter_deg;
  s.walk.bob_m = p.bob_m;
  if (p.vegetation) AddBushes(p, distance, far, x_min, x_max, rng, &s);
  s.Check();
  return s;
}

}  // namespace forsense3d::synth
