#include "forsense3d/measure/orientation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace forsense3d {

void OrientationParams::Check() const {
  if (!(stripe_height_m > 0.0)) throw std::invalid_argument("OrientationParams: stripe_height_m");
  if (num_stripes < 1) throw std::invalid_argument("OrientationParams: num_stripes must be >= 1");
  if (min_points_per_stripe < 2)
    throw std::invalid_argument("OrientationParams: min_points_per_stripe must be >= 2");
  if (!(min_visible_span_m > 0.0))
    throw std::invalid_argument("OrientationParams: min_visible_span_m must be > 0");
}

namespace {

// Least-squares 3D line (Eq. 8): centroid and principal direction.
bool FitLineOnce(const std::vector<Eigen::Vector3d>& pts,
                 Eigen::Vector3d* point,
                 Eigen::Vector3d* dir,
                 double* rms) {
  if (pts.size() < 2) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov / static_cast<double>(pts.size()));
  *point = c;
  *dir = es.eigenvectors().col(2);
  *rms = std::sqrt(std::max(0.0, es.eigenvalues()(0) + es.eigenvalues()(1)));
  return es.eigenvalues()(2) > 0.0;
}

// The least-squares line, refitted without the points more than 2.5 RMS from it (centre
// pixels of runs that a twig, a hole or a mixed edge pixel moved).
bool FitLine(const std::vector<Eigen::Vector3d>& pts,
             Eigen::Vector3d* point,
             Eigen::Vector3d* dir,
             double* rms) {
  if (!FitLineOnce(pts, point, dir, rms)) return false;
  for (int iter = 0; iter < 2; ++iter) {
    std::vector<Eigen::Vector3d> kept;
    for (const auto& p : pts) {
      const Eigen::Vector3d d = p - *point;
      if ((d - d.dot(*dir) * *dir).norm() <= 2.5 * *rms + 1e-4) kept.push_back(p);
    }
    if (kept.size() < 2 || kept.size() == pts.size()) break;
    if (!FitLineOnce(kept, point, dir, rms)) return false;
  }
  return true;
}

// When the stripes disagree (noisy centre points far away), one line through all the centre
// points of h_1..h_5 is four times longer and so far steadier; it is used when its direction is
// known to better than max_stripe_disagreement_deg / 3, and otherwise there is no orientation.
bool WholeSpanLine(const std::vector<std::vector<Eigen::Vector3d>>& stripe_pts,
                   const OrientationParams& params,
                   const Eigen::Vector3d& up,
                   Eigen::Vector3d* dir) {
  std::vector<Eigen::Vector3d> all;
  for (const auto& s : stripe_pts) all.insert(all.end(), s.begin(), s.end());
  Eigen::Vector3d point;
  double rms = 0.0;
  if (all.size() < 2 * static_cast<size_t>(params.min_points_per_stripe) ||
      !FitLine(all, &point, dir, &rms))
    return false;
  if (dir->dot(up) < 0.0) *dir = -*dir;
  const double span = params.stripe_height_m * params.num_stripes;
  const double sigma = rms * std::sqrt(12.0 / static_cast<double>(all.size())) / span;
  return sigma < params.max_stripe_disagreement_deg / 3.0 * M_PI / 180.0;
}

/// The trunk's centre points (one per scan line, Eq. 8) sorted into the stripes by their height
/// above the ground (Eq. 7).
struct StripeCentres {
  std::vector<std::vector<Eigen::Vector3d>> per_stripe;
  std::vector<Eigen::Vector2i> pixels;
  std::vector<Eigen::Vector3d> points;
  std::vector<double> all_heights_m;  ///< of every centre point, in a stripe or not
  int border_runs = 0;                ///< runs left out because they touch the image border
};

