#include "forsense3d/synth/suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "forsense3d/core/random.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {

void SuiteParams::Check() const {
  if (num_captures < 1) throw std::invalid_argument("suite: num_captures must be >= 1");
  if (frames_per_capture < 1) throw std::invalid_argument("suite: frames_per_capture must be >= 1");
  if (!(min_distance_m > 0.3 && max_distance_m >= min_distance_m && max_distance_m < 30.0))
    throw std::invalid_argument("suite: need 0.3 < min_distance_m <= max_distance_m < 30");
  if (!(max_tilt_deg >= 0.0 && max_tilt_deg < 60.0))
    throw std::invalid_argument("suite: max_tilt_deg must be in [0, 60)");
  if (!(camera_height_m > 0.2 && camera_height_m < 5.0))
    throw std::invalid_argument("suite: camera_height_m must be in (0.2, 5)");
  if (sensors.empty()) throw std::invalid_argument("suite: sensors must not be empty");
  if (!condition.empty()) {
    const std::vector<std::string>& known = FieldConditions();
    if (std::find(known.begin(), known.end(), condition) == known.end()) {
      std::string list;
      for (const std::string& c : known) list += (list.empty() ? "" : ", ") + c;
      throw std::invalid_argument("suite: unknown condition \"" + condition + "\" (known: " + list +
                                  ")");
    }
  }
  for (const std::string& s : sensors) SensorByName(s);  // throws for an unknown name
}

const std::vector<std::string>& FieldConditions() {
  static const std::vector<std::string> conditions = {
      "no-gravity", "no-ground", "base", "close", "thin", "sparse", "tof-3.5m"};
  return conditions;
}

namespace {

/// Pitch (degrees, up positive) that aims the optical axis at `target_m` on a stem `distance_m`
/// away from a camera `height_m` above the ground.
double AimPitchDeg(double target_m, double height_m, double distance_m) {
  return std::atan2(target_m - height_m, distance_m) * 180.0 / M_PI;
}

/// Changes scene `s` (the standard suite's scene i) as the field condition says; its own
/// random stream, so that the standard draws are the same with and without a condition.
void ApplyFieldCondition(const std::string& condition, uint64_t seed, int i, Scene& s) {
  Random rng = Random::Derived(seed, 0xf1e1d000u + static_cast<uint64_t>(i));
  StemSpec& st = s.stems[0];
  const double roll = s.camera.roll_deg;
  const bool iphone = s.camera.sensor == "iphone-lidar";
  if (condition == "no-gravity") {
    s.record_gravity = false;
  } else if (condition == "no-ground") {
    s.ground.enabled = false;
    s.camera.height_m = rng.Uniform(1.3, 1.5);
    s.camera.distance_m = rng.Uniform(0.8, 2.5);
    s.camera.pitch_deg = AimPitchDeg(1.4, s.camera.height_m, s.camera.distance_m);
    s.camera.roll_deg = roll;
  } else if (condition == "base") {
    s.camera.height_m = rng.Uniform(0.3, 0.6);
    s.camera.distance_m = rng.Uniform(0.6, 1.2) + 0.5 * st.dbh_m;
    s.camera.pitch_deg = AimPitchDeg(0.3, s.camera.height_m, s.camera.distance_m);
    s.camera.roll_deg = roll;
  } else if (condition == "close") {
    s.camera.distance_m = rng.Uniform(iphone ? 0.3 : 0.5, 1.5) + 0.5 * st.dbh_m;
  } else if (condition == "thin") {
    st.dbh_m = rng.Uniform(0.03, 0.15);
    s.camera.distance_m = rng.Uniform(0.5, 2.5);
  } else if (condition == "sparse") {
    s.noise.sample_fraction = rng.Uniform(0.15, 0.25);
  } else if (condition == "tof-3.5m") {
    s.noise.max_range_m = 3.5;
    s.camera.distance_m = rng.Uniform(1.0, 3.2);
  }
}

}  // namespace

