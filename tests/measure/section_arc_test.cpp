#include "forsense3d/measure/section_arc.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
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

TEST(GatherSectionArc, EdgeCandidatesAreTheOutermostPointsOrNoneWhenNotAskedFor) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const SectionArc arc = GatherSectionArc(p->in, 1.4);
  ASSERT_EQ(arc.status, MeasureStatus::kOk);
  SectionArcParams none;
  none.edge_candidates = false;
  const SectionArc bare = GatherSectionArc(p->in, 1.4, none);
  ASSERT_EQ(bare.status, MeasureStatus::kOk);
  ASSERT_EQ(bare.lines.size(), arc.lines.size());
  EXPECT_EQ(bare.points_in_section_m, arc.points_in_section_m);
  EXPECT_EQ(bare.centre_bearing_rad, arc.centre_bearing_rad);
  for (size_t k = 0; k < arc.lines.size(); ++k) {
    const ArcLine& l = arc.lines[k];
    EXPECT_EQ(bare.lines[k].lo_rad, l.lo_rad);
    EXPECT_EQ(bare.lines[k].hi_rad, l.hi_rad);
    EXPECT_TRUE(bare.lines[k].lo_candidates.empty());
    EXPECT_TRUE(bare.lines[k].hi_candidates.empty());
    // A third of the line's points, at most three, from each end, outermost first (which end
    // is the low side depends on the scan's direction).
    const size_t n = l.end_point - l.first_point;
    const size_t want = std::min<size_t>(3, (n + 2) / 3);
    ASSERT_EQ(l.lo_candidates.size(), want);
    ASSERT_EQ(l.hi_candidates.size(), want);
    const bool lo_first = l.lo_candidates.front().index == l.first_point;
    const std::vector<EdgeCandidate>& from_first = lo_first ? l.lo_candidates : l.hi_candidates;
    const std::vector<EdgeCandidate>& from_end = lo_first ? l.hi_candidates : l.lo_candidates;
    for (size_t j = 0; j < want; ++j) {
      EXPECT_EQ(from_first[j].index, l.first_point + j);
      EXPECT_EQ(from_end[j].index, l.end_point - 1 - j);
      // Further in, the bracket turns towards the centre.
      if (j > 0) {
        EXPECT_GT(l.lo_candidates[j].bracket_lo_rad, l.lo_candidates[j - 1].bracket_lo_rad);
        EXPECT_LT(l.hi_candidates[j].bracket_hi_rad, l.hi_candidates[j - 1].bracket_hi_rad);
      }
    }
  }
}

TEST(RunHeightsOf, EachRunsCentreAndEndHeightsAndEndKinds) {
  // An upright 30 cm stem 2 m ahead of a level camera: every run has a centre height on the
  // stem's span, its ends' heights beside it, and silhouette ends (neither cut nor occluded).
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false));
  const ScanGrid grid{p->in.scan_axis, p->f.cloud.width_px, p->f.cloud.height_px};
  const RunHeights h = RunHeightsOf(p->in);
  ASSERT_EQ(h.centre_m.size(), p->runs.size());
  ASSERT_GT(p->runs.size(), 100u);
  for (size_t k = 0; k < p->runs.size(); ++k) {
    const ScanRun& r = p->runs[k];
    ASSERT_TRUE(h.has_centre[k]) << k;
    EXPECT_FLOAT_EQ(static_cast<float>(h.centre_m[k]),
                    p->heights[grid.Index(r.line, r.centre())]);  // the centre pixel has a height
    EXPECT_NEAR(h.centre_z_m[k], 1.85, 0.02);                     // the stem's front, 2 m - 15 cm
    // A scan line is a plane through the camera (at breast height): its ends lie higher on
    // the stem than its centre above the camera and lower below, by at most the depth from
    // the front (1.85 m) to the tangent points (1.99 m) times the line's slope; the last pixels
    // inside the silhouette lie a little nearer.
    const double slope = (h.centre_m[k] - 1.4) / 1.85, most_m = (1.989 - 1.85) * slope;
    for (const double end_m : {h.first_m[k], h.last_m[k]}) {
      const double lift_m = end_m - h.centre_m[k];
      EXPECT_LE(std::abs(lift_m), std::abs(most_m) + 0.005) << k;
      EXPECT_GE(lift_m * most_m, 0.5 * most_m * most_m - 1e-4) << k;  // same side, over half
    }
    EXPECT_FALSE(h.cut[k] || h.occluded[k]) << k;
  }
  // A run without heights has no centre; runs touching the image border are cut.
  const ScanRun& first = p->runs.front();
  for (int s = first.first; s <= first.last; ++s)
    p->heights[grid.Index(first.line, s)] = std::numeric_limits<float>::quiet_NaN();
  for (ScanRun& r : p->runs) r.first = 0;
  const RunHeights cut = RunHeightsOf(p->in);
  EXPECT_FALSE(cut.has_centre.front());
  for (size_t k = 0; k < p->runs.size(); ++k) EXPECT_TRUE(cut.cut[k]) << k;
}

