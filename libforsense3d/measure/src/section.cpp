#include "forsense3d/measure/section.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/simd.hpp"

namespace forsense3d {

void SectionParams::Check() const {
  arc.Check();
  if (max_circle_points < 3) throw std::invalid_argument("SectionParams: max_circle_points >= 3");
  if (!(max_outlier_fraction > 0.0 && max_outlier_fraction <= 1.0))
    throw std::invalid_argument("SectionParams: max_outlier_fraction must be in (0, 1]");
  if (!(min_width_px >= 1.0 && min_circle_check_width_px >= min_width_px))
    throw std::invalid_argument(
        "SectionParams: min_width_px must be >= 1 and min_circle_check_width_px >= it");
  if (!(fit_tolerance_max_rel > 0.0))
    throw std::invalid_argument("SectionParams: fit_tolerance_max_rel must be > 0");
  if (!(fit_tolerance_abs_m >= 0.0 && fit_tolerance_rel >= 0.0 && fit_tolerance_sigmas >= 0.0 &&
        fit_tolerance_rel_silhouettes >= fit_tolerance_rel))
    throw std::invalid_argument(
        "SectionParams: fit tolerances must be >= 0 (the silhouettes' at least the other)");
  circle.Check();
}

double FitTolerance(const SectionParams& p,
                    double diameter_m,
                    double circle_sigma_m,
                    bool all_silhouettes) {
  const double rel = all_silhouettes ? p.fit_tolerance_rel_silhouettes : p.fit_tolerance_rel;
  const double t =
      std::max({p.fit_tolerance_abs_m, rel * diameter_m, p.fit_tolerance_sigmas * circle_sigma_m});
  return std::min(t, std::max(p.fit_tolerance_abs_m, p.fit_tolerance_max_rel * diameter_m));
}

namespace {

/// The points that enter p~: the arc's depth points, and of those the kept ones when `keep`
/// is given (all kept ones where that leaves fewer than three).
const std::vector<uint8_t>* DepthMask(const SectionArc& arc,
                                      const std::vector<uint8_t>* keep,
                                      std::vector<uint8_t>* storage) {
  storage->assign(arc.depth_points.begin(), arc.depth_points.end());
  int n = 0;
  for (size_t i = 0; i < storage->size(); ++i) {
    if (keep && !(*keep)[i]) (*storage)[i] = 0;
    n += (*storage)[i];
  }
  return n >= 3 ? storage : keep;
}

/// Rotation from the section coordinates (turned to the centre bearing) back to the stem
/// frame's section plane, both (x, z).
Eigen::Vector2d SectionToStem(const SectionArc& arc, const Eigen::Vector2d& q) {
  const double cb = std::cos(arc.centre_bearing_rad), sb = std::sin(arc.centre_bearing_rad);
  return {cb * q.x() + sb * q.y(), -sb * q.x() + cb * q.y()};
}

/// The circle fit from the chord solution's circle, on an even subsample of the arc.
CircleFitResult FitSectionCircle(const SectionArc& arc,
                                 const ChordSolution& chord,
                                 const SectionParams& p) {
  const std::vector<Eigen::Vector2d>& pts = arc.points_in_section_m;
  const double d0 = chord.in_range ? chord.diameter_m : chord.initial_diameter_m;
  std::vector<Eigen::Vector2d> fit_pts;
  const size_t max_pts = static_cast<size_t>(p.max_circle_points);
  const size_t stride = (pts.size() + max_pts - 1) / max_pts;
  for (size_t i = 0; i < pts.size(); i += stride) fit_pts.push_back(pts[i]);
  return FitCircle(
      fit_pts, Eigen::Vector2d(0.0, CentreDistance(d0, chord.chord_depth_m)), 0.5 * d0, p.circle);
}

/// The arc points the circle fit finds off the arc (mixed edge pixels, twigs): `keep` drops
/// those beyond 3 sigma (they leave p~); the count beyond min(3 sigma, r / 4 + 3 mm) is
/// returned (the test for more than one surface in the band).
int MarkOffCircle(const SectionArc& arc,
                  const CircleFitResult& circle,
                  std::vector<uint8_t>* keep,
                  int* num_outliers) {
  const std::vector<Eigen::Vector2d>& pts = arc.points_in_section_m;
  keep->assign(pts.size(), 1);
  *num_outliers = 0;
  if (!circle.converged) return 0;
  int off_circle = 0;
  const double r = 0.5 * circle.diameter_m;
  const double limit = std::max(3.0 * circle.robust_sigma_m, 0.003);
  const double off_limit = std::min(limit, 0.25 * r + 0.003);
  for (size_t i = 0; i < pts.size(); ++i) {
    const double res = std::abs((pts[i] - circle.centre).norm() - r);
    off_circle += res > off_limit;
    if (res > limit) {
      (*keep)[i] = 0;
      ++*num_outliers;
    }
  }
  return off_circle;
}

/// The width refined by the tangents to the circle (the circle fit's, or where it failed the
/// chord solution's circle, three times), combined with the pixel edges as `p.width` says,
/// and the chord solved again each time.
void RefineWidth(const SectionArc& arc,
                 const PixelEdgeWidth& pixel,
                 const std::vector<uint8_t>* keep_for_chord,
                 const std::vector<uint8_t>& keep,
                 double f_px,
                 const SectionParams& p,
                 SectionResult* out) {
  const bool use_fit =
      out->circle.converged && out->circle.arc_coverage_deg >= p.min_arc_coverage_deg;
  LineTangents tangents = HalfPixelTangents(arc);
  for (int iter = 0; iter < (use_fit ? 1 : 3) && out->chord.in_range; ++iter) {
    Eigen::Vector2d centre;
    if (use_fit) {
      centre = SectionToStem(arc, out->circle.centre);
    } else {
      const double dist = out->chord.centre_distance_m;
      centre = Eigen::Vector2d(dist * std::sin(arc.centre_bearing_rad),
                               dist * std::cos(arc.centre_bearing_rad));
    }
    FitTangentsToCircle(arc, centre, keep, &tangents);
    double width_tan = MeanWidthTan(tangents, arc.centre_bearing_rad);
    const bool combine = use_fit && p.width == SectionWidth::kCombined;
    if (combine) {
      out->width.residual_correlation = ResidualCorrelation(arc, out->circle, keep);
      const WidthCombination c = CombineWidths(width_tan,
                                               pixel,
                                               arc,
                                               out->circle,
                                               out->width.residual_correlation,
                                               out->chord.mean_chord_depth_m,
                                               f_px);
      out->width.tangent_sigma_px = c.tangent_sigma_px;
      out->width.tangent_weight = c.tangent_weight;
      width_tan = c.width_tan;
    } else {
      out->width.tangent_weight = p.width == SectionWidth::kPixelEdges ? 0.0 : 1.0;
    }
    if (p.width == SectionWidth::kPixelEdges) width_tan = pixel.width_tan;
    out->width.chord_width_px = f_px * width_tan;
    std::vector<uint8_t> mask;
    out->chord = SolveChord(arc.points_in_section_m,
                            DepthMask(arc, keep_for_chord, &mask),
                            width_tan,
                            ChordLut::Default(p.model, p.lut_cache_dir));
  }
}

/// The chord solution's centre and the circle fit's, back in the camera frame.
/// The point at `distance_m` on the arc's centre bearing, (x, z) in its section plane.
Eigen::Vector2d OnCentreBearing(const SectionArc& arc, double distance_m) {
  return {distance_m * std::sin(arc.centre_bearing_rad),
          distance_m * std::cos(arc.centre_bearing_rad)};
}

void PlaceCentres(const SectionArc& arc, SectionResult* out) {
  out->axis_in_camera = arc.section_from_camera.transpose().col(1);
  out->centre_in_camera = ArcPointInCamera(arc, OnCentreBearing(arc, out->chord.centre_distance_m));
  if (out->circle.converged)
    out->circle_centre_in_camera = ArcPointInCamera(arc, SectionToStem(arc, out->circle.centre));
}

}  // namespace

Eigen::Vector3d ArcPointInCamera(const SectionArc& arc, const Eigen::Vector2d& xz) {
  // The points of one scan line lie at different heights when the camera looks up or down at
  // the stem (the deeper ones further from the camera's level), so the arc points' mean axial
  // position is not the height's: solve for the y at which (x, y, z) is at the arc's height.
  const Eigen::Vector3d& g = arc.height_gradient;
  const double y =
      std::abs(g.y()) > 1e-6
          ? (arc.height_m - arc.height_offset_m - g.x() * xz.x() - g.z() * xz.y()) / g.y()
          : arc.mean_axial_m;
  return arc.section_from_camera.transpose() * Eigen::Vector3d(xz.x(), y, xz.y());
}

namespace {

/// ChordCentreOfArc's Gauss-Newton terms of m points: each point's J r and J^2, J the
/// derivative of its distance from the centre (dx, dist) less r by dx (0 at the centre itself).
FORSENSE3D_AVX2_CLONES
void CentreOffsetTerms(const Eigen::Vector2d* __restrict pts,
                       size_t m,
                       double dx,
                       double dist,
                       double r,
                       double* __restrict jr,
                       double* __restrict jj) {
  // Branch-free (the quotient at the centre, 0 / 0, is computed and not chosen): the loop
  // vectorises.
  for (size_t i = 0; i < m; ++i) {
    const double vx = pts[i].x() - dx, vz = pts[i].y() - dist;
    const double n = std::sqrt(vx * vx + vz * vz);
    const bool use = n > 0.0;
    const double j = ChooseDouble(use, -vx / n, 0.0);  // d(|v| - r) / d dx
    jr[i] = ChooseDouble(use, j * (n - r), 0.0);
    jj[i] = j * j;
  }
}

}  // namespace

ArcCentre ChordCentreOfArc(const SectionArc& arc,
                           const Intrinsics& k,
                           ScanAxis scan_axis,
                           const ChordLut& lut) {
  ArcCentre out;
  out.status = arc.status;
  if (arc.status != MeasureStatus::kOk) return out;
  const double width_tan = MeasurePixelEdgeWidth(arc, k, scan_axis).width_tan;
  std::vector<uint8_t> mask;
  out.chord = SolveChord(arc.points_in_section_m, DepthMask(arc, nullptr, &mask), width_tan, lut);
  if (!out.chord.in_range) {
    out.status = MeasureStatus::kOutOfLut;
    return out;
  }
  // The centre bearing of the half-pixel edges is quantised to half a pixel; the arc points'
  // depths place the centre across the line of sight to a fraction of one: the offset across it
  // that fits the points best with the chord's radius and distance held (Gauss-Newton, kept
  // within a pixel of the bearing).
  const double r = 0.5 * out.chord.diameter_m, dist = out.chord.centre_distance_m;
  const double max_dx = dist / ScanGrid{scan_axis, 0, 0}.FocalAlongLinesPx(k);
  const std::vector<Eigen::Vector2d>& pts = arc.points_in_section_m;
  double dx = 0.0;
  for (int iter = 0; iter < 3; ++iter) {
    double num = 0.0, den = 0.0;
    // In blocks: each point's terms first (a loop the compiler vectorises), then their sums in
    // point order.
    constexpr size_t kBlock = 64;
    double jr[kBlock], jj[kBlock];
    for (size_t b = 0; b < pts.size(); b += kBlock) {
      const size_t m = std::min(kBlock, pts.size() - b);
      CentreOffsetTerms(pts.data() + b, m, dx, dist, r, jr, jj);
      for (size_t i = 0; i < m; ++i) {
        num += jr[i];
        den += jj[i];
      }
    }
    if (den > 0.0) dx = std::clamp(dx - num / den, -max_dx, max_dx);
  }
  out.centre_in_section_plane_m = SectionToStem(arc, Eigen::Vector2d(dx, dist));
  out.centre_in_camera = ArcPointInCamera(arc, out.centre_in_section_plane_m);
  out.status = MeasureStatus::kOk;
  return out;
}

SectionResult MeasureSection(const SectionInput& in, double height_m, const SectionParams& p) {
  p.Check();
  SectionResult out;
  out.height_m = height_m;
  out.arc = GatherSectionArc(in, height_m, p.arc);
  const SectionArc& arc = out.arc;
  if (arc.status != MeasureStatus::kOk) {
    out.status = arc.status;
    return out;
  }
  const double f_px = ScanGrid{in.scan_axis, 0, 0}.FocalAlongLinesPx(in.intrinsics);
  // Eqs. (18)-(23): the width from the half-pixel edges (the paper's variant: the pixel count).
  PixelEdgeWidth pixel;
  if (p.arc.align_to_trunk) {
    pixel = MeasurePixelEdgeWidth(arc, in.intrinsics, in.scan_axis);
    out.width.edge_sigma_px = pixel.sigma_px;
    out.width.num_edge_lines = pixel.num_lines;
  } else {
    pixel.band_width_tan = pixel.width_tan = PixelCountWidthTan(arc, in.intrinsics, in.scan_axis);
  }
  // The first chord takes the band's own edges; the edge window's fit enters the combination.
  const double band_width_tan = pixel.band_width_tan;
  out.width.chord_width_px = f_px * band_width_tan;
  std::vector<uint8_t> mask;
  out.chord = SolveChord(arc.points_in_section_m,
                         DepthMask(arc, nullptr, &mask),
                         band_width_tan,
                         ChordLut::Default(p.model, p.lut_cache_dir));
  // The circle fit; its residuals find the points that are not on the arc, which then leave p~.
  out.circle = FitSectionCircle(arc, out.chord, p);
  std::vector<uint8_t> keep;
  const int off_circle = MarkOffCircle(arc, out.circle, &keep, &out.num_outliers);
  const int num_points = static_cast<int>(arc.points_in_section_m.size());
  const bool drop_outliers = out.num_outliers > 0 && out.num_outliers < num_points / 2;
  if (drop_outliers)
    out.chord = SolveChord(arc.points_in_section_m,
                           DepthMask(arc, &keep, &mask),
                           band_width_tan,
                           ChordLut::Default(p.model, p.lut_cache_dir));
  // Sub-pixel edges from the circle's tangents, combined with the pixel edges.
  if (p.arc.align_to_trunk && out.chord.in_range)
    RefineWidth(arc, pixel, drop_outliers ? &keep : nullptr, keep, f_px, p, &out);
  if (!out.chord.in_range) {
    out.status = MeasureStatus::kOutOfLut;
    return out;
  }
  PlaceCentres(arc, &out);
  if (out.width.chord_width_px < p.min_width_px) {
    out.status = MeasureStatus::kTooNarrow;
    return out;
  }
  if (out.width.chord_width_px < p.min_circle_check_width_px) {
    out.status = MeasureStatus::kOk;  // the chord alone: no circle to check it with
    return out;
  }
  if (!out.circle.converged || out.circle.arc_coverage_deg < p.min_arc_coverage_deg) {
    out.status = MeasureStatus::kLowArcCoverage;
    return out;
  }
  out.fit_tolerance_m = FitTolerance(
      p, out.chord.diameter_m, out.circle.diameter_sigma_m, arc.num_soft_scanlines == 0);
  // Many arc points off the circle: the band holds more than one stem's surface (a fork, a
  // branch beside the stem), and neither the chord nor the circle is that of one section.
  const bool two_surfaces = off_circle > p.max_outlier_fraction * num_points;
  const bool disagree =
      std::abs(out.circle.diameter_m - out.chord.diameter_m) > out.fit_tolerance_m;
  out.status = two_surfaces || disagree ? MeasureStatus::kFitDisagreement : MeasureStatus::kOk;
  return out;
}

}  // namespace forsense3d
