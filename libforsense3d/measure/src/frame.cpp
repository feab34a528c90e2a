#include "forsense3d/measure/frame.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace forsense3d {

void FrameParams::Check() const {
  densify.Check();
  upsample.Check();
  normals.Check();
  ground.Check();
  segmentation.Check();
  orientation.Check();
  scene_gravity.Check();
  section.Check();
  grabcut_params.Check();
  profile.Check();
  form.Check();
  taper.Check();
  volume.Check();
  for (const double h : protocol_heights_m)
    if (!(h > 0.0 && h <= 30.0))
      throw std::invalid_argument("FrameParams: protocol heights must be in (0, 30] m");
  if (!(min_valid_fraction >= 0.0 && min_valid_fraction < 1.0))
    throw std::invalid_argument("FrameParams: min_valid_fraction must be in [0, 1)");
}

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// Heights of the trunk pixels (NaN elsewhere): along the axis (Eq. 10) when aligned, else
/// above the ground plane (Eq. 7).
std::vector<float> TrunkHeights(const OrganisedCloud& cloud,
                                const PixelMask& trunk,
                                const Plane& ground,
                                const Eigen::Vector3d& axis,
                                bool along_axis) {
  const size_t n = cloud.points_in_camera.size();
  std::vector<float> heights(n, std::numeric_limits<float>::quiet_NaN());
  const uint8_t* const mask = trunk.data.data();
  const uint8_t* const end = mask + n;
  for (const uint8_t* at = FirstSet(mask, end); at < end; at = FirstSet(at + 1, end)) {
    const size_t i = static_cast<size_t>(at - mask);
    if (!(cloud.points_in_camera[i].z() > 0.0f)) continue;
    const Eigen::Vector3d p = cloud.points_in_camera[i].cast<double>();
    heights[i] =
        static_cast<float>(along_axis ? HeightAlongAxis(ground, axis, p) : ground.Height(p));
  }
  return heights;
}

/// LiftFrameFor with the frame copied (a const one) or moved (one the caller gives up) into
/// the lifted frame, only where it is lifted as it is.
template <typename Depth>
LiftedFrame LiftFrameAsFor(Depth&& depth,
                           const Intrinsics& depth_k,
                           const FrameParams& params,
                           const std::optional<Intrinsics>& rgb) {
  const std::optional<Intrinsics> upsample_to = params.upsample_to_rgb && rgb ? rgb : std::nullopt;
  // Scattered samples (projected LiDAR) filled first, on the grid they were recorded on; a
  // dense frame is lifted as it is.
  DensifyResult dense = DensifySparseDepth(depth, params.densify);
  if (!dense.densified)
    return LiftFrame(std::forward<Depth>(depth), depth_k, upsample_to, params.upsample);
  LiftedFrame f = LiftFrame(std::move(dense.depth), depth_k, upsample_to, params.upsample);
  f.densified = dense.densified;
  return f;
}

}  // namespace

LiftedFrame LiftFrameFor(const DepthImage& depth,
                         const Intrinsics& depth_k,
                         const FrameParams& params,
                         const std::optional<Intrinsics>& rgb) {
  return LiftFrameAsFor(depth, depth_k, params, rgb);
}

LiftedFrame LiftFrameFor(DepthImage&& depth,
                         const Intrinsics& depth_k,
                         const FrameParams& params,
                         const std::optional<Intrinsics>& rgb) {
  return LiftFrameAsFor(std::move(depth), depth_k, params, rgb);
}

namespace {

/// MeasureFrame of a depth frame copied or moved into the lifted frame, as LiftFrameFor takes it.
template <typename Depth>
FrameMeasurement MeasureDepthFrame(Depth&& depth,
                                   const Intrinsics& depth_k,
                                   const std::optional<Eigen::Vector3d>& gravity_down,
                                   const FrameParams& params,
                                   const std::optional<Intrinsics>& rgb,
                                   const RgbImage* rgb_image) {
  const auto t0 = Clock::now();
  const LiftedFrame lifted = LiftFrameFor(std::forward<Depth>(depth), depth_k, params, rgb);
  const double lift_ms = Ms(t0, Clock::now());
  FrameMeasurement m = MeasureFrame(lifted, gravity_down, params, rgb, rgb_image);
  m.timings.lift_ms = lift_ms;
  m.timings.total_ms += lift_ms;
  return m;
}

}  // namespace

FrameMeasurement MeasureFrame(const DepthImage& depth,
                              const Intrinsics& depth_k,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params,
                              const std::optional<Intrinsics>& rgb,
                              const RgbImage* rgb_image) {
  return MeasureDepthFrame(depth, depth_k, gravity_down, params, rgb, rgb_image);
}

