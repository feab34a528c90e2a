#include "forsense3d/synth/presets.hpp"

#include <stdexcept>

namespace forsense3d::synth {

const std::vector<ScenePreset>& ScenePresets() {
  static const std::vector<ScenePreset> presets = {
      {"d455-single",
       "one 30 cm stem with taper, bark and mild ellipticity; D455 848x480 held in portrait at "
       "breast height, 2.5 m away; 3 frames",
       R"({
  "name": "d455-single", "seed": 7,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.2, "ellipticity": 0.03,
             "ellipse_azimuth_deg": 30, "bark": {"amplitude_m": 0.002, "ridges": 26},
             "flare": {"amplitude": 0.25, "decay_height_m": 0.2}}],
  "ground": {"roughness_m": 0.01},
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"d455-landscape",
       "one 22 cm stem at 1.5 m, D455 1280x720 held in landscape; 3 frames",
       R"({
  "name": "d455-landscape", "seed": 11,
  "stems": [{"tree_id": 1, "dbh_m": 0.22, "taper_cm_per_m": 1.0,
             "bark": {"amplitude_m": 0.0015}}],
  "camera": {"sensor": "d455-1280x720", "portrait": false, "distance_m": 1.5, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"iphone-single",
       "one 25 cm stem at 1.5 m, iPhone LiDAR held in portrait; 3 frames",
       R"({
  "name": "iphone-single", "seed": 5,
  "stems": [{"tree_id": 1, "dbh_m": 0.25, "taper_cm_per_m": 1.0, "ellipticity": 0.04,
             "bark": {"amplitude_m": 0.002, "ridges": 30}}],
  "ground": {"roughness_m": 0.015},
  "camera": {"sensor": "iphone-lidar", "portrait": true, "distance_m": 1.5, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"iphone-close",
       "a 12 cm sapling 0.4 m from an iPhone; 3 frames",
       R"({
  "name": "iphone-close", "seed": 6,
  "stems": [{"tree_id": 1, "dbh_m": 0.12, "taper_cm_per_m": 0.8,
             "bark": {"amplitude_m": 0.001, "ridges": 18}}],
  "camera": {"sensor": "iphone-lidar", "portrait": true, "distance_m": 0.4, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"d455-walkby",
       "a row of three stems 5.5 m apart; D455 portrait walked past 2.5 m away at 1.5 m/s, "
       "30 fps, with hand wobble",
       R"({
  "name": "d455-walkby", "seed": 3,
  "stems": [
    {"tree_id": 1, "position_m": [0.0, 0.0], "dbh_m": 0.28, "taper_cm_per_m": 1.1,
     "bark": {"amplitude_m": 0.002}, "ellipticity": 0.03},
    {"tree_id": 2, "position_m": [5.5, 0.1], "dbh_m": 0.34, "taper_cm_per_m": 1.3,
     "lean_deg": 4, "lean_azimuth_deg": 20, "bark": {"amplitude_m": 0.0025},
     "sweeps": [{"shape": "bow", "amplitude_m": 0.03, "azimuth_deg": 0}]},
    {"tree_id": 3, "position_m": [11.0, -0.1], "dbh_m": 0.22, "taper_cm_per_m": 0.9,
     "bark": {"amplitude_m": 0.0015}, "ellipticity": 0.05}],
  "ground": {"roughness_m": 0.02, "slope_deg": 2, "slope_azimuth_deg": 0},
  "camera": {"sensor": "d455-848x480", "portrait": true, "position_m": [-2.0, -2.5, 1.4],
             "yaw_deg": 90},
  "walk": {"num_frames": 300, "fps": 30, "speed_m_s": 1.5, "direction_deg": 0,
           "jitter_deg": 1.0, "bob_m": 0.02}
})"},
      {"leaning-sweep",
       "a stem leaning 12 degrees towards the camera with a 4 cm sideways bow and a 3 cm sweep "
       "towards the camera; D455 portrait at 2.5 m",
       R"({
  "name": "leaning-sweep", "seed": 9,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0, "lean_deg": 12,
             "lean_azimuth_deg": -90, "bark": {"amplitude_m": 0.002},
             "sweeps": [{"shape": "bow", "amplitude_m": 0.04, "azimuth_deg": 0},
                        {"shape": "curve", "amplitude_m": 0.03, "azimuth_deg": -90,
                         "start_height_m": 1.0, "end_height_m": 3.0}]}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"tilted-camera",
       "a straight 30 cm stem seen by a D455 pitched up 20 degrees and rolled 10 degrees",
       R"({
  "name": "tilted-camera", "seed": 13,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0,
             "bark": {"amplitude_m": 0.002}}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.2,
             "pitch_deg": 20, "roll_deg": 10},
  "walk": {"num_frames": 3}
})"},
      {"low-camera",
       "a straight stem seen by a level camera held at 0.9 m instead of breast height",
       R"({
  "name": "low-camera", "seed": 14,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0,
             "bark": {"amplitude_m": 0.002}}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 0.9},
  "walk": {"num_frames": 3}
})"},
      {"rolled-camera",
       "a straight 30 cm stem seen by a D455 held at breast height, level but rolled 15 degrees "
       "about its optical axis (the 2D method's rows then cut the stem obliquely)",
       R"({
  "name": "rolled-camera", "seed": 15,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0,
             "bark": {"amplitude_m": 0.002}}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.4,
             "roll_deg": 15},
  "walk": {"num_frames": 3}
})"},
      {"pitched-down-camera",
       "a straight 30 cm stem seen by a D455 at breast height pitched 15 degrees down (the "
       "middle row is then not breast height)",
       R"({
  "name": "pitched-down-camera", "seed": 16,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0,
             "bark": {"amplitude_m": 0.002}}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.4,
             "pitch_deg": -15},
  "walk": {"num_frames": 3}
})"},
      {"sweep-towards-camera",
       "a stem bowed 6 cm towards the camera between 0.3 and 2.7 m: straight in the depth "
       "image's 2D centre line, crooked in 3D",
       R"({
  "name": "sweep-towards-camera", "seed": 17,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0,
             "bark": {"amplitude_m": 0.002},
             "sweeps": [{"shape": "bow", "amplitude_m": 0.06, "azimuth_deg": -90}]}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"leaning-sideways",
       "a 30 cm stem leaning 10 degrees across the line of sight; level D455 at breast height",
       R"({
  "name": "leaning-sideways", "seed": 18,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0, "lean_deg": 10,
             "lean_azimuth_deg": 0, "bark": {"amplitude_m": 0.002}}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.5, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"cluttered",
       "a flared stem with branch stubs on a 6-degree rough slope, undergrowth at its foot and "
       "two neighbour trees behind it",
       R"({
  "name": "cluttered", "seed": 21,
  "stems": [
    {"tree_id": 1, "dbh_m": 0.32, "taper_cm_per_m": 1.2, "ellipticity": 0.06,
     "ellipse_azimuth_deg": 60, "bark": {"amplitude_m": 0.003, "ridges": 22},
     "flare": {"amplitude": 0.35, "decay_height_m": 0.3, "lobes": 5, "lobe_amplitude": 0.5},
     "stubs": [{"height_m": 1.9, "azimuth_deg": -60, "length_m": 0.07, "diameter_m": 0.035},
               {"height_m": 2.3, "azimuth_deg": 150, "length_m": 0.10, "diameter_m": 0.03}]},
    {"tree_id": 2, "position_m": [1.5, 4.0], "dbh_m": 0.26},
    {"tree_id": 3, "position_m": [-2.0, 5.5], "dbh_m": 0.35}],
  "ground": {"slope_deg": 6, "slope_azimuth_deg": 90, "roughness_m": 0.03},
  "clutter": {"undergrowth_blobs": 6, "undergrowth_radius_m": 0.15},
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 2.2, "height_m": 1.4},
  "walk": {"num_frames": 3}
})"},
      {"cylinder-noise-free",
       "an upright 30 cm cylinder 2 m from a noise-free D455 (landscape), flat ground",
       R"({
  "name": "cylinder-noise-free", "seed": 1,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 0.0}],
  "camera": {"sensor": "d455-848x480", "distance_m": 2.0, "height_m": 1.4},
  "noise": {"model": "none"}
})"},
      {"too-close",
       "a D455 30 cm from a stem, inside its minimum range",
       R"({
  "name": "too-close", "seed": 2,
  "stems": [{"tree_id": 1, "dbh_m": 0.30, "taper_cm_per_m": 1.0}],
  "camera": {"sensor": "d455-848x480", "portrait": true, "distance_m": 0.45, "height_m": 1.4}
})"},
  };
  return presets;
}

const ScenePreset& ScenePresetByName(const std::string& name) {
  for (const ScenePreset& p : ScenePresets())
    if (p.name == name) return p;
  std::string known;
  for (const ScenePreset& p : ScenePresets()) known += (known.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown preset \"" + name + "\" (known: " + known + ")");
}

}  // namespace forsense3d::synth
