#include "forsense3d/measure/section.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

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

const char* ToString(SectionWidth width) {
  switch (width) {
    case SectionWidth::kTangents:
      return "tangents";
    case SectionWidth::kPixelEdges:
      return "pixel-edges";
    case SectionWidth::kCombined:
      return "combined";
  }
  return "?";
}

SectionWidth ParseSectionWidth(const std::string& name) {
  for (SectionWidth w :
       {SectionWidth::kTangents, SectionWidth::kPixelEdges, SectionWidth::kCombined})
    if (name == ToString(w)) return w;
  throw std::invalid_argument("unknown section width \"" + name +
                              "\" (known: tangents, pixel-edges, combined)");
}

void SectionParams::Check() const {
  if (max_circle_points < 3) throw std::invalid_argument("SectionParams: max_circle_points >= 3");
  if (!(band_half_height_m > 0.0)) throw std::invalid_argument("SectionParams: band_half_height_m");
  if (min_scanlines < 1 || min_points < 3)
    throw std::invalid_argument("SectionParams: min_scanlines >= 1 and min_points >= 3");
  if (!(max_outlier_fraction > 0.0 && max_outlier_fraction <= 1.0))
    throw std::invalid_argument("SectionParams: max_outlier_fraction must be in (0, 1]");
  if (!(edge_window_pitches >= 0.0))
    throw std::invalid_argument("SectionParams: edge_window_pitches must be >= 0");
  if (!(edge_window_max_half_height_m >= 0.0 && edge_window_max_half_height_m <= 0.25))
    throw std::invalid_argument(
        "SectionParams: edge_window_max_half_height_m must be in [0, 0.25] (the runs near a "
        "height are those within 0.25 m)");
  if (!(fit_tolerance_max_rel > 0.0))
    throw std::invalid_argument("SectionParams: fit_tolerance_max_rel must be > 0");
  if (!(fit_tolerance_abs_cm >= 0.0 && fit_tolerance_rel >= 0.0 && fit_tolerance_sigmas >= 0.0))
    throw std::invalid_argument("SectionParams: fit tolerances must be >= 0");
  circle.Check();
}

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

namespace {

// Least squares y = mean_y + slope (x - mean_x) over the points with use[i] set (all when
// use is null); ok when at least three are used and their x differ.
struct LineFit {
  bool ok = false;
  int n = 0;
  double mean_x = 0.0, mean_y = 0.0, slope = 0.0, sxx = 0.0;
  double At(double x) const { return mean_y + slope * (x - mean_x); }
};

LineFit FitLine(const std::vector<double>& x,
                const std::vector<double>& y,
                const std::vector<uint8_t>* use = nullptr) {
  LineFit f;
  for (size_t i = 0; i < x.size(); ++i)
    if (!use || (*use)[i]) {
      f.mean_x += x[i];
      f.mean_y += y[i];
      ++f.n;
    }
  if (f.n < 3) return f;
  f.mean_x /= f.n;
  f.mean_y /= f.n;
  double sxy = 0.0;
  for (size_t i = 0; i < x.size(); ++i)
    if (!use || (*use)[i]) {
      f.sxx += (x[i] - f.mean_x) * (x[i] - f.mean_x);
      sxy += (x[i] - f.mean_x) * (y[i] - f.mean_y);
    }
  if (!(f.sxx > 0.0)) return f;
  f.slope = sxy / f.sxx;
  f.ok = true;
  return f;
}

}  // namespace

