#include "forsense3d/measure/scene_gravity.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace forsense3d {

void SceneGravityParams::Check() const {
  if (max_planes < 0) throw std::invalid_argument("SceneGravityParams: max_planes must be >= 0");
  if (!(min_plane_fraction > 0.0 && min_plane_fraction < 1.0))
    throw std::invalid_argument("SceneGravityParams: min_plane_fraction must be in (0, 1)");
  if (!(max_stem_tilt_deg > 0.0 && max_stem_tilt_deg < 90.0))
    throw std::invalid_argument("SceneGravityParams: max_stem_tilt_deg must be in (0, 90)");
  if (!(min_camera_height_m >= 0.0 && max_camera_height_m > min_camera_height_m))
    throw std::invalid_argument("SceneGravityParams: need 0 <= min_ < max_camera_height_m");
  if (!(max_below_ground_m >= 0.0))
    throw std::invalid_argument("SceneGravityParams: max_below_ground_m must be >= 0");
  if (!(max_axis_eigen_ratio > 0.0 && max_axis_eigen_ratio <= 1.0) ||
      !(min_arc_eigen_share >= 0.0 && min_arc_eigen_share < 0.5))
    throw std::invalid_argument(
        "SceneGravityParams: eigenvalue ratio in (0, 1], share in [0, 0.5)");
  if (iterations < 0) throw std::invalid_argument("SceneGravityParams: iterations must be >= 0");
  if (!(min_radius_m > 0.0 && max_radius_m > min_radius_m && max_circle_rms_fraction > 0.0))
    throw std::invalid_argument(
        "SceneGravityParams: need 0 < min_radius_m < max_radius_m and "
        "max_circle_rms_fraction > 0");
  plane.Check();
}

namespace {

/// The circle a cylinder of axis `axis` makes of its points and normals: each point lies r
/// along its normal from the axis, p = c + t axis + r n, so in the plane across the axis
/// P p - r P n = c. Least squares over (r, c); the residual RMS left.
struct NormalCircle {
  double radius_m = 0.0;
  double rms_m = 0.0;
};
NormalCircle FitNormalCircle(const OrganisedCloud& cloud,
                             const NormalImage& normals,
                             const PixelMask& region,
                             const Eigen::Vector3d& axis) {
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  // Unknowns x = (r, cx, cy); each point gives two rows: [-Pn_k, -1 or 0, 0 or -1] x = -Pp_k.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector4d> rows;  // (pn1, pn2, pp1, pp2)
  for (size_t i = 0; i < region.data.size(); ++i) {
    if (!region.data[i]) continue;
    const Eigen::Vector3f& n = normals.at(i);
    const Eigen::Vector3f& p = cloud.points_in_camera[i];
    if (!(n.x() == n.x()) || !(p.z() == p.z())) continue;
    const Eigen::Vector3d nd = n.cast<double>(), pd = p.cast<double>();
    rows.emplace_back(nd.dot(e1), nd.dot(e2), pd.dot(e1), pd.dot(e2));
  }
  for (const Eigen::Vector4d& r : rows) {
    const Eigen::Vector3d a1(r(0), 1.0, 0.0), a2(r(1), 0.0, 1.0);
    ata += a1 * a1.transpose() + a2 * a2.transpose();
    atb += a1 * r(2) + a2 * r(3);
  }
  NormalCircle out;
  if (rows.size() < 10) return out;
  // p = c + r n: P p = c + r P n.
  const Eigen::Vector3d x = ata.ldlt().solve(atb);
  out.radius_m = x(0);
  double ss = 0.0;
  for (const Eigen::Vector4d& r : rows) {
    const double d1 = r(2) - x(1) - x(0) * r(0), d2 = r(3) - x(2) - x(0) * r(1);
    ss += d1 * d1 + d2 * d2;
  }
  out.rms_m = std::sqrt(ss / static_cast<double>(rows.size()));
  return out;
}

}  // namespace

