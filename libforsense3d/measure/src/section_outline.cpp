#include "forsense3d/measure/section_outline.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

void SectionOutlineParams::Check() const {
  if (!(width_se_m > 0.0))
    throw std::invalid_argument("SectionOutlineParams: width_se_m must be > 0");
  if (min_views < 1) throw std::invalid_argument("SectionOutlineParams: min_views must be >= 1");
  if (!(outlier_sigmas > 0.0))
    throw std::invalid_argument("SectionOutlineParams: outlier_sigmas must be > 0");
  if (!(min_azimuth_range_deg >= 0.0 && min_azimuth_range_deg < 360.0))
    throw std::invalid_argument("SectionOutlineParams: min_azimuth_range_deg must be in [0, 360)");
  if (!(max_ovality > 0.0) || !(max_correction > 0.0))
    throw std::invalid_argument("SectionOutlineParams: max_ovality and max_correction must be > 0");
  if (outline_samples < 16)
    throw std::invalid_argument("SectionOutlineParams: outline_samples must be >= 16");
}

namespace {

struct PlanePoint {
  Eigen::Vector2d p;
  double weight;  ///< 1 / the view's point count: every view counts the same
};

/// Kasa's algebraic circle fit: centre and radius minimising sum w (|p - c|^2 - r^2)^2.
bool FitCircle(const std::vector<PlanePoint>& pts, Eigen::Vector2d* centre, double* radius) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const PlanePoint& q : pts) {
    const Eigen::Vector3d row(q.p.x(), q.p.y(), 1.0);
    A += q.weight * row * row.transpose();
    b += q.weight * row * q.p.squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);  // |p|^2 = 2 c.p + (r^2 - |c|^2)
  if (!s.allFinite()) return false;
  *centre = 0.5 * s.head<2>();
  const double r2 = s[2] + centre->squaredNorm();
  if (!(r2 > 0.0)) return false;
  *radius = std::sqrt(r2);
  return true;
}

