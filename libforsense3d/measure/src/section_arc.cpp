#include "forsense3d/measure/section_arc.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

StemFrame StemFrame::FromAxis(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d y = axis.normalized();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - y.z() * y;
  if (z.norm() < 1e-9) z = Eigen::Vector3d::UnitX() - y.x() * y;  // axis along the optical axis
  z.normalize();
  const Eigen::Vector3d x = y.cross(z);
  StemFrame f;
  f.stem_from_camera.row(0) = x;
  f.stem_from_camera.row(1) = y;
  f.stem_from_camera.row(2) = z;
  return f;
}

void SectionInput::Check() const {
  if (!cloud || !trunk || !heights_m || !runs)
    throw std::invalid_argument("SectionInput: cloud, trunk, heights_m and runs are required");
  const size_t n = cloud->points_in_camera.size();
  if (trunk->data.size() != n || heights_m->size() != n)
    throw std::invalid_argument("SectionInput: trunk mask and heights differ from the cloud");
}

void SectionArcParams::Check() const {
  if (!(band_half_height_m > 0.0))
    throw std::invalid_argument("SectionArcParams: band_half_height_m must be > 0");
  if (min_scanlines < 1 || min_points < 3)
    throw std::invalid_argument("SectionArcParams: min_scanlines >= 1 and min_points >= 3");
  if (!(edge_window_pitches >= 0.0))
    throw std::invalid_argument("SectionArcParams: edge_window_pitches must be >= 0");
  if (!(edge_window_max_half_height_m >= 0.0 && edge_window_max_half_height_m <= 0.25))
    throw std::invalid_argument(
        "SectionArcParams: edge_window_max_half_height_m must be in [0, 0.25] (the runs near a "
        "height are those within 0.25 m)");
}