EdgeLine FitEdgeLine(const std::vector<double>& line,
                     const std::vector<double>& pos,
                     double line0) {
  EdgeLine out;
  std::vector<uint8_t> use(line.size(), 1);
  LineFit f = FitLine(line, pos);
  if (!f.ok) return out;
  std::vector<double> res;
  for (size_t i = 0; i < line.size(); ++i) res.push_back(std::abs(pos[i] - f.At(line[i])));
  const double limit = std::max(1.0, 3.0 * 1.4826 * Median(res));
  for (size_t i = 0; i < line.size(); ++i) use[i] = res[i] <= limit;
  f = FitLine(line, pos, &use);
  if (!f.ok) return out;
  const int n = f.n;
  double ss = 0.0, lo = 1e300, hi = -1e300;
  for (size_t i = 0; i < line.size(); ++i)
    if (use[i]) {
      const double r = pos[i] - f.At(line[i]);
      ss += r * r;
      lo = std::min(lo, line[i]);
      hi = std::max(hi, line[i]);
    }
  const double columns_crossed = std::abs(f.slope) * (hi - lo);
  // Away from the window's centre the slope's error adds in: the usual leverage factor.
  const double leverage = 1.0 + n * (line0 - f.mean_x) * (line0 - f.mean_x) / f.sxx;
  const double quantisation =
      std::sqrt(leverage / 12.0 / std::min<double>(n, 1.0 + columns_crossed));
  const double s2 = ss / std::max(n - 2, 1);
  const double residual = std::sqrt(s2 * leverage / n);
  out.ok = true;
  out.at_px = f.At(line0);
  out.sigma_px = std::max(quantisation, residual);
  out.num_lines = n;
  return out;
}

