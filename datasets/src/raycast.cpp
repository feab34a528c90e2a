#include "forsense3d/synth/raycast.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "forsense3d/core/random.hpp"

namespace forsense3d::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Smallest root of a t^2 + b t + c = 0 in (t_min, t_max) whose point passes `accept`.
template <typename Accept>
bool QuadraticFirstRoot(
    double a, double b, double c, double t_min, double t_max, Accept accept, double* t_out) {
  if (std::abs(a) < 1e-300) return false;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  // Numerically stable pair of roots.
  const double q = -0.5 * (b + std::copysign(sq, b));
  double r0 = q / a, r1 = (q != 0.0) ? c / q : r0;
  if (r0 > r1) std::swap(r0, r1);
  for (double r : {r0, r1}) {
    if (r > t_min && r < t_max && accept(r)) {
      *t_out = r;
      return true;
    }
  }
  return false;
}

// Ray interval inside the infinite cylinder |(p - c) x w| <= radius.
bool CylinderInterval(const Eigen::Vector3d& o,
                      const Eigen::Vector3d& d,
                      const Eigen::Vector3d& c,
                      const Eigen::Vector3d& w,
                      double radius,
                      double* t0,
                      double* t1) {
  const Eigen::Vector3d delta = o - c;
  const Eigen::Vector3d dp = d - d.dot(w) * w;
  const Eigen::Vector3d op = delta - delta.dot(w) * w;
  const double a = dp.squaredNorm();
  const double b = 2.0 * op.dot(dp);
  const double cc = op.squaredNorm() - radius * radius;
  if (a < 1e-18) {
    if (cc > 0.0) return false;
    *t0 = -kInf;
    *t1 = kInf;
    return true;
  }
  const double disc = b * b - 4.0 * a * cc;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  *t0 = (-b - sq) / (2.0 * a);
  *t1 = (-b + sq) / (2.0 * a);
  return true;
}

// Root of f between t_out (f > 0) and t_in (f <= 0): regula falsi with the Illinois rule
// (superlinear), falling back to bisection steps, to 1e-11 in t.
template <typename F>
double FindRoot(F&& f, double t_out, double f_out, double t_in, double f_in) {
  int side = 0;
  for (int i = 0; i < 100 && std::abs(t_in - t_out) > 1e-11; ++i) {
    double t = (f_out - f_in) != 0.0 ? t_in - f_in * (t_in - t_out) / (f_in - f_out)
                                     : 0.5 * (t_out + t_in);
    if (!(t > std::min(t_out, t_in) && t < std::max(t_out, t_in))) t = 0.5 * (t_out + t_in);
    const double ft = f(t);
    if (ft == 0.0) return t;
    if (ft > 0.0) {
      t_out = t;
      f_out = ft;
      if (side == +1) f_in *= 0.5;
      side = +1;
    } else {
      t_in = t;
      f_in = ft;
      if (side == -1) f_out *= 0.5;
      side = -1;
    }
  }
  return t_in;  // on or just inside the surface
}

}  // namespace

CameraPose CameraPose::FromAngles(const Eigen::Vector3d& position_m,
                                  double yaw_deg,
                                  double pitch_deg,
                                  double roll_deg) {
  const double yaw = yaw_deg * kDeg, pitch = pitch_deg * kDeg, roll = roll_deg * kDeg;
  const Eigen::Vector3d forward(
      std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), std::sin(pitch));
  const Eigen::Vector3d right0 = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down0 = forward.cross(right0);
  const Eigen::Vector3d right = std::cos(roll) * right0 + std::sin(roll) * down0;
  const Eigen::Vector3d down = -std::sin(roll) * right0 + std::cos(roll) * down0;
  CameraPose pose;
  pose.position_m = position_m;
  pose.world_from_camera.col(0) = right;
  pose.world_from_camera.col(1) = down;
  pose.world_from_camera.col(2) = forward;
  return pose;
}

Eigen::Vector3d CameraPose::GravityInCamera() const {
  return world_from_camera.transpose() * Eigen::Vector3d(0.0, 0.0, -1.0);
}