namespace {

/// Runs are looked at within this distance of the height (band, pitch, edge window).
constexpr double kNearRunM = 0.25;

/// A run with the height and depth of its centre pixel (or of the valid pixel nearest it), and
/// the heights at its ends (of the first and last pixels with a height and a depth like their
/// neighbour's). A scan line is a plane
/// through the camera: where the camera looks down on a section, the silhouette ends of a run
/// lie lower on the stem than its centre (by about r tan of the depression angle: 9 cm for a
/// 30 cm stem seen 30 degrees from level), and higher where it looks up.
struct RunAt {
  ScanRun run;
  size_t index = 0;  ///< in SectionInput::runs
  double height_m = 0.0;
  double z_m = 0.0;
  double first_height_m = 0.0, last_height_m = 0.0;
  double LowestM() const { return std::min({height_m, first_height_m, last_height_m}); }
  double HighestM() const { return std::max({height_m, first_height_m, last_height_m}); }
};

/// The pixel index of a run's centre pixel, or of the pixel with a height nearest it (the one
/// before the centre first); false when no pixel of the run has a height.
bool CentreWithHeight(const std::vector<float>& heights,
                      const ScanGrid& grid,
                      const ScanRun& run,
                      size_t* index) {
  for (int off = 0; off <= run.length() / 2; ++off)
    for (int s : {run.centre() - off, run.centre() + off}) {
      if (s < run.first || s > run.last) continue;
      const size_t i = grid.Index(run.line, s);
      if (!(heights[i] == heights[i])) continue;
      *index = i;
      return true;
    }
  return false;
}

/// The height at a run's end, walking in from `from` by `step`: the first pixel with a height
/// whose depth agrees with the next pixel in (an end pixel may mix stem and background depth, a
/// flying pixel, and its height then lies far off along the ray); `fallback` where none has.
double EndHeight(const SectionInput& in,
                 const ScanGrid& grid,
                 const ScanRun& run,
                 int from,
                 int step,
                 double fallback) {
  const auto z_at = [&](int s) { return in.cloud->points_in_camera[grid.Index(run.line, s)].z(); };
  for (int s = from, tries = 0; s >= run.first && s <= run.last; s += step) {
    const double h = (*in.heights_m)[grid.Index(run.line, s)];
    if (!(h == h)) continue;
    const int next = s + step;
    const bool inside = next >= run.first && next <= run.last;
    if (tries++ < 3 && inside && z_at(next) == z_at(next) &&
        std::abs(z_at(s) - z_at(next)) > EdgeJumpM(z_at(next)))
      continue;
    return h;
  }
  return fallback;
}

/// The runs near the height, from the frame's run heights, in the runs' order: those whose
/// centre lies within 0.5 m (kNearRunM + 0.25: farther, none of the run can be in reach) and
/// whose extent comes within kNearRunM of it. With RunHeights::by_centre, only the runs whose
/// centre is near are looked at (marked, then read in order).
std::vector<RunAt> RunsNear(const std::vector<ScanRun>& runs,
                            const RunHeights& known,
                            double height_m) {
  std::vector<RunAt> near;
  near.reserve(128);
  const auto add_if_near = [&](size_t k) {
    if (!known.has_centre[k] || std::abs(known.centre_m[k] - height_m) >= kNearRunM + 0.25) return;
    const RunAt r{
        runs[k], k, known.centre_m[k], known.centre_z_m[k], known.first_m[k], known.last_m[k]};
    if (r.LowestM() < height_m + kNearRunM && r.HighestM() > height_m - kNearRunM)
      near.push_back(r);
  };
  if (known.by_centre.empty()) {
    for (size_t k = 0; k < runs.size(); ++k) add_if_near(k);
    return near;
  }
  // The centres within 0.5 m, and a little more (the exact test is add_if_near's).
  const double reach = kNearRunM + 0.25 + 1e-6;
  const std::vector<uint32_t>& order = known.by_centre;
  const auto below = [&](uint32_t k, double h) { return known.centre_m[k] < h; };
  const auto lo = std::lower_bound(order.begin(), order.end(), height_m - reach, below);
  const auto hi = std::lower_bound(lo, order.end(), height_m + reach, below);
  if (lo == hi) return near;
  thread_local std::vector<uint8_t> marked;
  marked.resize(runs.size());
  uint32_t first = *lo, last = *lo;
  for (auto it = lo; it != hi; ++it) {
    marked[*it] = 1;
    first = std::min(first, *it);
    last = std::max(last, *it);
  }
  for (uint32_t k = first; k <= last; ++k) {
    if (!marked[k]) continue;
    marked[k] = 0;
    add_if_near(k);
  }
  return near;
}

/// How a run's ends meet what lies beyond them.
struct RunEnds {
  bool cut = false;       ///< touches the image border: the silhouette is outside the image
  bool occluded = false;  ///< something nearer beside an end: the occluder's edge
  bool soft_first = false, soft_last = false;  ///< no depth jump beyond: a mask stop
};

RunEnds ClassifyRunEnds(const OrganisedCloud& cloud, const ScanGrid& grid, const ScanRun& run) {
  RunEnds e;
  if (run.first == 0 || run.last == grid.line_length() - 1) {
    e.cut = true;
    return e;
  }
  auto z_at = [&](int s) { return cloud.points_in_camera[grid.Index(run.line, s)].z(); };
  // Both comparisons are false on NaN (no depth beyond the end before the border).
  auto occluded = [&](int end, int outward) {
    return DepthBeyond(cloud, grid, run.line, end, outward, 2) < z_at(end) - EdgeJumpM(z_at(end));
  };
  e.occluded = occluded(run.first, -1) || occluded(run.last, +1);
  if (e.occluded) return e;
  // The next pixel with depth within max(5 cm, 3%): the trunk mask stopped on continuous
  // surface (the stem's foot against the ground just behind it), not at a silhouette.
  auto soft = [&](int end, int outward) {
    return DepthBeyond(cloud, grid, run.line, end, outward, 3) - z_at(end) < EdgeJumpM(z_at(end));
  };
  e.soft_first = soft(run.first, -1);
  e.soft_last = soft(run.last, +1);
  return e;
}

/// The rotation the section is measured in: the stem frame, or (unaligned, the paper's
/// comparison) the camera frame as it is with the scan direction as x (camera y when the
/// columns cross the stem, in portrait).
Eigen::Matrix3d SectionFromCamera(const SectionInput& in, bool aligned) {
  if (aligned) return in.frame.stem_from_camera;
  Eigen::Matrix3d unaligned = Eigen::Matrix3d::Identity();
  if (in.scan_axis != ScanAxis::kRows) unaligned << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  return unaligned;
}

/// Which of a band line's points and ends lie in the band: the section is a slice of the stem
/// between two heights, not a scan line.
struct BandSlice {
  double height_m = 0.0, half_height_m = 0.0;
  bool first_end = false, last_end = false;  ///< the run's end pixel lies in the band
  bool centre = false;  ///< the run's centre lies in the band: the whole run is arc points
  bool Contains(double h) const { return std::abs(h - height_m) <= half_height_m; }
};

/// Arc points (the whole run where its centre is in the band, else its pixels in the band),
/// half-pixel edge directions and edge candidates (of the ends in the band; NaN and none for
/// an end outside it) of one band line.
ArcLine GatherArcLine(const SectionInput& in,
                      const ScanGrid& grid,
                      const ScanRun& r,
                      const RunEnds& ends,
                      const BandSlice& band,
                      bool edge_candidates,
                      SectionArc* arc,
                      double* axial_sum) {
  const OrganisedCloud& cloud = *in.cloud;
  const Eigen::Matrix3d& R = arc->section_from_camera;
  const bool rows = grid.axis == ScanAxis::kRows;
  auto angle_of = [&](double line, double s) {
    const Eigen::Vector3d d = R * grid.Ray(in.intrinsics, line, s);
    return std::atan2(d.x(), d.z());
  };
  ArcLine a;
  a.run = r;
  a.soft_first = ends.soft_first;
  a.soft_last = ends.soft_last;
  double lo = angle_of(r.line, r.first - 0.5), hi = angle_of(r.line, r.last + 0.5);
  // The tangent lies between an edge pixel's centre (which hit the stem) and two pixels
  // beyond it (the next one missed, or was a mixed pixel); beyond a soft end the next pixels
  // may be stem too, so up to kMaxRunGapPx.
  auto candidate = [&](int s, int outward, size_t index) {
    const double reach = (outward < 0 ? a.soft_first : a.soft_last) ? kMaxRunGapPx : 2.0;
    const double in_a = angle_of(r.line, s), out_a = angle_of(r.line, s + reach * outward);
    return EdgeCandidate{index, std::min(in_a, out_a), std::max(in_a, out_a)};
  };
  a.first_point = arc->points_in_stem_m.size();
  const std::vector<float>& heights = *in.heights_m;
  const Eigen::Vector3f* const points = cloud.points_in_camera.data();
  // Whether the run's pixel at scan position s is an arc point: it has depth, and the whole
  // run or that pixel lies in the band.
  const auto on_arc = [&](int s) {
    const size_t i = grid.Index(r.line, s);
    return points[i].z() == points[i].z() && (band.centre || band.Contains(heights[i]));
  };
  // The points written into room made for the whole run (then cut to those kept), the axial
  // sum kept in a local: no store per point to what the arrays might alias. The same sums in
  // the same order.
  const size_t most = a.first_point + static_cast<size_t>(r.length());
  arc->points_in_stem_m.resize(most);
  arc->points_in_camera_m.resize(most);
  Eigen::Vector2d* const in_stem = arc->points_in_stem_m.data() + a.first_point;
  Eigen::Vector2d* const in_camera = arc->points_in_camera_m.data() + a.first_point;
  double axial = *axial_sum;
  size_t count = 0;
  for (int s = r.first; s <= r.last; ++s) {
    if (!on_arc(s)) continue;
    const Eigen::Vector3f& pc = points[grid.Index(r.line, s)];
    const Eigen::Vector3d q = R * pc.cast<double>();
    axial += q.y();
    in_stem[count] = Eigen::Vector2d(q.x(), q.z());
    in_camera[count] = Eigen::Vector2d(rows ? pc.x() : pc.y(), pc.z());
    ++count;
  }
  *axial_sum = axial;
  a.end_point = a.first_point + count;
  arc->points_in_stem_m.resize(a.end_point);
  arc->points_in_camera_m.resize(a.end_point);
  // The edge candidates' pixels: the line's first and last arc points (up to three each way),
  // found again from the run's ends only where they are asked for.
  std::vector<EdgeCandidate> first_side, last_side;
  const size_t num_candidates = edge_candidates ? std::min<size_t>(3, (count + 2) / 3) : 0;
  for (int s = r.first, j = 0; band.first_end && static_cast<size_t>(j) < num_candidates; ++s)
    if (on_arc(s)) first_side.push_back(candidate(s, -1, a.first_point + j++));
  for (int s = r.last, j = 0; band.last_end && static_cast<size_t>(j) < num_candidates; --s)
    if (on_arc(s)) last_side.push_back(candidate(s, +1, a.end_point - 1 - j++));
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  const bool swap = lo > hi;
  if (!band.first_end) lo = kNan;
  if (!band.last_end) hi = kNan;
  if (swap) {
    std::swap(lo, hi);
    std::swap(first_side, last_side);
  }
  a.lo_rad = lo;
  a.hi_rad = hi;
  a.lo_candidates = std::move(first_side);
  a.hi_candidates = std::move(last_side);
  return a;
}

/// The band's and the edge window's half heights: the parameters', or 1.5 pixel pitches
/// where the image is coarser (the pitch from the runs' median depth).
void SetBandHeights(const std::vector<RunAt>& near,
                    const ScanGrid& grid,
                    const Intrinsics& intrinsics,
                    const SectionArcParams& p,
                    SectionArc* arc) {
  std::vector<double> zs;
  zs.reserve(near.size());
  for (const RunAt& r : near) zs.push_back(r.z_m);
  const double pitch_m =
      zs.empty() ? 0.0 : UpperMedian(std::move(zs)) / grid.FocalAlongStemPx(intrinsics);
  arc->band_half_height_m = std::max(p.band_half_height_m, 1.5 * pitch_m);
  arc->edge_window_half_height_m =
      p.edge_window_pitches > 0.0
          ? std::clamp(p.edge_window_pitches * pitch_m,
                       arc->band_half_height_m,
                       std::max(arc->band_half_height_m, p.edge_window_max_half_height_m))
          : arc->band_half_height_m;
}

/// A scan line in the band, its ends classified, and the slice of it the band holds.
struct BandLine {
  ScanRun run;
  RunEnds ends;
  BandSlice slice;
};

/// The band's lines and the edge window's runs.
struct BandLines {
  std::vector<BandLine> band;
  std::vector<const RunAt*> window;
};

/// A line is in the band where any of it is (its centre, its ends or between); its ends count
/// for the edges only where they themselves lie in the band (or the edge window). Lines cut by
/// the image edge or occluded are counted in `arc`, and left out.
BandLines LinesInBand(const std::vector<RunAt>& near,
                      const RunHeights& known,
                      double height_m,
                      SectionArc* arc) {
  BandLines out;
  out.band.reserve(32);
  out.window.reserve(near.size());
  const double reach = std::max(arc->band_half_height_m, arc->edge_window_half_height_m);
  for (const RunAt& r : near) {
    if (r.LowestM() > height_m + reach || r.HighestM() < height_m - reach) continue;
    const bool centre_in_band = std::abs(r.height_m - height_m) <= arc->band_half_height_m;
    const bool in_band = centre_in_band ||
                         std::abs(r.first_height_m - height_m) <= arc->band_half_height_m ||
                         std::abs(r.last_height_m - height_m) <= arc->band_half_height_m;
    arc->num_scanlines += in_band;
    RunEnds ends;
    ends.cut = known.cut[r.index];
    ends.occluded = known.occluded[r.index];
    ends.soft_first = known.soft_first[r.index];
    ends.soft_last = known.soft_last[r.index];
    if (ends.cut || ends.occluded) {
      (ends.cut ? arc->num_cut_scanlines : arc->num_occluded_scanlines) += in_band;
      continue;
    }
    const bool soft_end = ends.soft_first || ends.soft_last;
    if (in_band) arc->num_soft_scanlines += soft_end;
    const bool in_window =
        std::abs(r.first_height_m - height_m) <= arc->edge_window_half_height_m ||
        std::abs(r.last_height_m - height_m) <= arc->edge_window_half_height_m;
    if (in_window && !soft_end) out.window.push_back(&r);
    if (in_band) {
      BandSlice slice{height_m, arc->band_half_height_m, false, false, centre_in_band};
      slice.first_end = slice.Contains(r.first_height_m);
      slice.last_end = slice.Contains(r.last_height_m);
      out.band.push_back({r.run, ends, slice});
    }
  }
  return out;
}

/// The centre's direction: midway between the median edge directions of the two sides (an end
/// outside the band has none); with it, the edge window's run edges for the pixel-edge width.
/// False where one side has no silhouette in the band.
bool SetCentreBearing(const SectionInput& in,
                      const ScanGrid& grid,
                      const std::vector<const RunAt*>& window,
                      SectionArc* arc) {
  std::vector<double> los, his;
  los.reserve(arc->lines.size());
  his.reserve(arc->lines.size());
  for (const ArcLine& l : arc->lines) {
    if (l.lo_rad == l.lo_rad) los.push_back(l.lo_rad);
    if (l.hi_rad == l.hi_rad) his.push_back(l.hi_rad);
  }
  if (los.empty() || his.empty()) return false;
  arc->centre_bearing_rad = 0.5 * (UpperMedian(std::move(los)) + UpperMedian(std::move(his)));
  arc->edge_window.reserve(window.size());
  for (const RunAt* r : window)
    arc->edge_window.push_back(
        {r->run.line,
         r->first_height_m,
         r->last_height_m,
         RunEdgePx(*in.cloud, in.trunk->data, grid, r->run.line, r->run.first, -1),
         RunEdgePx(*in.cloud, in.trunk->data, grid, r->run.line, r->run.last, +1)});
  return true;
}

/// Turns the section so that its centre direction is +z: the chord AB is then perpendicular
/// to z and the depth of each arc point is its z (Eq. 20). p~ from the lines whose centre is in
/// the band: whole runs, as the LUT assumes; the lines that reach the band only with an end
/// add their end points to the arc, not to p~.
void TurnToSection(const std::vector<uint8_t>& line_centre_in_band, SectionArc* arc) {
  const double cb = std::cos(arc->centre_bearing_rad), sb = std::sin(arc->centre_bearing_rad);
  arc->points_in_section_m.reserve(arc->points_in_stem_m.size());
  for (const Eigen::Vector2d& q : arc->points_in_stem_m)
    arc->points_in_section_m.emplace_back(cb * q.x() - sb * q.y(), sb * q.x() + cb * q.y());
  arc->depth_points.assign(arc->points_in_section_m.size(), 0);
  for (size_t k = 0; k < arc->lines.size(); ++k)
    if (line_centre_in_band[k])
      std::fill(arc->depth_points.begin() + static_cast<long>(arc->lines[k].first_point),
                arc->depth_points.begin() + static_cast<long>(arc->lines[k].end_point),
                1);
}

}  // namespace

