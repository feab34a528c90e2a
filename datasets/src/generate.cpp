#include "forsense3d/synth/generate.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "forsense3d/core/azimuth.hpp"
#include "forsense3d/core/random.hpp"
#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/synth/noise.hpp"

namespace forsense3d::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string FrameName(int i) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", i);
  return buf;
}

}  // namespace

CaptureSynthesizer::CaptureSynthesizer(Scene scene)
    : scene_((scene.Check(), std::move(scene))),
      sensor_(&SensorByName(scene_.camera.sensor)),
      noise_(ResolveNoise(scene_.noise, *sensor_)),
      geometry_(scene_) {
  // Slow hand wobble: an AR(1) process per angle with a 0.5 s correlation time.
  const int n = scene_.walk.num_frames;
  jitter_deg_.assign(n, Eigen::Vector3d::Zero());
  bob_m_.assign(n, 0.0);
  if (scene_.walk.jitter_deg > 0.0 || scene_.walk.bob_m > 0.0) {
    Random rng = Random::Derived(scene_.seed, 0x717u);
    const double rho = std::exp(-1.0 / (0.5 * scene_.walk.fps));
    const double innov = std::sqrt(1.0 - rho * rho);
    Eigen::Vector4d state(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal());
    for (int i = 0; i < n; ++i) {
      if (i > 0)
        for (int c = 0; c < 4; ++c) state[c] = rho * state[c] + innov * rng.Normal();
      jitter_deg_[i] = scene_.walk.jitter_deg * state.head<3>();
      bob_m_[i] = scene_.walk.bob_m * state[3];
    }
  }
}

CameraPose CaptureSynthesizer::Pose(int index) const {
  const CameraSpec& c = scene_.camera;
  Eigen::Vector3d position;
  double yaw = c.yaw_deg;
  if (c.position_m) {
    position = *c.position_m;
  } else {
    const StemGeometry* target =
        c.target_tree_id < 0 ? &geometry_.stems().front() : geometry_.FindStem(c.target_tree_id);
    if (!target) throw std::invalid_argument("camera.target_tree_id names no stem");
    const Eigen::Vector3d centre = target->Centre(c.height_m);
    const double az = c.azimuth_deg * kDeg;
    const double x = centre.x() + c.distance_m * std::cos(az);
    const double y = centre.y() + c.distance_m * std::sin(az);
    position = Eigen::Vector3d(x, y, geometry_.GroundPlaneHeight(x, y) + c.height_m);
    yaw = c.azimuth_deg + 180.0;
  }
  const WalkSpec& w = scene_.walk;
  const double t = index / w.fps;
  const double dir = w.direction_deg * kDeg;
  position += w.speed_m_s * t * Eigen::Vector3d(std::cos(dir), std::sin(dir), 0.0);
  position.z() += bob_m_[index];
  const Eigen::Vector3d& j = jitter_deg_[index];
  return CameraPose::FromAngles(
      position, yaw + j[2], c.pitch_deg + j[0], c.roll_deg + (c.portrait ? 90.0 : 0.0) + j[1]);
}

