#include "forsense3d/synth/scene.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/synth/sensors.hpp"

using nlohmann::json;

namespace forsense3d::synth {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("scene: " + what);
}

bool Finite(double v) { return std::isfinite(v); }

// Reads the keys of one JSON object, remembering which were used, so that Done() can reject
// unknown (misspelt) keys.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw std::invalid_argument("scene: " + Name() + " must be an object");
  }
  ~ObjectReader() = default;

  bool Has(const char* key) {
    used_.insert(key);
    return j_.contains(key) && !j_.at(key).is_null();
  }
  const json& At(const char* key) {
    used_.insert(key);
    return j_.at(key);
  }
  std::string Key(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

  void Num(const char* key, double& out) {
    if (!Has(key)) return;
    const json& v = j_.at(key);
    if (!v.is_number()) throw std::invalid_argument("scene: " + Key(key) + " must be a number");
    out = v.get<double>();
  }
  void Int(const char* key, int& out) {
    if (!Has(key)) return;
    const json& v = j_.at(key);
    if (!v.is_number_integer())
      throw std::invalid_argument("scene: " + Key(key) + " must be an integer");
    out = v.get<int>();
  }
  void U64(const char* key, uint64_t& out) {
    if (!Has(key)) return;
    const json& v = j_.at(key);
    if (!v.is_number_integer() || v.get<int64_t>() < 0)
      throw std::invalid_argument("scene: " + Key(key) + " must be a non-negative integer");
    out = v.get<uint64_t>();
  }
  void Bool(const char* key, bool& out) {
    if (!Has(key)) return;
    if (!j_.at(key).is_boolean())
      throw std::invalid_argument("scene: " + Key(key) + " must be true or false");
    out = j_.at(key).get<bool>();
  }
  void Str(const char* key, std::string& out) {
    if (!Has(key)) return;
    if (!j_.at(key).is_string())
      throw std::invalid_argument("scene: " + Key(key) + " must be a string");
    out = j_.at(key).get<std::string>();
  }
  template <int N>
  void Vec(const char* key, Eigen::Matrix<double, N, 1>& out) {
    if (!Has(key)) return;
    const json& v = j_.at(key);
    if (!v.is_array() || v.size() != N)
      throw std::invalid_argument("scene: " + Key(key) + " must be an array of " +
                                  std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) {
      if (!v[i].is_number())
        throw std::invalid_argument("scene: " + Key(key) + " must hold numbers");
      out[i] = v[i].get<double>();
    }
  }
  void Done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key()))
        throw std::invalid_argument("scene: unknown key " + Key(it.key().c_str()));
  }

 private:
  std::string Name() const { return path_.empty() ? "the scene" : path_; }
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

template <typename T, typename F>
void ReadArray(ObjectReader& r, const char* key, std::vector<T>& out, F&& read_one) {
  if (!r.Has(key)) return;
  const json& arr = r.At(key);
  if (!arr.is_array()) throw std::invalid_argument("scene: " + r.Key(key) + " must be an array");
  out.clear();
  for (size_t i = 0; i < arr.size(); ++i) {
    ObjectReader item(arr[i], r.Key(key) + "[" + std::to_string(i) + "]");
    T value{};
    read_one(item, value);
    item.Done();
    out.push_back(value);
  }
}

