// Synthetic scene descriptions: stems, ground, clutter, camera and sensor noise.
//
// Scene frame ("world"): metres, z up, ground near z = 0. Angles in degrees. Azimuths are
// measured in the horizontal plane from +x towards +y. A scene is plain data; see
// docs/synthetic-scenes.md for its JSON form (ParseSceneJson) and synth/presets.hpp for examples.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace forsense3d::synth {

/// Bark ridges: an additive, zero-mean radial relief of the cross-section.
struct BarkSpec {
  double amplitude_m = 0.0;             ///< peak radial relief (mm scale: 0.001-0.005)
  int ridges = 24;                      ///< ridges around the circumference
  double vertical_wavelength_m = 0.35;  ///< how fast the ridges wander with height
};

/// Root flare: the radius grows towards the ground, with lobes (buttress roots).
struct FlareSpec {
  double amplitude = 0.0;         ///< extra radius at h = 0, as a fraction of the radius
  double decay_height_m = 0.25;   ///< e-folding height of the flare
  int lobes = 5;                  ///< number of root lobes around the stem
  double lobe_amplitude = 0.4;    ///< lobe depth as a fraction of the flare
  double lobe_azimuth_deg = 0.0;  ///< direction of the first lobe (stem frame)
};

/// A displacement of the centre line perpendicular to the stem axis (sweep, crook).
struct SweepSpec {
  enum class Shape {
    kBow,    ///< A sin(pi (h - h0) / (h1 - h0)) on [h0, h1], zero elsewhere
    kCurve,  ///< A ((h - h0) / (h1 - h0))^2 above h0, zero below
  };
  Shape shape = Shape::kBow;
  double amplitude_m = 0.0;
  double azimuth_deg = 0.0;     ///< direction of the displacement (stem frame, ~world azimuth)
  double start_height_m = 0.3;  ///< h0
  double end_height_m = 2.7;    ///< h1
};

/// A cut-off branch: a cylinder from the stem axis outwards.
struct BranchStubSpec {
  double height_m = 2.0;        ///< along the stem axis
  double azimuth_deg = 0.0;     ///< stem frame
  double elevation_deg = 20.0;  ///< upward angle from the cross-section plane
  double length_m = 0.08;       ///< protrusion beyond the stem surface
  double diameter_m = 0.03;
};

/// One stem. Heights h are along the stem axis from where it meets the ground plane.
/// Cross-section radius (stem frame angle phi from e1, the world +x projected onto the section):
///   r0(h) = dbh/2 - taper/2 (h - 1.4)                              linear taper
///   r_ell = a b / sqrt((b cos psi)^2 + (a sin psi)^2),  a,b = r0 (1 +/- e)   ellipse
///   r = r_ell (1 + F exp(-h/h_f) (1 + L cos(n (phi - phi_l)))) + bark(phi, h)
struct StemSpec {
  int tree_id = 1;
  int row = 0;  ///< the planted row it stands in (0: none; truth only)
  /// Stems of one forked tree share a fork group (0: not forked; truth only): they grow from
  /// one base and part at fork_height_m, where their mean sections touch.
  int fork_group = 0;
  double fork_height_m = 0.0;
  Eigen::Vector2d position_m{0.0, 0.0};  ///< where the axis meets the ground (x, y)
  double dbh_m = 0.30;                   ///< mean diameter of the smooth section at 1.4 m
  double taper_cm_per_m = 1.0;           ///< diameter loss per metre of height
  double height_m = 8.0;                 ///< stem length along the axis
  double lean_deg = 0.0;                 ///< axis angle from the vertical
  double lean_azimuth_deg = 0.0;         ///< direction the stem leans towards
  double ellipticity = 0.0;              ///< (a - b) / (a + b) of the section
  double ellipse_azimuth_deg = 0.0;      ///< major axis direction (stem frame)
  BarkSpec bark;
  FlareSpec flare;
  std::vector<SweepSpec> sweeps;
  std::vector<BranchStubSpec> stubs;
};

/// Ground: a plane with slope plus a zero-mean smooth roughness of bounded amplitude.
struct GroundSpec {
  bool enabled = true;
  double height_at_origin_m = 0.0;
  double slope_deg = 0.0;
  double slope_azimuth_deg = 0.0;  ///< uphill direction
  double roughness_m = 0.0;        ///< peak height of the roughness
  double roughness_wavelength_m = 0.6;
};

struct SphereSpec {
  Eigen::Vector3d centre_m{0.0, 0.0, 0.0};
  double radius_m = 0.1;
};

/// An infinite plane (a wall or a test target).
struct WallSpec {
  Eigen::Vector3d point_m{0.0, 3.0, 0.0};
  Eigen::Vector3d normal{0.0, -1.0, 0.0};
};