NormalAxis AxisFromNormals(const OrganisedCloud& cloud,
                           const NormalImage& normals,
                           const PixelMask& region,
                           const SceneGravityParams& params) {
  NormalAxis out;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < region.data.size(); ++i) {
    if (!region.data[i]) continue;
    const Eigen::Vector3f& n = normals.at(i);
    if (!(n.x() == n.x())) continue;
    const Eigen::Vector3d nd = n.cast<double>();
    scatter += nd * nd.transpose();
    ++out.num_normals;
  }
  if (out.num_normals < 10) return out;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  const double trace = ev.sum();
  if (!(trace > 0.0) || !(ev(1) > 0.0)) return out;
  out.axis_in_camera = es.eigenvectors().col(0).normalized();
  out.eigen_ratio = ev(0) / ev(1);
  out.arc_share = ev(1) / trace;
  if (out.eigen_ratio > params.max_axis_eigen_ratio || out.arc_share < params.min_arc_eigen_share)
    return out;
  // A cylinder seen from outside, not two planes meeting (a wall and the ground): its points
  // lie one radius behind their normals from one line.
  const NormalCircle circle = FitNormalCircle(cloud, normals, region, out.axis_in_camera);
  out.radius_m = circle.radius_m;
  out.circle_rms_m = circle.rms_m;
  out.found = circle.radius_m >= params.min_radius_m && circle.radius_m <= params.max_radius_m &&
              circle.rms_m <= params.max_circle_rms_fraction * circle.radius_m;
  return out;
}

Plane PlaneBelowEverything(const OrganisedCloud& cloud, const Eigen::Vector3d& up) {
  Plane p;
  p.normal_up = up.normalized();
  double lowest = 0.0;  // the camera itself is never below the plane
  for (const Eigen::Vector3f& q : cloud.points_in_camera)
    if (q.z() == q.z()) lowest = std::min(lowest, p.normal_up.dot(q.cast<double>()));
  p.offset_m = 1.0 - lowest;
  return p;
}