void ReadStem(ObjectReader& r, StemSpec& s) {
  r.Int("tree_id", s.tree_id);
  r.Int("row", s.row);
  r.Int("fork_group", s.fork_group);
  r.Num("fork_height_m", s.fork_height_m);
  r.Vec<2>("position_m", s.position_m);
  r.Num("dbh_m", s.dbh_m);
  r.Num("taper_cm_per_m", s.taper_cm_per_m);
  r.Num("height_m", s.height_m);
  r.Num("lean_deg", s.lean_deg);
  r.Num("lean_azimuth_deg", s.lean_azimuth_deg);
  r.Num("ellipticity", s.ellipticity);
  r.Num("ellipse_azimuth_deg", s.ellipse_azimuth_deg);
  if (r.Has("bark")) {
    ObjectReader b(r.At("bark"), r.Key("bark"));
    b.Num("amplitude_m", s.bark.amplitude_m);
    b.Int("ridges", s.bark.ridges);
    b.Num("vertical_wavelength_m", s.bark.vertical_wavelength_m);
    b.Done();
  }
  if (r.Has("flare")) {
    ObjectReader f(r.At("flare"), r.Key("flare"));
    f.Num("amplitude", s.flare.amplitude);
    f.Num("decay_height_m", s.flare.decay_height_m);
    f.Int("lobes", s.flare.lobes);
    f.Num("lobe_amplitude", s.flare.lobe_amplitude);
    f.Num("lobe_azimuth_deg", s.flare.lobe_azimuth_deg);
    f.Done();
  }
  ReadArray(r, "sweeps", s.sweeps, [](ObjectReader& w, SweepSpec& sw) {
    std::string shape = "bow";
    w.Str("shape", shape);
    if (shape == "bow") {
      sw.shape = SweepSpec::Shape::kBow;
    } else if (shape == "curve") {
      sw.shape = SweepSpec::Shape::kCurve;
    } else {
      throw std::invalid_argument("scene: sweep shape must be \"bow\" or \"curve\"");
    }
    w.Num("amplitude_m", sw.amplitude_m);
    w.Num("azimuth_deg", sw.azimuth_deg);
    w.Num("start_height_m", sw.start_height_m);
    w.Num("end_height_m", sw.end_height_m);
  });
  ReadArray(r, "stubs", s.stubs, [](ObjectReader& b, BranchStubSpec& st) {
    b.Num("height_m", st.height_m);
    b.Num("azimuth_deg", st.azimuth_deg);
    b.Num("elevation_deg", st.elevation_deg);
    b.Num("length_m", st.length_m);
    b.Num("diameter_m", st.diameter_m);
  });
}

constexpr EnumName<NoiseSpec::Model> kNoiseModelNames[] = {
    {NoiseSpec::Model::kSensorDefault, "sensor"},
    {NoiseSpec::Model::kNone, "none"},
    {NoiseSpec::Model::kStereo, "stereo"},
    {NoiseSpec::Model::kTimeOfFlight, "tof"},
};
// The models' other names: the sensors they are measured on.
constexpr EnumName<NoiseSpec::Model> kNoiseModelSensorNames[] = {
    {NoiseSpec::Model::kStereo, "d455"},
    {NoiseSpec::Model::kTimeOfFlight, "iphone"},
};

NoiseSpec::Model ParseNoiseModel(const std::string& name) {
  for (const EnumName<NoiseSpec::Model>& other : kNoiseModelSensorNames)
    if (name == other.name) return other.value;
  return ValueOf(kNoiseModelNames, name, "scene noise.model");
}

}  // namespace

