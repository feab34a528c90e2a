#include "forsense3d/measure/segmentation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "forsense3d/core/random.hpp"
#include "forsense3d/measure/ground_plane.hpp"
#include "forsense3d/measure/scene_gravity.hpp"
#include "forsense3d/synth/walkby.hpp"
#include "synthetic_frame.hpp"

namespace forsense3d {
namespace {

using synth::HitKind;

// Fraction of the pixels the renderer labelled `kind` that are in `mask`, and of the mask's
// pixels that carry that label.
void Overlap(const PixelMask& mask,
             const synth::RenderedFrame& f,
             HitKind kind,
             double* recall,
             double* precision) {
  int in_both = 0, labelled = 0, masked = 0;
  for (size_t i = 0; i < mask.data.size(); ++i) {
    const bool is = f.kind[i] == static_cast<uint8_t>(kind);
    labelled += is;
    masked += mask.data[i];
    in_both += is && mask.data[i];
  }
  *recall = static_cast<double>(in_both) / labelled;
  *precision = static_cast<double>(in_both) / masked;
}

TEST(ClassifyNormals, StemIsTrunkLikeAndGroundIsGroundLike) {
  const testing::SyntheticLift f = testing::Lift(testing::UprightStem(0.3, 2.0, false));
  int trunk_on_stem = 0, stem = 0, ground_on_ground = 0, ground = 0;
  for (size_t i = 0; i < f.frame.exact.kind.size(); ++i) {
    if (!f.normals.at(i).allFinite()) continue;
    if (f.frame.exact.kind[i] == static_cast<uint8_t>(HitKind::kStem)) {
      ++stem;
      trunk_on_stem += f.classes.TrunkLike(f.normals, i);
    } else if (f.frame.exact.kind[i] == static_cast<uint8_t>(HitKind::kGround)) {
      ++ground;
      ground_on_ground += f.classes.GroundLike(f.normals, i);
    }
  }
  EXPECT_GT(trunk_on_stem, 0.95 * stem);
  EXPECT_GT(ground_on_ground, 0.95 * ground);
}

TEST(ClassifyNormals, EveryPixelTakesItsNormalsClassesWhateverTheImagesSize) {
  // Random normals (some NaN) shared by random pixels, on sizes whose pixel counts leave every
  // remainder of eight: each pixel's classes are Eqs. (4) and (5) of its normal, as written.
  Random rng(31);
  const SegmentationParams p;
  const Eigen::Vector3d g = Eigen::Vector3d(0.1, 0.95, -0.2).normalized();
  const Eigen::Vector3f gf = g.cast<float>();
  for (const auto& [w, h] : {std::pair{1, 1}, {7, 1}, {9, 3}, {13, 5}, {64, 48}, {37, 11}}) {
    NormalImage n;
    n.width_px = w;
    n.height_px = h;
    for (int k = 0; k < 50; ++k) {
      const Eigen::Vector3f v(static_cast<float>(rng.Normal()),
                              static_cast<float>(rng.Normal()),
                              static_cast<float>(rng.Normal()));
      n.shared_normals_in_camera.push_back(rng.Uniform() < 0.1
                                               ? Eigen::Vector3f::Constant(std::nanf(""))
                                               : Eigen::Vector3f(v.normalized()));
    }
    // A few exactly level and exactly upright normals too.
    n.shared_normals_in_camera.push_back(gf);
    n.shared_normals_in_camera.push_back(gf.unitOrthogonal());
    for (int i = 0; i < w * h; ++i)
      n.normal_of_pixel.push_back(
          static_cast<int32_t>(rng.NextU64() % n.shared_normals_in_camera.size()));
    const NormalClasses c = ClassifyNormals(n, g, p);
    ASSERT_EQ(c.trunk_like_normal.size(), n.shared_normals_in_camera.size());
    ASSERT_EQ(c.ground_like_normal.size(), n.shared_normals_in_camera.size());
    // Each normal's |n . g| is Eigen's, to the bit, whichever version of the loop runs.
    ASSERT_EQ(c.abs_cos_to_gravity.size(), n.shared_normals_in_camera.size());
    EXPECT_EQ(c.gravity_down_in_camera, gf);
    for (size_t k = 0; k < n.shared_normals_in_camera.size(); ++k) {
      const Eigen::Vector3f& v = n.shared_normals_in_camera[k];
      const float expected = std::abs(v.dot(gf)), got = c.abs_cos_to_gravity[k];
      uint32_t expected_bits = 0, got_bits = 0;
      std::memcpy(&expected_bits, &expected, sizeof expected);
      std::memcpy(&got_bits, &got, sizeof got);
      EXPECT_EQ(got_bits, expected_bits) << k;
      EXPECT_EQ(c.has_normal[k], static_cast<uint8_t>(v.x() == v.x())) << k;
    }
    const PixelMask trunk_mask = TrunkLikeMask(n, c), ground_mask = GroundLikeMask(n, c);
    ASSERT_EQ(trunk_mask.data.size(), n.size());
    ASSERT_EQ(ground_mask.data.size(), n.size());
    int wrong = 0, trunk = 0, ground = 0;
    for (size_t i = 0; i < n.size(); ++i) {
      const Eigen::Vector3f& v = n.at(i);
      const float d = std::abs(v.dot(gf));
      const bool has = v.x() == v.x();
      const bool is_trunk = has && d < p.eps_trunk, is_ground = has && d > 1.0 - p.eps_ground;
      wrong += c.TrunkLike(n, i) != is_trunk;
      wrong += c.GroundLike(n, i) != is_ground;
      wrong += trunk_mask.data[i] != static_cast<uint8_t>(is_trunk);
      wrong += ground_mask.data[i] != static_cast<uint8_t>(is_ground);
      trunk += trunk_mask.data[i];
      ground += ground_mask.data[i];
    }
    EXPECT_EQ(wrong, 0) << w << "x" << h;
    if (w * h >= 64) EXPECT_GT(trunk + ground, 0) << w << "x" << h;
  }
}

TEST(ClassifyNormals, NormalsOfAnEmptyImageHaveNoClasses) {
  const NormalImage none;
  const NormalClasses c = ClassifyNormals(none, Eigen::Vector3d(0.0, 1.0, 0.0));
  EXPECT_TRUE(c.trunk_like_normal.empty());
  EXPECT_TRUE(c.ground_like_normal.empty());
  EXPECT_TRUE(c.abs_cos_to_gravity.empty());
  EXPECT_TRUE(TrunkLikeMask(none, c).data.empty());
}

TEST(ClassifyNormals, ClassesOfOtherNormalsAreRefused) {
  const testing::SyntheticLift f = testing::Lift(testing::UprightStem(0.3, 2.0, false));
  NormalImage other = f.normals;
  other.shared_normals_in_camera.pop_back();
  for (size_t i = 0; i < other.normal_of_pixel.size(); ++i)
    other.normal_of_pixel[i] = std::min(
        other.normal_of_pixel[i], static_cast<int32_t>(other.shared_normals_in_camera.size() - 1));
  const Plane below = PlaneBelowEverything(f.cloud, -f.gravity);
  EXPECT_THROW(TrunkLikeMask(other, f.classes), std::invalid_argument);
  EXPECT_THROW(GroundLikeMask(other, f.classes), std::invalid_argument);
  EXPECT_THROW(SegmentGround(f.cloud, other, f.classes, f.gravity), std::invalid_argument);
  EXPECT_THROW(SegmentTrunk(f.cloud, other, f.classes, f.gravity, below), std::invalid_argument);
  EXPECT_THROW(SegmentAllTrunks(f.cloud, other, f.classes, f.gravity, below, {}, 3),
               std::invalid_argument);
  EXPECT_NO_THROW(SegmentGround(f.cloud, f.normals, f.classes, f.gravity));
}

TEST(ClassifyNormals, ClassesOfAnotherGravityGiveWhatTheirConditionsAndThatGravitySay) {
  // The segmentations read the classes' |n . g| where the classes were made against their
  // gravity and take the products again where not: classes of one gravity with a segmentation
  // under another give what the same flags give with the other gravity's own cosines.
  const testing::SyntheticLift f =
      testing::Lift(testing::UprightStem(0.3, 2.0, false), /*noisy=*/true);
  SegmentationParams p;
  p.ground_grow_eps = 0.12;  // the ground grows over normals within 28.4 degrees of gravity
  const NormalClasses own = ClassifyNormals(f.normals, f.gravity, p);
  for (const double tilt_rad : {0.3, 0.52}) {
    // Within and beyond the growth's limit from the level ground's normals.
    const Eigen::Vector3d tilted =
        (Eigen::AngleAxisd(tilt_rad, f.gravity.unitOrthogonal()) * f.gravity).normalized();
    NormalClasses mixed = ClassifyNormals(f.normals, tilted, p);
    EXPECT_NE(mixed.abs_cos_to_gravity, own.abs_cos_to_gravity);
    mixed.trunk_like_normal = own.trunk_like_normal;
    mixed.ground_like_normal = own.ground_like_normal;
    const GroundSegmentation a = SegmentGround(f.cloud, f.normals, own, tilted, p);
    const GroundSegmentation b = SegmentGround(f.cloud, f.normals, mixed, tilted, p);
    EXPECT_EQ(a.status, tilt_rad < 0.5 ? MeasureStatus::kOk : MeasureStatus::kNoGround);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.mask.data, b.mask.data);
    EXPECT_EQ(a.num_pixels, b.num_pixels);
    EXPECT_EQ(a.points_in_camera, b.points_in_camera);
    const Plane below = PlaneBelowEverything(f.cloud, -tilted);
    const TrunkSegmentation ta = SegmentTrunk(f.cloud, f.normals, own, tilted, below, p);
    const TrunkSegmentation tb = SegmentTrunk(f.cloud, f.normals, mixed, tilted, below, p);
    ASSERT_EQ(ta.status, MeasureStatus::kOk);
    EXPECT_EQ(ta.mask.data, tb.mask.data);
    EXPECT_EQ(ta.seed.u_px, tb.seed.u_px);
    EXPECT_EQ(ta.seed.v_px, tb.seed.v_px);
  }
  EXPECT_EQ(SegmentGround(f.cloud, f.normals, own, f.gravity, p).status, MeasureStatus::kOk);
}

TEST(SegmentGroundAndTrunk, MatchTheRenderersLabels) {
  for (bool portrait : {false, true}) {
    SCOPED_TRACE(portrait ? "portrait" : "landscape");
    // Pitched down so that the stem's foot is in view and the ground is one region.
    synth::Scene scene = testing::UprightStem(0.3, 2.0, portrait);
    scene.camera.pitch_deg = -20.0;
    const testing::SyntheticLift f = testing::Lift(scene);
    const GroundSegmentation g = SegmentGround(f.cloud, f.normals, f.classes, f.gravity);
    ASSERT_EQ(g.status, MeasureStatus::kOk);
    ASSERT_TRUE(g.seed.found);
    // The region's node points come with it, in pixel order: one per masked pixel on the grid
    // through the seed.
    ASSERT_EQ(g.num_pixels, g.mask.Count());
    const int s = g.grid_px, w = f.cloud.width_px;
    EXPECT_EQ(s, std::max(1, std::min(f.cloud.width_px, f.cloud.height_px) / 160));
    size_t next = 0;
    for (size_t i = 0; i < g.mask.data.size(); ++i) {
      const int u = static_cast<int>(i % w), v = static_cast<int>(i / w);
      if (!g.mask.data[i] || (u - g.seed.u_px) % s != 0 || (v - g.seed.v_px) % s != 0) continue;
      ASSERT_LT(next, g.points_in_camera.size());
      ASSERT_EQ(g.points_in_camera[next++], f.cloud.points_in_camera[i]);
    }
    EXPECT_EQ(next, g.points_in_camera.size());
    EXPECT_GT(g.points_in_camera.size() * s * s, static_cast<size_t>(g.num_pixels) * 9 / 10);
    double recall, precision;
    Overlap(g.mask, f.frame.exact, HitKind::kGround, &recall, &precision);
    EXPECT_GT(recall, 0.8);
    EXPECT_GT(precision, 0.99);
    std::vector<Eigen::Vector3f> pts;
    for (size_t i = 0; i < g.mask.data.size(); ++i)
      if (g.mask.data[i]) pts.push_back(f.cloud.points_in_camera[i]);
    const GroundPlaneResult plane = FitGroundPlane(pts, f.gravity);
    ASSERT_EQ(plane.status, MeasureStatus::kOk);
    const TrunkSegmentation t = SegmentTrunk(f.cloud, f.normals, f.classes, f.gravity, plane.plane);
    ASSERT_EQ(t.status, MeasureStatus::kOk);
    EXPECT_EQ(t.attempts, 1);
    EXPECT_GT(t.height_span_m, 1.5);
    Overlap(t.mask, f.frame.exact, HitKind::kStem, &recall, &precision);
    EXPECT_GT(recall, 0.97);
    EXPECT_GT(precision, 0.999);
  }
}

TEST(SegmentTrunk, SkipsABushInFrontOfTheStem) {
  synth::Scene s = testing::UprightStem(0.3, 2.5, true);
  // A bush 60 cm across, 1 m in front of the stem, low enough to leave breast height clear
  // but inside the central seed window.
  s.blobs.push_back({Eigen::Vector3d(0.0, -1.2, 1.15), 0.25});
  const testing::SyntheticLift f = testing::Lift(s);
  const TrunkSegmentation t = testing::Segment(f).trunk;
  ASSERT_EQ(t.status, MeasureStatus::kOk);
  double recall, precision;
  Overlap(t.mask, f.frame.exact, HitKind::kStem, &recall, &precision);
  EXPECT_GT(precision, 0.99);
  EXPECT_GT(recall, 0.8);
}

// The pixels reachable from `seed` by the growth's rule, breadth first: a 4-neighbour whose
// depth lies within max(depth_step_abs_m, depth_step_rel z) of the depth z of the pixel it is
// reached from, whose normal is not ground-like, and that stands more than min_height_m above
// the ground.
PixelMask ReachableFrom(const testing::SyntheticLift& f,
                        const Plane& ground,
                        int seed,
                        const SegmentationParams& p = {}) {
  const int w = f.cloud.width_px, h = f.cloud.height_px;
  const Eigen::Vector3f g = f.gravity.normalized().cast<float>();
  PixelMask in(w, h);
  std::vector<int> queue{seed};
  in.data[static_cast<size_t>(seed)] = 1;
  for (size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head], u = i % w, v = i / w;
    const float z = f.cloud.points_in_camera[static_cast<size_t>(i)].z();
    const float step = static_cast<float>(std::max(p.depth_step_abs_m, p.depth_step_rel * z));
    for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int uj = u + du, vj = v + dv;
      if (uj < 0 || uj >= w || vj < 0 || vj >= h) continue;
      const size_t j = static_cast<size_t>(vj) * w + uj;
      const Eigen::Vector3f& q = f.cloud.points_in_camera[j];
      if (in.data[j] || !(q.z() == q.z()) || std::abs(q.z() - z) > step) continue;
      const Eigen::Vector3f& n = f.normals.at(j);
      if (n.x() == n.x() && std::abs(n.dot(g)) > static_cast<float>(1.0 - p.eps_ground)) continue;
      if (!(ground.Height(q.cast<double>()) > p.min_height_m)) continue;
      in.data[j] = 1;
      queue.push_back(static_cast<int>(j));
    }
  }
  return in;
}