SectionResult MeasureSection(const SectionInput& in, double height_m, const SectionParams& p) {
  p.Check();
  SectionResult out;
  out.height_m = height_m;
  const OrganisedCloud& cloud = *in.cloud;
  const std::vector<float>& heights = *in.heights_m;
  const Intrinsics& k = in.intrinsics;
  const ScanGrid grid{in.scan_axis, cloud.width_px, cloud.height_px};
  const bool rows = in.scan_axis == ScanAxis::kRows;
  const double f_along = rows ? k.fy_px : k.fx_px;   // along the stem
  const double f_across = rows ? k.fx_px : k.fy_px;  // along the scan lines
  // Unaligned (the paper's comparison): the camera frame as it is, with the scan direction
  // as the section's x (camera y when the columns cross the stem, in portrait).
  Eigen::Matrix3d unaligned = Eigen::Matrix3d::Identity();
  if (!rows) unaligned << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d R = p.align_to_trunk ? in.frame.stem_from_camera : unaligned;

  // Height of a run: that of its centre pixel, or of the valid pixel nearest to it.
  struct ScanRunAt {
    ScanRun run;
    double h = 0.0;
    double z = 0.0;
  };
  std::vector<ScanRunAt> near;
  std::vector<ScanRun> own_runs;
  if (!in.runs) own_runs = TrunkRuns(cloud, in.trunk->data, in.scan_axis);
  for (const ScanRun& run : in.runs ? *in.runs : own_runs) {
    for (int off = 0; off <= run.length() / 2; ++off) {
      bool found = false;
      for (int s : {run.centre() - off, run.centre() + off}) {
        if (s < run.first || s > run.last) continue;
        const size_t i = grid.Index(run.line, s);
        if (!(heights[i] == heights[i])) continue;
        if (std::abs(heights[i] - height_m) < 0.25)
          near.push_back({run, heights[i], cloud.points_in_camera[i].z()});
        found = true;
        break;
      }
      if (found) break;
    }
  }
  // The band: 2 cm, or 1.5 pixel pitches where the image is coarser.
  std::vector<double> zs;
  for (const ScanRunAt& r : near) zs.push_back(r.z);
  const double pitch_m = zs.empty() ? 0.0 : Median(zs) / f_along;
  out.band_half_height_m = std::max(p.band_half_height_m, 1.5 * pitch_m);
  const double edge_window_m =
      p.edge_window_pitches > 0.0
          ? std::clamp(p.edge_window_pitches * pitch_m,
                       out.band_half_height_m,
                       std::max(out.band_half_height_m, p.edge_window_max_half_height_m))
          : out.band_half_height_m;
  std::vector<ScanRun> band;
  std::vector<std::array<bool, 2>> band_soft;  // per band run: its first / last end is soft
  std::vector<ScanRunAt> edge_window;          // usable runs within edge_window_m of the height
  for (const ScanRunAt& r : near) {
    const double dh = std::abs(r.h - height_m);
    if (dh > std::max(out.band_half_height_m, edge_window_m)) continue;
    const bool in_band = dh <= out.band_half_height_m;
    out.num_scanlines += in_band;
    if (r.run.first == 0 || r.run.last == grid.line_length() - 1) {
      out.num_cut_scanlines += in_band;  // the silhouette is outside the image
      continue;
    }
    auto z_at = [&](int s) { return cloud.points_in_camera[grid.Index(r.run.line, s)].z(); };
    auto z_beyond = [&](int end, int outward, int steps) {
      return DepthBeyond(cloud, grid, r.run.line, end, outward, steps);
    };
    auto jump = [&](int end) { return EdgeJumpM(z_at(end)); };
    // An end next to something nearer than the stem is the occluder's edge, not a tangent.
    auto occluded = [&](int end, int outward) {
      return z_beyond(end, outward, 2) < z_at(end) - jump(end);  // false on NaN
    };
    if (occluded(r.run.first, -1) || occluded(r.run.last, +1)) {
      out.num_occluded_scanlines += in_band;
      continue;
    }
    // An end without a depth jump beyond it (the next pixel with depth lies within
    // max(5 cm, 3%)) is where the trunk mask stopped on continuous surface - the stem's foot
    // against the ground just behind it - not a silhouette: its run edge is not a width.
    auto soft = [&](int end, int outward) {
      return z_beyond(end, outward, 3) - z_at(end) < jump(end);  // false on NaN
    };
    const bool soft_first = soft(r.run.first, -1), soft_last = soft(r.run.last, +1);
    const bool soft_end = soft_first || soft_last;
    if (in_band) out.num_soft_scanlines += soft_end;
    if (dh <= edge_window_m && !soft_end) edge_window.push_back(r);
    if (in_band) {
      band.push_back(r.run);
      band_soft.push_back({soft_first, soft_last});
    }
  }
  if (out.num_scanlines == 0) {
    out.status = MeasureStatus::kHeightOutOfView;
    return out;
  }
  if (static_cast<int>(band.size()) < p.min_scanlines) {
    out.status =
        out.num_occluded_scanlines > 0 && out.num_occluded_scanlines >= out.num_cut_scanlines
            ? MeasureStatus::kOccluded
            : MeasureStatus::kStemCutByEdge;
    return out;
  }

  // Tangent directions of every run in the section plane, and the arc points.
  auto angle_of = [&](const Eigen::Vector3d& dir_in_camera) {
    const Eigen::Vector3d d = R * dir_in_camera;
    return std::atan2(d.x(), d.z());
  };
  auto ray = [&](double line, double s) {
    return rows ? PixelRay(k, s, line) : PixelRay(k, line, s);
  };
  // Per run and side: the half-pixel edge angle, the bracket in which the true tangent lies
  // (the end pixel's centre hits the trunk; the next one, or a mixed pixel after it, misses),
  // and the outermost arc point.
  // The outermost arc points of a side, outermost first: the point (its index in pts) and the
  // bracket its pixel allows for the tangent.
  struct EdgeCandidate {
    size_t index = 0;
    double bracket_lo = 0.0, bracket_hi = 0.0;
  };
  struct Side {
    double angle = 0.0;
    std::vector<EdgeCandidate> candidates;
  };
  std::vector<Side> lo_side, hi_side;
  std::vector<double> widths_px;
  std::vector<Eigen::Vector2d> pts, raw;
  std::vector<size_t> run_begin;  // index in pts of each band run's first point
  double axial_sum = 0.0;         // of the arc points along the section's axis
  for (size_t bi = 0; bi < band.size(); ++bi) {
    const ScanRun& r = band[bi];
    Side a, b;
    a.angle = angle_of(ray(r.line, r.first - 0.5));
    b.angle = angle_of(ray(r.line, r.last + 0.5));
    widths_px.push_back(r.length());
    // The tangent lies between an edge pixel's centre (which hit the stem) and two pixels
    // beyond it (the next one missed, or was a mixed pixel); beyond a soft end the next pixels
    // may be stem too, so up to kMaxRunGapPx.
    auto candidate = [&](int s, int outward) {
      const double reach = band_soft[bi][outward < 0 ? 0 : 1] ? kMaxRunGapPx : 2.0;
      const double in_a = angle_of(ray(r.line, s)),
                   out_a = angle_of(ray(r.line, s + reach * outward));
      return EdgeCandidate{pts.size() - 1, std::min(in_a, out_a), std::max(in_a, out_a)};
    };
    std::vector<std::pair<int, size_t>> run_pts;  // scan position, index in pts
    run_begin.push_back(pts.size());
    for (int s = r.first; s <= r.last; ++s) {
      const size_t i = grid.Index(r.line, s);
      const Eigen::Vector3f& pc = cloud.points_in_camera[i];
      if (!(pc.z() == pc.z())) continue;
      const Eigen::Vector3d q = R * pc.cast<double>();
      axial_sum += q.y();
      pts.emplace_back(q.x(), q.z());
      raw.emplace_back(rows ? pc.x() : pc.y(), pc.z());
      run_pts.emplace_back(s, pts.size() - 1);
    }
    for (size_t j = 0; j < std::min<size_t>(3, (run_pts.size() + 2) / 3); ++j) {
      EdgeCandidate ca = candidate(run_pts[j].first, -1);
      ca.index = run_pts[j].second;
      a.candidates.push_back(ca);
      EdgeCandidate cb = candidate(run_pts[run_pts.size() - 1 - j].first, +1);
      cb.index = run_pts[run_pts.size() - 1 - j].second;
      b.candidates.push_back(cb);
    }
    if (a.angle > b.angle) std::swap(a, b);
    lo_side.push_back(a);
    hi_side.push_back(b);
  }
  out.num_points = static_cast<int>(pts.size());
  out.raw_arc_points_m = raw;
  if (out.num_points < p.min_points) {
    out.status = MeasureStatus::kTooFewPoints;
    return out;
  }
  // Turn the section so that its centre direction is +z: the chord AB is then perpendicular to
  // z and the depth of each arc point is its z (Eq. 20). The paper's variant keeps the camera's
  // z and takes the width from the pixel count (Eq. 18).
  double beta_c = 0.0;
  double mean_dtan = 0.0;
  auto width_of = [&](const std::vector<double>& lo, const std::vector<double>& hi) {
    double sum = 0.0;
    for (size_t i = 0; i < lo.size(); ++i)
      sum += std::tan(hi[i] - beta_c) - std::tan(lo[i] - beta_c);
    return sum / static_cast<double>(lo.size());
  };
  std::vector<double> b_lo, b_hi;
  double pixel_dtan = 0.0;
  for (size_t i = 0; i < lo_side.size(); ++i) {
    b_lo.push_back(lo_side[i].angle);
    b_hi.push_back(hi_side[i].angle);
  }
  if (p.align_to_trunk) {
    std::vector<double> mids;
    for (size_t i = 0; i < b_lo.size(); ++i) mids.push_back(0.5 * (b_lo[i] + b_hi[i]));
    beta_c = Median(mids);
    mean_dtan = width_of(b_lo, b_hi);
    pixel_dtan = mean_dtan;
    // The half-pixel edges fitted along the edge window, at the scan line of the height.
    std::vector<double> lines, hs, firsts, lasts;
    for (const ScanRunAt& r : edge_window) {
      lines.push_back(r.run.line);
      hs.push_back(r.h);
      firsts.push_back(RunEdgePx(cloud, in.trunk->data, grid, r.run.line, r.run.first, -1));
      lasts.push_back(RunEdgePx(cloud, in.trunk->data, grid, r.run.line, r.run.last, +1));
    }
    const LineFit height_of_line = FitLine(lines, hs);  // h along the window's scan lines
    if (height_of_line.ok && std::abs(height_of_line.slope) > 1e-9) {
      const auto [lo_line, hi_line] = std::minmax_element(lines.begin(), lines.end());
      const double line0 = std::clamp(
          height_of_line.mean_x + (height_m - height_of_line.mean_y) / height_of_line.slope,
          *lo_line,
          *hi_line);
      const EdgeLine first = FitEdgeLine(lines, firsts, line0),
                     last = FitEdgeLine(lines, lasts, line0);
      if (first.ok && last.ok) {
        const double a1 = angle_of(ray(line0, first.at_px)), a2 = angle_of(ray(line0, last.at_px));
        const double fitted =
            std::tan(std::max(a1, a2) - beta_c) - std::tan(std::min(a1, a2) - beta_c);
        const double sigma_px = std::hypot(first.sigma_px, last.sigma_px);
        // The window reaches beyond the band (a fork, a branch, the flare may start there):
        // its fit must agree with the band's own edges within a pixel and 3 sigma, or the
        // band's edges stand alone.
        if (std::abs(fitted - pixel_dtan) * f_across <= 1.0 + 3.0 * sigma_px) {
          pixel_dtan = fitted;
          out.edge_sigma_px = sigma_px;
          out.num_edge_lines = std::min(first.num_lines, last.num_lines);
        }
      }
    }
  } else {
    double n = 0.0;
    for (double wpx : widths_px) n += wpx;
    mean_dtan = n / static_cast<double>(widths_px.size()) / f_across;
  }
  const double cb = std::cos(beta_c), sb = std::sin(beta_c);
  const std::vector<Eigen::Vector2d> unrotated = pts;  // stem frame, for the edge refinement
  for (Eigen::Vector2d& q : pts)
    q = Eigen::Vector2d(cb * q.x() - sb * q.y(), sb * q.x() + cb * q.y());
  out.arc_points_m = pts;
  out.chord_width_px = f_across * mean_dtan;

  auto chord = [&](const std::vector<uint8_t>* keep) {
    double sum = 0.0;
    int n = 0;
    for (size_t i = 0; i < pts.size(); ++i)
      if (!keep || (*keep)[i]) {
        sum += pts[i].y();
        ++n;
      }
    out.mean_chord_depth_cm = 100.0 * sum / std::max(n, 1);                     // Eq. (20)
    const double l_tilde = out.mean_chord_depth_cm * mean_dtan;                 // Eq. (22)
    out.initial_diameter_cm = ChordDiameter(l_tilde, out.mean_chord_depth_cm);  // Eq. (23)
    return ChordLut::Default(p.model).Query(out.initial_diameter_cm, out.mean_chord_depth_cm);
  };
  ChordLutQuery q = chord(nullptr);
  // Circle fit from the chord solution's circle; its residuals find the points that are not
  // on the arc (mixed edge pixels, twigs), which are then left out of p~.
  const double d0 = q.in_range ? q.d_cm / 100.0 : out.initial_diameter_cm / 100.0;
  const double p_chord =
      out.mean_chord_depth_cm / 100.0 * (q.in_range ? q.d_cm / out.initial_diameter_cm : 1.0);
  std::vector<Eigen::Vector2d> fit_pts;
  const size_t max_pts = static_cast<size_t>(p.max_circle_points);
  const size_t stride = (pts.size() + max_pts - 1) / max_pts;
  for (size_t i = 0; i < pts.size(); i += stride) fit_pts.push_back(pts[i]);
  out.circle =
      FitCircle(fit_pts, Eigen::Vector2d(0.0, CentreDistance(d0, p_chord)), 0.5 * d0, p.circle);
  std::vector<uint8_t> keep(pts.size(), 1);
  // Points off the circle by more than 3 sigma or by more than a quarter of its radius (the
  // test for more than one surface in the band, below).
  int off_circle = 0;
  if (out.circle.converged) {
    const double r = 0.5 * out.circle.diameter_m;
    const double limit = std::max(3.0 * out.circle.robust_sigma_m, 0.003);
    const double off_limit = std::min(limit, 0.25 * r + 0.003);
    for (size_t i = 0; i < pts.size(); ++i) {
      const double res = std::abs((pts[i] - out.circle.centre).norm() - r);
      off_circle += res > off_limit;
      if (res > limit) {
        keep[i] = 0;
        ++out.num_outliers;
      }
    }
    if (out.num_outliers > 0 && out.num_outliers < out.num_points / 2) q = chord(&keep);
  }
  // Sub-pixel edges: the tangent from the camera to the circle through each run's outermost
  // point, kept within the bracket its pixels allow. The circle's centre is the circle fit's
  // (or, when it failed, where the chord solution puts it). A noise-free arc gets its exact
  // tangents; on noisy data each run's edge moves within its own bracket.
  if (p.align_to_trunk && q.in_range) {
    const bool use_fit =
        out.circle.converged && out.circle.arc_coverage_deg >= p.min_arc_coverage_deg;
    for (int iter = 0; iter < (use_fit ? 1 : 3) && q.in_range; ++iter) {
      Eigen::Vector2d c;
      if (use_fit) {  // back from the centre-aligned section coordinates
        const Eigen::Vector2d& f = out.circle.centre;
        c = Eigen::Vector2d(cb * f.x() + sb * f.y(), -sb * f.x() + cb * f.y());
      } else {
        const double p_cm = out.mean_chord_depth_cm * q.d_cm / out.initial_diameter_cm;
        const double dist = CentreDistance(q.d_cm, p_cm) / 100.0;
        c = Eigen::Vector2d(dist * std::sin(beta_c), dist * std::cos(beta_c));
      }
      const double dist = c.norm(), beta_centre = std::atan2(c.x(), c.y());
      for (size_t i = 0; i < lo_side.size(); ++i) {
        for (int side = 0; side < 2; ++side) {
          const Side& sd = side == 0 ? lo_side[i] : hi_side[i];
          if (sd.candidates.empty()) continue;
          // The outermost point the circle fit kept: an end pixel off the arc is a mixed
          // (fore- and background) pixel, and the edge lies inside it.
          EdgeCandidate e = sd.candidates.front();
          for (const EdgeCandidate& cand : sd.candidates)
            if (keep[cand.index]) {
              e = cand;
              break;
            }
          const Eigen::Vector2d& edge = unrotated[e.index];
          const double ratio = (edge - c).norm() / dist;
          if (!(ratio < 1.0)) continue;
          const double a = std::asin(ratio);
          const double t = side == 0 ? beta_centre - a : beta_centre + a;
          (side == 0 ? b_lo[i] : b_hi[i]) = std::clamp(t, e.bracket_lo, e.bracket_hi);
        }
      }
      mean_dtan = width_of(b_lo, b_hi);
      const bool combine = use_fit && p.width == SectionWidth::kCombined;
      if (combine) {
        // Two estimates of the angular width: the circle's tangents (exact on clean data; their
        // standard error taken as the circle's diameter's over the distance) and the fitted
        // half-pixel edges (their own standard error), weighted by inverse variance.
        // The circle's covariance takes its residuals as independent; neighbouring pixels'
        // depth noise is not (sensors filter it), so its variance is inflated by the AR(1)
        // factor (1 + rho) / (1 - rho) of the residuals' lag-one correlation along the lines.
        double s_xy = 0.0, s_xx = 0.0;
        const double radius = 0.5 * out.circle.diameter_m;
        for (size_t r = 0; r < run_begin.size(); ++r) {
          const size_t end = r + 1 < run_begin.size() ? run_begin[r + 1] : pts.size();
          for (size_t i = run_begin[r]; i + 1 < end; ++i) {
            if (!keep[i] || !keep[i + 1]) continue;
            const double a = (pts[i] - out.circle.centre).norm() - radius,
                         b = (pts[i + 1] - out.circle.centre).norm() - radius;
            s_xy += a * b;
            s_xx += 0.5 * (a * a + b * b);
          }
        }
        out.residual_correlation = s_xx > 0.0 ? std::clamp(s_xy / s_xx, 0.0, 0.95) : 0.0;
        const double inflation =
            std::sqrt((1.0 + out.residual_correlation) / (1.0 - out.residual_correlation));
        const double sigma_c = inflation * out.circle.diameter_sigma_m /
                               std::max(out.mean_chord_depth_cm / 100.0, 0.1);
        // Run edges that are mostly mask stops, not silhouettes, give no width: tangents only.
        const bool edges_usable = 2 * out.num_soft_scanlines <= static_cast<int>(band.size());
        const double sigma_q =
            edges_usable
                ? (out.num_edge_lines > 0 ? out.edge_sigma_px : std::sqrt(2.0 / 12.0)) / f_across
                : 1e9;
        out.tangent_sigma_px = f_across * sigma_c;
        const double wc = 1.0 / (sigma_c * sigma_c + 1e-18), wq = 1.0 / (sigma_q * sigma_q);
        out.tangent_weight = wc / (wc + wq);
        mean_dtan = (wc * mean_dtan + wq * pixel_dtan) / (wc + wq);
      }
      if (!combine) out.tangent_weight = p.width == SectionWidth::kPixelEdges ? 0.0 : 1.0;
      if (p.width == SectionWidth::kPixelEdges) mean_dtan = pixel_dtan;
      out.chord_width_px = f_across * mean_dtan;
      q = chord(out.num_outliers > 0 && out.num_outliers < out.num_points / 2 ? &keep : nullptr);
    }
  }
  if (!q.in_range) {
    out.status = MeasureStatus::kOutOfLut;
    return out;
  }
  out.diameter_cm = q.d_cm;
  const double p_cm = out.mean_chord_depth_cm * out.diameter_cm / out.initial_diameter_cm;
  out.centre_distance_m = CentreDistance(out.diameter_cm, p_cm) / 100.0;
  // The centres back in the camera frame (for pictures): the chord solution's on the centre
  // direction, the circle fit's from its centre-aligned coordinates.
  const double axial = axial_sum / static_cast<double>(pts.size());
  const Eigen::Matrix3d camera_from_section = R.transpose();
  out.axis_in_camera = camera_from_section.col(1);
  out.centre_in_camera =
      camera_from_section * Eigen::Vector3d(out.centre_distance_m * std::sin(beta_c),
                                            axial,
                                            out.centre_distance_m * std::cos(beta_c));
  if (out.circle.converged) {
    const Eigen::Vector2d& f = out.circle.centre;
    out.circle_centre_in_camera =
        camera_from_section *
        Eigen::Vector3d(cb * f.x() + sb * f.y(), axial, -sb * f.x() + cb * f.y());
  }
  if (!out.circle.converged || out.circle.arc_coverage_deg < p.min_arc_coverage_deg) {
    out.status = MeasureStatus::kLowArcCoverage;
    return out;
  }
  out.fit_tolerance_cm = FitTolerance(p, out.diameter_cm, 100.0 * out.circle.diameter_sigma_m);
  // Many arc points off the circle: the band holds more than one stem's surface (a fork, a
  // branch beside the stem), and neither the chord nor the circle is that of one section.
  if (off_circle > p.max_outlier_fraction * out.num_points) {
    out.status = MeasureStatus::kFitDisagreement;
    return out;
  }
  if (std::abs(100.0 * out.circle.diameter_m - out.diameter_cm) > out.fit_tolerance_cm) {
    out.status = MeasureStatus::kFitDisagreement;
    return out;
  }
  out.status = MeasureStatus::kOk;
  return out;
}

double FitTolerance(const SectionParams& p, double diameter_cm, double circle_sigma_cm) {
  const double t = std::max({p.fit_tolerance_abs_cm,
                             p.fit_tolerance_rel * diameter_cm,
                             p.fit_tolerance_sigmas * circle_sigma_cm});
  return std::min(t, std::max(p.fit_tolerance_abs_cm, p.fit_tolerance_max_rel * diameter_cm));
}

}  // namespace forsense3d