SceneGeometry::SceneGeometry(const Scene& scene) : ground_(scene.ground), walls_(scene.walls) {
  for (const StemSpec& s : scene.stems) {
    stems_.emplace_back(s, GroundPlaneHeight(s.position_m.x(), s.position_m.y()));
    const StemGeometry& g = stems_.back();
    for (const BranchStubSpec& b : s.stubs) {
      const double az = b.azimuth_deg * kDeg, el = b.elevation_deg * kDeg;
      const Eigen::Vector3d radial = std::cos(az) * g.e1() + std::sin(az) * g.e2();
      const Eigen::Vector3d dir = (std::cos(el) * radial + std::sin(el) * g.axis()).normalized();
      // From the axis out through the surface, `length_m` beyond the local radius.
      const double r_here = g.Radius(b.height_m, az);
      stubs_.push_back(
          {g.Centre(b.height_m), dir, r_here + b.length_m, 0.5 * b.diameter_m, s.tree_id});
    }
  }
  spheres_ = scene.blobs;
  Random rng = Random::Derived(scene.seed, 0xC1u);
  if (scene.clutter.undergrowth_blobs > 0) {
    for (const StemGeometry& g : stems_) {
      for (int i = 0; i < scene.clutter.undergrowth_blobs; ++i) {
        const double az = rng.Uniform(0.0, 2.0 * M_PI);
        const double r = scene.clutter.undergrowth_radius_m * rng.Uniform(0.5, 1.0);
        const double dist =
            g.Radius(0.2, az) + r * 0.5 + rng.Uniform(0.0, scene.clutter.undergrowth_spread_m);
        const double x = g.base_m().x() + dist * std::cos(az);
        const double y = g.base_m().y() + dist * std::sin(az);
        const double z = GroundPlaneHeight(x, y) +
                         rng.Uniform(-0.3 * r, scene.clutter.undergrowth_max_height_m - r);
        spheres_.push_back({Eigen::Vector3d(x, y, z), r});
      }
    }
  }
  if (ground_.enabled && ground_.roughness_m > 0.0) {
    Random grng = Random::Derived(scene.seed, 0x6Au);
    const double weights[4] = {0.4, 0.3, 0.2, 0.1};
    double slope_bound = 0.0;
    for (double w : weights) {
      const double lambda = ground_.roughness_wavelength_m * grng.Uniform(0.5, 1.5);
      const double dir = grng.Uniform(0.0, 2.0 * M_PI);
      const double k = 2.0 * M_PI / lambda;
      waves_.push_back({k * std::cos(dir), k * std::sin(dir), grng.Uniform(0.0, 2.0 * M_PI), w});
      slope_bound += w * k * ground_.roughness_m;
    }
    ground_max_slope_ = 1.05 * (std::abs(std::tan(ground_.slope_deg * kDeg)) + slope_bound);
  }
}

const StemGeometry* SceneGeometry::FindStem(int tree_id) const {
  for (const StemGeometry& s : stems_)
    if (s.spec().tree_id == tree_id) return &s;
  return nullptr;
}

double SceneGeometry::GroundPlaneHeight(double x, double y) const {
  const double az = ground_.slope_azimuth_deg * kDeg;
  return ground_.height_at_origin_m +
         std::tan(ground_.slope_deg * kDeg) * (x * std::cos(az) + y * std::sin(az));
}

double SceneGeometry::Roughness(double x, double y) const {
  double r = 0.0;
  for (const Wave& w : waves_) r += w.weight * std::sin(w.kx * x + w.ky * y + w.phase);
  return ground_.roughness_m * r;
}

double SceneGeometry::GroundHeight(double x, double y) const {
  return GroundPlaneHeight(x, y) + Roughness(x, y);
}

bool SceneGeometry::IntersectStem(const StemGeometry& stem,
                                  const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& d,
                                  double t_min,
                                  double t_max,
                                  double* t_hit) const {
  double t0, t1;
  if (!CylinderInterval(o, d, stem.base_m(), stem.axis(), stem.bounding_radius_m(), &t0, &t1))
    return false;
  // Clip to the stem's height range along the axis.
  const double h_o = (o - stem.base_m()).dot(stem.axis());
  const double h_d = d.dot(stem.axis());
  const double h_lo = StemGeometry::min_height_m(), h_hi = stem.spec().height_m;
  if (std::abs(h_d) < 1e-15) {
    if (h_o < h_lo || h_o > h_hi) return false;
  } else {
    double s0 = (h_lo - h_o) / h_d, s1 = (h_hi - h_o) / h_d;
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0);
    t1 = std::min(t1, s1);
  }
  t0 = std::max(t0, t_min);
  t1 = std::min(t1, t_max);
  if (t0 >= t1) return false;
  const double inv_len = 1.0 / d.norm();
  const double step_scale = inv_len / stem.lipschitz();
  const double min_step = 5e-5 * inv_len;
  auto f = [&](double t) { return stem.Implicit(o + t * d); };
  double t = t0;
  double ft = f(t);
  if (ft <= 0.0) {
    *t_hit = t;  // the ray starts inside (clipped at t_min or the bounding volume)
    return true;
  }
  // Sphere tracing with over-relaxation (Keinert et al. 2014, omega = 1.6). r = F / L bounds
  // the surface-free distance around a point (and |F| / L the all-inside distance). A relaxed
  // step is kept only when the spheres at its two ends overlap, which leaves no room for a
  // surface between them; otherwise the conservative step r is taken.
  const double omega = 1.6;
  for (int iter = 0; iter < 20000; ++iter) {
    const double r = ft * step_scale;
    double t_next = std::min(t + std::max(omega * r, min_step), t1);
    double f_next = f(t_next);
    if (t_next - t > std::max(r, min_step) && t_next - t > r + std::abs(f_next) * step_scale) {
      t_next = std::min(t + std::max(r, min_step), t1);
      f_next = f(t_next);
    }
    if (f_next <= 0.0) {
      *t_hit = FindRoot(f, t, ft, t_next, f_next);
      return true;
    }
    if (t_next >= t1) return false;
    t = t_next;
    ft = f_next;
  }
  return false;
}

