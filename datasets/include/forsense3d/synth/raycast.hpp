// Exact ray casting of a synthetic scene: each pixel's depth is the z of its ray's first hit on
// the analytic surfaces (stems as implicit surfaces, root-found to 1e-10 m; ground height field;
// spheres, planes and branch-stub cylinders in closed form).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/synth/scene.hpp"
#include "forsense3d/synth/stem.hpp"

namespace forsense3d::synth {

/// A camera placed in the scene frame.
struct CameraPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d world_from_camera = Eigen::Matrix3d::Identity();  ///< columns: x, y, z axes

  /// Heading yaw (azimuth of the optical axis), pitch (up positive), roll about the optical
  /// axis (positive turns the image x axis towards the world down direction), all in degrees.
  static CameraPose FromAngles(const Eigen::Vector3d& position_m,
                               double yaw_deg,
                               double pitch_deg,
                               double roll_deg);
  /// Unit vector pointing down (scene -z) in the camera frame.
  Eigen::Vector3d GravityInCamera() const;
};

enum class HitKind : uint8_t {
  kNone = 0,
  kGround = 1,
  kStem = 2,
  kStub = 3,
  kClutter = 4,
  kWall = 5
};

struct Hit {
  double t = 0.0;  ///< ray parameter (z-depth for rays from PixelRay)
  HitKind kind = HitKind::kNone;
  int tree_id = -1;  ///< for kStem and kStub
};

/// A rendered frame before any sensor noise.
struct RenderedFrame {
  DepthImage depth;              ///< exact z-depth (m); 0 where the ray hits nothing
  std::vector<uint8_t> kind;     ///< HitKind per pixel
  std::vector<int32_t> tree_id;  ///< tree of kStem / kStub pixels, else -1
};

/// The scene's surfaces, ready for ray casting.
class SceneGeometry {
 public:
  explicit SceneGeometry(const Scene& scene);

  const std::vector<StemGeometry>& stems() const { return stems_; }
  const StemGeometry* FindStem(int tree_id) const;
  /// Spheres: the scene's own plus generated undergrowth.
  const std::vector<SphereSpec>& spheres() const { return spheres_; }
  double GroundPlaneHeight(double x_m, double y_m) const;  ///< without roughness
  double GroundHeight(double x_m, double y_m) const;       ///< with roughness

  /// First hit of origin + t dir for t in (t_min, t_max).
  Hit Intersect(const Eigen::Vector3d& origin,
                const Eigen::Vector3d& dir,
                double t_min,
                double t_max) const;
  /// Ray casts every pixel (rays from PixelRay, so t is z-depth), up to `max_depth_m`.
  RenderedFrame Render(const CameraPose& pose,
                       const Intrinsics& intrinsics,
                       double max_depth_m = 30.0) const;

 private:
  struct Stub {
    Eigen::Vector3d start_m, dir;
    double length_m, radius_m;
    int tree_id;
  };
  /// The objects a ray may hit (all, or those within reach of one frame's camera).
  struct Candidates {
    std::vector<const StemGeometry*> stems;
    std::vector<const Stub*> stubs;
    std::vector<const SphereSpec*> spheres;
  };
  Candidates All() const;
  /// Those whose nearest point lies within `reach_m` of `origin` (the others cannot be hit
  /// before the ray has gone that far).
  Candidates Within(const Eigen::Vector3d& origin, double reach_m) const;
  Hit IntersectAmong(const Candidates& c,
                     const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d,
                     double t_min,
                     double t_max) const;
  bool IntersectStem(const StemGeometry& stem,
                     const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d,
                     double t_min,
                     double t_max,
                     double* t_hit) const;
  bool IntersectGround(const Eigen::Vector3d& o,
                       const Eigen::Vector3d& d,
                       double t_min,
                       double t_max,
                       double* t_hit) const;
  double Roughness(double x_m, double y_m) const;

  GroundSpec ground_;
  std::vector<StemGeometry> stems_;
  std::vector<SphereSpec> spheres_;
  std::vector<WallSpec> walls_;
  std::vector<Stub> stubs_;
  struct Wave {
    double kx, ky, phase, weight;
  };
  std::vector<Wave> waves_;
  double ground_max_slope_ = 0.0;  ///< bound on |grad ground height|
};

}  // namespace forsense3d::synth