SyntheticFrame CaptureSynthesizer::RenderFrame(int index) const {
  if (index < 0 || index >= num_frames()) throw std::out_of_range("RenderFrame: bad index");
  SyntheticFrame f;
  f.name = FrameName(index);
  f.timestamp_s = index / scene_.walk.fps;
  f.pose = Pose(index);
  f.gravity_in_camera = f.pose.GravityInCamera();
  const double max_depth = noise_.max_range_m > 0.0 ? noise_.max_range_m * 1.2 + 1.0 : 30.0;
  f.exact = geometry_.Render(f.pose, intrinsics(), max_depth);
  Random rng = Random::Derived(scene_.seed, 0x1000u + static_cast<uint64_t>(index));
  f.depth = ApplySensorNoise(f.exact.depth, intrinsics(), noise_, rng);
  f.truth.frame = f.name;
  std::map<int, int> counts;
  std::map<int, std::pair<double, double>> spans;  // lowest and highest stem pixel, along the axis
  const Intrinsics k = intrinsics();
  for (size_t i = 0; i < f.exact.kind.size(); ++i)
    if (f.exact.kind[i] == static_cast<uint8_t>(HitKind::kStem) && f.depth.depth_m[i] > 0.0f) {
      const int id = f.exact.tree_id[i];
      ++counts[id];
      const StemGeometry* stem = geometry_.FindStem(id);
      if (!stem) continue;
      const double z = f.exact.depth.depth_m[i];
      const double u = static_cast<double>(i % static_cast<size_t>(k.width_px));
      const double v = static_cast<double>(i / static_cast<size_t>(k.width_px));
      const Eigen::Vector3d p_in_camera(
          (u - k.cx_px) / k.fx_px * z, (v - k.cy_px) / k.fy_px * z, z);
      const Eigen::Vector3d p = f.pose.position_m + f.pose.world_from_camera * p_in_camera;
      double h = 0.0, phi = 0.0;
      stem->StemCoordinates(p, &h, &phi);
      auto [it, fresh] = spans.try_emplace(id, h, h);
      it->second.first = std::min(it->second.first, h);
      it->second.second = std::max(it->second.second, h);
    }
  const Eigen::Vector3d& c = f.pose.position_m;
  for (const auto& [id, n] : counts) {
    f.truth.tree_ids.push_back(std::to_string(id));
    f.truth.stem_pixels.push_back(n);
    const StemGeometry* stem = geometry_.FindStem(id);
    const Eigen::Vector3d axis = stem ? stem->Centre(1.4) : Eigen::Vector3d(NAN, NAN, NAN);
    f.truth.distances_m.push_back(std::hypot(axis.x() - c.x(), axis.y() - c.y()));
    const auto span = spans.find(id);
    f.truth.stem_span_m.push_back(
        span == spans.end() ? std::array<double, 2>{NAN, NAN}
                            : std::array<double, 2>{span->second.first, span->second.second});
    // Seen from this camera: world vectors into its frame, against its gravity.
    const Eigen::Matrix3d camera_from_world = f.pose.world_from_camera.transpose();
    const StemGeometry::Deviation md = stem ? stem->MaxDeviation() : StemGeometry::Deviation{};
    f.truth.sweep_azimuth_deg.push_back(
        md.md_m > 1e-4 ? AzimuthSeenFromCamera(camera_from_world * md.offset_m, f.gravity_in_camera)
                       : NAN);
    f.truth.lean_azimuth_deg.push_back(
        stem && stem->LeanDeg() > 0.01
            ? AzimuthSeenFromCamera(camera_from_world * stem->axis(), f.gravity_in_camera)
            : NAN);
  }
  f.truth.camera_height_m = c.z() - geometry_.GroundPlaneHeight(c.x(), c.y());
  return f;
}

RgbImage CaptureSynthesizer::RenderRgb(int index) const {
  if (!sensor_->rgb) throw std::invalid_argument("RenderRgb: the sensor has no rgb stream");
  const Intrinsics& k = *sensor_->rgb;
  const CameraPose pose = Pose(index);
  const RenderedFrame f = geometry_.Render(pose, k, 40.0);
  RgbImage img(k.width_px, k.height_px);
  Random rng = Random::Derived(scene_.seed, 0x5000u + static_cast<uint64_t>(index));
  const Eigen::Vector3d light = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();  // world
  auto point = [&](int u, int v) -> Eigen::Vector3d {  // not auto: no dangling expression
    return pose.position_m + f.depth.at(u, v) * (pose.world_from_camera * PixelRay(k, u, v));
  };
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * k.width_px + u;
      const HitKind kind = static_cast<HitKind>(f.kind[i]);
      Eigen::Vector3d albedo(0.70, 0.80, 0.95);  // sky
      double shade = 1.0;
      if (kind != HitKind::kNone) {
        const Eigen::Vector3d p = point(u, v);
        switch (kind) {
          case HitKind::kStem:
          case HitKind::kStub: {
            albedo = Eigen::Vector3d(0.36, 0.26, 0.18);
            const StemGeometry* s = geometry_.FindStem(f.tree_id[i]);
            if (s && kind == HitKind::kStem && s->spec().bark.amplitude_m > 0.0) {
              double h, phi;
              s->StemCoordinates(p, &h, &phi);
              albedo *= 0.8 + 0.2 * s->BarkRelief(h, phi) / s->spec().bark.amplitude_m;
            }
            break;
          }
          case HitKind::kGround:
            albedo = Eigen::Vector3d(0.33, 0.34, 0.20);
            break;
          case HitKind::kClutter:
            albedo = Eigen::Vector3d(0.20, 0.45, 0.14);
            break;
          case HitKind::kWall:
            albedo = Eigen::Vector3d(0.60, 0.60, 0.60);
            break;
          case HitKind::kNone:
            break;
        }
        // Lambert shading from the rendered surface's normal (central differences).
        if (u > 0 && v > 0 && u + 1 < k.width_px && v + 1 < k.height_px &&
            f.depth.at(u - 1, v) > 0 && f.depth.at(u + 1, v) > 0 && f.depth.at(u, v - 1) > 0 &&
            f.depth.at(u, v + 1) > 0) {
          Eigen::Vector3d n =
              (point(u + 1, v) - point(u - 1, v)).cross(point(u, v + 1) - point(u, v - 1));
          if (n.norm() > 0) {
            n.normalize();
            if (n.dot(p - pose.position_m) > 0) n = -n;
            shade = 0.35 + 0.65 * std::max(0.0, n.dot(light));
          }
        }
      }
      uint8_t* o = img.at(u, v);
      for (int c = 0; c < 3; ++c)
        o[c] = static_cast<uint8_t>(
            std::clamp(255.0 * albedo[c] * shade + rng.Normal(0.0, 3.0), 0.0, 255.0));
    }
  }
  return img;
}