namespace {

/// The image axis nearest `axis`, as "down": +y when the axis runs more along the rows' normal
/// (the image's v), else +x. The weak prior of a camera held upright in either orientation.
Eigen::Vector3d ImageDownNear(const Eigen::Vector3d& axis) {
  return std::abs(axis.y()) >= std::abs(axis.x()) ? Eigen::Vector3d::UnitY()
                                                  : Eigen::Vector3d::UnitX();
}

/// The trunk of the central window grown with `up` taken as up over a plane below every point,
/// and its axis from its normals; re-grown with that axis as up. The first growth takes only
/// normals within 45 degrees of `up` as ground (the camera may be pitched that much), later
/// ones the segmentation's own ground condition.
struct StemGuess {
  TrunkSegmentation trunk;
  NormalAxis axis;
};
StemGuess GuessStem(const OrganisedCloud& cloud,
                    const NormalImage& normals,
                    Eigen::Vector3d up,
                    const SegmentationParams& segmentation,
                    const SceneGravityParams& params) {
  StemGuess g;
  for (int iter = 0; iter <= params.iterations; ++iter) {
    SegmentationParams seg = segmentation;
    if (iter == 0) seg.eps_ground = seg.ground_grow_eps = std::max(seg.ground_grow_eps, 0.3);
    const Eigen::Vector3d down = -up;
    const NormalClasses classes = ClassifyNormals(normals, down, seg);
    TrunkSegmentation trunk =
        SegmentTrunk(cloud, normals, classes, down, PlaneBelowEverything(cloud, up), seg);
    if (trunk.status != MeasureStatus::kOk) break;
    NormalAxis axis = AxisFromNormals(cloud, normals, trunk.mask, params);
    if (!axis.found) break;
    if (axis.axis_in_camera.dot(up) < 0.0) axis.axis_in_camera = -axis.axis_in_camera;
    g.trunk = std::move(trunk);
    g.axis = axis;
    up = axis.axis_in_camera;
  }
  return g;
}

/// The stem's lowest points above `plane` (the 2nd percentile of its pixels' heights).
double LowestAbove(const OrganisedCloud& cloud, const PixelMask& stem, const Plane& plane) {
  std::vector<double> h;
  for (size_t i = 0; i < stem.data.size(); ++i)
    if (stem.data[i] && cloud.points_in_camera[i].z() == cloud.points_in_camera[i].z())
      h.push_back(plane.Height(cloud.points_in_camera[i].cast<double>()));
  if (h.empty()) return 0.0;
  const size_t k = h.size() / 50;
  std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(k), h.end());
  return h[k];
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

SceneGravityResult EstimateSceneGravity(const OrganisedCloud& cloud,
                                        const NormalImage& normals,
                                        const SegmentationParams& segmentation,
                                        const SceneGravityParams& params) {
  params.Check();
  SceneGravityResult r;
  // Ground candidates: the trunk grown over each, its axis along the plane's normal and its
  // lowest points above the plane when it is the ground the stem stands on.
  for (const ScenePlane& sp : FitScenePlanes(
           cloud.points_in_camera, params.max_planes, params.min_plane_fraction, params.plane)) {
    GroundCandidate c;
    c.plane = sp.plane;
    c.num_inliers = sp.num_inliers;
    c.camera_height_m = sp.plane.offset_m;
    r.candidates.push_back(c);
  }
  for (size_t k = 0; k < r.candidates.size() && r.chosen_candidate < 0; ++k) {
    GroundCandidate& c = r.candidates[k];
    if (c.camera_height_m < params.min_camera_height_m ||
        c.camera_height_m > params.max_camera_height_m)
      continue;
    const Eigen::Vector3d down = -c.plane.normal_up;
    const NormalClasses classes = ClassifyNormals(normals, down, segmentation);
    const TrunkSegmentation trunk =
        SegmentTrunk(cloud, normals, classes, down, c.plane, segmentation);
    if (trunk.status != MeasureStatus::kOk) continue;
    const NormalAxis axis = AxisFromNormals(cloud, normals, trunk.mask, params);
    if (!axis.found) continue;
    c.stem_tilt_deg = std::min(AngleDeg(axis.axis_in_camera, c.plane.normal_up),
                               AngleDeg(-axis.axis_in_camera, c.plane.normal_up));
    c.stem_lowest_m = LowestAbove(cloud, trunk.mask, c.plane);
    c.consistent = c.stem_tilt_deg <= params.max_stem_tilt_deg &&
                   c.stem_lowest_m >= -params.max_below_ground_m;
    if (!c.consistent) continue;
    r.chosen_candidate = static_cast<int>(k);
    r.found_stem = true;
    r.stem = axis;
  }
  if (r.chosen_candidate >= 0) {
    const GroundCandidate& c = r.candidates[static_cast<size_t>(r.chosen_candidate)];
    r.gravity.down_in_camera = -c.plane.normal_up;
    r.gravity.origin = GravityOrigin::kGround;
    r.detail = "the ground plane the stem stands on";
  } else {
    // No ground the stem stands on: the stem's own axis, grown with either image axis as up.
    StemGuess stem;
    for (const Eigen::Vector3d& up :
         {Eigen::Vector3d(-Eigen::Vector3d::UnitY()), Eigen::Vector3d(-Eigen::Vector3d::UnitX())}) {
      StemGuess g = GuessStem(cloud, normals, up, segmentation, params);
      if (g.axis.found && (!stem.axis.found || g.axis.circle_rms_m / g.axis.radius_m <
                                                   stem.axis.circle_rms_m / stem.axis.radius_m))
        stem = std::move(g);
    }
    r.found_stem = stem.axis.found;
    r.stem = stem.axis;
    if (r.found_stem) {
      Eigen::Vector3d up = stem.axis.axis_in_camera;
      if (up.dot(ImageDownNear(up)) > 0.0) up = -up;
      r.gravity.down_in_camera = -up;
      r.gravity.origin = GravityOrigin::kStemAxis;
      r.detail = "the stem's axis (no ground it stands on in view)";
    } else {
      // Without a stem: the largest level-looking plane, else the image's y axis (a frame to
      // be found without a trunk anyway).
      for (size_t k = 0; k < r.candidates.size() && r.chosen_candidate < 0; ++k) {
        const GroundCandidate& c = r.candidates[k];
        if (c.camera_height_m >= params.min_camera_height_m &&
            c.camera_height_m <= params.max_camera_height_m &&
            AngleDeg(c.plane.normal_up, -Eigen::Vector3d::UnitY()) <= 45.0)
          r.chosen_candidate = static_cast<int>(k);
      }
      if (r.chosen_candidate >= 0) {
        r.gravity.down_in_camera =
            -r.candidates[static_cast<size_t>(r.chosen_candidate)].plane.normal_up;
        r.gravity.origin = GravityOrigin::kGround;
        r.detail = "the largest level plane (no stem to check it against)";
      } else {
        r.gravity.down_in_camera = Eigen::Vector3d::UnitY();
        r.gravity.origin = GravityOrigin::kAssumed;
        r.detail = "the image's y axis (neither a stem nor a level ground in view)";
      }
    }
  }
  if (r.found_stem) {
    r.stem_axis_in_camera = r.stem.axis_in_camera;
    if (r.stem_axis_in_camera.dot(r.gravity.down_in_camera) > 0.0)
      r.stem_axis_in_camera = -r.stem_axis_in_camera;
  }
  return r;
}

}  // namespace forsense3d