/// An ellipse in the section plane: centre, mean radius r = (a + b) / 2 and (p, q) =
/// e (cos 2 theta, sin 2 theta) with e = (a - b) / (a + b) and theta the major axis.
struct Ellipse2 {
  Eigen::Vector2d centre;
  double r, p, q;
  double Eccentricity() const { return std::hypot(p, q); }
  double Theta() const { return 0.5 * std::atan2(q, p); }
  double A() const { return r * (1.0 + Eccentricity()); }
  double B() const { return r * (1.0 - Eccentricity()); }
  /// Radius at polar angle phi about the centre.
  double RadiusAt(double phi) const {
    const double a = A(), b = B(), t = phi - Theta();
    return a * b / std::hypot(b * std::cos(t), a * std::sin(t));
  }
  Eigen::Vector2d At(double phi) const {
    return centre + RadiusAt(phi) * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
};

/// An Ellipse2 with its semi-axes and major axis' direction worked out once, for the residuals
/// over many points without a transcendental function per point. The radial residual of x,
/// d = x - centre: |d| - RadiusAt(atan2(d)); with (u, v) = d in the axes' frame, cos t = u / |d|
/// and sin t = v / |d|, so the radius is a b |d| / hypot(b u, a v). The width along the unit
/// direction n: 2 sqrt(a^2 (n.e1)^2 + b^2 (n.e2)^2).
struct EllipseAxes {
  Eigen::Vector2d centre;
  double a, b, cos_theta, sin_theta;
  explicit EllipseAxes(const Ellipse2& e)
      : centre(e.centre),
        a(e.A()),
        b(e.B()),
        cos_theta(std::cos(e.Theta())),
        sin_theta(std::sin(e.Theta())) {}
  double RadialResidual(const Eigen::Vector2d& x) const {
    const Eigen::Vector2d d = x - centre;
    const double n = d.norm();
    // At the centre itself the polar angle is atan2(0, 0) = 0.
    const double u = n > 0.0 ? d.x() * cos_theta + d.y() * sin_theta : cos_theta;
    const double v = n > 0.0 ? -d.x() * sin_theta + d.y() * cos_theta : -sin_theta;
    const double scale = n > 0.0 ? n : 1.0;
    return n - a * b * scale / std::hypot(b * u, a * v);
  }
  double Width(const Eigen::Vector2d& n) const {
    const double c1 = n.x() * cos_theta + n.y() * sin_theta;
    const double c2 = -n.x() * sin_theta + n.y() * cos_theta;
    return 2.0 * std::hypot(a * c1, b * c2);
  }
};

/// Gauss-Newton (Levenberg-damped, numeric Jacobian) over (cx, cy, r, p, q): the kept points'
/// radial residuals / sigma_points, each view's points weighted to count as one view, and the
/// views' width residuals / sigma_width.
template <typename SightT>
Ellipse2 FitEllipse(const std::vector<PlanePoint>& pts,
                    const std::vector<uint8_t>& keep,
                    const std::vector<SightT>& sights,
                    double sigma_points,
                    double sigma_width,
                    double prior_e,
                    Ellipse2 e) {
  auto residuals =
      [&](const Eigen::Matrix<double, 5, 1>& x, std::vector<double>* r, std::vector<double>* w) {
        const EllipseAxes t(Ellipse2{Eigen::Vector2d(x[0], x[1]), x[2], x[3], x[4]});
        r->clear();
        w->clear();
        for (size_t i = 0; i < pts.size(); ++i)
          if (keep[i]) {
            r->push_back(t.RadialResidual(pts[i].p) / sigma_points);
            w->push_back(pts[i].weight);
          }
        for (const SightT& s : sights) {
          r->push_back((t.Width(s.across) - s.diameter_m) / sigma_width);
          w->push_back(1.0);
        }
        // A weak prior on the out-of-roundness, worth one view: stems are rarely more than 20%
        // oval, and views from a narrow range of directions leave it loose.
        r->push_back(x[3] / prior_e);
        r->push_back(x[4] / prior_e);
        w->push_back(1.0);
        w->push_back(1.0);
      };
  Eigen::Matrix<double, 5, 1> x(e.centre.x(), e.centre.y(), e.r, e.p, e.q);
  double lambda = 1e-3;
  std::vector<double> r0, w0, r1, w1;
  residuals(x, &r0, &w0);
  auto cost = [](const std::vector<double>& r, const std::vector<double>& w) {
    double c = 0.0;
    for (size_t i = 0; i < r.size(); ++i) c += w[i] * r[i] * r[i];
    return c;
  };
  double c0 = cost(r0, w0);
  for (int iter = 0; iter < 30; ++iter) {
    Eigen::MatrixXd J(r0.size(), 5);
    for (int k = 0; k < 5; ++k) {
      Eigen::Matrix<double, 5, 1> xk = x;
      const double step = 1e-6;
      xk[k] += step;
      residuals(xk, &r1, &w1);
      for (size_t i = 0; i < r0.size(); ++i) J(i, k) = (r1[i] - r0[i]) / step;
    }
    Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
    for (size_t i = 0; i < r0.size(); ++i) {
      H += w0[i] * J.row(i).transpose() * J.row(i);
      g += w0[i] * J.row(i).transpose() * r0[i];
    }
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::Matrix<double, 5, 5> Hd = H;
      for (int k = 0; k < 5; ++k) Hd(k, k) *= 1.0 + lambda;
      const Eigen::Matrix<double, 5, 1> dx = Hd.ldlt().solve(-g);
      if (!dx.allFinite()) break;
      residuals(x + dx, &r1, &w1);
      const double c1 = cost(r1, w1);
      if (c1 < c0) {
        x += dx;
        r0 = r1, w0 = w1, c0 = c1;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (dx.norm() < 1e-9) iter = 1000;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  return Ellipse2{Eigen::Vector2d(x[0], x[1]), x[2], x[3], x[4]};
}

/// The width of a polygon across direction `n` (unit): its extent along n.
double WidthAlong(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& n) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector2d& p : poly) {
    const double t = p.dot(n);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  return hi - lo;
}

/// Perimeter of the convex hull of `poly` (Andrew's monotone chain).
double HullPerimeter(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0.0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k > 0 ? k - 1 : 0);
  double perimeter = 0.0;
  for (size_t i = 0; i < hull.size(); ++i)
    perimeter += (hull[(i + 1) % hull.size()] - hull[i]).norm();
  return perimeter;
}

/// The smallest arc of directions holding every angle (radians in, degrees out).
double AngularRangeDeg(std::vector<double> angles) {
  if (angles.size() < 2) return 0.0;
  std::sort(angles.begin(), angles.end());
  double largest_gap = angles.front() + 2.0 * M_PI - angles.back();
  for (size_t i = 1; i < angles.size(); ++i)
    largest_gap = std::max(largest_gap, angles[i] - angles[i - 1]);
  return (2.0 * M_PI - largest_gap) * 180.0 / M_PI;
}

/// The section plane: the axis `a` and a basis (u, v) across it.
struct SectionPlane {
  Eigen::Vector3d a, u, v;
  explicit SectionPlane(const Eigen::Vector3d& axis) : a(axis.normalized()) {
    u = (std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY())
            .cross(a)
            .normalized();
    v = a.cross(u);
  }
  Eigen::Vector2d In(const Eigen::Vector3d& p) const { return {p.dot(u), p.dot(v)}; }
  Eigen::Vector3d World(const Eigen::Vector2d& p, double axial) const {
    return p.x() * u + p.y() * v + axial * a;
  }
};

/// A view's diameter and the direction across its line of sight (unit).
struct Sight {
  Eigen::Vector2d across;
  double diameter_m;
};

std::vector<Sight> SightsOf(const std::vector<const OutlineView*>& used,
                            const SectionPlane& plane,
                            const Eigen::Vector2d& centre) {
  std::vector<Sight> sights;
  for (const OutlineView* view : used) {
    const Eigen::Vector2d s = (centre - plane.In(view->camera_in_world_m)).normalized();
    sights.push_back({Eigen::Vector2d(-s.y(), s.x()), view->diameter_m});
  }
  return sights;
}

/// The section as an ellipse: centre c, mean radius r and (p, q) = e (cos 2 theta, sin 2
/// theta), e = (a - b) / (a + b), fitted jointly to the views' points (their radial distance
/// from the curve) and to the views' diameters (the ellipse's width across each line of sight),
/// in three passes that drop the points beyond outlier_sigmas and rescale both noises by their
/// residuals' MAD. A front arc alone cannot tell a flatter section from a larger circle farther
/// back; the silhouettes' widths can, and the points tell how the width turns with direction.
/// `keep`: the points used.
Ellipse2 RobustEllipse(const std::vector<PlanePoint>& pts,
                       const std::vector<Sight>& sights,
                       Ellipse2 ell,
                       const SectionOutlineParams& params,
                       std::vector<uint8_t>* keep) {
  keep->assign(pts.size(), 1);
  double sigma_points = 0.01, sigma_width = params.width_se_m;
  for (int pass = 0; pass < 3; ++pass) {
    ell = FitEllipse(pts, *keep, sights, sigma_points, sigma_width, params.prior_eccentricity, ell);
    const EllipseAxes axes(ell);
    std::vector<double> residuals(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) residuals[i] = std::abs(axes.RadialResidual(pts[i].p));
    sigma_points = std::max(MadSigmaOfFinite(residuals), 1e-4);
    for (size_t i = 0; i < pts.size(); ++i)
      (*keep)[i] = residuals[i] <= params.outlier_sigmas * sigma_points;
    std::vector<double> width_residuals;
    width_residuals.reserve(sights.size());
    for (const Sight& w : sights)
      width_residuals.push_back(std::abs(axes.Width(w.across) - w.diameter_m));
    sigma_width = std::max(MadSigmaOfFinite(width_residuals), params.width_se_m);
  }
  return ell;
}

/// The outline's smallest and largest width, over 180 directions.
std::pair<double, double> WidthRange(const std::vector<Eigen::Vector2d>& poly) {
  double w_min = std::numeric_limits<double>::infinity(), w_max = 0.0;
  for (int s = 0; s < 180; ++s) {
    const double t = M_PI * s / 180.0;
    const double w = WidthAlong(poly, Eigen::Vector2d(std::cos(t), std::sin(t)));
    w_min = std::min(w_min, w);
    w_max = std::max(w_max, w);
  }
  return {w_min, w_max};
}

}  // namespace

