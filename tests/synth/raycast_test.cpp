#include "forsense3d/synth/raycast.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "forsense3d/synth/sensors.hpp"

namespace forsense3d::synth {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Closed-form first hit of origin + t dir on the vertical cylinder x^2 + y^2 = r^2, written
// independently of the renderer.
double AnalyticCylinderHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r) {
  const double a = d.x() * d.x() + d.y() * d.y();
  const double b = 2.0 * (o.x() * d.x() + o.y() * d.y());
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - 4.0 * a * c;
  if (a == 0.0 || disc < 0.0) return -1.0;
  return (-b - std::sqrt(disc)) / (2.0 * a);
}

Scene UprightCylinderScene(double diameter_m) {
  Scene s;
  StemSpec stem;
  stem.dbh_m = diameter_m;
  stem.taper_cm_per_m = 0.0;
  s.stems.push_back(stem);
  s.noise.model = NoiseSpec::Model::kNone;
  return s;
}

TEST(CameraPose, LevelCameraLooksAlongItsHeading) {
  const CameraPose p = CameraPose::FromAngles({0, 0, 1.4}, 90.0, 0.0, 0.0);
  EXPECT_TRUE(p.world_from_camera.col(2).isApprox(Eigen::Vector3d(0, 1, 0)));   // forward
  EXPECT_TRUE(p.world_from_camera.col(0).isApprox(Eigen::Vector3d(1, 0, 0)));   // right
  EXPECT_TRUE(p.world_from_camera.col(1).isApprox(Eigen::Vector3d(0, 0, -1)));  // down
  EXPECT_TRUE(p.GravityInCamera().isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_NEAR(p.world_from_camera.determinant(), 1.0, 1e-12);
}

TEST(CameraPose, PortraitRollPutsGravityAlongImageX) {
  const CameraPose p = CameraPose::FromAngles({0, 0, 1.4}, 90.0, 0.0, 90.0);
  EXPECT_TRUE(p.GravityInCamera().isApprox(Eigen::Vector3d(1, 0, 0), 1e-12));
}

TEST(CameraPose, PitchUpTiltsGravityTowardsTheImageBottomAndBack) {
  const CameraPose p = CameraPose::FromAngles({0, 0, 1.4}, 90.0, 20.0, 0.0);
  const Eigen::Vector3d g = p.GravityInCamera();
  EXPECT_NEAR(g.y(), std::cos(20.0 * kDeg), 1e-12);
  EXPECT_NEAR(g.z(), -std::sin(20.0 * kDeg), 1e-12);
}

TEST(Render, UprightCylinderMatchesTheAnalyticIntersectionEverywhere) {
  // Diameter 0.30 m at 2 m, noise off: every stem pixel's depth equals the closed form.
  const Scene scene = UprightCylinderScene(0.30);
  const SceneGeometry geometry(scene);
  for (const char* sensor : {"d455-848x480", "iphone-lidar"}) {
    SCOPED_TRACE(sensor);
    const Intrinsics k = SensorByName(sensor).depth;
    for (double pitch : {0.0, 15.0}) {
      const CameraPose pose = CameraPose::FromAngles({0.0, -2.0, 1.4}, 90.0, pitch, 7.0);
      const RenderedFrame f = geometry.Render(pose, k);
      int stem_pixels = 0, checked = 0;
      for (int v = 0; v < k.height_px; ++v) {
        for (int u = 0; u < k.width_px; ++u) {
          const Eigen::Vector3d d = pose.world_from_camera * PixelRay(k, u, v);
          const double t = AnalyticCylinderHit(pose.position_m, d, 0.15);
          const double z_hit = pose.position_m.z() + t * d.z();
          const bool analytic_hit = t > 0.0 && z_hit > 0.0 && z_hit < 8.0;
          const size_t i = static_cast<size_t>(v) * k.width_px + u;
          const bool stem = f.kind[i] == static_cast<uint8_t>(HitKind::kStem);
          stem_pixels += stem;
          if (stem) {
            ASSERT_TRUE(analytic_hit) << u << "," << v;
            ASSERT_NEAR(f.depth.at(u, v), t, 1e-6) << u << "," << v;
            ++checked;
          } else if (analytic_hit) {
            // Only a ray grazing the silhouette within a sub-micrometre sliver may be missed.
            const Eigen::Vector3d closest = pose.position_m + t * d;
            ADD_FAILURE() << "missed stem pixel " << u << "," << v
                          << " at r=" << closest.head<2>().norm();
          }
        }
      }
      EXPECT_GT(stem_pixels, 1000);
      EXPECT_EQ(checked, stem_pixels);
    }
  }
}

TEST(Render, FlatGroundMatchesThePlane) {
  Scene scene = UprightCylinderScene(0.30);
  scene.ground.height_at_origin_m = 0.1;
  const SceneGeometry geometry(scene);
  const Intrinsics k = SensorByName("d455-848x480").depth;
  const CameraPose pose = CameraPose::FromAngles({0.0, -2.0, 1.4}, 90.0, -10.0, 0.0);
  const RenderedFrame f = geometry.Render(pose, k);
  int ground = 0;
  for (int v = 0; v < k.height_px; v += 3)
    for (int u = 0; u < k.width_px; u += 3) {
      const size_t i = static_cast<size_t>(v) * k.width_px + u;
      if (f.kind[i] != static_cast<uint8_t>(HitKind::kGround)) continue;
      const Eigen::Vector3d d = pose.world_from_camera * PixelRay(k, u, v);
      const double t = (0.1 - pose.position_m.z()) / d.z();
      ASSERT_NEAR(f.depth.at(u, v), t, 1e-5 * t);
      ++ground;
    }
  EXPECT_GT(ground, 5000);
}

TEST(Render, EveryHitOfAComplexStemLiesOnItsSurface) {
  Scene scene;
  StemSpec s;
  s.dbh_m = 0.35;
  s.lean_deg = 15.0;
  s.lean_azimuth_deg = -90.0;  // towards the camera
  s.ellipticity = 0.07;
  s.bark.amplitude_m = 0.003;
  s.flare.amplitude = 0.3;
  s.sweeps.push_back({SweepSpec::Shape::kBow, 0.05, -60.0, 0.3, 2.7});
  scene.stems.push_back(s);
  scene.ground.roughness_m = 0.02;
  const SceneGeometry geometry(scene);
  const Intrinsics k = SensorByName("iphone-lidar").depth;
  const CameraPose pose = CameraPose::FromAngles({0.0, -1.5, 1.4}, 90.0, 0.0, 90.0);
  const RenderedFrame f = geometry.Render(pose, k);
  int stem = 0, ground = 0;
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * k.width_px + u;
      const Eigen::Vector3d p =
          pose.position_m + f.depth.at(u, v) * (pose.world_from_camera * PixelRay(k, u, v));
      if (f.kind[i] == static_cast<uint8_t>(HitKind::kStem)) {
        ASSERT_NEAR(geometry.stems()[0].Implicit(p), 0.0, 2e-6);
        ++stem;
      } else if (f.kind[i] == static_cast<uint8_t>(HitKind::kGround)) {
        ASSERT_NEAR(p.z(), geometry.GroundHeight(p.x(), p.y()), 2e-6);
        ++ground;
      }
    }
  EXPECT_GT(stem, 5000);
  EXPECT_GT(ground, 1000);
}