void Scene::Check() const {
  Require(!stems.empty() || !walls.empty(), "needs at least one stem or wall");
  Require(depth_scale_m > 0.0 && Finite(depth_scale_m), "depth_scale_m must be positive");
  Require(noise.sample_fraction > 0.0 && noise.sample_fraction <= 1.0,
          "noise.sample_fraction must be in (0, 1]");
  if (render_rgb)
    Require(SensorByName(camera.sensor).rgb.has_value(), "rgb: the sensor has no rgb stream");
  std::set<int> ids;
  for (const StemSpec& s : stems) {
    const std::string id = "stem " + std::to_string(s.tree_id);
    Require(ids.insert(s.tree_id).second, id + ": tree_id is used twice");
    Require(s.position_m.allFinite(), id + ": position_m must be finite");
    Require(s.dbh_m > 0.01 && s.dbh_m < 3.0, id + ": dbh_m must be in (0.01, 3) m");
    Require(Finite(s.taper_cm_per_m) && s.taper_cm_per_m >= 0.0 && s.taper_cm_per_m < 20.0,
            id + ": taper_cm_per_m must be in [0, 20)");
    Require(s.height_m > 1.0 && s.height_m < 60.0, id + ": height_m must be in (1, 60) m");
    Require(s.lean_deg >= 0.0 && s.lean_deg < 60.0, id + ": lean_deg must be in [0, 60)");
    Require(std::abs(s.ellipticity) < 0.5, id + ": |ellipticity| must be below 0.5");
    Require(s.fork_group >= 0, id + ": fork_group must be >= 0");
    Require(s.fork_group == 0 || (s.fork_height_m >= 0.0 && s.fork_height_m < s.height_m),
            id + ": fork_height_m must be in [0, height_m) for a forked stem");
    Require(s.bark.amplitude_m >= 0.0 && s.bark.amplitude_m < 0.05,
            id + ": bark.amplitude_m must be in [0, 0.05) m");
    Require(s.bark.ridges >= 1 && s.bark.ridges <= 200, id + ": bark.ridges must be 1-200");
    Require(s.bark.vertical_wavelength_m > 0.01, id + ": bark.vertical_wavelength_m too small");
    Require(s.flare.amplitude >= 0.0 && s.flare.amplitude < 2.0,
            id + ": flare.amplitude must be in [0, 2)");
    Require(s.flare.decay_height_m > 0.01, id + ": flare.decay_height_m must exceed 0.01 m");
    Require(s.flare.lobes >= 0, id + ": flare.lobes must be >= 0");
    Require(std::abs(s.flare.lobe_amplitude) <= 1.0, id + ": |flare.lobe_amplitude| <= 1");
    for (const SweepSpec& w : s.sweeps) {
      Require(Finite(w.amplitude_m) && std::abs(w.amplitude_m) < 1.0,
              id + ": sweep amplitude_m must be below 1 m");
      Require(w.end_height_m > w.start_height_m, id + ": sweep end_height_m <= start_height_m");
    }
    for (const BranchStubSpec& b : s.stubs) {
      Require(b.diameter_m > 0.0 && b.length_m > 0.0, id + ": stub diameter and length > 0");
      Require(b.height_m > 0.0 && b.height_m < s.height_m, id + ": stub height out of the stem");
    }
  }
  Require(Finite(ground.slope_deg) && std::abs(ground.slope_deg) < 45.0,
          "ground.slope_deg must be below 45");
  Require(ground.roughness_m >= 0.0 && ground.roughness_m < 0.5,
          "ground.roughness_m must be in [0, 0.5)");
  Require(ground.roughness_wavelength_m > 0.02, "ground.roughness_wavelength_m too small");
  Require(clutter.undergrowth_blobs >= 0 && clutter.undergrowth_blobs <= 200,
          "clutter.undergrowth_blobs must be 0-200");
  for (const SphereSpec& s : blobs) Require(s.radius_m > 0.0, "blobs: radius_m must be > 0");
  for (const WallSpec& w : walls) Require(w.normal.norm() > 1e-9, "walls: normal must be nonzero");
  SensorByName(camera.sensor);  // throws for an unknown sensor
  Require(camera.distance_m > 0.05 && camera.distance_m < 50.0,
          "camera.distance_m must be in (0.05, 50) m");
  Require(camera.height_m > -5.0 && camera.height_m < 20.0, "camera.height_m out of range");
  Require(std::abs(camera.pitch_deg) < 80.0, "camera.pitch_deg must be below 80");
  Require(Finite(camera.roll_deg) && Finite(camera.yaw_deg) && Finite(camera.azimuth_deg),
          "camera angles must be finite");
  if (!camera.position_m) Require(!stems.empty(), "camera aim mode needs a stem");
  if (camera.target_tree_id >= 0)
    Require(ids.count(camera.target_tree_id) == 1, "camera.target_tree_id names no stem");
  Require(walk.num_frames >= 1 && walk.num_frames <= 100000, "walk.num_frames must be >= 1");
  Require(walk.fps > 0.0 && walk.fps <= 1000.0, "walk.fps must be in (0, 1000]");
  Require(walk.speed_m_s >= 0.0 && walk.speed_m_s < 20.0, "walk.speed_m_s must be in [0, 20)");
  Require(walk.jitter_deg >= 0.0 && walk.jitter_deg < 20.0, "walk.jitter_deg must be in [0, 20)");
  Require(walk.bob_m >= 0.0 && walk.bob_m < 1.0, "walk.bob_m must be in [0, 1)");
  Require(noise.subpixel_px >= 0.0 && noise.baseline_m > 0.0, "noise: bad stereo parameters");
  Require(noise.flying_pixel_prob >= 0.0 && noise.flying_pixel_prob <= 1.0,
          "noise.flying_pixel_prob must be in [0, 1]");
  Require(noise.hole_fraction >= 0.0 && noise.hole_fraction < 0.5,
          "noise.hole_fraction must be in [0, 0.5)");
  Require(noise.tof_sigma_m >= 0.0 && noise.tof_sigma_per_m >= 0.0 && noise.tof_smooth_px >= 0.0,
          "noise: bad time-of-flight parameters");
  Require(noise.min_range_m >= 0.0 && noise.max_range_m >= 0.0, "noise: range limits >= 0");
}

