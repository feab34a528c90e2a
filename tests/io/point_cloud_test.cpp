#include "forsense3d/io/point_cloud.hpp"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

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

// Headers whose lines disagree, which PCL's reader trusted (a missing COUNT made it index an
// empty cloud, damaged ASCII data made it read address 0: the fuzzer's inputs,
// tests/fuzz/regressions/pcd/). COUNT itself may be left out, as in PCD v0.6.
TEST(PcdPly, APcdHeaderWhoseLinesDisagreeIsRefused) {
  testing::TempDir tmp;
  auto pcd = [&](const std::string& name, const std::string& header) {
    std::ofstream(tmp / name) << "# .PCD v0.7\nVERSION 0.7\n"
                              << header << "VIEWPOINT 0 0 0 1 0 0 0\nDATA ascii\n1 2 3\n4 5 6\n";
    return tmp / name;
  };
  EXPECT_EQ(
      ReadPointCloud(
          pcd("nocount.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"))
          .points_m.size(),
      2u);
  ExpectError(pcd("sizes.pcd",
                  "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"),
              "3 FIELDS but 2 SIZE");
  ExpectError(
      pcd("points.pcd",
          "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 2\n"),
      "WIDTH x HEIGHT (3 x 1) is not its POINTS (2)");
  ExpectError(
      pcd("type.pcd",
          "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"),
      "has TYPE \"Q\"");
  ExpectError(
      pcd("size.pcd",
          "FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"),
      "has SIZE 3 for TYPE F");
  ExpectError(pcd("noz.pcd", "FIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nPOINTS 2\n"),
              "have no z field");
  // ASCII points short of their values, and data that ends before POINTS do.
  std::ofstream(tmp / "short.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 3\n"
                                      "DATA ascii\n1 2 3\n4 5\n7 8 9 10 11 12\n";
  ExpectError(tmp / "short.pcd", "point 1 (the line after 1 points) holds 2 of its 3 values");
  std::ofstream(tmp / "ends.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 3\n"
                                     "DATA ascii\n1.000 2.000 3.000\n4.000 5.000 6.000\n";
  ExpectError(tmp / "ends.pcd", "ends after 2 of 3 points");
}

/// A PCL cloud of `n` seeded points with intensity, written by PCL's own writer as `data`.
pcl::PointCloud<pcl::PointXYZI> PclCloud(int n) {
  Random rng(17);
  pcl::PointCloud<pcl::PointXYZI> c;
  for (int i = 0; i < n; ++i) {
    pcl::PointXYZI p;
    p.x = static_cast<float>(rng.Uniform(-5, 5));
    // Repeated values, so that LZF finds back-references to take.
    p.y = static_cast<float>(std::floor(i / 7) * 0.25);
    p.z = static_cast<float>(i % 3);
    p.intensity = static_cast<float>(i);
    c.push_back(p);
  }
  return c;
}

TEST(Pcd, ReadsWhatPclsWriterWritesInEachEncoding) {
  testing::TempDir tmp;
  const pcl::PointCloud<pcl::PointXYZI> cloud = PclCloud(5000);
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    const std::string path = tmp / (std::string(data) + ".pcd");
    const std::string d = data;
    const int rc = d == "ascii"    ? pcl::io::savePCDFileASCII(path, cloud)
                   : d == "binary" ? pcl::io::savePCDFileBinary(path, cloud)
                                   : pcl::io::savePCDFileBinaryCompressed(path, cloud);
    ASSERT_EQ(rc, 0) << data;
    const PointCloudData r = ReadPointCloud(path);
    ASSERT_EQ(r.points_m.size(), cloud.size()) << data;
    EXPECT_EQ(r.format, "PCD " + d);
    for (size_t i = 0; i < cloud.size(); i += 97) {
      // ASCII holds what PCL prints of each float (8 significant digits).
      const double tol = d == "ascii" ? 1e-6 * 5 : 0.0;
      EXPECT_NEAR(r.points_m[i].x(), cloud[i].x, tol) << data << " point " << i;
      EXPECT_NEAR(r.points_m[i].y(), cloud[i].y, tol) << data << " point " << i;
      EXPECT_NEAR(r.points_m[i].z(), cloud[i].z, tol) << data << " point " << i;
    }
  }
  // Compressed data cut short, or one of its back-references pointed before the start.
  const std::string whole = tmp / "binary_compressed.pcd";
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t body = bytes.find("DATA binary_compressed\n") + 23;
  std::ofstream(tmp / "cut.pcd", std::ios::binary) << bytes.substr(0, bytes.size() - 100);
  ExpectError(tmp / "cut.pcd", "bytes, but");
  std::string flipped = bytes;
  uint32_t packed = 0;
  std::memcpy(&packed, bytes.data() + body, 4);
  flipped.resize(body + 8 + packed);
  // The first byte is a literal run's control byte; make it a long back-reference.
  flipped[body + 8] = static_cast<char>(0xff);
  std::ofstream(tmp / "flipped.pcd", std::ios::binary) << flipped;
  ExpectError(tmp / "flipped.pcd", "a back-reference before the start");
}

TEST(Pcd, IntegerFieldsAndCountsOfSeveralValuesRead) {
  // x y z as 16-bit integers after a 3-value field, binary.
  testing::TempDir tmp;
  {
    std::ofstream out(tmp / "ints.pcd", std::ios::binary);
    out << "VERSION .7\nFIELDS normal x y z\nSIZE 4 2 2 2\nTYPE F I I U\nCOUNT 3 1 1 1\n"
           "WIDTH 2\nHEIGHT 1\nDATA binary\n";
    for (int p = 0; p < 2; ++p) {
      const float n[3] = {0, 0, 1};
      const int16_t xy[2] = {static_cast<int16_t>(-3 - p), 4};
      const uint16_t z = 500;
      out.write(reinterpret_cast<const char*>(n), sizeof(n));
      out.write(reinterpret_cast<const char*>(xy), sizeof(xy));
      out.write(reinterpret_cast<const char*>(&z), sizeof(z));
    }
  }
  const PointCloudData r = ReadPointCloud(tmp / "ints.pcd");
  ASSERT_EQ(r.points_m.size(), 2u);
  EXPECT_EQ(r.points_m[1], Eigen::Vector3d(-4, 4, 500));
}

TEST(PcdPly, ReadAsciiFiles) {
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
  ExpectError(tmp / "bad.pcd", "not a readable PCD file (line 1, \"not a pcd\"");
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
  // No vertices (PCL's conversion then indexed an empty cloud: the fuzzer's input,
  // tests/fuzz/regressions/ply/).
  std::ofstream(tmp / "none.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
                                     "property float x\nproperty float y\nproperty float z\n"
                                     "end_header\n";
  ExpectError(tmp / "none.ply", "holds no points (0 vertices)");
  // A list among the vertices' properties, here after a mangled end_header (PCL's reader aborts
  // the process on it: the fuzzer's input, tests/fuzz/regressions/ply/), and either alone.
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  std::ofstream(tmp / "mangled.ply") << "ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                                     << xyz
                                     << "end_headeelement face 1\nproperty list uchar int "
                                        "vertex_indices\nend_header\n"
                                     << std::string(64, '\0');
  ExpectError(tmp / "mangled.ply", "line 7 begins with \"end_headeelement\", not a PLY keyword");
  std::ofstream(tmp / "vertex-list.ply")
      << "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
      << xyz << "property list uchar int vertex_indices\n"
      << "end_header\n"
      << std::string(64, '\0');
  ExpectError(tmp / "vertex-list.ply", "vertices carry a list (\"vertex_indices\")");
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