TEST(Intersect, SpheresWallsAndStubsInClosedForm) {
  Scene scene;
  StemSpec s;
  s.dbh_m = 0.2;
  s.taper_cm_per_m = 0.0;
  s.stubs.push_back({1.4, -90.0, 0.0, 0.1, 0.04});  // points at the camera (at -y)
  scene.stems.push_back(s);
  scene.blobs.push_back({Eigen::Vector3d(1.0, 0.0, 1.0), 0.25});
  scene.walls.push_back({Eigen::Vector3d(0.0, 4.0, 0.0), Eigen::Vector3d(0.0, -1.0, 0.0)});
  const SceneGeometry geometry(scene);
  const Eigen::Vector3d o(0.0, -2.0, 1.4);
  Hit h = geometry.Intersect(o, {0.0, 1.0, 0.0}, 1e-3, 30.0);
  EXPECT_EQ(h.kind, HitKind::kStub);
  EXPECT_NEAR(h.t, 2.0 - 0.1 - 0.1, 1e-9);  // cut face 10 cm beyond the 10 cm radius
  h = geometry.Intersect({1.0, -2.0, 1.0}, {0.0, 1.0, 0.0}, 1e-3, 30.0);
  EXPECT_EQ(h.kind, HitKind::kClutter);
  EXPECT_NEAR(h.t, 1.75, 1e-9);
  h = geometry.Intersect({-1.0, -2.0, 1.0}, {0.0, 1.0, 0.0}, 1e-3, 30.0);
  EXPECT_EQ(h.kind, HitKind::kWall);
  EXPECT_NEAR(h.t, 6.0, 1e-9);
  h = geometry.Intersect({-1.0, -2.0, 1.0}, {0.0, 0.0, 1.0}, 1e-3, 30.0);
  EXPECT_EQ(h.kind, HitKind::kNone);
}

}  // namespace
}  // namespace forsense3d::synth
