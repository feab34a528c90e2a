#include "forsense3d/measure/grabcut.hpp"

#include <gtest/gtest.h>

#include "forsense3d/measure/frame.hpp"
#include "forsense3d/synth/generate.hpp"

namespace forsense3d {
namespace {

// A stem with a green bush pressed against its side at breast height: depth alone grows the
// trunk region into the bush; colour tells them apart.
synth::Scene StemWithBush() {
  synth::Scene s;
  synth::StemSpec st;
  st.dbh_m = 0.30;
  st.bark.amplitude_m = 0.002;
  s.stems.push_back(st);
  s.blobs.push_back({Eigen::Vector3d(0.27, -0.06, 1.25), 0.17});
  s.camera.distance_m = 2.0;
  s.noise.model = synth::NoiseSpec::Model::kNone;
  s.render_rgb = true;
  return s;
}

int Count(const PixelMask& m, const synth::RenderedFrame& f, synth::HitKind kind) {
  int n = 0;
  for (size_t i = 0; i < m.data.size(); ++i)
    n += m.data[i] && f.kind[i] == static_cast<uint8_t>(kind);
  return n;
}

TEST(RefineTrunkWithGrabCut, RemovesABushTheDepthRegionGrewInto) {
  const synth::CaptureSynthesizer synth(StemWithBush());
  const synth::SyntheticFrame f = synth.RenderFrame(0);
  const RgbImage rgb = synth.RenderRgb(0);
  FrameParams plain;
  const FrameMeasurement without = MeasureFrame(
      f.exact.depth, synth.intrinsics(), f.gravity_in_camera, plain, synth.sensor().rgb);
  ASSERT_EQ(without.trunk.status, MeasureStatus::kOk);
  const int bush_before = Count(without.trunk.mask, f.exact, synth::HitKind::kClutter);
  ASSERT_GT(bush_before, 200) << "the scene should make the depth region leak into the bush";
  FrameParams with = plain;
  with.grabcut = true;
  const FrameMeasurement refined = MeasureFrame(
      f.exact.depth, synth.intrinsics(), f.gravity_in_camera, with, synth.sensor().rgb, &rgb);
  ASSERT_TRUE(refined.grabcut.ran);
  const int bush_after = Count(refined.trunk.mask, f.exact, synth::HitKind::kClutter);
  const int stem_before = Count(without.trunk.mask, f.exact, synth::HitKind::kStem);
  const int stem_after = Count(refined.trunk.mask, f.exact, synth::HitKind::kStem);
  EXPECT_LT(bush_after, bush_before / 5);
  EXPECT_GT(stem_after, 0.97 * stem_before);
  EXPECT_GT(refined.grabcut.removed_px, bush_before / 2);
}

TEST(RefineTrunkWithGrabCut, DoesNothingWithoutAUsableImage) {
  PixelMask m(10, 10);
  m.data[55] = 1;
  const Intrinsics k{10, 10, 10, 10, 4.5, 4.5};
  const GrabCutResult r = RefineTrunkWithGrabCut(m, ScanAxis::kRows, k, RgbImage(), k);
  EXPECT_FALSE(r.ran);
  EXPECT_EQ(r.trunk.data, m.data);
}

}  // namespace
}  // namespace forsense3d
