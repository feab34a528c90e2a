// Suites of synthetic captures for accuracy comparisons (`forsense3d synth --suite`): many
// single-tree captures with random stems and camera poses drawn from one seed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "forsense3d/synth/scene.hpp"

namespace forsense3d::synth {

struct SuiteParams {
  int num_captures = 60;       ///< one tree each
  int frames_per_capture = 4;  ///< a hand-held camera standing still (wobble and bobbing)
  uint64_t seed = 2026;
  double min_distance_m = 1.0;  ///< camera to the stem axis, horizontal
  double max_distance_m = 5.0;
  double max_tilt_deg = 25.0;    ///< camera tilt (pitch and roll combined) from level
  double camera_height_m = 1.4;  ///< mean camera height; each capture within +/- 0.1 m
  /// Sensors in turn: capture i uses sensors[i % size] (names of synth/sensors.hpp), portrait.
  std::vector<std::string> sensors = {"d455-848x480", "iphone-lidar", "d455-1280x720"};
  /// A stem-form suite: every stem bowed by 2-6 cm, the bow's direction seen from the camera
  /// taking turns across the view, along the line of sight and oblique (each +/- 10 degrees);
  /// half the feet flared; the ground sloped up to 10 degrees with 2 cm bumps.
  bool form = false;
  /// A field condition (FieldConditions), or empty for the standard suite: the same scenes,
  /// changed as the condition says.
  std::string condition;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// The field conditions of `synth --suite --condition NAME`, each applied to every scene:
///  - "no-gravity": the captures carry no gravity (no IMU recorded);
///  - "no-ground": no ground in view (as a time-of-flight sensor whose range ends behind the
///    trunk), the camera 1.3-1.5 m high and 0.8-2.5 m away, aimed at the stem at 1.4 m;
///  - "base": the camera 0.3-0.6 m high and 0.6-1.2 m from the stem's axis, aimed at 0.3 m:
///    it sees the lowest metre;
///  - "close": the stem's surface 0.5-1.5 m away (D455; 0.3-1.5 m for the iPhone);
///  - "thin": stems 3-15 cm at breast height, 0.5-2.5 m away;
///  - "sparse": 15-25% of the pixels keep depth, scattered (LiDAR projected into a colour
///    view);
///  - "tof-3.5m": a sensor whose range ends at 3.5 m, the camera 1-3.2 m away.
const std::vector<std::string>& FieldConditions();

/// The suite's scenes, named "suite-000", "suite-001", ... Scene i depends only on the
/// parameters and i: stems 15-50 cm at breast height with taper, bark relief, ellipticity up
/// to 0.02 and lean up to 3 degrees; half of them bowed by up to 6 cm in a random direction;
/// ground sloped up to 5 degrees; the camera at a uniform distance and a uniform tilt magnitude
/// whose direction (pitch versus roll) is random. With params.form, the stems and ground of a
/// stem-form suite instead (SuiteParams::form).
std::vector<Scene> SuiteScenes(const SuiteParams& params);

/// Writes every scene of the suite as a capture DIR/<scene name> (each atomically, with
/// truth.json and scene.json), then DIR/suite.json with the parameters. `progress(done,
/// total)` after each capture.
void WriteSuite(const SuiteParams& params,
                const std::string& dir,
                bool overwrite,
                const std::function<void(int, int)>& progress = {});

}  // namespace forsense3d::synth