RunHeights RunHeightsOf(const SectionInput& in) {
  in.Check();
  const ScanGrid grid{in.scan_axis, in.cloud->width_px, in.cloud->height_px};
  RunHeights h;
  const size_t n = in.runs->size();
  h.has_centre.assign(n, 0);
  for (auto* v : {&h.centre_m, &h.centre_z_m, &h.first_m, &h.last_m}) v->assign(n, 0.0);
  h.by_centre.reserve(n);
  for (auto* v : {&h.cut, &h.occluded, &h.soft_first, &h.soft_last}) v->assign(n, 0);
  for (size_t k = 0; k < n; ++k) {
    const ScanRun& run = (*in.runs)[k];
    const RunEnds ends = ClassifyRunEnds(*in.cloud, grid, run);
    h.cut[k] = ends.cut;
    h.occluded[k] = ends.occluded;
    h.soft_first[k] = ends.soft_first;
    h.soft_last[k] = ends.soft_last;
    size_t i = 0;
    if (!CentreWithHeight(*in.heights_m, grid, run, &i)) continue;
    h.has_centre[k] = 1;
    h.centre_m[k] = (*in.heights_m)[i];
    h.centre_z_m[k] = in.cloud->points_in_camera[i].z();
    h.first_m[k] = EndHeight(in, grid, run, run.first, +1, h.centre_m[k]);
    h.last_m[k] = EndHeight(in, grid, run, run.last, -1, h.centre_m[k]);
    h.by_centre.push_back(static_cast<uint32_t>(k));
  }
  std::stable_sort(h.by_centre.begin(), h.by_centre.end(), [&](uint32_t a, uint32_t b) {
    return h.centre_m[a] < h.centre_m[b];
  });
  return h;
}