Scene ParseSceneJson(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("scene: not valid JSON: ") + e.what());
  }
  Scene s;
  ObjectReader r(j, "");
  r.Str("name", s.name);
  r.U64("seed", s.seed);
  r.Num("depth_scale_m", s.depth_scale_m);
  r.Bool("rgb", s.render_rgb);
  r.Bool("record_gravity", s.record_gravity);
  ReadArray(r, "stems", s.stems, [](ObjectReader& sr, StemSpec& st) { ReadStem(sr, st); });
  if (r.Has("ground")) {
    ObjectReader g(r.At("ground"), "ground");
    g.Bool("enabled", s.ground.enabled);
    g.Num("height_at_origin_m", s.ground.height_at_origin_m);
    g.Num("slope_deg", s.ground.slope_deg);
    g.Num("slope_azimuth_deg", s.ground.slope_azimuth_deg);
    g.Num("roughness_m", s.ground.roughness_m);
    g.Num("roughness_wavelength_m", s.ground.roughness_wavelength_m);
    g.Done();
  }
  if (r.Has("clutter")) {
    ObjectReader c(r.At("clutter"), "clutter");
    c.Int("undergrowth_blobs", s.clutter.undergrowth_blobs);
    c.Num("undergrowth_radius_m", s.clutter.undergrowth_radius_m);
    c.Num("undergrowth_spread_m", s.clutter.undergrowth_spread_m);
    c.Num("undergrowth_max_height_m", s.clutter.undergrowth_max_height_m);
    c.Done();
  }
  ReadArray(r, "blobs", s.blobs, [](ObjectReader& b, SphereSpec& sp) {
    b.Vec<3>("centre_m", sp.centre_m);
    b.Num("radius_m", sp.radius_m);
  });
  ReadArray(r, "gaps", s.gaps, [](ObjectReader& g, GapSpec& gap) {
    g.Int("row", gap.row);
    g.Vec<2>("position_m", gap.position_m);
  });
  ReadArray(r, "walls", s.walls, [](ObjectReader& w, WallSpec& wall) {
    w.Vec<3>("point_m", wall.point_m);
    w.Vec<3>("normal", wall.normal);
  });
  if (r.Has("camera")) {
    ObjectReader c(r.At("camera"), "camera");
    c.Str("sensor", s.camera.sensor);
    c.Bool("portrait", s.camera.portrait);
    c.Int("target_tree_id", s.camera.target_tree_id);
    c.Num("distance_m", s.camera.distance_m);
    c.Num("height_m", s.camera.height_m);
    c.Num("azimuth_deg", s.camera.azimuth_deg);
    if (c.Has("position_m")) {
      Eigen::Vector3d p;
      c.Vec<3>("position_m", p);
      s.camera.position_m = p;
    }
    c.Num("yaw_deg", s.camera.yaw_deg);
    c.Num("pitch_deg", s.camera.pitch_deg);
    c.Num("roll_deg", s.camera.roll_deg);
    c.Done();
  }
  if (r.Has("walk")) {
    ObjectReader w(r.At("walk"), "walk");
    w.Int("num_frames", s.walk.num_frames);
    w.Num("fps", s.walk.fps);
    w.Num("speed_m_s", s.walk.speed_m_s);
    w.Num("direction_deg", s.walk.direction_deg);
    w.Num("jitter_deg", s.walk.jitter_deg);
    w.Num("bob_m", s.walk.bob_m);
    w.Done();
  }
  if (r.Has("noise")) {
    ObjectReader n(r.At("noise"), "noise");
    std::string model = "sensor";
    n.Str("model", model);
    s.noise.model = ParseNoiseModel(model);
    n.Num("subpixel_px", s.noise.subpixel_px);
    n.Num("baseline_m", s.noise.baseline_m);
    n.Num("flying_pixel_prob", s.noise.flying_pixel_prob);
    n.Bool("stereo_shadow", s.noise.stereo_shadow);
    n.Num("hole_fraction", s.noise.hole_fraction);
    n.Num("tof_sigma_m", s.noise.tof_sigma_m);
    n.Num("tof_sigma_per_m", s.noise.tof_sigma_per_m);
    n.Num("tof_smooth_px", s.noise.tof_smooth_px);
    n.Num("tof_edge_blur_prob", s.noise.tof_edge_blur_prob);
    n.Num("min_range_m", s.noise.min_range_m);
    n.Num("max_range_m", s.noise.max_range_m);
    n.Num("sample_fraction", s.noise.sample_fraction);
    n.Done();
  }
  r.Done();
  s.Check();
  return s;
}

