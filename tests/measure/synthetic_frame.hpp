// Test helper: one noise-free synthetic frame lifted to a cloud with its normals and classes.
#pragma once

#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/normals.hpp"
#include "forsense3d/measure/segmentation.hpp"
#include "forsense3d/synth/generate.hpp"

namespace forsense3d::testing {

struct LiftedFrame {
  synth::SyntheticFrame frame;
  Intrinsics intrinsics;
  OrganisedCloud cloud;
  NormalImage normals;
  NormalClasses classes;
  Eigen::Vector3d gravity;
};

inline LiftedFrame Lift(const synth::Scene& scene, bool noisy = false) {
  const synth::CaptureSynthesizer synth(scene);
  LiftedFrame f;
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

inline Segmented Segment(const LiftedFrame& f) {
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

}  // namespace forsense3d::testing
