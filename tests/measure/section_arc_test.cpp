#include "forsense3d/measure/section_arc.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

TEST(StemFrame, PutsTheAxisOnYAndTheViewOnZ) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, -1.0, 0.3).normalized();
  const StemFrame f = StemFrame::FromAxis(axis);
  EXPECT_TRUE((f.stem_from_camera * axis).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_NEAR((f.stem_from_camera * Eigen::Vector3d::UnitZ()).x(), 0.0, 1e-12);
  EXPECT_NEAR(f.stem_from_camera.determinant(), 1.0, 1e-12);
}

TEST(GatherSectionArc, TheBandOfAnUprightCylinderInFrontOfTheCamera) {
  // 30 cm stem, axis 2 m ahead of a level camera at breast height (D455 848x480, fy 425 px):
  // the 2 cm band holds about 2 cm x 425 / 1.85 m = 4-5 lines (a pitch of 4.4 mm is below it).
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const SectionArc arc = GatherSectionArc(p->in, 1.4);
  ASSERT_EQ(arc.status, MeasureStatus::kOk);
  EXPECT_DOUBLE_EQ(arc.band_half_height_m, 0.01);
  EXPECT_GE(arc.num_scanlines, 4);
  EXPECT_LE(arc.num_scanlines, 6);
  EXPECT_EQ(arc.num_cut_scanlines, 0);
  EXPECT_EQ(arc.num_occluded_scanlines, 0);
  EXPECT_EQ(arc.num_soft_scanlines, 0);
  ASSERT_EQ(static_cast<int>(arc.lines.size()), arc.num_scanlines);
  // The edge window: 10 pitches (the median run depth, about 1.85 m, over fy) either side,
  // every line's ends silhouettes.
  EXPECT_NEAR(arc.edge_window_half_height_m, 10.0 * 1.85 / 425.0, 0.002);
  EXPECT_GT(arc.edge_window.size(), 2 * arc.lines.size());
  // The centre straight ahead; every arc point on the circle of radius 0.15 about (0, 2).
  EXPECT_NEAR(arc.centre_bearing_rad, 0.0, 1.0 / 425.0);
  ASSERT_EQ(arc.points_in_section_m.size(), arc.points_in_stem_m.size());
  ASSERT_EQ(arc.points_in_camera_m.size(), arc.points_in_stem_m.size());
  for (const Eigen::Vector2d& q : arc.points_in_stem_m)
    EXPECT_NEAR((q - Eigen::Vector2d(0.0, 2.0)).norm(), 0.15, 1e-3);
  EXPECT_NEAR(arc.mean_axial_m, 0.0, 0.01);  // the camera is at breast height
  // Lines partition the points; each side's outermost candidate brackets the tangent.
  size_t next = 0;
  const double half_angle = std::asin(0.15 / 2.0);
  for (const ArcLine& l : arc.lines) {
    EXPECT_EQ(l.first_point, next);
    next = l.end_point;
    EXPECT_LT(l.lo_rad, l.hi_rad);
    ASSERT_FALSE(l.lo_candidates.empty());
    EXPECT_LE(l.lo_candidates.front().bracket_lo_rad, -half_angle + 1e-4);
    EXPECT_GE(l.lo_candidates.front().bracket_hi_rad, -half_angle - 1e-4);
    EXPECT_LE(l.hi_candidates.front().bracket_lo_rad, half_angle + 1e-4);
    EXPECT_GE(l.hi_candidates.front().bracket_hi_rad, half_angle - 1e-4);
  }
  EXPECT_EQ(next, arc.points_in_stem_m.size());
}

TEST(RunHeightsOf, SectionsSharingThemGatherTheSameArcs) {
  // The heights and the run ends' kinds found once give each section the arc it finds alone.
  // A leaning stem in noisy depth: the runs' end heights differ from their centres'.
  synth::Scene scene = testing::UprightStem(0.30, 2.0, false);
  scene.stems[0].lean_deg = 8.0;
  scene.noise.model = synth::NoiseSpec::Model::kStereo;
  auto p = testing::PrepareSection(scene, true);
  const RunHeights shared = RunHeightsOf(p->in);
  ASSERT_EQ(shared.centre_m.size(), p->runs.size());
  SectionInput with = p->in;
  with.run_heights = &shared;
  int ok = 0;
  for (double h = 0.3; h <= 2.7; h += 0.1) {
    const SectionArc a = GatherSectionArc(p->in, h), b = GatherSectionArc(with, h);
    ASSERT_EQ(a.status, b.status) << h;
    ASSERT_EQ(a.points_in_stem_m.size(), b.points_in_stem_m.size()) << h;
    EXPECT_EQ(a.num_scanlines, b.num_scanlines) << h;
    EXPECT_EQ(a.num_cut_scanlines, b.num_cut_scanlines) << h;
    EXPECT_EQ(a.num_occluded_scanlines, b.num_occluded_scanlines) << h;
    EXPECT_EQ(a.num_soft_scanlines, b.num_soft_scanlines) << h;
    EXPECT_EQ(a.edge_window.size(), b.edge_window.size()) << h;
    EXPECT_EQ(a.band_half_height_m, b.band_half_height_m) << h;
    EXPECT_EQ(a.edge_window_half_height_m, b.edge_window_half_height_m) << h;
    for (size_t i = 0; i < a.points_in_stem_m.size(); ++i)
      ASSERT_EQ(a.points_in_stem_m[i], b.points_in_stem_m[i]) << h;
    ok += a.status == MeasureStatus::kOk;
  }
  EXPECT_GT(ok, 10);
}

TEST(GatherSectionArc, StatusesOfHeightsItCannotMeasure) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  EXPECT_EQ(GatherSectionArc(p->in, 9.0).status, MeasureStatus::kHeightOutOfView);
  // Runs touching the image border: cut.
  for (ScanRun& r : p->runs) r.first = 0;
  const SectionArc cut = GatherSectionArc(p->in, 1.4);
  EXPECT_EQ(cut.status, MeasureStatus::kStemCutByEdge);
  EXPECT_EQ(cut.num_cut_scanlines, cut.num_scanlines);
  // Fewer arc points than asked for.
  p->runs = TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis);
  SectionArcParams many;
  many.min_points = 100000;
  EXPECT_EQ(GatherSectionArc(p->in, 1.4, many).status, MeasureStatus::kTooFewPoints);
}

TEST(GatherSectionArc, AMaskStoppingShortOfTheSilhouetteIsSoft) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const ScanGrid grid{p->in.scan_axis, p->f.cloud.width_px, p->f.cloud.height_px};
  for (const ScanRun& r : p->runs) p->trunk.data[grid.Index(r.line, r.last)] = 0;
  p->runs = TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis);
  const SectionArc arc = GatherSectionArc(p->in, 1.4);
  ASSERT_EQ(arc.status, MeasureStatus::kOk);
  EXPECT_EQ(arc.num_soft_scanlines, arc.num_scanlines);
  for (const ArcLine& l : arc.lines) {
    EXPECT_FALSE(l.soft_first);
    EXPECT_TRUE(l.soft_last);
  }
  EXPECT_TRUE(arc.edge_window.empty());  // soft lines give no pixel edges
}

TEST(SectionInput, RequiresEveryInput) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  SectionInput in = p->in;
  in.runs = nullptr;
  EXPECT_THROW(GatherSectionArc(in, 1.4), std::invalid_argument);
  SectionArcParams bad;
  bad.band_half_height_m = 0.0;
  EXPECT_THROW(GatherSectionArc(p->in, 1.4, bad), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
