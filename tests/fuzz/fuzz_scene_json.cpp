// `forsense3d synth --scene FILE`: ParseSceneJson on the input's text (stems, ground, clutter,
// camera, walk and noise; unknown keys are errors), the scene's Check, and SceneToJson of what
// was parsed.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "forsense3d/synth/scene.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  try {
    const synth::Scene scene = synth::ParseSceneJson(fuzz::Text(data, size));
    scene.Check();
    synth::SceneToJson(scene);
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
