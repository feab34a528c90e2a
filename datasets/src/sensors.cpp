#include "forsense3d/synth/sensors.hpp"

#include <stdexcept>

namespace forsense3d::synth {

const std::vector<SensorPreset>& SensorPresets() {
  static const std::vector<SensorPreset> presets = [] {
    std::vector<SensorPreset> p;
    // D455 depth at 848x480: about 87 x 58 degrees field of view.
    p.push_back({"d455-848x480",
                 "Intel RealSense D455 depth 848x480 (synthetic)",
                 Intrinsics{848, 480, 425.0, 425.0, 424.0, 240.0},
                 Intrinsics{1280, 720, 640.0, 640.0, 640.0, 360.0},
                 NoiseSpec::Model::kStereo,
                 0.40,
                 10.0});
    p.push_back({"d455-1280x720",
                 "Intel RealSense D455 depth 1280x720 (synthetic)",
                 Intrinsics{1280, 720, 640.0, 640.0, 640.0, 360.0},
                 Intrinsics{1280, 720, 640.0, 640.0, 640.0, 360.0},
                 NoiseSpec::Model::kStereo,
                 0.52,
                 10.0});
    // iPhone 13 Pro LiDAR: 256x192 depth registered to the 1920x1440 wide camera
    // (f = 1452 px there; Xiang et al. 2025 quote f = 1451.99 px), so f = 1452 / 7.5 at 256x192.
    const Intrinsics rgb{1920, 1440, 1452.0, 1452.0, 959.5, 719.5};
    p.push_back({"iphone-lidar",
                 "Apple iPhone LiDAR depth 256x192 (synthetic)",
                 rgb.Scaled(256.0 / 1920.0),
                 rgb,
                 NoiseSpec::Model::kTimeOfFlight,
                 0.20,
                 6.0});
    return p;
  }();
  return presets;
}

const SensorPreset& SensorByName(const std::string& name) {
  for (const SensorPreset& p : SensorPresets())
    if (p.name == name) return p;
  std::string known;
  for (const SensorPreset& p : SensorPresets()) known += (known.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown sensor \"" + name + "\" (known: " + known + ")");
}

}  // namespace forsense3d::synth
