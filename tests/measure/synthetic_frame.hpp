// Test helper: one noise-free synthetic frame lifted to a cloud with its normals and classes.
#pragma once

#include <limits>
#include <memory>

#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/normals.hpp"
#include "forsense3d/measure/orientation.hpp"
#include "forsense3d/measure/section.hpp"
#include "forsense3d/measure/segmentation.hpp"
#include "forsense3d/synth/generate.hpp"

namespace forsense3d::testing {

struct SyntheticLift {
  synth::SyntheticFrame frame;
  Intrinsics intrinsics;
  OrganisedCloud cloud;
  NormalImage normals;
  NormalClasses classes;
  Eigen::Vector3d gravity;
};

inline SyntheticLift Lift(const synth::Scene& scene, bool noisy = false) {
  const synth::CaptureSynthesizer synth(scene);
  SyntheticLift f;
  f.frame = synth.RenderFrame(0);
  f.intrinsics = synth.intrinsics();
  f.cloud = LiftToCloud(noisy ? f.frame.depth : f.frame.exact.depth, f.intrinsics);
  f.normals = ComputeNormals(f.cloud);
  f.gravity = f.frame.gravity_in_camera;
  f.classes = ClassifyNormals(f.normals, f.gravity);
  return f;
}

/// Ground region, plane and trunk region of a lifted frame, as MeasureFrame chains them.
struct Segmented {
  GroundSegmentation ground;
  GroundPlaneResult plane;
  TrunkSegmentation trunk;
};

inline Segmented Segment(const SyntheticLift& f) {
  Segmented s;
  s.ground = SegmentGround(f.cloud, f.normals, f.classes, f.gravity);
  std::vector<Eigen::Vector3f> pts;
  for (size_t i = 0; i < s.ground.mask.data.size(); ++i)
    if (s.ground.mask.data[i]) pts.push_back(f.cloud.points_in_camera[i]);
  s.plane = FitGroundPlane(pts, f.gravity);
  s.trunk = SegmentTrunk(f.cloud, f.normals, f.classes, f.gravity, s.plane.plane);
  return s;
}

inline synth::Scene UprightStem(double d_m, double axis_distance_m, bool portrait) {
  synth::Scene s;
  synth::StemSpec st;
  st.dbh_m = d_m;
  st.taper_cm_per_m = 0.0;
  s.stems.push_back(st);
  s.camera.portrait = portrait;
  s.camera.distance_m = axis_distance_m;
  s.noise.model = synth::NoiseSpec::Model::kNone;
  return s;
}

// Section input for a stem (noise-free unless `noisy`), with its true axis and the level ground.
struct PreparedSection {
  SyntheticLift f;
  PixelMask trunk;
  std::vector<float> heights;
  std::vector<ScanRun> runs;
  SectionInput in;
};

inline std::unique_ptr<PreparedSection> PrepareSection(const synth::Scene& s, bool noisy = false) {
  auto p = std::make_unique<PreparedSection>();
  p->f = Lift(s, noisy);
  const Eigen::Matrix3d camera_from_world = p->f.frame.pose.world_from_camera.transpose();
  const Eigen::Vector3d axis =
      camera_from_world * synth::CaptureSynthesizer(s).geometry().stems()[0].axis();
  Plane ground;  // level, at z = 0
  ground.normal_up = camera_from_world * Eigen::Vector3d::UnitZ();
  ground.offset_m = p->f.frame.pose.position_m.z();
  p->trunk = PixelMask(p->f.cloud.width_px, p->f.cloud.height_px);
  p->heights.assign(p->trunk.data.size(), std::numeric_limits<float>::quiet_NaN());
  for (size_t i = 0; i < p->trunk.data.size(); ++i)
    if (p->f.frame.exact.kind[i] == static_cast<uint8_t>(synth::HitKind::kStem)) {
      p->trunk.data[i] = 1;
      p->heights[i] = static_cast<float>(
          HeightAlongAxis(ground, axis, p->f.cloud.points_in_camera[i].cast<double>()));
    }
  p->in.cloud = &p->f.cloud;
  p->in.trunk = &p->trunk;
  p->in.heights_m = &p->heights;
  p->in.intrinsics = p->f.intrinsics;
  p->in.scan_axis = ChooseScanAxis(p->f.gravity);
  p->in.frame = StemFrame::FromAxis(axis);
  p->in.ground = ground;
  p->in.runs = &p->runs;
  p->runs = TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis);
  return p;
}

// The section at `height_m`, with the trunk runs made again from the (possibly edited) mask
// and cloud, as MeasureFrame makes them once per frame.
inline SectionResult Section(PreparedSection* p,
                             double height_m,
                             const SectionParams& params = {}) {
  p->runs = TrunkRuns(p->f.cloud, p->trunk.data, p->in.scan_axis);
  return MeasureSection(p->in, height_m, params);
}

}  // namespace forsense3d::testing