FrameMeasurement MeasureFrame(DepthImage&& depth,
                              const Intrinsics& depth_k,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params,
                              const std::optional<Intrinsics>& rgb,
                              const RgbImage* rgb_image) {
  return MeasureDepthFrame(std::move(depth), depth_k, gravity_down, params, rgb, rgb_image);
}

namespace {

/// The stages before a trunk: normals, gravity, classes, the ground region and plane.
struct FrameScene {
  NormalImage normals;
  NormalClasses classes;
};

/// Fills `m` up to the ground plane; with no ground in view, m.height_reference is kCamera and
/// m.height_plane a plane below every point (CameraReferencePlane places it once the trunk is
/// known). False when the frame ends there (m.status says why).
bool MeasureScene(const LiftedFrame& frame,
                  const std::optional<Eigen::Vector3d>& gravity_down,
                  const FrameParams& params,
                  FrameMeasurement& m,
                  FrameScene& scene) {
  const auto t1 = Clock::now();
  auto finish = [&](MeasureStatus s, std::string detail) {
    m.status = s;
    m.status_detail = std::move(detail);
    m.timings.total_ms = Ms(t1, Clock::now());
    return false;
  };
  // Section 2.1: the lifted frame (optionally at the rgb resolution).
  const OrganisedCloud& cloud = frame.cloud;
  m.intrinsics = frame.intrinsics;
  const int valid = frame.ValidPixels();
  if (valid < params.min_valid_fraction * static_cast<double>(frame.depth.depth_m.size()))
    return finish(MeasureStatus::kNoData, "the frame has almost no valid depth");

  // Section 2.2: normals (Eqs. 2-3), gravity (the recording's, else the scene's), classes
  // (Eqs. 4-5), ground region.
  scene.normals = ComputeNormals(cloud, frame.depth, params.normals);
  const NormalImage& normals = scene.normals;
  const auto t2 = Clock::now();
  m.timings.normals_ms = Ms(t1, t2);
  if (gravity_down && gravity_down->allFinite() && gravity_down->norm() > 0.0) {
    m.gravity.down_in_camera = gravity_down->normalized();
    m.gravity.origin = GravityOrigin::kGiven;
  } else {
    m.scene_gravity =
        EstimateSceneGravity(cloud, normals, params.segmentation, params.scene_gravity);
    m.gravity = m.scene_gravity.gravity;
  }
  const Eigen::Vector3d& g = m.gravity.down_in_camera;
  m.scan_axis = ChooseScanAxis(g);
  scene.classes = ClassifyNormals(normals, g, params.segmentation);
  const NormalClasses& classes = scene.classes;
  const auto t3 = Clock::now();
  m.timings.gravity_ms = Ms(t2, t3);
  m.ground_region = SegmentGround(cloud, normals, classes, g, params.segmentation);
  m.ground.status = MeasureStatus::kNoGround;
  // The region's points, in pixel order, leave the result: only the plane fit reads them.
  std::vector<Eigen::Vector3f> ground_pts;
  ground_pts.swap(m.ground_region.points_in_camera);
  if (m.ground_region.status == MeasureStatus::kOk)
    m.ground = FitGroundPlane(ground_pts, g, params.ground);  // Eq. (6): the ground plane
  // No ground in view (or no level plane in the ground region): the heights are measured from
  // the section the optical axis meets.
  if (m.ground.status == MeasureStatus::kOk) {
    m.height_reference = HeightReference::kGround;
    m.height_plane = m.ground.plane;
  } else {
    m.height_reference = HeightReference::kCamera;
    m.height_plane = PlaneBelowEverything(cloud, -g);
  }
  const auto t4 = Clock::now();
  m.timings.ground_ms = Ms(t3, t4);
  m.timings.total_ms = Ms(t1, t4);
  return true;
}

/// The trunk's centre point on the scan line nearest the principal point (or the nearest line
/// with a run): where the optical axis meets the stem. False when no run has one.
bool TrunkPointOnOpticalAxis(const OrganisedCloud& cloud,
                             const std::vector<ScanRun>& runs,
                             ScanAxis axis,
                             const Intrinsics& k,
                             Eigen::Vector3d* point) {
  const ScanGrid grid{axis, cloud.width_px, cloud.height_px};
  const double principal_line = axis == ScanAxis::kRows ? k.cy_px : k.cx_px;
  double best = 1e30;
  for (const ScanRun& run : runs) {
    const double d = std::abs(run.line - principal_line);
    if (d >= best) continue;
    for (int off = 0; off <= run.length() / 2; ++off) {
      bool found = false;
      for (int s : {run.centre() - off, run.centre() + off}) {
        if (s < run.first || s > run.last) continue;
        int u = 0, v = 0;
        grid.Pixel(run.line, s, &u, &v);
        if (!cloud.valid(u, v)) continue;
        *point = cloud.at(u, v).cast<double>();
        best = d;
        found = true;
        break;
      }
      if (found) break;
    }
  }
  return best < 1e30;
}

/// What the sections are measured from: the trunk, its heights along the axis `o`, its runs.
SectionInput SectionInputOf(const OrganisedCloud& cloud,
                            const std::vector<float>& heights,
                            const Eigen::Vector3d& o,
                            const FrameMeasurement& m) {
  SectionInput in;
  in.cloud = &cloud;
  in.trunk = &m.trunk.mask;
  in.heights_m = &heights;
  in.runs = &m.trunk_runs;
  in.intrinsics = m.intrinsics;
  in.scan_axis = m.scan_axis;
  in.frame = StemFrame::FromAxis(o);
  in.ground = m.height_plane;
  return in;
}

/// The stem profile and its form (straightness in 3D, the lean of its chord), the taper and
/// the volume.
void MeasureProfileAndForm(const SectionInput& in,
                           const FrameParams& params,
                           const Eigen::Vector3d& g,
                           FrameMeasurement* m) {
  StemProfileParams pp = params.profile;
  pp.arc = params.section.arc;
  pp.lut_cache_dir = params.section.lut_cache_dir;
  m->profile = MeasureStemProfile(in, pp);
  m->form = MeasureStemForm(m->profile, params.form);
  if (m->form.status == MeasureStatus::kOk) {
    const Eigen::Vector3d chord_in_stem =
        m->form.centre_line_in_stem.back() - m->form.centre_line_in_stem.front();
    const Lean lean = LeanFromVertical(in.frame.stem_from_camera.transpose() * chord_in_stem, g);
    m->form.lean_deg = lean.lean_deg;
    m->form.lean_azimuth_deg = lean.azimuth_deg;
  }
  m->taper = BuildStemTaper(m->profile, params.taper);
  m->volume = MeasureStemVolume(
      m->taper, m->form.straightness, params.form.from_m, params.form.to_m, params.volume);
}

/// From the trunk mask in m.trunk on: GrabCut, orientation, the sections, the profile and form.
FrameMeasurement MeasureFromTrunk(const LiftedFrame& frame,
                                  const FrameParams& params,
                                  const std::optional<Intrinsics>& rgb,
                                  const RgbImage* rgb_image,
                                  FrameMeasurement m) {
  const auto t4 = Clock::now();
  const double before_ms = m.timings.total_ms;
  auto finish = [&](MeasureStatus s, std::string detail) {
    m.status = s;
    m.status_detail = std::move(detail);
    m.timings.total_ms = before_ms + Ms(t4, Clock::now());
    return std::move(m);  // each call is the function's last act: no copy of the masks
  };
  const OrganisedCloud& cloud = frame.cloud;
  const Eigen::Vector3d& g = m.gravity.down_in_camera;
  if (params.grabcut && rgb && rgb_image && m.trunk.status == MeasureStatus::kOk) {
    m.grabcut = RefineTrunkWithGrabCut(
        m.trunk.mask, m.scan_axis, m.intrinsics, *rgb_image, *rgb, params.grabcut_params);
    if (m.grabcut.ran) m.trunk.mask = m.grabcut.trunk;
  }
  const auto t5 = Clock::now();
  m.timings.trunk_ms += Ms(t4, t5);  // the GrabCut refinement
  if (m.trunk.status != MeasureStatus::kOk)
    return finish(m.trunk.status,
                  m.trunk.status == MeasureStatus::kTooClose
                      ? "the middle of the view has no depth"
                      : "no trunk grows from the central window");

  // No gravity recorded, and the region grown is not a stem: its normals do not turn about an
  // axis, and no ground it stands on is in view (EstimateSceneGravity).
  if (m.gravity.origin == GravityOrigin::kAssumed)
    return finish(MeasureStatus::kNoTrunk,
                  "no stem in the central window (no gravity recorded; the region there is no "
                  "cylinder)");

  // Section 2.3: orientation (Eqs. 8-12) from the trunk's runs along the scan lines.
  m.trunk_runs = TrunkRuns(cloud, m.trunk.mask.data, m.scan_axis);
  const double breast_height_m = params.section_heights_m[kBreastHeightSection];
  if (m.height_reference == HeightReference::kCamera) {
    // No ground: the section on the optical axis is at breast height, first with the trunk
    // taken as upright, then (below) along the axis found.
    Eigen::Vector3d on_axis;
    if (!TrunkPointOnOpticalAxis(cloud, m.trunk_runs, m.scan_axis, m.intrinsics, &on_axis))
      return finish(MeasureStatus::kNoTrunk, "no trunk run with depth");
    m.height_plane = CameraReferencePlane(on_axis, -g, -g, breast_height_m);
  }
  m.orientation = EstimateTrunkOrientation(
      cloud, m.trunk_runs, m.height_plane, g, m.scan_axis, params.orientation);
  const auto t6 = Clock::now();
  m.timings.orientation_ms = Ms(t5, t6);
  if (m.orientation.status == MeasureStatus::kStemCutByEdge)
    return finish(MeasureStatus::kStemCutByEdge, "the stem runs out of the image at the sides");
  if (m.orientation.status != MeasureStatus::kOk)
    return finish(MeasureStatus::kNoOrientation,
                  "too few trunk centre points along the visible stem for its axis");
  const Eigen::Vector3d& o = m.orientation.axis_in_camera;
  if (m.height_reference == HeightReference::kCamera)
    m.height_plane = CameraReferencePlane(
        OpticalAxisMeetsLine(m.orientation.c0_in_camera, o), o, -g, breast_height_m);
  if (m.gravity.origin == GravityOrigin::kStemAxis) {
    m.lean_deg = std::numeric_limits<double>::quiet_NaN();  // the axis is the vertical
  } else {
    m.lean_deg = m.orientation.lean_deg;
    m.lean_azimuth_deg = LeanFromVertical(o, g).azimuth_deg;
  }

  // Section 2.4: heights along the axis (Eq. 10), rotation, and the three sections.
  const std::vector<float> heights =
      TrunkHeights(cloud, m.trunk.mask, m.height_plane, o, params.section.arc.align_to_trunk);
  SectionInput in = SectionInputOf(cloud, heights, o, m);
  const RunHeights run_heights = RunHeightsOf(in);  // shared by all the sections below
  in.run_heights = &run_heights;
  for (size_t k = 0; k < params.section_heights_m.size(); ++k)
    m.sections[k] = MeasureSection(in, params.section_heights_m[k], params.section);
  for (const double h : params.protocol_heights_m)
    m.protocol_sections.push_back(MeasureSection(in, h, params.section));
  const auto t7 = Clock::now();
  m.timings.sections_ms = Ms(t6, t7);
  if (params.stem_profile) {
    MeasureProfileAndForm(in, params, g, &m);
    m.timings.profile_ms = Ms(t7, Clock::now());
  }
  const SectionResult& dbh = m.breast_height();
  m.distance_m = dbh.centre_distance_m();
  return finish(dbh.status, dbh.ok() ? "" : std::string("breast height: ") + ToString(dbh.status));
}

}  // namespace