bool SceneGeometry::IntersectGround(const Eigen::Vector3d& o,
                                    const Eigen::Vector3d& d,
                                    double t_min,
                                    double t_max,
                                    double* t_hit) const {
  if (!ground_.enabled) return false;
  const double az = ground_.slope_azimuth_deg * kDeg;
  const double s = std::tan(ground_.slope_deg * kDeg);
  const Eigen::Vector3d u(std::cos(az), std::sin(az), 0.0);
  // Height of the ray above the plane: a + b t.
  const double a = o.z() - GroundPlaneHeight(o.x(), o.y());
  const double b = d.z() - s * d.dot(u);
  const double amp = ground_.roughness_m;
  if (waves_.empty()) {
    if (b >= 0.0) return false;
    const double t = -a / b;
    if (t <= t_min || t >= t_max) return false;
    *t_hit = t;
    return true;
  }
  // Start where the ray enters the slab below plane + amp; it cannot hit before that.
  double t = t_min;
  if (a > amp) {
    if (b >= 0.0) return false;
    t = std::max(t, (amp - a) / b);
  }
  auto g = [&](double tt) {
    const Eigen::Vector3d p = o + tt * d;
    return p.z() - GroundHeight(p.x(), p.y());
  };
  // Height above the ground, g(t), falls at most at rate -d_z + s_max |d_xy| per unit t, with
  // s_max the steepest ground slope: a step of g / rate can never pass through the surface.
  const double rate = std::max(-d.z(), 0.0) + ground_max_slope_ * d.head<2>().norm();
  if (rate <= 0.0) return false;
  const double min_step = 1e-3 / d.norm();
  double gt = g(t);
  if (gt <= 0.0) {
    if (t <= t_min) return false;  // camera below ground
    *t_hit = t;
    return true;
  }
  for (int iter = 0; iter < 100000 && t < t_max; ++iter) {
    const double t_next = std::min(t + std::max(gt / rate, min_step), t_max);
    const double g_next = g(t_next);
    if (g_next <= 0.0) {
      *t_hit = FindRoot(g, t, gt, t_next, g_next);
      return true;
    }
    if (b >= 0.0 && a + b * t_next > amp) return false;  // left the slab upwards
    if (t_next >= t_max) return false;
    t = t_next;
    gt = g_next;
  }
  return false;
}

SceneGeometry::Candidates SceneGeometry::All() const {
  Candidates c;
  for (const StemGeometry& s : stems_) c.stems.push_back(&s);
  for (const Stub& s : stubs_) c.stubs.push_back(&s);
  for (const SphereSpec& s : spheres_) c.spheres.push_back(&s);
  return c;
}