SectionOutline FuseSectionOutline(const std::vector<OutlineView>& views,
                                  const Eigen::Vector3d& axis_in_world,
                                  const SectionOutlineParams& params) {
  params.Check();
  SectionOutline out;
  out.status = MeasureStatus::kTooFewPoints;
  // The section plane's basis (u, v) and its height along the axis.
  const SectionPlane plane(axis_in_world);
  std::vector<PlanePoint> pts;
  std::vector<const OutlineView*> used;
  double axial = 0.0;
  for (const OutlineView& view : views) {
    if (view.points_in_world_m.size() < 3 || !(view.diameter_m > 0.0)) continue;
    used.push_back(&view);
    const double w = 1.0 / static_cast<double>(view.points_in_world_m.size());
    for (const Eigen::Vector3f& pf : view.points_in_world_m) {
      const Eigen::Vector3d p = pf.cast<double>();
      pts.push_back({plane.In(p), w});
      axial += w * p.dot(plane.a);
    }
  }
  out.num_views = static_cast<int>(used.size());
  if (out.num_views < params.min_views) return out;
  axial /= out.num_views;
  Eigen::Vector2d centre;
  double radius = 0.0;
  if (!FitCircle(pts, &centre, &radius)) return out;
  std::vector<uint8_t> keep;
  const Ellipse2 ell = RobustEllipse(
      pts, SightsOf(used, plane, centre), Ellipse2{centre, radius, 0.0, 0.0}, params, &keep);
  centre = ell.centre;
  if (!(ell.r > 0.0) || !(ell.Eccentricity() < 0.5)) return out;
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(static_cast<size_t>(params.outline_samples));
  for (int s = 0; s < params.outline_samples; ++s)
    poly.push_back(ell.At(2.0 * M_PI * s / params.outline_samples));
  const double mean_width = HullPerimeter(poly) / M_PI;
  const auto [w_min, w_max] = WidthRange(poly);
  // Each view's diameter is its width across its line of sight; scaled to the mean width.
  std::vector<double> estimates, directions;
  for (const OutlineView* view : used) {
    const Eigen::Vector2d sight = (centre - plane.In(view->camera_in_world_m)).normalized();
    const double across = WidthAlong(poly, Eigen::Vector2d(-sight.y(), sight.x()));
    estimates.push_back(view->diameter_m * mean_width / across);
    directions.push_back(std::atan2(-sight.y(), -sight.x()));
  }
  int n_used = 0;
  for (uint8_t k : keep) n_used += k;
  out.azimuth_range_deg = AngularRangeDeg(directions);
  if (out.azimuth_range_deg < params.min_azimuth_range_deg) return out;
  std::vector<double> diameters;
  diameters.reserve(used.size());
  for (const OutlineView* view : used) diameters.push_back(view->diameter_m);
  const double median_diameter = MedianOfFinite(diameters);
  out.tape_diameter_m = MedianOfFinite(estimates);
  out.fitted_diameter_m = mean_width;
  out.ovality = (w_max - w_min) / mean_width;
  if (!(out.ovality <= params.max_ovality) || !(std::abs(out.tape_diameter_m - median_diameter) <=
                                                params.max_correction * median_diameter)) {
    out.status = MeasureStatus::kFitDisagreement;
    out.tape_diameter_m = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  out.status = MeasureStatus::kOk;
  out.num_points = n_used;
  out.centre_in_world_m = plane.World(centre, axial);
  for (const Eigen::Vector2d& p : poly) out.outline_in_world_m.push_back(plane.World(p, axial));
  out.outline_in_world_m.push_back(out.outline_in_world_m.front());
  return out;
}

}  // namespace forsense3d
