#include "forsense3d/io/point_cloud.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "../test_util.hpp"
#include "forsense3d/core/random.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d {
namespace {

std::string RealData(const std::string& rel) {
  return std::string(FORSENSE3D_SOURCE_DIR) + "/../shared/data/real/" + rel;
}

void ExpectError(const std::string& path, const std::string& problem) {
  try {
    ReadPointCloud(path);
    FAIL() << "no error for " << path;
  } catch (const CaptureError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
}

TEST(Las, WriteReadRoundTrip) {
  testing::TempDir tmp;
  Random rng(5);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 1000; ++i)
    pts.emplace_back(rng.Uniform(4000.0, 4010.0), rng.Uniform(-20.0, 20.0), rng.Uniform(250, 260));
  WriteLas(tmp / "a.las", pts, 0.001);
  const PointCloudData r = ReadPointCloud(tmp / "a.las");
  ASSERT_EQ(r.points_m.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i)
    EXPECT_LE((r.points_m[i] - pts[i]).cwiseAbs().maxCoeff(), 0.0005 + 1e-9) << i;
  EXPECT_EQ(r.format, "LAS 1.2, point format 0");
  EXPECT_LE(r.min_m.x(), r.max_m.x());
}

TEST(Las, CorruptHeadersGiveClearErrors) {
  testing::TempDir tmp;
  WriteLas(tmp / "good.las", {{1, 2, 3}, {4, 5, 6}});
  std::string good;
  {
    std::ifstream in(tmp / "good.las", std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(tmp / name, std::ios::binary) << bytes;
    return tmp / name;
  };
  ExpectError(write("short.las", good.substr(0, 100)), "too short for a LAS header");
  std::string bad = good;
  bad[0] = 'X';
  ExpectError(write("sig.las", bad), "no \"LASF\" signature");
  bad = good;
  bad[104] = static_cast<char>(0x83);  // the LAZ compression bit
  ExpectError(write("laz.las", bad), "LAZ-compressed");
  bad = good;
  bad[104] = 5;
  ExpectError(write("fmt.las", bad), "point data format 5 is not supported");
  ExpectError(write("trunc.las", good.substr(0, good.size() - 5)), "truncated");
  bad = good;
  bad[105] = 10;  // record length 10 < 20
  ExpectError(write("rec.las", bad), "too short for point format 0");
  ExpectError(write("x.laz", good), "LAZ (compressed LAS) is not supported");
  // A LAS 1.4 header that claims 375 bytes in a file of 240: nothing is read past its end.
  bad = good.substr(0, 240);
  bad[25] = 4;
  const uint16_t claimed = 375;
  std::memcpy(&bad[94], &claimed, 2);
  ExpectError(write("short14.las", bad), "header size 375, the file has 240 bytes");
  ExpectError(tmp / "missing.las", "cannot be read");
}

TEST(Xyz, ReadsWithHeaderCommentsAndSeparators) {
  testing::TempDir tmp;
  std::ofstream(tmp / "a.xyz") << "x,y,z\n# a comment\n1 2 3\n4\t5\t6 99\n\n7,8,9\n";
  const PointCloudData r = ReadPointCloud(tmp / "a.xyz");
  ASSERT_EQ(r.points_m.size(), 3u);
  EXPECT_EQ(r.points_m[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(r.max_m, Eigen::Vector3d(7, 8, 9));
  std::ofstream(tmp / "b.xyz") << "1 2 3\n4 five 6\n";
  ExpectError(tmp / "b.xyz", "line 2 does not start with three numbers");
  std::ofstream(tmp / "c.xyz") << "";
  ExpectError(tmp / "c.xyz", "holds no points");
}

// Headers whose lines disagree, which PCL's reader trusts (a missing COUNT made it index an
// empty cloud: the fuzzer's input, tests/fuzz/regressions/pcd/).
TEST(PcdPly, APcdHeaderWhoseLinesDisagreeIsRefused) {
  testing::TempDir tmp;
  auto pcd = [&](const std::string& name, const std::string& header) {
    std::ofstream(tmp / name) << "# .PCD v0.7\nVERSION 0.7\n"
                              << header << "VIEWPOINT 0 0 0 1 0 0 0\nDATA ascii\n1 2 3\n4 5 6\n";
    return tmp / name;
  };
  ExpectError(
      pcd("nocount.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"),
      "no \"COUNT\" in its header");
  ExpectError(pcd("sizes.pcd",
                  "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"),
              "3 FIELDS but 2 SIZE");
  ExpectError(
      pcd("points.pcd",
          "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 2\n"),
      "WIDTH x HEIGHT (3 x 1) is not its POINTS (2)");
}

TEST(PcdPly, ReadThroughPcl) {
  testing::TempDir tmp;
  std::ofstream(tmp / "a.pcd") << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                  "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                                  "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  PointCloudData r = ReadPointCloud(tmp / "a.pcd");
  ASSERT_EQ(r.points_m.size(), 2u);
  EXPECT_EQ(r.points_m[1], Eigen::Vector3d(4, 5, 6));
  std::ofstream(tmp / "a.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0.5\n";
  r = ReadPointCloud(tmp / "a.ply");
  ASSERT_EQ(r.points_m.size(), 3u);
  EXPECT_EQ(r.points_m[2], Eigen::Vector3d(0, 1, 0.5));
  std::ofstream(tmp / "bad.pcd") << "not a pcd";
  ExpectError(tmp / "bad.pcd", "not a readable PCD file");
  std::ofstream(tmp / "bad.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                    "end_header\n1\n";
  ExpectError(tmp / "bad.ply", "have no y field");
  ExpectError(tmp / "a.obj", "unknown point cloud extension");
}

TEST(PcdPly, HeaderCountsBeyondTheFileAreRefusedBeforeReading) {
  // A 200-byte PLY claiming a billion vertices: an error naming the counts, and no allocation
  // (PCL would reserve gigabytes first).
  testing::TempDir tmp;
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const std::string path = tmp / (std::string("huge-") + format + ".ply");
    std::ofstream(path) << "ply\nformat " << format
                        << " 1.0\nelement vertex 999999999\nproperty float x\n"
                           "property float y\nproperty float z\nend_header\n0 0 0\n";
    ExpectError(path, "claims 999999999 vertices");
  }
  std::ofstream(tmp / "faces.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
                                      "property float x\nproperty float y\nproperty float z\n"
                                      "element face 50000000\nproperty list uchar int "
                                      "vertex_indices\nend_header\n"
                                   << std::string(12, '\0');
  ExpectError(tmp / "faces.ply", "claims 50000000 face elements");
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string path = tmp / (std::string("huge-") + data + ".pcd");
    std::ofstream(path) << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                           "COUNT 1 1 1\nWIDTH 999999999\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                           "POINTS 999999999\nDATA "
                        << data << "\n1 2 3\n";
    ExpectError(path, "claims 999999999 points");
  }
  std::ofstream(tmp / "word.ply") << "ply\nformat ascii 1.0\nelement vertex many\n"
                                     "property float x\nend_header\n";
  ExpectError(tmp / "word.ply", "is not a count");
  // A binary PLY whose count fits reads.
  {
    std::ofstream out(tmp / "ok.ply", std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
           "property float y\nproperty float z\nend_header\n";
    const float v[6] = {1, 2, 3, 4, 5, 6};
    out.write(reinterpret_cast<const char*>(v), sizeof(v));
  }
  EXPECT_EQ(ReadPointCloud(tmp / "ok.ply").points_m.size(), 2u);
}

TEST(RealClouds, EveryFileReadsWithItsDocumentedPointCount) {
  // ../shared/data/real/README.md gives the counts.
  const struct {
    const char* file;
    size_t points;
  } files[] = {{"archi/Tree_1_point_cloud.las", 20198},
               {"archi/Tree_2_point_cloud.las", 58219},
               {"rtwig/cloud.txt", 14667},
               {"treels/pine.xyz", 73851},
               {"treels/spruce.xyz", 83392}};
  if (!std::filesystem::exists(RealData("README.md")))
    GTEST_SKIP() << "the real clouds are not at " << RealData("");
  for (const auto& f : files) {
    const PointCloudData r = ReadPointCloud(RealData(f.file));
    EXPECT_EQ(r.points_m.size(), f.points) << f.file;
    EXPECT_GT(r.max_m.z() - r.min_m.z(), 1.0) << f.file;  // a tree, metres, z up
  }
  EXPECT_EQ(ReadPointCloud(RealData("archi/Tree_1_point_cloud.las")).format.rfind("LAS 1.2", 0),
            0u);
}

}  // namespace
}  // namespace forsense3d
