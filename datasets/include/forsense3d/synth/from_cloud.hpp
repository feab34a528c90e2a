// Virtual depth captures of real tree scans (`forsense3d synth --from-cloud`): the cloud is
// splatted (synth/splat.hpp) into a D455 or iPhone at a given distance, height, azimuth and
// tilt, a ground plane is added where the scan has none, and the sensor's noise is applied.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "forsense3d/synth/scene.hpp"
#include "forsense3d/synth/splat.hpp"

namespace forsense3d::synth {

/// Stem diameters of a quantitative structure model (QSM) at heights above the stem base.
struct StemReference {
  double d030_cm = 0.0, d130_cm = 0.0, d270_cm = 0.0;  ///< NaN where no stem cylinder is
  std::string source;                                  ///< "TreeQSM" or "rTwig QSM"
};

/// Reads a QSM cylinder file: TreeQSM's tab-separated text (radius length start axis ...
/// branch ...; the stem is branch 1) or rTwig's CSV with a header (startX..endZ, radius,
/// branchOrder; the stem is branch order 0). Diameters are those of the stem cylinder that
/// spans base_z_m + h. Throws CaptureError (io/capture.hpp) naming the file when it is neither.
StemReference ReadQsmReference(const std::string& path, double base_z_m);

struct CloudCaptureSpec {
  std::string cloud_path;
  Eigen::Vector3d stem_base_m = Eigen::Vector3d::Zero();  ///< where the stem meets the ground
  bool stem_base_estimated = false;     ///< by EstimateStemBase (recorded in from_cloud.json)
  std::string sensor = "d455-848x480";  ///< synth/sensors.hpp
  bool portrait = true;
  double distance_m = 2.0;  ///< camera to the stem base's vertical, horizontally
  double height_m = 1.4;    ///< camera above the stem base
  std::vector<double> azimuths_deg = {
      0.0};  ///< one frame per azimuth (from the stem to the camera)
  double pitch_deg = 0.0, roll_deg = 0.0;
  uint64_t seed = 1;
  NoiseSpec noise;  ///< kSensorDefault: the sensor's model
  SplatParams splat;
  bool add_ground = true;      ///< a plane at the stem base's height
  std::string reference_path;  ///< QSM file for truth.json; empty for none
  void Check() const;
};

/// One frame of a cloud capture: the noisy depth, the exact render and the camera's gravity.
struct CloudFrame {
  DepthImage depth;
  RenderedFrame exact;
  Eigen::Vector3d gravity_in_camera = Eigen::Vector3d::UnitY();
  CameraPose pose;
};
/// Renders `splats` as spec describes, from `azimuth_deg`, with the noise stream `index`.
CloudFrame RenderCloudFrame(const SplatCloud& splats,
                            const CloudCaptureSpec& spec,
                            double azimuth_deg,
                            int index);

/// Where a stem meets the ground when the source does not say: x, y of the stem 1.0-1.6 m
/// above the cloud's lowest points (the median of that slice, refined by medians of the
/// points within 0.5, 0.3 and 0.2 m of it, then the centre of a trimmed circle fit), at the height
/// of the lowest point within 1.2 m of it that has 10 others within 5 cm (not a stray). Assumes one
/// dominant stem; say so when it is used.
Eigen::Vector3d EstimateStemBase(const std::vector<Eigen::Vector3d>& points_m);

/// The scan's own cross-section `height_m` above the base (a 10 cm slice): a circle fitted
/// (Kasa) to the slice's points near the base's vertical, trimmed three times to those within
/// max(3 MAD, 2 cm) of it, the convex hull's perimeter / pi (a girth tape's diameter) and
/// the points' extents across directions (a caliper's).
/// Diameters NaN where no circle fits. What the cloud says, not a reference.
struct StemSlice {
  Eigen::Vector2d centre_m = Eigen::Vector2d::Zero();  ///< circle centre, cloud x, y
  double circle_diameter_cm = std::numeric_limits<double>::quiet_NaN();  ///< trimmed fit
  double girth_diameter_cm = std::numeric_limits<double>::quiet_NaN();   ///< hull perimeter / pi
  double caliper_min_cm = std::numeric_limits<double>::quiet_NaN();      ///< narrowest and widest
  double caliper_max_cm = std::numeric_limits<double>::quiet_NaN();      ///< extent, 5-degree steps
  std::vector<Eigen::Vector2d> ring_m;  ///< the points kept by the fit, cloud x, y
};
StemSlice SliceStem(const std::vector<Eigen::Vector3d>& points_m,
                    const Eigen::Vector3d& base_m,
                    double height_m);

/// How much of the stem's side facing a camera at `azimuth_deg` (from the stem to the
/// camera) the scan covers in `slice`: the fraction of 10-degree sectors within +/-70 degrees
/// of the camera's direction holding a point (NaN where no circle fits). A low value means
/// the scan has a gap there: the rendered frame shows what is behind the gap, not bark.
double VisibleScanCoverage(const StemSlice& slice, double azimuth_deg);

/// Renders every azimuth as one frame and writes the capture (truth.json with the reference
/// diameters at 0.3, 1.3 and 2.7 m when there is one, and frame truth: stem pixels, distance,
/// camera height) atomically to `dir`. `progress(done, total)` after each frame.
void WriteCloudCapture(const CloudCaptureSpec& spec,
                       const std::string& dir,
                       bool overwrite,
                       const std::function<void(int, int)>& progress = {});

}  // namespace forsense3d::synth