// The trunk is every pixel the rule reaches from its seed, and no other: on a noisy frame with
// holes punched in its stem and patches of it whose depth is stepped just past the rule's limit one
// way and not the other (4% of the depth: a nearer patch is entered but not left, a farther one
// left but not entered), portrait and landscape.
TEST(SegmentTrunk, IsThePixelsTheRuleReachesFromTheSeed) {
  for (const bool portrait : {false, true}) {
    testing::SyntheticLift f = testing::Lift(testing::UprightStem(0.35, 2.0, portrait), true);
    // On the stem only: the ground stays as it is for the plane.
    const auto on_stem = [&](size_t i) {
      return f.frame.exact.kind[i] == static_cast<uint8_t>(HitKind::kStem);
    };
    Random rng(portrait ? 12 : 11);
    for (size_t i = 0; i < f.cloud.points_in_camera.size(); ++i)
      if (on_stem(i) && rng.Uniform() < 0.03)
        f.cloud.points_in_camera[i].setConstant(std::numeric_limits<float>::quiet_NaN());
    const int w = f.cloud.width_px, h = f.cloud.height_px;
    int patch = 0;
    for (int v0 = 5; v0 + 8 < h; v0 += 23)
      for (int u0 = 5; u0 + 8 < w; u0 += 19) {
        // None in the middle of the view, where the seed is.
        if (std::abs(v0 - h / 2) < h / 4 && std::abs(u0 - w / 2) < w / 4) continue;
        const float scale = patch++ % 2 ? 1.041f : 1.0f / 1.041f;
        for (int v = v0; v < v0 + 8; ++v)
          for (int u = u0; u < u0 + 8; ++u) {
            const size_t i = static_cast<size_t>(v) * w + u;
            if (on_stem(i)) f.cloud.points_in_camera[i] *= scale;
          }
      }
    const testing::Segmented s = testing::Segment(f);
    ASSERT_EQ(s.trunk.status, MeasureStatus::kOk) << portrait;
    ASSERT_EQ(s.trunk.attempts, 1) << portrait;
    const int seed = s.trunk.seed.v_px * w + s.trunk.seed.u_px;
    const PixelMask want = ReachableFrom(f, s.plane.plane, seed);
    EXPECT_GT(want.Count(), 20000) << portrait;
    EXPECT_EQ(s.trunk.mask.Count(), want.Count()) << portrait;
    EXPECT_TRUE(s.trunk.mask.data == want.data) << portrait;
  }
}