namespace {

const char* NoiseModelName(NoiseSpec::Model m) { return NameOf(kNoiseModelNames, m); }

json Vec(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

namespace {

/// One stem of scene.json: its shape, bark, flare, sweeps, branch stubs, row and fork.
json StemJson(const StemSpec& st) {
  json sweeps = json::array();
  for (const SweepSpec& w : st.sweeps)
    sweeps.push_back({{"shape", w.shape == SweepSpec::Shape::kBow ? "bow" : "curve"},
                      {"amplitude_m", w.amplitude_m},
                      {"azimuth_deg", w.azimuth_deg},
                      {"start_height_m", w.start_height_m},
                      {"end_height_m", w.end_height_m}});
  json stubs = json::array();
  for (const BranchStubSpec& b : st.stubs)
    stubs.push_back({{"height_m", b.height_m},
                     {"azimuth_deg", b.azimuth_deg},
                     {"elevation_deg", b.elevation_deg},
                     {"length_m", b.length_m},
                     {"diameter_m", b.diameter_m}});
  json stem({{"tree_id", st.tree_id},
             {"position_m", Vec(st.position_m)},
             {"dbh_m", st.dbh_m},
             {"taper_cm_per_m", st.taper_cm_per_m},
             {"height_m", st.height_m},
             {"lean_deg", st.lean_deg},
             {"lean_azimuth_deg", st.lean_azimuth_deg},
             {"ellipticity", st.ellipticity},
             {"ellipse_azimuth_deg", st.ellipse_azimuth_deg},
             {"bark",
              {{"amplitude_m", st.bark.amplitude_m},
               {"ridges", st.bark.ridges},
               {"vertical_wavelength_m", st.bark.vertical_wavelength_m}}},
             {"flare",
              {{"amplitude", st.flare.amplitude},
               {"decay_height_m", st.flare.decay_height_m},
               {"lobes", st.flare.lobes},
               {"lobe_amplitude", st.flare.lobe_amplitude},
               {"lobe_azimuth_deg", st.flare.lobe_azimuth_deg}}},
             {"sweeps", sweeps},
             {"stubs", stubs}});
  if (st.row > 0) stem["row"] = st.row;
  if (st.fork_group > 0) {
    stem["fork_group"] = st.fork_group;
    stem["fork_height_m"] = st.fork_height_m;
  }
  return stem;
}

/// The camera, the walk and the sensor noise of scene.json.
void AddSensingJson(const Scene& s, json* out) {
  json& j = *out;
  const CameraSpec& cam = s.camera;
  j["camera"] = {{"sensor", cam.sensor},
                 {"portrait", cam.portrait},
                 {"target_tree_id", cam.target_tree_id},
                 {"distance_m", cam.distance_m},
                 {"height_m", cam.height_m},
                 {"azimuth_deg", cam.azimuth_deg},
                 {"yaw_deg", cam.yaw_deg},
                 {"pitch_deg", cam.pitch_deg},
                 {"roll_deg", cam.roll_deg}};
  if (cam.position_m) j["camera"]["position_m"] = Vec(*cam.position_m);
  const WalkSpec& w = s.walk;
  j["walk"] = {{"num_frames", w.num_frames},
               {"fps", w.fps},
               {"speed_m_s", w.speed_m_s},
               {"direction_deg", w.direction_deg},
               {"jitter_deg", w.jitter_deg},
               {"bob_m", w.bob_m}};
  const NoiseSpec& n = s.noise;
  j["noise"] = {{"model", NoiseModelName(n.model)},
                {"subpixel_px", n.subpixel_px},
                {"baseline_m", n.baseline_m},
                {"flying_pixel_prob", n.flying_pixel_prob},
                {"stereo_shadow", n.stereo_shadow},
                {"hole_fraction", n.hole_fraction},
                {"tof_sigma_m", n.tof_sigma_m},
                {"tof_sigma_per_m", n.tof_sigma_per_m},
                {"tof_smooth_px", n.tof_smooth_px},
                {"tof_edge_blur_prob", n.tof_edge_blur_prob},
                {"min_range_m", n.min_range_m},
                {"max_range_m", n.max_range_m},
                {"sample_fraction", n.sample_fraction}};
}

}  // namespace

std::string SceneToJson(const Scene& s) {
  json j;
  j["name"] = s.name;
  j["seed"] = s.seed;
  j["depth_scale_m"] = s.depth_scale_m;
  j["rgb"] = s.render_rgb;
  j["record_gravity"] = s.record_gravity;
  json stems = json::array();
  for (const StemSpec& st : s.stems) stems.push_back(StemJson(st));
  j["stems"] = stems;
  const GroundSpec& g = s.ground;
  j["ground"] = {{"enabled", g.enabled},
                 {"height_at_origin_m", g.height_at_origin_m},
                 {"slope_deg", g.slope_deg},
                 {"slope_azimuth_deg", g.slope_azimuth_deg},
                 {"roughness_m", g.roughness_m},
                 {"roughness_wavelength_m", g.roughness_wavelength_m}};
  const ClutterSpec& c = s.clutter;
  j["clutter"] = {{"undergrowth_blobs", c.undergrowth_blobs},
                  {"undergrowth_radius_m", c.undergrowth_radius_m},
                  {"undergrowth_spread_m", c.undergrowth_spread_m},
                  {"undergrowth_max_height_m", c.undergrowth_max_height_m}};
  json blobs = json::array();
  for (const SphereSpec& b : s.blobs)
    blobs.push_back({{"centre_m", Vec(b.centre_m)}, {"radius_m", b.radius_m}});
  j["blobs"] = blobs;
  json walls = json::array();
  for (const WallSpec& w : s.walls)
    walls.push_back({{"point_m", Vec(w.point_m)}, {"normal", Vec(w.normal)}});
  j["walls"] = walls;
  if (!s.gaps.empty()) {
    json gaps = json::array();
    for (const GapSpec& gap : s.gaps)
      gaps.push_back({{"row", gap.row}, {"position_m", Vec(gap.position_m)}});
    j["gaps"] = gaps;
  }
  AddSensingJson(s, &j);
  return j.dump(2) + "\n";
}

}  // namespace forsense3d::synth
