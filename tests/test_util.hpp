// Helpers shared by the tests: temporary folders and small captures on disk.
#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/results/results.hpp"

namespace forsense3d::testing {

/// A fresh folder under the system temp dir, removed with everything in it on destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("forsense3d-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// The whole text of a file.
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline Intrinsics SmallIntrinsics() { return Intrinsics{64, 48, 50.0, 50.0, 32.0, 24.0}; }

/// A depth ramp with a hole, for round-trip tests.
inline DepthImage RampDepth(const Intrinsics& k, float offset_m = 0.0f) {
  DepthImage d(k.width_px, k.height_px);
  for (int v = 0; v < k.height_px; ++v)
    for (int u = 0; u < k.width_px; ++u) d.at(u, v) = offset_m + 1.0f + 0.01f * u + 0.02f * v;
  d.at(3, 4) = 0.0f;
  return d;
}

/// Writes a valid two-frame capture into `dir` and returns its info.
inline CaptureInfo WriteSmallCapture(const std::string& dir) {
  CaptureInfo info;
  info.sensor = "test sensor";
  info.depth = SmallIntrinsics();
  info.depth_scale_m = 0.001;
  info.gravity_in_camera = Eigen::Vector3d(0.0, 1.0, 0.0);
  CaptureWriter w(dir, info, /*overwrite=*/true);
  const DepthImage a = RampDepth(info.depth), b = RampDepth(info.depth, 0.5f);
  w.AddFrame({"000000", &a, 0.0, std::nullopt});
  w.AddFrame({"000001", &b, 0.033, Eigen::Vector3d(0.0, 0.0, 2.0)});
  w.Commit();
  return info;
}

/// A point-cloud tree row placed at (x, y) at breast height in the world, with a DBH.
inline TreeRow PlacedTree(const std::string& id, double x, double y, double dbh_cm) {
  TreeRow t;
  t.tree_id = id;
  t.position_m = {x, y, 1.4};
  t.position_frame = PositionFrame::kWorld;
  t.diameter_cm[1].value = dbh_cm;
  return t;
}

}  // namespace forsense3d::testing