SceneGeometry::Candidates SceneGeometry::Within(const Eigen::Vector3d& o, double reach_m) const {
  // Distance from o to the segment a + s (b - a), s in [0, 1].
  auto segment_distance = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector3d ab = b - a;
    const double s = std::clamp((o - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
    return (a + s * ab - o).norm();
  };
  Candidates c;
  // Nearest first: a ray that hits a near stem then clips the far ones' intervals, which
  // are then refused before they are traced.
  std::vector<std::pair<double, const StemGeometry*>> stems;
  for (const StemGeometry& s : stems_) {
    const Eigen::Vector3d a = s.base_m() + StemGeometry::min_height_m() * s.axis();
    const Eigen::Vector3d b = s.base_m() + s.spec().height_m * s.axis();
    const double near_m = segment_distance(a, b) - s.bounding_radius_m();
    if (near_m <= reach_m) stems.emplace_back(near_m, &s);
  }
  std::stable_sort(
      stems.begin(), stems.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& [near_m, s] : stems) c.stems.push_back(s);
  for (const Stub& s : stubs_)
    if (segment_distance(s.start_m, s.start_m + s.length_m * s.dir) - s.radius_m <= reach_m)
      c.stubs.push_back(&s);
  for (const SphereSpec& s : spheres_)
    if ((s.centre_m - o).norm() - s.radius_m <= reach_m) c.spheres.push_back(&s);
  return c;
}

Hit SceneGeometry::Intersect(const Eigen::Vector3d& o,
                             const Eigen::Vector3d& d,
                             double t_min,
                             double t_max) const {
  return IntersectAmong(All(), o, d, t_min, t_max);
}

Hit SceneGeometry::IntersectAmong(const Candidates& c,
                                  const Eigen::Vector3d& o,
                                  const Eigen::Vector3d& d,
                                  double t_min,
                                  double t_max) const {
  Hit best;
  double t_best = t_max;
  // The ground first: most rays that reach a stem's foot or pass behind it meet the ground
  // sooner, and the stems are then traced only up to it.
  double t_ground;
  if (IntersectGround(o, d, t_min, t_best, &t_ground)) {
    t_best = t_ground;
    best = {t_ground, HitKind::kGround, -1};
  }
  for (const StemGeometry* stem_ptr : c.stems) {
    const StemGeometry& stem = *stem_ptr;
    double t;
    if (IntersectStem(stem, o, d, t_min, t_best, &t)) {
      t_best = t;
      best = {t, HitKind::kStem, stem.spec().tree_id};
    }
  }
  for (const Stub* st_ptr : c.stubs) {
    const Stub& st = *st_ptr;
    const Eigen::Vector3d delta = o - st.start_m;
    const double dw = d.dot(st.dir), ow = delta.dot(st.dir);
    const Eigen::Vector3d dp = d - dw * st.dir, op = delta - ow * st.dir;
    double t;
    auto on_side = [&](double tt) {
      const double s = ow + tt * dw;
      return s >= 0.0 && s <= st.length_m;
    };
    if (QuadraticFirstRoot(dp.squaredNorm(),
                           2.0 * op.dot(dp),
                           op.squaredNorm() - st.radius_m * st.radius_m,
                           t_min,
                           t_best,
                           on_side,
                           &t)) {
      t_best = t;
      best = {t, HitKind::kStub, st.tree_id};
    }
    if (std::abs(dw) > 1e-15) {  // the cut face at the outer end
      const double tc = (st.length_m - ow) / dw;
      if (tc > t_min && tc < t_best && (op + tc * dp).norm() <= st.radius_m) {
        t_best = tc;
        best = {tc, HitKind::kStub, st.tree_id};
      }
    }
  }
  for (const SphereSpec* sp_ptr : c.spheres) {
    const SphereSpec& sp = *sp_ptr;
    const Eigen::Vector3d delta = o - sp.centre_m;
    double t;
    if (QuadraticFirstRoot(
            d.squaredNorm(),
            2.0 * delta.dot(d),
            delta.squaredNorm() - sp.radius_m * sp.radius_m,
            t_min,
            t_best,
            [](double) { return true; },
            &t)) {
      t_best = t;
      best = {t, HitKind::kClutter, -1};
    }
  }
  for (const WallSpec& w : walls_) {
    const Eigen::Vector3d n = w.normal.normalized();
    const double dn = d.dot(n);
    if (std::abs(dn) < 1e-15) continue;
    const double t = (w.point_m - o).dot(n) / dn;
    if (t > t_min && t < t_best) {
      t_best = t;
      best = {t, HitKind::kWall, -1};
    }
  }
  return best;
}

RenderedFrame SceneGeometry::Render(const CameraPose& pose,
                                    const Intrinsics& k,
                                    double max_depth_m) const {
  k.Check();
  RenderedFrame out;
  out.depth = DepthImage(k.width_px, k.height_px);
  const size_t n = static_cast<size_t>(k.width_px) * k.height_px;
  out.kind.assign(n, static_cast<uint8_t>(HitKind::kNone));
  out.tree_id.assign(n, -1);
  // Only the objects a ray can reach before max_depth_m (t is z-depth: a ray goes |ray| t).
  double longest_ray = 1.0;
  for (int v : {0, k.height_px - 1})
    for (int u : {0, k.width_px - 1}) longest_ray = std::max(longest_ray, PixelRay(k, u, v).norm());
  const Candidates near = Within(pose.position_m, max_depth_m * longest_ray);
#pragma omp parallel for schedule(dynamic, 4)
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      const Eigen::Vector3d d = pose.world_from_camera * PixelRay(k, u, v);
      const Hit hit = IntersectAmong(near, pose.position_m, d, 1e-3, max_depth_m);
      if (hit.kind == HitKind::kNone) continue;
      const size_t i = static_cast<size_t>(v) * k.width_px + u;
      out.depth.depth_m[i] = static_cast<float>(hit.t);
      out.kind[i] = static_cast<uint8_t>(hit.kind);
      out.tree_id[i] = hit.tree_id;
    }
  }
  return out;
}

}  // namespace forsense3d::synth
