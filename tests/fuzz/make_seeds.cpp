// forsense3d_fuzz_seeds OUT: writes each fuzz target's seed inputs to OUT/<target>/seed-*, with
// the project's own writers (CaptureWriter, Ros1BagWriter and WriteCaptureAsBag, WriteLas,
// TruthToJson, the result and products writers, ResultsDb, the ROS message encoders) and, where
// it has none, by the formats' specs (fuzz_fixtures.hpp). scripts/fuzz.sh adds what the
// command line writes and real recordings read in place. Seeds of targets whose first byte picks
// a file or a decoder start with that byte.
#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "forsense3d/io/ros1_bag_writer.hpp"
#include "forsense3d/io/ros_message_encoders.hpp"
#include "forsense3d/io/ros_messages.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/measure/chord.hpp"
#include "forsense3d/measure/log_products.hpp"
#include "forsense3d/results/results.hpp"
#include "forsense3d/results/results_db.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/synth/presets.hpp"
#include "forsense3d/walkby/measure_capture.hpp"
#include "fuzz_fixtures.hpp"
#include "fuzz_util.hpp"

namespace forsense3d::fuzz {
namespace {

std::string g_out;  // OUT

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) FixtureFailed("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void Seed(const std::string& target, const std::string& label, const std::string& bytes) {
  const fs::path dir = fs::path(g_out) / target;
  fs::create_directories(dir);
  WriteFile((dir / ("seed-" + label)).string(), bytes);
}

std::string Prefixed(int selector, const std::string& bytes) {
  return std::string(1, static_cast<char>(selector)) + bytes;
}
std::string Prefixed(int selector, const std::vector<uint8_t>& bytes) {
  return Prefixed(selector, std::string(bytes.begin(), bytes.end()));
}

// ---- captures ---------------------------------------------------------------------------------

void CaptureSeeds() {
  const std::string with_rgb = ScratchPath("seeds/capture-rgb");
  WriteFixtureCapture(with_rgb, 1, /*rgb=*/true);
  Seed("capture_json", "fixture", Slurp(with_rgb + "/capture.json"));
  Seed("rgb_image", "fixture-png", Slurp(with_rgb + "/rgb/000000.png"));
  const std::string three = ScratchPath("seeds/capture-3");
  WriteFixtureCapture(three, 3, /*rgb=*/false);
  Seed("capture_json", "fixture-no-rgb", Slurp(three + "/capture.json"));
  Seed("frames_csv", "fixture", Slurp(three + "/frames.csv"));
  Seed("frames_csv",
       "png-names-nan",
       "frame,timestamp_s,gravity_x,gravity_y,gravity_z\n000000.png,0.5,nan,nan,nan\n"
       "000001.PNG,1.0,0,1,0\n000002,,0.1,0.9,0.1\n");
  Seed("depth_png", "fixture", Slurp(three + "/depth/000000.png"));
  Seed("depth_png", "other-size", DepthPng16(64, 48, 900));
  Seed("depth_png", "8-bit", ConfidencePng8(32, 24));
  // A JPEG for the colour reader (imdecode sniffs the format, not the name).
  cv::Mat bgr(24, 32, CV_8UC3, cv::Scalar(40, 120, 200));
  std::vector<uchar> jpg;
  cv::imencode(".jpg", bgr, jpg);
  Seed("rgb_image", "jpeg", std::string(jpg.begin(), jpg.end()));

  CaptureTruth truth;
  truth.generator = "fuzz seeds";
  TreeTruth t;
  t.tree_id = "1";
  t.d030_cm = 31.0, t.dbh_cm = 30.0, t.d270_cm = 28.5, t.straightness_3d = 0.98;
  t.dbh_centre_m = {1.0, 2.0, 1.4};
  t.row = 1;
  truth.trees.push_back(t);
  t.tree_id = "A-17";
  t.fork_group = 2;
  t.fork_height_m = 1.1;
  truth.trees.push_back(t);
  truth.gaps.push_back(GapTruth{1, 4.0, 0.0});
  FrameTruth f;
  f.frame = "000000";
  f.tree_ids = {"1", "A-17"};
  f.stem_pixels = {400, 250};
  f.distances_m = {2.5, 3.1};
  f.sweep_azimuth_deg = {10.0, std::numeric_limits<double>::quiet_NaN()};
  f.lean_azimuth_deg = {0.0, 90.0};
  f.stem_span_m = {{0.2, 2.9}, {0.5, 2.1}};
  f.camera_height_m = 1.4;
  truth.frames.push_back(f);
  Seed("truth_json", "fixture", TruthToJson(truth));
}

// ---- ROS recordings ---------------------------------------------------------------------------

void RosSeeds() {
  const std::string dir = ScratchPath("seeds/capture-bag");
  WriteFixtureCapture(dir, 3, /*rgb=*/false);
  const Capture capture = OpenCapture(dir);
  for (const char* compression : {"none", "lz4", "bz2"}) {
    const std::string bag = ScratchPath(std::string("seeds/fixture-") + compression + ".bag");
    Ros1BagWriterParams params;
    params.compression = ParseBagCompression(compression);
    {
      Ros1BagWriter w(bag, params);
      WriteCaptureAsBag(capture, w);
      w.Close();
    }
    const std::string bytes = Slurp(bag);
    Seed("ros1_bag", compression, bytes);
    Seed("recording", std::string("bag-") + compression, bytes);
    // Cut off before its index (a recording whose battery died): read record by record.
    Seed("ros1_bag", std::string(compression) + "-cut", bytes.substr(0, bytes.size() * 2 / 3));
  }
  // The SDK's layout with a colour stream 15 mm beside the depth and a device record: its
  // colour registered into the depth view on reading.
  {
    const std::string colour_dir = ScratchPath("seeds/capture-bag-colour");
    WriteFixtureCapture(colour_dir, 2, /*rgb=*/true);
    const Capture with_colour = OpenCapture(colour_dir);
    const std::string bag = ScratchPath("seeds/fixture-colour.bag");
    CaptureAsBagParams params;
    params.colour_from_depth.translation() = Eigen::Vector3d(-0.015, 0.0, 0.0);
    {
      Ros1BagWriter w(bag);
      WriteCaptureAsBag(with_colour, w, {}, params);
      w.Close();
    }
    const std::string bytes = Slurp(bag);
    Seed("ros1_bag", "colour-beside", bytes);
    Seed("recording", "bag-colour-beside", bytes);
  }
  for (const char* compression : {"", "lz4", "zstd"}) {
    const std::string label = *compression ? compression : "none";
    const std::string mcap = RealsenseRosMcap(compression, 2);
    Seed("mcap", label, mcap);
    Seed("recording", "mcap-" + label, mcap);
  }
  Seed("mcap", "cut", RealsenseRosMcap("lz4", 3).substr(0, 700));
  const std::string db3 = ScratchPath("seeds/rec.db3");
  WriteRealsenseRosDb3(db3, 2);
  Seed("rosbag2_db3", "fixture", Slurp(db3));
  Seed("recording", "db3", Slurp(db3));
  Seed("rosbag2_metadata",
       "block",
       "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
       "  relative_file_paths:\n    - rec_0.db3\n    - rec_1.db3\n"
       "  duration:\n    nanoseconds: 1\n");
  Seed("rosbag2_metadata",
       "flow",
       "rosbag2_bagfile_information:\n  relative_file_paths: [rec_0.db3, \"rec_1.db3\"]\n");
  Seed("rosbag2_metadata",
       "mcap",
       "rosbag2_bagfile_information:\n  storage_identifier: mcap\n"
       "  relative_file_paths:\n    - rec_0.mcap\n");
  Seed("rosbag2_metadata",
       "outside",
       "rosbag2_bagfile_information:\n  relative_file_paths:\n    - ../rec_0.db3\n"
       "    - /tmp/x.db3\n    - missing.db3\n    - rec_0.db3\n");

  // The decoders: bit 0 of the first byte CDR, the rest the type (fuzz_ros_messages.cpp).
  auto message = [](int type, bool cdr, const std::vector<uint8_t>& bytes) {
    return Prefixed(type * 2 + (cdr ? 1 : 0), bytes);
  };
  RosImage colour = Depth16(4, 3, 0);
  colour.encoding = "rgb8";
  colour.step = 12;
  colour.data.assign(36, 7);
  RosPose pose;
  pose.header.frame_id = "world";
  pose.position_m = Eigen::Vector3d(1.0, 2.0, 0.5);
  Seed("ros_messages",
       "image-ros1",
       message(0, false, EncodeImage(Depth16(8, 6, 1500), RosSerialization::kRos1)));
  Seed("ros_messages",
       "image-cdr",
       message(0, true, EncodeImage(Depth16(8, 6, 1500), RosSerialization::kCdr)));
  Seed("ros_messages", "colour-cdr", message(0, true, EncodeImage(colour, RosSerialization::kCdr)));
  Seed("ros_messages",
       "info-ros1",
       message(1, false, EncodeCameraInfo(CameraInfo(8, 6), RosSerialization::kRos1)));
  Seed("ros_messages",
       "info-cdr",
       message(1, true, EncodeCameraInfo(CameraInfo(8, 6), RosSerialization::kCdr)));
  Seed("ros_messages",
       "imu-ros1",
       message(2, false, EncodeImu(RestingImu(), RosSerialization::kRos1)));
  Seed(
      "ros_messages", "imu-cdr", message(2, true, EncodeImu(RestingImu(), RosSerialization::kCdr)));
  Seed("ros_messages",
       "pose-ros1",
       message(3, false, EncodePoseStamped(pose, RosSerialization::kRos1)));
  const RosKeyValue device{"Serial Number", "728612070259"};
  Seed("ros_messages",
       "keyvalue-ros1",
       message(6, false, EncodeKeyValue(device, RosSerialization::kRos1)));
  Seed("ros_messages",
       "keyvalue-cdr",
       message(6, true, EncodeKeyValue(device, RosSerialization::kCdr)));
  RosTransform extrinsics;
  extrinsics.translation_m = Eigen::Vector3d(0.0147, 0.0001, 0.0003);
  Seed("ros_messages",
       "transform-ros1",
       message(7, false, EncodeTransform(extrinsics, RosSerialization::kRos1)));
  // nav_msgs/Odometry (ROS 1): a PoseStamped's bytes with child_frame_id after the header.
  {
    std::vector<uint8_t> b = EncodePoseStamped(pose, RosSerialization::kRos1);
    const size_t header = 4 + 8 + 4 + pose.header.frame_id.size();
    const std::string child = "camera";
    std::string c;
    PutU32(c, static_cast<uint32_t>(child.size()));
    c += child;
    b.insert(b.begin() + static_cast<std::ptrdiff_t>(header), c.begin(), c.end());
    Seed("ros_messages", "odometry-ros1", message(4, false, b));
  }
  const float units = 0.001f;
  std::vector<uint8_t> f32(4);
  std::memcpy(f32.data(), &units, 4);
  Seed("ros_messages", "float32-ros1", message(5, false, f32));
  f32.insert(f32.begin(), {0, 1, 0, 0});
  Seed("ros_messages", "float32-cdr", message(5, true, f32));
}

// ---- recording folders ------------------------------------------------------------------------

void FolderSeeds() {
  // fuzz_stray.cpp's selectors: 0 odometry.csv ... 6 depth/000000.png.
  const char* const stray[7] = {"odometry.csv",
                                "camera_matrix.csv",
                                "imu.csv",
                                "rgb.mp4",
                                "depth/000000.npy",
                                "confidence/000000.png",
                                "depth/000000.png"};
  for (const FolderFile& f : StrayFolderFiles())
    for (int k = 0; k < 7; ++k)
      if (f.path == stray[k]) Seed("stray", std::to_string(k), Prefixed(k, f.bytes));
  Seed("stray", "4", Prefixed(4, NpyU16(32, 24, 1500)));
  Seed("stray",
       "0-intrinsics",
       Prefixed(0,
                std::string("timestamp,frame,x,y,z,qx,qy,qz,qw,fx,fy,cx,cy\n"
                            "0.0,0,0,0,0,0,0,0,1,120,120,63.5,47.5\n"
                            "0.033,000001,0.1,0,0,0,0.1,0,0.995,120,120,63.5,47.5\n")));
  // fuzz_tum.cpp's selectors: 0 depth.txt, 1 calibration.txt, 2 groundtruth.txt, 3 the PNG,
  // 4 accelerometer.txt, 5 rgb.txt, 6 the colour PNG.
  const char* const tum[7] = {"depth.txt",
                              "calibration.txt",
                              "groundtruth.txt",
                              "depth/1.000000.png",
                              "accelerometer.txt",
                              "rgb.txt",
                              "rgb/1.005.png"};
  for (const FolderFile& f : TumFolderFiles())
    for (int k = 0; k < 7; ++k)
      if (f.path == tum[k]) Seed("tum", std::to_string(k), Prefixed(k, f.bytes));
  // fuzz_scanner3d.cpp's selectors: 0 frame_00000.json, 1 depth_00000.png, 2 conf_00000.png,
  // 3 frame_00000.jpg, 4 info.json.
  const char* const scanner3d[5] = {
      "frame_00000.json", "depth_00000.png", "conf_00000.png", "frame_00000.jpg", "info.json"};
  for (const FolderFile& f : Scanner3dFolderFiles())
    for (int k = 0; k < 5; ++k)
      if (f.path == scanner3d[k]) Seed("scanner3d", std::to_string(k), Prefixed(k, f.bytes));
}

// ---- point clouds -----------------------------------------------------------------------------

void PointCloudSeeds() {
  std::vector<Eigen::Vector3d> cylinder;
  for (int k = 0; k < 10; ++k)
    for (int a = 0; a < 24; ++a)
      cylinder.emplace_back(
          0.15 * std::cos(a * M_PI / 12.0), 0.15 * std::sin(a * M_PI / 12.0), 0.2 * k);
  const std::string las = ScratchPath("seeds/cylinder.las");
  WriteLas(las, cylinder);
  const std::string las12 = Slurp(las);
  Seed("las", "1.2-format-0", las12);
  // The same points as LAS 1.4, point format 6 (30-byte records), the count in its 64-bit field.
  {
    std::string b = las12.substr(0, 227) + std::string(375 - 227, '\0');
    b[25] = 4;
    const uint16_t header = 375, record = 30;
    const uint32_t offset = 375, legacy = 0;
    const uint64_t count = cylinder.size();
    std::memcpy(&b[94], &header, 2);
    std::memcpy(&b[96], &offset, 4);
    b[104] = 6;
    std::memcpy(&b[105], &record, 2);
    std::memcpy(&b[107], &legacy, 4);
    std::memcpy(&b[247], &count, 8);
    for (size_t i = 0; i < cylinder.size(); ++i) {
      std::string r(30, '\0');
      r.replace(0, 12, las12, 227 + 20 * i, 12);
      b += r;
    }
    Seed("las", "1.4-format-6", b);
  }
  std::string xyz = "x y z\n# a cylinder\n";
  std::string pcd_ascii, ply_ascii;
  for (const Eigen::Vector3d& p : cylinder) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.4f %.4f %.4f\n", p.x(), p.y(), p.z());
    xyz += line;
    pcd_ascii += line;
    ply_ascii += line;
  }
  Seed("xyz", "spaces", xyz);
  Seed("xyz", "commas", "1.0,2.0,3.0\n4;5;6\n7\t8\t9 extra\n\n# end\n");
  const std::string n = std::to_string(cylinder.size());
  Seed("pcd",
       "ascii",
       "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + n +
           "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA ascii\n" + pcd_ascii);
  std::string pcd_binary =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " + n +
      "\nHEIGHT 1\nPOINTS " + n + "\nDATA binary\n";
  std::string ply_binary = "ply\nformat binary_little_endian 1.0\nelement vertex " + n +
                           "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const Eigen::Vector3d& p : cylinder)
    for (int k = 0; k < 3; ++k) {
      const float v = static_cast<float>(p[k]);
      pcd_binary.append(reinterpret_cast<const char*>(&v), 4);
      ply_binary.append(reinterpret_cast<const char*>(&v), 4);
    }
  Seed("pcd", "binary", pcd_binary);
  Seed("ply",
       "ascii-faces",
       "ply\nformat ascii 1.0\ncomment fuzz seed\nelement vertex " + n +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
           "property list uchar int vertex_indices\nend_header\n" +
           ply_ascii + "3 0 1 2\n");
  Seed("ply", "binary", ply_binary);
}