/// Random undergrowth blobs around each stem that has clutter enabled.
struct ClutterSpec {
  int undergrowth_blobs = 0;           ///< blobs per stem
  double undergrowth_radius_m = 0.15;  ///< blob radius (each drawn in [0.5, 1] of it)
  double undergrowth_spread_m = 0.7;   ///< horizontal distance from the stem axis
  double undergrowth_max_height_m = 0.5;
};

/// A planting position of a row where no tree stands (written to truth.json as a gap).
struct GapSpec {
  int row = 1;
  Eigen::Vector2d position_m{0.0, 0.0};
};

/// Where the camera is for the first (or only) frame.
struct CameraSpec {
  std::string sensor = "d455-848x480";  ///< a name from synth/sensors.hpp
  bool portrait = false;                ///< held rotated 90 degrees about the optical axis
  /// Aim mode (default): the camera stands `distance_m` horizontally from the target stem's
  /// axis in direction `azimuth_deg` (from the tree), `height_m` above the ground, and looks
  /// at the stem.
  int target_tree_id = -1;  ///< -1 = the first stem
  double distance_m = 2.5;
  double height_m = 1.4;
  double azimuth_deg = -90.0;
  /// Explicit mode: set `position_m` to place the camera directly; yaw is the heading of the
  /// optical axis (azimuth), pitch is positive looking up, roll about the optical axis.
  std::optional<Eigen::Vector3d> position_m;
  double yaw_deg = 90.0;  ///< explicit mode only
  double pitch_deg = 0.0;
  double roll_deg = 0.0;
};

/// A walk-by sequence: the camera moves in a straight line at constant speed.
struct WalkSpec {
  int num_frames = 1;
  double fps = 30.0;
  double speed_m_s = 0.0;
  double direction_deg = 0.0;  ///< walking direction (azimuth)
  double jitter_deg = 0.0;     ///< std of the slow hand wobble of pitch, roll and yaw
  double bob_m = 0.0;          ///< std of the vertical bobbing of the camera
};

/// Sensor noise. kSensorDefault takes the model the sensor preset names.
struct NoiseSpec {
  enum class Model { kSensorDefault, kNone, kStereo, kTimeOfFlight };
  Model model = Model::kSensorDefault;
  // Stereo (D455-like): disparity noise -> sigma_z = z^2 sigma_d / (f B).
  double subpixel_px = 0.08;       ///< sigma_d, stereo matching error in pixels
  double baseline_m = 0.095;       ///< B
  double flying_pixel_prob = 0.3;  ///< chance an edge pixel mixes fore- and background
  bool stereo_shadow = true;       ///< invalid band left of foreground edges
  double hole_fraction = 0.002;    ///< fraction of pixels in random dropout holes
  // Time of flight (iPhone-like): smoothed Gaussian noise of about 1 cm.
  double tof_sigma_m = 0.01;
  double tof_sigma_per_m = 0.0;     ///< extra sigma per metre of depth
  double tof_smooth_px = 1.0;       ///< Gaussian smoothing of the noise field (pixels)
  double tof_edge_blur_prob = 0.7;  ///< chance an edge pixel takes a blended depth
  // Range limits (0 = the sensor preset's).
  double min_range_m = 0.0;
  double max_range_m = 0.0;
  /// The share of pixels that keep their depth, drawn at random: below 1, scattered samples
  /// like LiDAR depth projected into a colour view (15-25% of its pixels).
  double sample_fraction = 1.0;
};

struct Scene {
  std::string name = "custom";
  uint64_t seed = 1;
  double depth_scale_m = 0.001;  ///< written into capture.json
  bool render_rgb = false;       ///< also render colour images (the sensor's rgb stream)
  bool record_gravity = true;    ///< false: the capture carries no gravity (no IMU recorded)
  std::vector<StemSpec> stems;
  GroundSpec ground;
  ClutterSpec clutter;
  std::vector<SphereSpec> blobs;  ///< extra spheres placed by hand
  std::vector<WallSpec> walls;
  std::vector<GapSpec> gaps;  ///< informative: planted rows' empty positions
  CameraSpec camera;
  WalkSpec walk;
  NoiseSpec noise;

  /// Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

/// Parses a scene from JSON text (docs/synthetic-scenes.md). Unknown keys are errors, so that
/// typos do not silently fall back to defaults. Throws std::invalid_argument with the key path.
Scene ParseSceneJson(const std::string& json_text);

/// The scene as JSON text (every field written) that ParseSceneJson reads back to the same
/// scene.
std::string SceneToJson(const Scene& scene);

}  // namespace forsense3d::synth
