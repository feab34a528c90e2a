// Synthetic captures: camera trajectory, rendering, noise, ground truth, and writing to disk.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/synth/raycast.hpp"
#include "forsense3d/synth/scene.hpp"
#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {

struct SyntheticFrame {
  std::string name;  ///< "000000", "000001", ...
  double timestamp_s = 0.0;
  CameraPose pose;
  Eigen::Vector3d gravity_in_camera = Eigen::Vector3d::UnitY();
  RenderedFrame exact;  ///< noise-free depth and per-pixel labels
  DepthImage depth;     ///< with sensor noise (equal to exact.depth for "none")
  FrameTruth truth;     ///< trees in view
};

/// Renders the frames of one scene. Frame i depends only on the scene and its seed.
class CaptureSynthesizer {
 public:
  /// Throws std::invalid_argument when the scene is invalid.
  explicit CaptureSynthesizer(Scene scene);

  const Scene& scene() const { return scene_; }
  const SensorPreset& sensor() const { return *sensor_; }
  const SceneGeometry& geometry() const { return geometry_; }
  const Intrinsics& intrinsics() const { return sensor_->depth; }
  const NoiseSpec& noise() const { return noise_; }
  int num_frames() const { return scene_.walk.num_frames; }

  CameraPose Pose(int index) const;
  SyntheticFrame RenderFrame(int index) const;
  /// The colour image of frame `index` at the sensor's rgb intrinsics, from the same viewpoint:
  /// bark brown with darker furrows, ground, green undergrowth, grey walls, pale sky, Lambert
  /// shading from the normals of the rendered surface, and a little pixel noise.
  RgbImage RenderRgb(int index) const;
  CaptureInfo Info() const;
  std::vector<TreeTruth> TreeTruths() const;

 private:
  Scene scene_;
  const SensorPreset* sensor_ = nullptr;
  NoiseSpec noise_;
  SceneGeometry geometry_;
  std::vector<Eigen::Vector3d> jitter_deg_;  ///< per frame (pitch, roll, yaw) wobble
  std::vector<double> bob_m_;
};

/// Renders every frame and writes the capture (with truth.json and the scene as scene.json)
/// atomically to `dir`. `progress(done, total)` is called after each frame.
void WriteSyntheticCapture(const Scene& scene,
                           const std::string& scene_json_text,
                           const std::string& dir,
                           bool overwrite,
                           const std::function<void(int, int)>& progress = {});

}  // namespace forsense3d::synth