// ---- the measurement's inputs and outputs -----------------------------------------------------

void PipelineSeeds() {
  Seed("log_products", "default", BuckingParamsToJson(BuckingParams{}));
  Seed("log_products",
       "one-product",
       "{\"kerf_m\": 0.004, \"grid_m\": 0.1, \"volume_formula\": \"smalian\", \"products\": "
       "[{\"name\": \"veneer\", \"min_length_m\": 2.0, \"max_length_m\": 3.0, \"length_step_m\": "
       "0.5, \"min_small_end_diameter_cm\": 20, \"value_per_m3\": 300, "
       "\"straightness_weighted\": true}]}\n");
  Seed("tags", "list", "T-1\nT-2\n# skipped\nT-3\n");
  Seed("tags", "list-header", "tag\n101\n102\n103\n104\n");
  Seed("tags", "positions", "tag,x_m,y_m\nA,0.0,0.0\nB,2.5,0.1\nC,5.0,0.2\nD,9,9\n");
  std::string gps = "timestamp_s,latitude_deg,longitude_deg,altitude_m\n";
  for (int i = 0; i <= 10; ++i) {
    char line[96];
    std::snprintf(line, sizeof(line), "%.1f,%.7f,%.7f,120\n", 1.0 * i, 48.1 + 1.5e-5 * i, 11.5);
    gps += line;
  }
  Seed("gps", "track", gps);

  FrameRow frame;
  frame.frame = "000000";
  frame.status = MeasureStatus::kOk;
  frame.diameter_cm = {31.0, 30.0, 28.5};
  frame.straightness = 0.97;
  frame.distance_m = 2.5;
  TreeRow tree;
  tree.n_frames = 3;
  tree.n_frames_ok = 2;
  tree.diameter_cm[1].value = 30.0;
  tree.diameter_cm[1].num_used = 2;
  tree.position_m = {1.0, 2.0, 0.0};
  tree.tag = "A-1";
  ProfileRow profile;
  profile.frame = "000000";
  LogRow log;
  log.frame = "000000";
  Seed("results_csv", "frames", Prefixed(0, FramesCsv({frame, frame})));
  Seed("results_csv", "trees", Prefixed(1, TreesCsv({tree})));
  Seed("results_csv", "profiles", Prefixed(2, ProfilesCsv({profile})));
  Seed("results_csv", "logs", Prefixed(3, LogsCsv({log})));
  CaptureMeasurement m;
  m.frames = {frame};
  m.trees = {tree};
  m.profiles = {profile};
  m.logs = {log};
  Seed("results_json", "fixture", ResultsJson("capture", m, MeasureOptions{}));
  {
    const std::string dir = ScratchPath("seeds/capture-db");
    WriteFixtureCapture(dir, 1, /*rgb=*/false);
    const std::string path = ScratchPath("seeds/results.db");
    {
      ResultsDb db = ResultsDb::Open(path);
      db.WriteRecording(dir, OpenCapture(dir), m, OptionsToJson(MeasureOptions{}));
    }
    Seed("results_db", "fixture", Slurp(path));
  }

  const std::string lut = ScratchPath("seeds/chord-lut.bin");
  ChordLut::Build(FuzzLutParams()).Save(lut);
  Seed("chord_lut", "fixture", Slurp(lut));

  for (const synth::ScenePreset& p : synth::ScenePresets()) Seed("scene_json", p.name, p.json);
  Seed("qsm_reference",
       "treeqsm",
       "0.15\t0.5\t0\t0\t0\t0\t0\t1\t0\t2\t0\t0.15\t1\t0\t1\n"
       "0.14\t1.0\t0\t0\t0.5\t0\t0\t1\t1\t3\t0\t0.14\t1\t0\t2\n"
       "0.13\t2.0\t0\t0\t1.5\t0.01\t0\t1\t2\t0\t0\t0.13\t1\t0\t3\n"
       "0.03\t0.8\t0\t0\t2.0\t1\t0\t1\t3\t0\t0\t0.03\t2\t1\t1\n");
  Seed("qsm_reference",
       "rtwig",
       "startX,startY,startZ,endX,endY,endZ,radius,branchOrder\n"
       "0,0,0,0,0,1,0.1,0\n0,0,1,0,0,2,0.09,0\n0,0,2,0,0,3,0.08,0\n0,0,2,1,0,2.5,0.02,1\n");
}