TEST(RunHeightsOf, OrdersTheRunsByCentreHeight) {
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 2.0, false), true);
  const ScanGrid grid{p->in.scan_axis, p->f.cloud.width_px, p->f.cloud.height_px};
  const ScanRun& first = p->runs.front();
  for (int s = first.first; s <= first.last; ++s)
    p->heights[grid.Index(first.line, s)] = std::numeric_limits<float>::quiet_NaN();
  const RunHeights h = RunHeightsOf(p->in);
  // Every run with a centre once (the one without none), lowest centre first.
  ASSERT_EQ(h.by_centre.size(), p->runs.size() - 1);
  EXPECT_TRUE(std::is_sorted(h.by_centre.begin(), h.by_centre.end(), [&](uint32_t a, uint32_t b) {
    return h.centre_m[a] < h.centre_m[b];
  }));
  std::vector<uint32_t> runs = h.by_centre;
  std::sort(runs.begin(), runs.end());
  for (size_t j = 0; j < runs.size(); ++j) EXPECT_EQ(runs[j], j + 1);
}

TEST(GatherSectionArc, TheRunsNearAHeightAreFoundAlikeWithOrWithoutTheirOrder) {
  // A noisy stem: every run's depth is its own, so the band's pitch (the median depth of the
  // runs near the height) differs wherever one run more or less is taken. The sections every
  // 5 cm, from the runs in centre order and from all runs in turn (RunHeights without it).
  auto p = testing::PrepareSection(testing::UprightStem(0.30, 1.2, false), true);
  const RunHeights ordered = RunHeightsOf(p->in);
  RunHeights plain = ordered;
  plain.by_centre.clear();
  SectionArcParams params;
  params.edge_window_pitches = 40.0;  // the window reaches 0.15 m
  int ok = 0;
  for (double h = 0.3; h < 2.6; h += 0.05) {
    p->in.run_heights = &ordered;
    const SectionArc a = GatherSectionArc(p->in, h, params);
    p->in.run_heights = &plain;
    const SectionArc b = GatherSectionArc(p->in, h, params);
    ASSERT_EQ(a.status, b.status) << h;
    ok += a.status == MeasureStatus::kOk;
    EXPECT_EQ(a.num_scanlines, b.num_scanlines) << h;
    EXPECT_EQ(a.band_half_height_m, b.band_half_height_m) << h;
    EXPECT_EQ(a.edge_window_half_height_m, b.edge_window_half_height_m) << h;
    EXPECT_EQ(a.edge_window.size(), b.edge_window.size()) << h;
    EXPECT_EQ(a.points_in_section_m, b.points_in_section_m) << h;
    EXPECT_EQ(a.centre_bearing_rad, b.centre_bearing_rad) << h;
  }
  EXPECT_GT(ok, 20);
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