StripeCentres GatherStripeCentres(const OrganisedCloud& cloud,
                                  const std::vector<ScanRun>& runs,
                                  const Plane& ground,
                                  ScanAxis axis,
                                  const OrientationParams& params) {
  const ScanGrid grid{axis, cloud.width_px, cloud.height_px};
  StripeCentres c;
  c.per_stripe.resize(static_cast<size_t>(params.num_stripes));
  for (const ScanRun& run : runs) {
    // A run cut by the image border has its centre off the stem's centre line.
    if (run.first == 0 || run.last == grid.line_length() - 1) {
      ++c.border_runs;
      continue;
    }
    // The centre pixel of the run, or the valid pixel nearest to it.
    int u = -1, v = -1;
    for (int off = 0; off <= run.length() / 2 && u < 0; ++off)
      for (int s : {run.centre() - off, run.centre() + off}) {
        if (s < run.first || s > run.last) continue;
        int uu, vv;
        grid.Pixel(run.line, s, &uu, &vv);
        if (cloud.valid(uu, vv)) {
          u = uu;
          v = vv;
          break;
        }
      }
    if (u < 0) continue;
    const Eigen::Vector3d p = cloud.at(u, v).cast<double>();
    const double hh = ground.Height(p);  // Eq. (7)
    c.all_heights_m.push_back(hh);
    const int k =
        static_cast<int>(std::ceil((hh - params.stripes_bottom_m) / params.stripe_height_m)) - 1;
    if (k < 0 || k >= params.num_stripes) continue;
    c.per_stripe[static_cast<size_t>(k)].push_back(p);
    c.pixels.emplace_back(u, v);
    c.points.push_back(p);
  }
  return c;
}

/// Eq. (9)'s stripes: with three or more, only the largest group that agrees within
/// max_stripe_disagreement_deg stays used (a stripe half hidden by a branch, a bush or the
/// frame edge points elsewhere). Returns true when no group agrees (two stripes that
/// disagree, or no two of three or more), so that the whole span's line is needed.
bool KeepAgreeingStripes(const OrientationParams& params,
                         std::vector<StripeLine>* stripes,
                         int* used) {
  const double cos_max = std::cos(params.max_stripe_disagreement_deg * M_PI / 180.0);
  bool whole_span = false;
  if (*used == 2) {
    // Two stripes that disagree: no way to tell which is right.
    const StripeLine* pair[2] = {nullptr, nullptr};
    for (const StripeLine& s : *stripes)
      if (s.used) pair[pair[0] ? 1 : 0] = &s;
    if (pair[0]->direction_in_camera.dot(pair[1]->direction_in_camera) < cos_max) whole_span = true;
  }
  if (*used >= 3) {
    std::vector<StripeLine>& st = *stripes;
    std::vector<int> agree(st.size(), 0);
    int best = 0;
    for (size_t i = 0; i < st.size(); ++i) {
      if (!st[i].used) continue;
      for (const StripeLine& o : st)
        agree[i] += o.used && st[i].direction_in_camera.dot(o.direction_in_camera) >= cos_max;
      best = std::max(best, agree[i]);
    }
    if (best < 2) whole_span = true;  // no two stripes agree
    // On a tie (two pairs), the group of the straightest stripe (smallest RMS about its line)
    // wins.
    int anchor = -1;
    for (size_t i = 0; i < st.size(); ++i)
      if (st[i].used && agree[i] == best &&
          (anchor < 0 || st[i].rms_m < st[static_cast<size_t>(anchor)].rms_m))
        anchor = static_cast<int>(i);
    const Eigen::Vector3d ref = st[static_cast<size_t>(anchor)].direction_in_camera;
    for (size_t i = 0; i < st.size(); ++i)
      if (st[i].used && (agree[i] < best || st[i].direction_in_camera.dot(ref) < cos_max)) {
        st[i].used = false;
        --*used;
      }
  }
  return whole_span;
}