// Whether the frame holds enough ground-like pixels is counted on the seed's lattice first, and
// over the whole image only where the lattice holds too few; the seed is the lattice's pixel
// nearest the lattice's mean depth, or, where no ground-like pixel lies on the lattice, the
// image's. On a 480 x 320 frame (a lattice of 2 pixels) of level ground seen from above, whose
// depth grows by 1 mm a row: a block whose lattice holds 35 of its 130 pixels (too few alone,
// enough with the rest), ground-like pixels only between the lattice's (odd rows and
// columns), and a block of 56 (too few).
TEST(SegmentGround, CountsAndSeedsOnTheLatticeAndWhereItHoldsNoneOnEveryPixel) {
  const int w = 480, h = 320;
  const Intrinsics k{w, h, 400.0, 400.0, 239.5, 159.5};
  DepthImage d(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) d.at(u, v) = static_cast<float>(2.0 + 0.001 * v);
  const OrganisedCloud cloud = LiftToCloud(d, k);
  const Eigen::Vector3d down(0.0, 1.0, 0.0);
  NormalImage n;
  n.width_px = w;
  n.height_px = h;
  n.shared_normals_in_camera = {Eigen::Vector3f(0.0f, -1.0f, 0.0f),
                                Eigen::Vector3f::Constant(std::nanf(""))};
  struct Case {
    int u0, u1, v0, v1, step;  // ground-like pixels: columns u0..u1, rows v0..v1, every step-th
    MeasureStatus status;
    int seed_u, seed_v, num_pixels;
  };
  for (const Case& c : {Case{100, 109, 100, 112, 1, MeasureStatus::kOk, 100, 106, 130},
                        Case{101, 199, 101, 197, 2, MeasureStatus::kOk, 101, 149, 50 * 49},
                        Case{100, 106, 100, 107, 1, MeasureStatus::kNoGround, -1, -1, 0}}) {
    SCOPED_TRACE(::testing::Message() << "block " << c.u0 << "-" << c.u1 << " x " << c.v0 << "-"
                                      << c.v1 << " every " << c.step);
    n.normal_of_pixel.assign(static_cast<size_t>(w) * h, 1);
    for (int v = c.v0; v <= c.v1; v += c.step)
      for (int u = c.u0; u <= c.u1; u += c.step)
        n.normal_of_pixel[static_cast<size_t>(v) * w + u] = 0;
    const GroundSegmentation g = SegmentGround(cloud, n, ClassifyNormals(n, down), down);
    ASSERT_EQ(g.grid_px, 2);
    EXPECT_EQ(g.status, c.status);
    EXPECT_EQ(g.seed.found, c.status == MeasureStatus::kOk);
    if (c.status != MeasureStatus::kOk) continue;
    EXPECT_EQ(g.seed.u_px, c.seed_u);
    EXPECT_EQ(g.seed.v_px, c.seed_v);
    EXPECT_EQ(g.num_pixels, c.num_pixels);
  }
}