std::vector<Scene> SuiteScenes(const SuiteParams& p) {
  p.Check();
  std::vector<Scene> scenes;
  for (int i = 0; i < p.num_captures; ++i) {
    Random rng = Random::Derived(p.seed, 0x5017e000u + static_cast<uint64_t>(i));
    Scene s;
    char name[32];
    std::snprintf(name, sizeof(name), "suite-%03d", i);
    s.name = name;
    s.seed = p.seed * 1000003u + static_cast<uint64_t>(i);
    StemSpec st;
    st.dbh_m = rng.Uniform(0.15, 0.50);
    st.taper_cm_per_m = rng.Uniform(0.5, 1.5);
    st.height_m = 10.0;
    st.bark.amplitude_m = rng.Uniform(0.001, 0.003);
    st.bark.ridges = static_cast<int>(rng.Uniform(16, 40));
    st.ellipticity = rng.Uniform(0.0, 0.02);
    st.ellipse_azimuth_deg = rng.Uniform(0, 180);
    st.lean_deg = rng.Uniform(0, 3);
    st.lean_azimuth_deg = rng.Uniform(0, 360);
    // The random draws of the standard suite keep their order (its captures are unchanged).
    SweepSpec bow;
    const bool bowed = rng.Bernoulli(0.5);
    if (bowed) {
      bow.amplitude_m = rng.Uniform(0.0, 0.06);
      bow.azimuth_deg = rng.Uniform(0, 360);
    }
    s.ground.roughness_m = 0.01;
    s.ground.slope_deg = rng.Uniform(0, 5);
    s.ground.slope_azimuth_deg = rng.Uniform(0, 360);
    s.camera.sensor = p.sensors[static_cast<size_t>(i) % p.sensors.size()];
    s.camera.portrait = true;
    s.camera.distance_m = rng.Uniform(p.min_distance_m, p.max_distance_m);
    s.camera.height_m = p.camera_height_m + rng.Uniform(-0.1, 0.1);
    s.camera.azimuth_deg = rng.Uniform(0, 360);
    if (p.form) {
      // The camera looks from camera.azimuth_deg towards the tree: a bow in that direction
      // points at the camera. Across, along the line of sight, oblique, in turn.
      static constexpr double kSeenFrom[3] = {90.0, 0.0, 45.0};
      bow.amplitude_m = rng.Uniform(0.02, 0.06);
      bow.azimuth_deg = s.camera.azimuth_deg + kSeenFrom[i % 3] +
                        (rng.Bernoulli(0.5) ? 180.0 : 0.0) + rng.Uniform(-10.0, 10.0);
      if (rng.Bernoulli(0.5)) {
        st.flare.amplitude = rng.Uniform(0.1, 0.4);
        st.flare.decay_height_m = rng.Uniform(0.15, 0.35);
        st.flare.lobe_azimuth_deg = rng.Uniform(0, 360);
      }
      s.ground.roughness_m = 0.02;
      s.ground.slope_deg = rng.Uniform(0, 10);
    }
    if (bowed || p.form) st.sweeps.push_back(bow);
    s.stems.push_back(st);
    const double tilt = rng.Uniform(0.0, p.max_tilt_deg);
    const double direction = rng.Uniform(0.0, 2.0 * M_PI);
    s.camera.pitch_deg = tilt * std::cos(direction);
    s.camera.roll_deg = tilt * std::sin(direction);
    s.walk.num_frames = p.frames_per_capture;
    s.walk.jitter_deg = 0.5;
    s.walk.bob_m = 0.01;
    if (!p.condition.empty()) ApplyFieldCondition(p.condition, p.seed, i, s);
    s.Check();
    scenes.push_back(std::move(s));
  }
  return scenes;
}

void WriteSuite(const SuiteParams& params,
                const std::string& dir,
                bool overwrite,
                const std::function<void(int, int)>& progress) {
  const std::vector<Scene> scenes = SuiteScenes(params);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir) && !overwrite && !fs::is_empty(dir, ec))
    throw std::runtime_error(dir + ": exists and is not empty (use --overwrite)");
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot be created: " + ec.message());
  for (size_t i = 0; i < scenes.size(); ++i) {
    WriteSyntheticCapture(
        scenes[i], SceneToJson(scenes[i]), (fs::path(dir) / scenes[i].name).string(), overwrite);
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(scenes.size()));
  }
  nlohmann::json j;
  j["generator"] = "forsense3d synth --suite";
  j["num_captures"] = params.num_captures;
  j["frames_per_capture"] = params.frames_per_capture;
  j["seed"] = params.seed;
  j["distance_m"] = {params.min_distance_m, params.max_distance_m};
  j["max_tilt_deg"] = params.max_tilt_deg;
  j["camera_height_m"] = params.camera_height_m;
  j["sensors"] = params.sensors;
  j["form"] = params.form;
  j["condition"] = params.condition;
  nlohmann::json names = nlohmann::json::array();
  for (const Scene& s : scenes) names.push_back(s.name);
  j["captures"] = names;
  WriteFileAtomic((fs::path(dir) / "suite.json").string(), j.dump(2) + "\n");
}

}  // namespace forsense3d::synth