/// Eqs. (8)-(12) over the stripes of `params`, from the centre points `c` gathered for them.
OrientationResult FitStripes(const StripeCentres& c,
                             const Plane& ground,
                             const Eigen::Vector3d& up,
                             const OrientationParams& params) {
  OrientationResult out;
  out.status = MeasureStatus::kNoOrientation;
  int used = 0;
  for (int k = 0; k < params.num_stripes; ++k) {
    const std::vector<Eigen::Vector3d>& pts = c.per_stripe[static_cast<size_t>(k)];
    StripeLine s;
    s.bottom_m = params.stripes_bottom_m + k * params.stripe_height_m;
    s.num_points = static_cast<int>(pts.size());
    if (s.num_points >= params.min_points_per_stripe &&
        FitLine(pts, &s.point_in_camera, &s.direction_in_camera, &s.rms_m)) {
      if (s.direction_in_camera.dot(up) < 0.0) s.direction_in_camera = -s.direction_in_camera;
      s.used = true;
      ++used;
    }
    out.stripes.push_back(s);
  }
  // Eq. (9): the mean direction of the stripes that agree.
  const bool whole_span = KeepAgreeingStripes(params, &out.stripes, &used);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const StripeLine& s : out.stripes)
    if (s.used) sum += s.direction_in_camera;
  out.centre_points_in_camera = c.points;
  out.centre_pixels = c.pixels;
  out.num_border_runs = c.border_runs;
  if (used == 0 || !(sum.norm() > 0.0)) {
    // Every scan line across the stem reached the image border: it is cut by the frame.
    if (c.border_runs > 0 && c.points.size() < static_cast<size_t>(params.min_points_per_stripe))
      out.status = MeasureStatus::kStemCutByEdge;
    return out;
  }
  out.axis_in_camera = sum.normalized();
  if (whole_span) {
    out.used_whole_span = true;
    for (StripeLine& s : out.stripes) s.used = false;
    if (!WholeSpanLine(c.per_stripe, params, up, &out.axis_in_camera)) return out;
  }
  out.lean_deg = std::acos(std::clamp(out.axis_in_camera.dot(up), -1.0, 1.0)) * 180.0 / M_PI;
  if (out.lean_deg > params.max_lean_deg) return out;
  // Eqs. (10)-(12): the centre point whose height along o is closest to breast height.
  double best = 1e30;
  for (size_t i = 0; i < c.points.size(); ++i) {
    const double dh =
        std::abs(HeightAlongAxis(ground, out.axis_in_camera, c.points[i]) - params.breast_height_m);
    if (dh < best) {
      best = dh;
      out.c0_in_camera = c.points[i];
      out.c0_px = c.pixels[i];
    }
  }
  out.status = MeasureStatus::kOk;
  return out;
}

}  // namespace

OrientationResult EstimateTrunkOrientation(const OrganisedCloud& cloud,
                                           const std::vector<ScanRun>& runs,
                                           const Plane& ground,
                                           const Eigen::Vector3d& gravity_down,
                                           ScanAxis axis,
                                           const OrientationParams& params) {
  params.Check();
  const Eigen::Vector3d up = -gravity_down.normalized();
  // Eq. (8): the centre points, and a line through each stripe's.
  const StripeCentres c = GatherStripeCentres(cloud, runs, ground, axis, params);
  OrientationResult out = FitStripes(c, ground, up, params);
  int with_points = 0;
  for (const StripeLine& s : out.stripes)
    with_points += s.num_points >= params.min_points_per_stripe;
  if (out.status == MeasureStatus::kOk || with_points >= 2 || c.all_heights_m.size() < 2)
    return out;
  // The stem is not seen at h_1..h_5 (a close-up of its foot, a span above 2 m): the stripes
  // laid over the span it is seen over (its centre points' 2nd to 98th percentile heights).
  std::vector<double> h = c.all_heights_m;
  std::sort(h.begin(), h.end());
  const double lo = h[h.size() / 50], hi = h[h.size() - 1 - h.size() / 50];
  if (hi - lo < params.min_visible_span_m) return out;
  OrientationParams visible = params;
  visible.stripes_bottom_m = lo;
  visible.stripe_height_m = (hi - lo) / params.num_stripes;
  const StripeCentres cv = GatherStripeCentres(cloud, runs, ground, axis, visible);
  OrientationResult over_span = FitStripes(cv, ground, up, visible);
  over_span.stripes_over_visible_span = true;
  if (over_span.status == MeasureStatus::kOk) return over_span;
  return out;
}

}  // namespace forsense3d