FrameMeasurement MeasureFrame(const LiftedFrame& frame,
                              const std::optional<Eigen::Vector3d>& gravity_down,
                              const FrameParams& params,
                              const std::optional<Intrinsics>& rgb,
                              const RgbImage* rgb_image) {
  params.Check();
  FrameMeasurement m;
  FrameScene scene;
  if (!MeasureScene(frame, gravity_down, params, m, scene)) return m;
  const auto t = Clock::now();
  m.trunk = SegmentTrunk(frame.cloud,
                         scene.normals,
                         scene.classes,
                         m.gravity.down_in_camera,
                         m.height_plane,
                         params.segmentation);
  m.timings.trunk_ms = Ms(t, Clock::now());
  m.timings.total_ms += m.timings.trunk_ms;
  return MeasureFromTrunk(frame, params, rgb, rgb_image, std::move(m));
}

std::vector<FrameMeasurement> MeasureFrameTrees(const LiftedFrame& frame,
                                                const std::optional<Eigen::Vector3d>& gravity_down,
                                                const FrameParams& params,
                                                int max_trees,
                                                const std::optional<Intrinsics>& rgb,
                                                const RgbImage* rgb_image) {
  params.Check();
  FrameMeasurement m;
  FrameScene scene;
  if (!MeasureScene(frame, gravity_down, params, m, scene)) return {m};
  const auto t = Clock::now();
  std::vector<TrunkSegmentation> trunks = SegmentAllTrunks(frame.cloud,
                                                           scene.normals,
                                                           scene.classes,
                                                           m.gravity.down_in_camera,
                                                           m.height_plane,
                                                           params.segmentation,
                                                           max_trees);
  const double trunk_ms = Ms(t, Clock::now());
  if (trunks.empty()) {
    m.status = MeasureStatus::kNoTrunk;
    m.status_detail = "no stem in view";
    return {m};
  }
  std::vector<FrameMeasurement> out;
  for (TrunkSegmentation& trunk : trunks) {
    FrameMeasurement one = m;
    one.trunk = std::move(trunk);
    one.timings.trunk_ms = trunk_ms / static_cast<double>(trunks.size());
    one.timings.total_ms += one.timings.trunk_ms;
    out.push_back(MeasureFromTrunk(frame, params, rgb, rgb_image, std::move(one)));
  }
  return out;
}

}  // namespace forsense3d