// The ground region's nodes are every node of its grid the rule reaches from the seed, and no
// other: a node `grid_px` away whose depth lies within grid_px max(depth_step_abs_m,
// depth_step_rel z) of the node it is reached from, with a normal within ground_grow_eps of
// gravity. On a noisy frame whose ground has stripes stepped just past that limit one way and
// not the other (a nearer stripe is entered but not left, a farther one left but not entered).
TEST(SegmentGround, IsTheNodesTheRuleReachesFromTheSeed) {
  testing::SyntheticLift f = testing::Lift(testing::UprightStem(0.35, 2.0, false), true);
  const int w = f.cloud.width_px, h = f.cloud.height_px;
  const SegmentationParams p;
  const int s = std::max(1, std::min(w, h) / 160);
  ASSERT_EQ(s, 3);
  // Stripes of 12 columns, every 60, down the ground (whose depth, seen level, changes from row
  // to row but not along a row): a step between nodes of 12.3% of the depth is within
  // 3 x 4% of the farther node's depth, not of the nearer one's.
  int stripe = 0;
  for (int u0 = 30; u0 + 12 < w; u0 += 60) {
    const float scale = stripe++ % 2 ? 1.123f : 1.0f / 1.123f;
    for (int v = 0; v < h; ++v)
      for (int u = u0; u < u0 + 12; ++u) {
        const size_t i = static_cast<size_t>(v) * w + u;
        if (f.frame.exact.kind[i] == static_cast<uint8_t>(HitKind::kGround))
          f.cloud.points_in_camera[i] *= scale;
      }
  }
  const GroundSegmentation g = SegmentGround(f.cloud, f.normals, f.classes, f.gravity);
  ASSERT_EQ(g.status, MeasureStatus::kOk);
  ASSERT_EQ(g.grid_px, s);
  // The rule, breadth first on the seed's lattice.
  const Eigen::Vector3f down = f.gravity.normalized().cast<float>();
  std::vector<uint8_t> in(static_cast<size_t>(w) * h, 0);
  std::vector<int> queue{g.seed.v_px * w + g.seed.u_px};
  in[static_cast<size_t>(queue.front())] = 1;
  for (size_t head = 0; head < queue.size(); ++head) {
    const int i = queue[head], u = i % w, v = i / w;
    const float z = f.cloud.points_in_camera[static_cast<size_t>(i)].z();
    const float step = static_cast<float>(s * std::max(p.depth_step_abs_m, p.depth_step_rel * z));
    for (const auto& [du, dv] : {std::pair{s, 0}, {-s, 0}, {0, s}, {0, -s}}) {
      const int uj = u + du, vj = v + dv;
      if (uj < 0 || uj >= w || vj < 0 || vj >= h) continue;
      const size_t j = static_cast<size_t>(vj) * w + uj;
      const float zj = f.cloud.points_in_camera[j].z();
      if (in[j] || !(zj == zj) || std::abs(zj - z) > step) continue;
      const Eigen::Vector3f& n = f.normals.at(j);
      if (!(n.x() == n.x() && std::abs(n.dot(down)) > static_cast<float>(1.0 - p.ground_grow_eps)))
        continue;
      in[j] = 1;
      queue.push_back(static_cast<int>(j));
    }
  }
  std::vector<Eigen::Vector3f> want;
  for (size_t i = 0; i < in.size(); ++i)
    if (in[i]) want.push_back(f.cloud.points_in_camera[i]);
  EXPECT_GT(want.size(), 500u);
  ASSERT_EQ(g.points_in_camera.size(), want.size());
  EXPECT_TRUE(g.points_in_camera == want);
}