SectionArc GatherSectionArc(const SectionInput& in, double height_m, const SectionArcParams& p) {
  in.Check();
  p.Check();
  SectionArc arc;
  arc.height_m = height_m;
  arc.section_from_camera = SectionFromCamera(in, p.align_to_trunk);
  // Heights are affine in the point: Eq. (10) divides the plane distance by n . o.
  const double scale = p.align_to_trunk
                           ? in.ground.normal_up.dot(in.frame.stem_from_camera.row(1).transpose())
                           : 1.0;
  arc.height_gradient = arc.section_from_camera * in.ground.normal_up / scale;
  arc.height_offset_m = in.ground.offset_m / scale;
  const OrganisedCloud& cloud = *in.cloud;
  const ScanGrid grid{in.scan_axis, cloud.width_px, cloud.height_px};
  // The runs' heights and end kinds: the frame's, or found here for this section alone.
  RunHeights own;
  if (!in.run_heights) own = RunHeightsOf(in);
  const RunHeights& known = in.run_heights ? *in.run_heights : own;
  const std::vector<RunAt> near = RunsNear(*in.runs, known, height_m);
  SetBandHeights(near, grid, in.intrinsics, p, &arc);
  const BandLines lines = LinesInBand(near, known, height_m, &arc);
  const std::vector<BandLine>& band = lines.band;
  if (arc.num_scanlines == 0) {
    arc.status = MeasureStatus::kHeightOutOfView;
    return arc;
  }
  if (static_cast<int>(band.size()) < p.min_scanlines) {
    arc.status =
        arc.num_occluded_scanlines > 0 && arc.num_occluded_scanlines >= arc.num_cut_scanlines
            ? MeasureStatus::kOccluded
            : MeasureStatus::kStemCutByEdge;
    return arc;
  }
  // The slice's front must be in view: a line through it has its centre in the band. Where
  // only lines that reach the band with an end remain (the front beyond the image edge), the
  // frame does not see the section whole.
  if (std::none_of(band.begin(), band.end(), [](const BandLine& b) { return b.slice.centre; })) {
    arc.status = MeasureStatus::kHeightOutOfView;
    return arc;
  }
  double axial_sum = 0.0;
  size_t max_points = 0;
  for (const BandLine& b : band) max_points += static_cast<size_t>(b.run.length());
  arc.points_in_stem_m.reserve(max_points);
  arc.points_in_camera_m.reserve(max_points);
  arc.lines.reserve(band.size());
  std::vector<uint8_t> line_centre_in_band;
  for (const BandLine& b : band) {
    ArcLine line =
        GatherArcLine(in, grid, b.run, b.ends, b.slice, p.edge_candidates, &arc, &axial_sum);
    if (line.end_point > line.first_point) {
      arc.lines.push_back(std::move(line));
      line_centre_in_band.push_back(b.slice.centre);
    }
  }
  if (static_cast<int>(arc.points_in_stem_m.size()) < p.min_points) {
    arc.status = MeasureStatus::kTooFewPoints;
    return arc;
  }
  arc.mean_axial_m = axial_sum / static_cast<double>(arc.points_in_stem_m.size());
  if (p.align_to_trunk && !SetCentreBearing(in, grid, lines.window, &arc)) {
    arc.status = MeasureStatus::kTooFewPoints;  // no silhouette on one side in the band
    return arc;
  }
  TurnToSection(line_centre_in_band, &arc);
  arc.status = MeasureStatus::kOk;
  return arc;
}

}  // namespace forsense3d
