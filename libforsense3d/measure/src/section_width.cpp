#include "forsense3d/measure/section_width.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

constexpr EnumName<SectionWidth> kSectionWidthNames[] = {
    {SectionWidth::kTangents, "tangents"},
    {SectionWidth::kPixelEdges, "pixel-edges"},
    {SectionWidth::kCombined, "combined"},
};

const char* ToString(SectionWidth width) { return NameOf(kSectionWidthNames, width); }

SectionWidth ParseSectionWidth(const std::string& name) {
  return ValueOf(kSectionWidthNames, name, "section width");
}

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

/// Direction of a point of a scan line in the section plane (as ArcLine::lo_rad).
double DirectionRad(
    const SectionArc& arc, const ScanGrid& grid, const Intrinsics& k, double line, double s) {
  const Eigen::Vector3d d = arc.section_from_camera * grid.Ray(k, line, s);
  return std::atan2(d.x(), d.z());
}

}  // namespace

EdgeLine FitEdgeLine(const std::vector<double>& line,
                     const std::vector<double>& pos,
                     double line0) {
  EdgeLine out;
  std::vector<uint8_t> use(line.size(), 1);
  LineFit f = FitLine(line, pos);
  if (!f.ok) return out;
  std::vector<double> res(line.size());
  for (size_t i = 0; i < line.size(); ++i) res[i] = std::abs(pos[i] - f.At(line[i]));
  const double limit = std::max(1.0, 3.0 * MadSigma(res));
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

LineTangents HalfPixelTangents(const SectionArc& arc) {
  LineTangents t;
  t.lo_rad.reserve(arc.lines.size());
  t.hi_rad.reserve(arc.lines.size());
  for (const ArcLine& l : arc.lines) {
    t.lo_rad.push_back(l.lo_rad);
    t.hi_rad.push_back(l.hi_rad);
  }
  return t;
}

double MeanWidthTan(const LineTangents& t, double bearing_rad) {
  // Each side over its own lines (a line may have one end in the band and not the other).
  double sum_lo = 0.0, sum_hi = 0.0;
  int n_lo = 0, n_hi = 0;
  for (size_t i = 0; i < t.lo_rad.size(); ++i) {
    if (t.lo_rad[i] == t.lo_rad[i]) sum_lo += std::tan(t.lo_rad[i] - bearing_rad), ++n_lo;
    if (t.hi_rad[i] == t.hi_rad[i]) sum_hi += std::tan(t.hi_rad[i] - bearing_rad), ++n_hi;
  }
  if (n_lo == 0 || n_hi == 0) return std::numeric_limits<double>::quiet_NaN();
  return sum_hi / n_hi - sum_lo / n_lo;
}

PixelEdgeWidth MeasurePixelEdgeWidth(const SectionArc& arc,
                                     const Intrinsics& k,
                                     ScanAxis scan_axis) {
  PixelEdgeWidth out;
  const double bearing = arc.centre_bearing_rad;
  out.band_width_tan = MeanWidthTan(HalfPixelTangents(arc), bearing);
  out.width_tan = out.band_width_tan;
  // Each side on its own: the scan line where that side's edge is at the section's height
  // (the two ends of one scan line lie at different heights where the stem leans across the
  // view), and the edge there from a line fit over the window.
  struct Side {
    bool ok = false;
    double line = 0.0;
    EdgeLine edge;
  };
  auto side = [&](bool first_end) {
    Side out_side;
    std::vector<double> lines, hs, edges;
    lines.reserve(arc.edge_window.size());
    hs.reserve(arc.edge_window.size());
    edges.reserve(arc.edge_window.size());
    for (const EdgeWindowLine& w : arc.edge_window) {
      const double h = first_end ? w.first_height_m : w.last_height_m;
      if (std::abs(h - arc.height_m) > arc.edge_window_half_height_m) continue;
      lines.push_back(w.line);
      hs.push_back(h);
      edges.push_back(first_end ? w.first_edge_px : w.last_edge_px);
    }
    const LineFit height_of_line = FitLine(lines, hs);  // h along the window's scan lines
    if (!height_of_line.ok || !(std::abs(height_of_line.slope) > 1e-9)) return out_side;
    const auto [lo_line, hi_line] = std::minmax_element(lines.begin(), lines.end());
    out_side.line = std::clamp(
        height_of_line.mean_x + (arc.height_m - height_of_line.mean_y) / height_of_line.slope,
        *lo_line,
        *hi_line);
    out_side.edge = FitEdgeLine(lines, edges, out_side.line);
    out_side.ok = out_side.edge.ok;
    return out_side;
  };
  const Side s1 = side(true), s2 = side(false);
  if (!s1.ok || !s2.ok || !std::isfinite(out.width_tan)) return out;
  const EdgeLine& first = s1.edge;
  const EdgeLine& last = s2.edge;
  // The grid's size does not matter for rays: only its axis.
  const ScanGrid grid{scan_axis, 0, 0};
  const double a1 = DirectionRad(arc, grid, k, s1.line, first.at_px),
               a2 = DirectionRad(arc, grid, k, s2.line, last.at_px);
  const double fitted = std::tan(std::max(a1, a2) - bearing) - std::tan(std::min(a1, a2) - bearing);
  const double sigma_px = std::hypot(first.sigma_px, last.sigma_px);
  if (std::abs(fitted - out.width_tan) * grid.FocalAlongLinesPx(k) <= 1.0 + 3.0 * sigma_px) {
    out.width_tan = fitted;
    out.window_fit = true;
    out.sigma_px = sigma_px;
    out.num_lines = std::min(first.num_lines, last.num_lines);
  }
  return out;
}

double PixelCountWidthTan(const SectionArc& arc, const Intrinsics& k, ScanAxis scan_axis) {
  // The lines with both ends in the band; all lines where none has.
  double n = 0.0, n_both = 0.0;
  int lines_both = 0;
  for (const ArcLine& l : arc.lines) {
    n += l.run.length();
    if (l.lo_rad == l.lo_rad && l.hi_rad == l.hi_rad) n_both += l.run.length(), ++lines_both;
  }
  const double mean =
      lines_both > 0 ? n_both / lines_both : n / static_cast<double>(arc.lines.size());
  return mean / ScanGrid{scan_axis, 0, 0}.FocalAlongLinesPx(k);
}

void FitTangentsToCircle(const SectionArc& arc,
                         const Eigen::Vector2d& c,
                         const std::vector<uint8_t>& keep,
                         LineTangents* t) {
  const double dist = c.norm(), bearing_centre = std::atan2(c.x(), c.y());
  for (size_t i = 0; i < arc.lines.size(); ++i) {
    for (int side = 0; side < 2; ++side) {
      const std::vector<EdgeCandidate>& candidates =
          side == 0 ? arc.lines[i].lo_candidates : arc.lines[i].hi_candidates;
      if (candidates.empty()) continue;
      // The outermost point the circle fit kept: an end pixel off the arc is a mixed
      // (fore- and background) pixel, and the edge lies inside it.
      EdgeCandidate e = candidates.front();
      for (const EdgeCandidate& cand : candidates)
        if (keep[cand.index]) {
          e = cand;
          break;
        }
      const double ratio = (arc.points_in_stem_m[e.index] - c).norm() / dist;
      if (!(ratio < 1.0)) continue;
      const double a = std::asin(ratio);
      const double tangent = side == 0 ? bearing_centre - a : bearing_centre + a;
      (side == 0 ? t->lo_rad[i] : t->hi_rad[i]) =
          std::clamp(tangent, e.bracket_lo_rad, e.bracket_hi_rad);
    }
  }
}

double ResidualCorrelation(const SectionArc& arc,
                           const CircleFitResult& circle,
                           const std::vector<uint8_t>& keep) {
  const std::vector<Eigen::Vector2d>& pts = arc.points_in_section_m;
  const double radius = 0.5 * circle.diameter_m;
  double s_xy = 0.0, s_xx = 0.0;
  for (const ArcLine& l : arc.lines)
    for (size_t i = l.first_point; i + 1 < l.end_point; ++i) {
      if (!keep[i] || !keep[i + 1]) continue;
      const double a = (pts[i] - circle.centre).norm() - radius,
                   b = (pts[i + 1] - circle.centre).norm() - radius;
      s_xy += a * b;
      s_xx += 0.5 * (a * a + b * b);
    }
  return s_xx > 0.0 ? std::clamp(s_xy / s_xx, 0.0, 0.95) : 0.0;
}

WidthCombination CombineWidths(double tangent_width_tan,
                               const PixelEdgeWidth& pixel,
                               const SectionArc& arc,
                               const CircleFitResult& circle,
                               double rho,
                               double mean_chord_depth_m,
                               double f_px) {
  WidthCombination out;
  const double inflation = std::sqrt((1.0 + rho) / (1.0 - rho));
  const double sigma_c = inflation * circle.diameter_sigma_m / std::max(mean_chord_depth_m, 0.1);
  // Run edges that are mostly mask stops, not silhouettes, give no width: tangents only.
  const bool edges_usable = 2 * arc.num_soft_scanlines <= static_cast<int>(arc.lines.size());
  const double sigma_q =
      edges_usable ? (pixel.num_lines > 0 ? pixel.sigma_px : std::sqrt(2.0 / 12.0)) / f_px : 1e9;
  out.tangent_sigma_px = f_px * sigma_c;
  out.pixel_sigma_px = f_px * sigma_q;
  const double wc = 1.0 / (sigma_c * sigma_c + 1e-18), wq = 1.0 / (sigma_q * sigma_q);
  out.tangent_weight = wc / (wc + wq);
  out.width_tan = (wc * tangent_width_tan + wq * pixel.width_tan) / (wc + wq);
  return out;
}

}  // namespace forsense3d