// Two stems of `dbh_m` from one base at the origin, parting across the view (along x) at
// `fork_height_m` (synth::ForkedStems). The camera 2.5 m away, pitched down to see the foot.
synth::Scene ForkedStem(double dbh_m, double fork_height_m) {
  synth::Scene s = testing::UprightStem(dbh_m, 2.5, true);
  s.camera.pitch_deg = -10.0;
  const auto stems = synth::ForkedStems(s.stems.front(), fork_height_m, 0.0, {dbh_m, dbh_m}, 1);
  s.stems = {stems[0], stems[1]};
  s.stems[1].tree_id = 2;
  return s;
}

std::vector<TrunkSegmentation> AllTrunks(const testing::SyntheticLift& f) {
  const testing::Segmented s = testing::Segment(f);
  EXPECT_EQ(s.plane.status, MeasureStatus::kOk);
  return SegmentAllTrunks(f.cloud, f.normals, f.classes, f.gravity, s.plane.plane);
}

TEST(SegmentAllTrunks, SplitsAStemForkedBelowBreastHeightIntoTwo) {
  for (bool noisy : {false, true}) {
    SCOPED_TRACE(noisy ? "noisy" : "exact");
    const testing::SyntheticLift f = testing::Lift(ForkedStem(0.2, 0.7), noisy);
    const std::vector<TrunkSegmentation> trunks = AllTrunks(f);
    ASSERT_EQ(trunks.size(), 2u);
    EXPECT_NE(trunks[0].fork_id, 0);
    EXPECT_EQ(trunks[0].fork_id, trunks[1].fork_id);
    for (const TrunkSegmentation& t : trunks) {
      // Where the silhouettes part, seen square on: within a slab or two of the truth.
      EXPECT_NEAR(t.fork_height_m, 0.7, 0.15);
      double recall, precision;
      Overlap(t.mask, f.frame.exact, HitKind::kStem, &recall, &precision);
      EXPECT_GT(precision, 0.99);
    }
  }
}

