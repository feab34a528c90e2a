#include "forsense3d/synth/presets.hpp"

#include <gtest/gtest.h>

#include <set>

#include "forsense3d/synth/generate.hpp"
#include "forsense3d/synth/scene.hpp"

namespace forsense3d::synth {
namespace {

TEST(ScenePresets, EveryPresetParsesAndShowsItsTargetStem) {
  std::set<std::string> names;
  for (const ScenePreset& p : ScenePresets()) {
    SCOPED_TRACE(p.name);
    EXPECT_TRUE(names.insert(p.name).second);
    EXPECT_FALSE(p.description.empty());
    const Scene scene = ParseSceneJson(p.json);
    EXPECT_EQ(scene.name, p.name);
    const CaptureSynthesizer synth(scene);
    const SyntheticFrame f = synth.RenderFrame(synth.num_frames() / 2);
    int stem = 0;
    for (uint8_t kind : f.exact.kind) stem += kind == static_cast<uint8_t>(HitKind::kStem);
    EXPECT_GT(stem, 500);
    if (p.name == "too-close") {
      // Inside the sensor's minimum range: the stem gives no data at all.
      EXPECT_TRUE(f.truth.tree_ids.empty());
    } else {
      EXPECT_FALSE(f.truth.tree_ids.empty());
    }
  }
  EXPECT_TRUE(names.count("d455-single"));
  EXPECT_TRUE(names.count("iphone-single"));
  EXPECT_TRUE(names.count("d455-walkby"));
}

TEST(ScenePresetByName, UnknownNameListsTheKnownOnes) {
  try {
    ScenePresetByName("nope");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("d455-single"), std::string::npos);
  }
}

}  // namespace
}  // namespace forsense3d::synth
