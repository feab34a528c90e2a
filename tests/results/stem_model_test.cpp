#include "forsense3d/results/stem_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace forsense3d {
namespace {

TEST(StemModelPly, RingsOfTheMeasuredDiameterAroundTheCentresColouredByLog) {
  std::vector<double> hs, ds;
  std::vector<Eigen::Vector3d> cs;
  for (int i = 0; i <= 20; ++i) {
    hs.push_back(0.3 + 0.1 * i);
    ds.push_back(0.30 - 0.01 * i * 0.1);
    cs.push_back(Eigen::Vector3d(0.01 * i, hs.back(), 2.0));
  }
  const StemTaper t = MakeStemTaper(hs, ds, cs);
  BuckedLog log;
  log.from_m = 0.3;
  log.to_m = 1.5;
  const std::string ply = StemModelPly(t, Eigen::Matrix3d::Identity(), {log}, {12});
  std::istringstream in(ply);
  std::string line;
  size_t vertices = 0, faces = 0;
  while (std::getline(in, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) faces = std::stoul(line.substr(13));
  }
  EXPECT_EQ(vertices, 21u * 12u);
  EXPECT_EQ(faces, 20u * 12u * 2u);
  // Every vertex lies at its section's radius from its centre, in the plane of its height.
  int in_log = 0, grey = 0;
  for (size_t v = 0; v < vertices; ++v) {
    double x, y, z;
    int r, g, b;
    in >> x >> y >> z >> r >> g >> b;
    const size_t k = v / 12;
    EXPECT_NEAR(y, hs[k], 1e-4);
    EXPECT_NEAR(std::hypot(x - cs[k].x(), z - cs[k].z()), ds[k] / 2.0, 1e-4);
    (r == 170 && g == 170 ? grey : in_log)++;
  }
  EXPECT_EQ(in_log, 13 * 12);  // 0.3-1.5 m: 13 rings
  EXPECT_EQ(grey, 8 * 12);
  int first = 0, a = 0, b = 0, c = 0;
  in >> first >> a >> b >> c;
  EXPECT_EQ(first, 3);
  EXPECT_LT(c, static_cast<int>(vertices));
  EXPECT_TRUE(StemModelPly(StemTaper{}, Eigen::Matrix3d::Identity(), {}).empty());
  EXPECT_THROW(StemModelParams{2}.Check(), std::invalid_argument);
}

TEST(StemModelMesh, PlacedByItsRotationAndOriginAndMergedIntoAStand) {
  const StemTaper t = MakeStemTaper(
      {0.3, 1.4, 2.7},
      {0.30, 0.28, 0.26},
      {Eigen::Vector3d(0, 0.3, 0), Eigen::Vector3d(0, 1.4, 0), Eigen::Vector3d(0, 2.7, 0)});
  // The stem frame's y (its axis) to +z, its origin at (10, 20, 0).
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  const StemMesh a = StemModelMesh(t, r, Eigen::Vector3d(10, 20, 0), {}, {8});
  ASSERT_EQ(a.vertices_m.size(), 24u);
  EXPECT_EQ(a.faces.size(), 2u * 8u * 2u);
  for (size_t v = 0; v < 8; ++v) {
    EXPECT_NEAR(a.vertices_m[v].z(), 0.3f, 1e-5f);
    EXPECT_NEAR(std::hypot(a.vertices_m[v].x() - 10.0f, a.vertices_m[v].y() - 20.0f), 0.15f, 1e-5f);
  }
  const StemMesh b = StemModelMesh(t, r, Eigen::Vector3d(13, 20, 0), {}, {8});
  const StemMesh both = MergeMeshes({&a, &b});
  EXPECT_EQ(both.vertices_m.size(), 48u);
  EXPECT_EQ(both.faces.size(), 64u);
  EXPECT_EQ(both.faces[32][0], a.faces[0][0] + 24);  // b's faces index its own vertices
  const std::string ply = PlyText(both, "two stems");
  EXPECT_NE(ply.find("comment two stems\nelement vertex 48\n"), std::string::npos);
  EXPECT_NE(ply.find("element face 64\n"), std::string::npos);
}

}  // namespace
}  // namespace forsense3d