CaptureInfo CaptureSynthesizer::Info() const {
  CaptureInfo info;
  info.sensor = sensor_->description;
  info.depth = sensor_->depth;
  info.depth_scale_m = scene_.depth_scale_m;
  info.rgb = sensor_->rgb;
  // A static camera has one gravity for the capture; a moving one gets per-frame values.
  const bool moving = scene_.walk.jitter_deg > 0.0;
  if (!moving && scene_.record_gravity) {
    Eigen::Vector3d g = Pose(0).GravityInCamera();
    for (int i = 0; i < 3; ++i)
      if (std::abs(g[i]) < 1e-12) g[i] = 0.0;  // cos(90 deg) round-off
    info.gravity_in_camera = g;
  }
  return info;
}

std::vector<TreeTruth> CaptureSynthesizer::TreeTruths() const {
  std::vector<TreeTruth> out;
  for (const StemGeometry& s : geometry_.stems()) {
    TreeTruth t;
    t.tree_id = std::to_string(s.spec().tree_id);
    t.d030_cm = 100.0 * s.CaliperDiameter(0.3);
    t.dbh_cm = 100.0 * s.CaliperDiameter(1.4);
    t.d270_cm = 100.0 * s.CaliperDiameter(2.7);
    t.tape_cm = {
        100.0 * s.TapeDiameter(0.3), 100.0 * s.TapeDiameter(1.4), 100.0 * s.TapeDiameter(2.7)};
    t.straightness_3d = s.Straightness3d();
    t.lean_deg = s.LeanDeg();
    t.max_sagitta_cm = 100.0 * s.MaxDeviation().md_m;
    t.base_x_m = s.base_m().x();
    t.base_y_m = s.base_m().y();
    t.base_z_m = s.base_m().z();
    const Eigen::Vector3d c = s.Centre(1.4);
    t.dbh_centre_m = {c.x(), c.y(), c.z()};
    t.row = s.spec().row;
    if (s.spec().fork_group > 0) {
      t.fork_group = s.spec().fork_group;
      t.fork_height_m = s.spec().fork_height_m;
    }
    out.push_back(t);
  }
  return out;
}

void WriteSyntheticCapture(const Scene& scene,
                           const std::string& scene_json_text,
                           const std::string& dir,
                           bool overwrite,
                           const std::function<void(int, int)>& progress) {
  const CaptureSynthesizer synth(scene);
  const CaptureInfo info = synth.Info();
  CaptureWriter writer(dir, info, overwrite);
  CaptureTruth truth;
  truth.generator =
      "forsense3d synth, scene \"" + scene.name + "\", seed " + std::to_string(scene.seed);
  truth.trees = synth.TreeTruths();
  for (const GapSpec& g : scene.gaps)
    truth.gaps.push_back(GapTruth{g.row, g.position_m.x(), g.position_m.y()});
  const bool per_frame_gravity = !info.gravity_in_camera.has_value() && scene.record_gravity;
  for (int i = 0; i < synth.num_frames(); ++i) {
    const SyntheticFrame f = synth.RenderFrame(i);
    FrameToWrite w;
    w.name = f.name;
    w.depth = &f.depth;
    w.timestamp_s = f.timestamp_s;
    if (per_frame_gravity) w.gravity_in_camera = f.gravity_in_camera;
    CameraPoseInWorld pose{f.pose.world_from_camera, f.pose.position_m};
    for (int k = 0; k < 3; ++k)
      if (std::abs(pose.position_m[k]) < 1e-12) pose.position_m[k] = 0.0;  // cos(90 deg) round-off
    w.world_from_camera = pose;
    writer.AddFrame(w);
    if (scene.render_rgb) writer.AddRgbFrame(f.name, synth.RenderRgb(i));
    truth.frames.push_back(f.truth);
    if (progress) progress(i + 1, synth.num_frames());
  }
  writer.AddTextFile("truth.json", TruthToJson(truth));
  if (!scene_json_text.empty()) writer.AddTextFile("scene.json", scene_json_text);
  writer.Commit();
}

}  // namespace forsense3d::synth
