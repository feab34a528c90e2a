// Named example scenes for `forsense3d synth --preset NAME`. Each preset is scene JSON
// (docs/synthetic-scenes.md), so `forsense3d synth --print-scene NAME` gives a file to edit.
#pragma once

#include <string>
#include <vector>

namespace forsense3d::synth {

struct ScenePreset {
  std::string name;
  std::string description;
  std::string json;  ///< scene JSON text
};

const std::vector<ScenePreset>& ScenePresets();
/// Throws std::invalid_argument listing the known names when `name` is not one of them.
const ScenePreset& ScenePresetByName(const std::string& name);

}  // namespace forsense3d::synth