TEST(SegmentAllTrunks, CutsAStemForkedAboveBreastHeightAtTheFork) {
  const testing::SyntheticLift f = testing::Lift(ForkedStem(0.2, 2.0));
  const std::vector<TrunkSegmentation> trunks = AllTrunks(f);
  ASSERT_EQ(trunks.size(), 1u);
  EXPECT_NE(trunks[0].fork_id, 0);
  EXPECT_NEAR(trunks[0].fork_height_m, 2.0, 0.2);
}

TEST(SegmentAllTrunks, KeepsAnUnforkedStemWhole) {
  synth::Scene s = testing::UprightStem(0.3, 2.5, true);
  s.camera.pitch_deg = -10.0;
  const std::vector<TrunkSegmentation> trunks = AllTrunks(testing::Lift(s, true));
  ASSERT_EQ(trunks.size(), 1u);
  EXPECT_EQ(trunks[0].fork_id, 0);
  EXPECT_TRUE(std::isnan(trunks[0].fork_height_m));
}

TEST(SegmentAllTrunks, SplitsTwoStemsJoinedByABushWithoutAFork) {
  synth::Scene s = testing::UprightStem(0.2, 3.0, true);
  s.camera.pitch_deg = -10.0;
  s.stems.push_back(s.stems.front());
  s.stems[0].position_m = Eigen::Vector2d(-0.45, 0.0);
  s.stems[1].tree_id = 2;
  s.stems[1].position_m = Eigen::Vector2d(0.45, 0.0);
  s.blobs.push_back({Eigen::Vector3d(0.0, 0.0, 0.1), 0.42});  // between and around their feet
  const std::vector<TrunkSegmentation> trunks = AllTrunks(testing::Lift(s));
  ASSERT_EQ(trunks.size(), 2u);
  for (const TrunkSegmentation& t : trunks) EXPECT_EQ(t.fork_id, 0);
}