// ---- the decompression on its own -------------------------------------------------------------

void DecompressSeeds() {
  std::string plain;
  for (int i = 0; i < 3000; ++i) plain += static_cast<char>("forsense3d"[i % 10] + i / 300);
  auto seed = [&](const char* label, int method, const std::string& payload) {
    std::string b(1, static_cast<char>(method));
    for (int shift = 0; shift < 24; shift += 8)
      b += static_cast<char>((plain.size() >> shift) & 0xFF);
    Seed("decompress", label, b + payload);
  };
  seed("none", 0, plain);
  std::string bz2(plain.size() + plain.size() / 100 + 600, '\0');
  unsigned int bz2_size = static_cast<unsigned int>(bz2.size());
  if (BZ2_bzBuffToBuffCompress(
          bz2.data(), &bz2_size, plain.data(), static_cast<unsigned int>(plain.size()), 9, 0, 0) !=
      BZ_OK)
    FixtureFailed("bz2");
  seed("bz2", 1, bz2.substr(0, bz2_size));
  std::string lz4(LZ4F_compressFrameBound(plain.size(), nullptr), '\0');
  lz4.resize(LZ4F_compressFrame(lz4.data(), lz4.size(), plain.data(), plain.size(), nullptr));
  seed("lz4", 2, lz4);
  std::string zstd(ZSTD_compressBound(plain.size()), '\0');
  zstd.resize(ZSTD_compress(zstd.data(), zstd.size(), plain.data(), plain.size(), 3));
  seed("zstd", 3, zstd);
}

}  // namespace
}  // namespace forsense3d::fuzz

int main(int argc, char** argv) {
  using namespace forsense3d::fuzz;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT (writes OUT/<target>/seed-*)\n", argv[0]);
    return 2;
  }
  g_out = argv[1];
  try {
    CaptureSeeds();
    RosSeeds();
    FolderSeeds();
    PointCloudSeeds();
    PipelineSeeds();
    DecompressSeeds();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "forsense3d_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  std::printf("forsense3d_fuzz_seeds: wrote the seeds under %s\n", g_out.c_str());
  return 0;
}
