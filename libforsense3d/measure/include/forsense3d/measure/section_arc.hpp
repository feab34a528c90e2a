// The arc of one cross-section of the trunk: which scan lines cross the band at a height, how
// their runs end, and the arc points they give in the stem frame (Xiang, Fei and Zhang,
// "Single Shot High-Accuracy Diameter at Breast Height Measurement with Smartphone Embedded
// Sensors", Sensors 2025, 25, 5060, Eq. 17). The first stage of MeasureSection; cheap enough to
// run at many heights along the stem.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/core/pixel_mask.hpp"
#include "forsense3d/core/plane.hpp"
#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/scanlines.hpp"
#include "forsense3d/measure/status.hpp"

namespace forsense3d {

/// The trunk-aligned frame: y along the trunk axis o (up), z the camera's forward direction
/// made perpendicular to o, x = y x z. It is the rotation of Eq. (16) of Xiang et al. 2025 taken
/// about the optical centre instead of c0 (the two differ by a translation), so the camera
/// stays at the origin of every cross-section plane y = const and the chord geometry of their
/// Fig. 3 holds exactly for a cylinder of any lean.
struct StemFrame {
  Eigen::Matrix3d stem_from_camera = Eigen::Matrix3d::Identity();
  static StemFrame FromAxis(const Eigen::Vector3d& axis_in_camera);
};

/// What a section measurement needs from the earlier stages of a frame. Every pointer is
/// required (SectionInput::Check).
struct RunHeights;

struct SectionInput {
  const OrganisedCloud* cloud = nullptr;
  const PixelMask* trunk = nullptr;
  const std::vector<float>* heights_m = nullptr;  ///< per pixel: along the axis (Eq. 10) when
                                                  ///< aligned, else Eq. 7; NaN off the trunk
  /// The trunk's longest run on every scan line (TrunkRuns in scanlines.hpp), made once per
  /// frame and shared by its sections and the orientation stage.
  const std::vector<ScanRun>* runs = nullptr;
  Intrinsics intrinsics;
  ScanAxis scan_axis = ScanAxis::kRows;
  StemFrame frame;
  Plane ground;  ///< the ground heights_m are measured from (places section centres at height)
  /// Optional: RunHeightsOf(*this), made once for all the sections of a frame; null: each
  /// section makes it for itself.
  const RunHeights* run_heights = nullptr;
  void Check() const;  ///< throws std::invalid_argument naming a missing input
};

/// Per run of SectionInput::runs: the height and depth of its centre pixel (or of the valid
/// pixel nearest it; none where no pixel of the run has a height), the heights at its ends
/// (of the first and last pixels with a height and a depth like their neighbour's), and how
/// its ends meet what lies beyond them (cut by the image border, occluded, or a soft end where
/// the mask stopped on continuous surface). None of it depends on the section's height: a
/// frame's sections share them.
struct RunHeights {
  std::vector<uint8_t> has_centre;
  std::vector<double> centre_m, centre_z_m, first_m, last_m;
  std::vector<uint8_t> cut, occluded, soft_first, soft_last;
  /// The runs with a centre, in the order of their centre heights: a section looks only at the
  /// runs whose centre lies near it (empty: at every run).
  std::vector<uint32_t> by_centre;
};
RunHeights RunHeightsOf(const SectionInput& in);

struct SectionArcParams {
  bool align_to_trunk = true;  ///< false: the paper's "not transformed" variant (camera frame,
                               ///< heights by Eq. 7)
  double band_half_height_m = 0.01;  ///< the 2 cm band of Eq. (17), widened to 1.5 pixel
                                     ///< pitches where the image is coarser
  /// The half-pixel edges are fitted by a straight line per side over the scan lines within
  /// this many pixel pitches of the height (at least the band, at most the cap below), which
  /// averages their quantisation where the edge crosses pixel columns (docs/measurement.md).
  /// 0: the band's lines alone.
  double edge_window_pitches = 10.0;
  double edge_window_max_half_height_m = 0.15;  ///< the window's cap (at most 0.25 m)
  int min_scanlines = 1;
  int min_points = 8;
  /// Each band line's edge candidates (ArcLine::lo_candidates, hi_candidates), which only the
  /// circle's tangents read (MeasureSection); false leaves them empty (the stem profile's
  /// chord centres need none).
  bool edge_candidates = true;
  void Check() const;
};

/// One of the outermost arc points of a band line's side: the point (its index in
/// SectionArc::points_in_stem_m) and the bracket of directions its pixels allow for the
/// tangent (the end pixel's centre hit the stem; the next pixel, or the mixed one after it,
/// missed; beyond a soft end up to kMaxRunGapPx pixels).
struct EdgeCandidate {
  size_t index = 0;
  double bracket_lo_rad = 0.0, bracket_hi_rad = 0.0;
};

/// One scan line crossing the band: its points in the band, and its ends where they lie in it.
struct ArcLine {
  ScanRun run;
  bool soft_first = false, soft_last = false;  ///< that end has no depth jump beyond it
  /// Directions (in the section plane, from the camera's forward axis, about the stem axis) of
  /// the half-pixel edges of the run's two ends, lo < hi; NaN for an end whose pixel lies
  /// outside the band (its candidates are then empty).
  double lo_rad = 0.0, hi_rad = 0.0;
  std::vector<EdgeCandidate> lo_candidates, hi_candidates;  ///< outermost first
  size_t first_point = 0, end_point = 0;  ///< the line's arc points: [first_point, end_point)
};

/// One scan line of the edge window (the band's lines and those around it whose ends are
/// both silhouettes), with the run edges the pixel-edge fit uses.
struct EdgeWindowLine {
  int line = 0;
  double first_height_m = 0.0;  ///< of the run's first end pixel (its own height: a scan line
  double last_height_m = 0.0;   ///< crosses heights where the camera looks up or down)
  double first_edge_px = 0.0;   ///< RunEdgePx of the run's first end, along the scan line
  double last_edge_px = 0.0;    ///< and of its last end
};

struct SectionArc {
  MeasureStatus status = MeasureStatus::kNotRun;  ///< kOk, kHeightOutOfView, kStemCutByEdge,
                                                  ///< kOccluded or kTooFewPoints
  double height_m = 0.0;                          ///< requested height along the axis
  double band_half_height_m = 0.0;                ///< as used
  double edge_window_half_height_m = 0.0;         ///< as used
  int num_scanlines = 0;                          ///< scan lines crossing the band
  int num_cut_scanlines = 0;                      ///< of those, touching the image border
  int num_occluded_scanlines = 0;  ///< of those, with a nearer object beside an end: the
                                   ///< silhouette there is the occluder's, not the stem's
  int num_soft_scanlines = 0;      ///< of those, with an end that no depth jump follows (a mask
                                   ///< stop on continuous surface, not a silhouette)
  std::vector<ArcLine> lines;      ///< the band lines measured (not cut, not occluded)
  /// Per arc point, 1 where it enters the chord depth p~ (Eq. 20): the whole runs of the lines
  /// whose centre is in the band, as the LUT assumes; 0 for the end points of the lines that
  /// reach the band only with an end (where the camera looks down or up on the section, the
  /// silhouette at its height lies on other scan lines than its front).
  std::vector<uint8_t> depth_points;
  std::vector<EdgeWindowLine> edge_window;
  /// (x, z) of the arc points in the section plane of the stem frame (camera at the origin).
  std::vector<Eigen::Vector2d> points_in_stem_m;
  /// The same points turned about the stem axis so that the section's centre direction is +z
  /// (the chord AB is then perpendicular to z, Eq. 20): the section coordinates.
  std::vector<Eigen::Vector2d> points_in_section_m;
  /// (x, z) of the same points in the camera frame, before the rotation (x along the lines).
  std::vector<Eigen::Vector2d> points_in_camera_m;
  double mean_axial_m = 0.0;        ///< mean stem-frame y of the arc points
  double centre_bearing_rad = 0.0;  ///< direction of the section's centre in the stem frame
                                    ///< (median of the lines' mid directions; 0 unaligned)
  Eigen::Matrix3d section_from_camera = Eigen::Matrix3d::Identity();  ///< the stem frame, or
                                                                      ///< the unaligned one
  /// The height of a point q in section coordinates (x, y, z) is height_gradient . q +
  /// height_offset_m: along the axis from the ground (Eq. 10) when aligned, else above it
  /// (Eq. 7); heights_m follows the same rule.
  Eigen::Vector3d height_gradient = Eigen::Vector3d::UnitY();
  double height_offset_m = 0.0;
};

/// Gathers the band's scan lines and arc points at `height_m`:
///  - the runs whose centre lies within 0.25 m of the height give the pixel pitch, which
///    widens the band to 1.5 pitches and sets the edge window;
///  - runs touching the image border are cut, runs beside something nearer are occluded, and a
///    run end without a depth jump beyond it is soft (DepthBeyond, EdgeJumpM);
///  - each band line gives its arc points, its half-pixel edge directions and the outermost
///    points with the brackets of their tangents.
SectionArc GatherSectionArc(const SectionInput& in,
                            double height_m,
                            const SectionArcParams& params = {});

}  // namespace forsense3d