// The stems come left to right in the image (by their pixels' mean column), whatever order
// they are grown in (nearest first).
TEST(SegmentAllTrunks, GivesTheStemsLeftToRight) {
  synth::Scene s = testing::UprightStem(0.2, 3.0, false);
  s.camera.pitch_deg = -10.0;
  s.stems = {s.stems.front(), s.stems.front(), s.stems.front()};
  const double xs[3] = {0.7, -0.7, 0.0}, ys[3] = {-0.6, 0.0, 0.5};  // the nearest on the right
  for (int k = 0; k < 3; ++k) {
    s.stems[k].tree_id = k + 1;
    s.stems[k].position_m = Eigen::Vector2d(xs[k], ys[k]);
  }
  const testing::SyntheticLift f = testing::Lift(s);
  const std::vector<TrunkSegmentation> trunks = AllTrunks(f);
  ASSERT_EQ(trunks.size(), 3u);
  double previous = -1.0;
  for (const TrunkSegmentation& t : trunks) {
    double sum_u = 0.0;
    int n = 0;
    for (int v = 0; v < t.mask.height_px; ++v)
      for (int u = 0; u < t.mask.width_px; ++u)
        if (t.mask.at(u, v)) sum_u += u, ++n;
    ASSERT_GT(n, 0);
    EXPECT_GT(sum_u / n, previous);
    previous = sum_u / n;
  }
}

TEST(SegmentationParams, CheckRejectsBadValues) {
  SegmentationParams p;
  p.eps_trunk = 1.5;
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = {};
  p.ground_grow_eps = 0.05;  // below eps_ground
  EXPECT_THROW(p.Check(), std::invalid_argument);
  p = {};
  p.fork_min_run_m = 0.01;  // shorter than a slab
  EXPECT_THROW(p.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace forsense3d
