// Sensor presets of the scene generator: intrinsics, range limits and the noise model family.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/synth/scene.hpp"

namespace forsense3d::synth {

struct SensorPreset {
  std::string name;               ///< e.g. "d455-848x480"
  std::string description;        ///< written as capture.json's free-text "sensor"
  Intrinsics depth;               ///< native (landscape) depth intrinsics
  std::optional<Intrinsics> rgb;  ///< colour stream registered to the depth view
  NoiseSpec::Model noise_model = NoiseSpec::Model::kNone;
  double min_range_m = 0.0;  ///< closer surfaces give no data
  double max_range_m = 0.0;  ///< further surfaces give no data
};

/// The presets: "d455-848x480", "d455-1280x720" (RealSense D455 depth), "iphone-lidar"
/// (256x192 depth with 1920x1440 RGB intrinsics).
const std::vector<SensorPreset>& SensorPresets();
/// Throws std::invalid_argument listing the known names when `name` is not one of them.
const SensorPreset& SensorByName(const std::string& name);

}  // namespace forsense3d::synth
