#include "forsense3d/io/capture_writer.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "forsense3d/io/atomic_write.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "image_codec.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace forsense3d {

namespace {

json IntrinsicsJson(const Intrinsics& k) {
  return json{{"width", k.width_px},
              {"height", k.height_px},
              {"fx", k.fx_px},
              {"fy", k.fy_px},
              {"cx", k.cx_px},
              {"cy", k.cy_px}};
}

std::string FormatDouble(double v) {
  std::ostringstream ss;
  ss << std::setprecision(17) << v;
  return ss.str();
}

}  // namespace

struct CaptureWriter::Impl {
  StagingDirectory staging;
  CaptureInfo info;
  std::vector<FrameToWrite> rows;  // depth pointers not kept: only names, times, gravity
  std::vector<std::pair<std::string, std::string>> text_files;
  Impl(std::string dir, CaptureInfo i, bool overwrite)
      : staging(std::move(dir), overwrite), info(std::move(i)) {}
};

CaptureWriter::CaptureWriter(std::string dir, CaptureInfo info, bool overwrite) {
  info.depth.Check();
  if (!(info.depth_scale_m > 0.0) || !std::isfinite(info.depth_scale_m))
    throw std::invalid_argument("CaptureWriter: depth_scale_m must be finite and positive");
  impl_ = std::make_unique<Impl>(std::move(dir), std::move(info), overwrite);
  std::error_code ec;
  fs::create_directories(fs::path(impl_->staging.path()) / "depth", ec);
  if (ec) throw std::runtime_error(impl_->staging.path() + ": cannot create depth folder");
}

CaptureWriter::~CaptureWriter() = default;

void CaptureWriter::AddFrame(const FrameToWrite& frame) {
  if (frame.name.empty() || frame.name.find('/') != std::string::npos)
    throw std::invalid_argument("CaptureWriter: bad frame name \"" + frame.name + "\"");
  const Intrinsics& k = impl_->info.depth;
  if (!frame.depth || frame.depth->width_px != k.width_px || frame.depth->height_px != k.height_px)
    throw std::invalid_argument("CaptureWriter: frame " + frame.name +
                                " does not match the capture's depth size");
  cv::Mat raw(k.height_px, k.width_px, CV_16UC1);
  const double inv_scale = 1.0 / impl_->info.depth_scale_m;
  for (int v = 0; v < k.height_px; ++v) {
    uint16_t* row = raw.ptr<uint16_t>(v);
    for (int u = 0; u < k.width_px; ++u) {
      const double z = frame.depth->at(u, v);
      const double q = std::round(z * inv_scale);
      // The saturated code is no data (kSaturatedDepthCode): depth is written up to one unit
      // below it.
      row[u] =
          (std::isfinite(q) && q > 0.0 && q < kSaturatedDepthCode) ? static_cast<uint16_t>(q) : 0;
    }
  }
  const std::string path =
      (fs::path(impl_->staging.path()) / "depth" / (frame.name + ".png")).string();
  if (!detail::WriteImageFile(path, raw, 3)) throw std::runtime_error(path + ": cannot write PNG");
  FrameToWrite row = frame;
  row.depth = nullptr;
  impl_->rows.push_back(std::move(row));
}

void CaptureWriter::AddRgbFrame(const std::string& name, const RgbImage& image) {
  const auto& k = impl_->info.rgb;
  if (!k || image.width_px != k->width_px || image.height_px != k->height_px)
    throw std::invalid_argument("CaptureWriter: colour frame " + name +
                                " does not match the capture's rgb intrinsics");
  const cv::Mat bgr = detail::BgrFromRgb(image);
  const fs::path dir = fs::path(impl_->staging.path()) / "rgb";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string path = (dir / (name + ".png")).string();
  if (!detail::WriteImageFile(path, bgr, 3)) throw std::runtime_error(path + ": cannot write PNG");
}

void CaptureWriter::AddTextFile(const std::string& relative_name, const std::string& text) {
  if (relative_name.empty() || relative_name.find("..") != std::string::npos ||
      relative_name.front() == '/')
    throw std::invalid_argument("CaptureWriter: bad file name \"" + relative_name + "\"");
  impl_->text_files.emplace_back(relative_name, text);
}

void CaptureWriter::Commit() {
  const CaptureInfo& info = impl_->info;
  json j;
  j["format"] = kCaptureFormat;
  j["sensor"] = info.sensor;
  json depth = IntrinsicsJson(info.depth);
  depth["depth_scale"] = info.depth_scale_m;
  if (info.max_range_m > 0.0) depth["max_range_m"] = info.max_range_m;
  j["depth"] = depth;
  if (info.rgb) j["rgb"] = IntrinsicsJson(*info.rgb);
  if (info.gravity_in_camera) {
    const Eigen::Vector3d& g = *info.gravity_in_camera;
    j["gravity"] = {g.x(), g.y(), g.z()};
  }
  const fs::path root(impl_->staging.path());
  WriteFileAtomic((root / "capture.json").string(), j.dump(2) + "\n");
  bool any_row_data = false, any_pose = false;
  for (const auto& r : impl_->rows) {
    any_row_data |= r.timestamp_s || r.gravity_in_camera || r.world_from_camera;
    any_pose |= r.world_from_camera.has_value();
  }
  if (any_row_data) {
    std::ostringstream csv;
    csv << "frame,timestamp_s,gravity_x,gravity_y,gravity_z";
    if (any_pose)
      csv << ",world_from_camera_tx,world_from_camera_ty,world_from_camera_tz,"
             "world_from_camera_qw,world_from_camera_qx,world_from_camera_qy,world_from_camera_qz";
    csv << '\n';
    for (const auto& r : impl_->rows) {
      csv << r.name << ',' << (r.timestamp_s ? FormatDouble(*r.timestamp_s) : "");
      if (r.gravity_in_camera) {
        const Eigen::Vector3d& g = *r.gravity_in_camera;
        csv << ',' << FormatDouble(g.x()) << ',' << FormatDouble(g.y()) << ','
            << FormatDouble(g.z());
      } else {
        csv << ",,,";
      }
      if (any_pose) {
        if (r.world_from_camera) {
          const Eigen::Vector3d& t = r.world_from_camera->position_m;
          Eigen::Quaterniond q(r.world_from_camera->rotation);
          if (q.w() < 0.0) q.coeffs() *= -1.0;  // one of the two signs, always the same
          csv << ',' << FormatDouble(t.x()) << ',' << FormatDouble(t.y()) << ','
              << FormatDouble(t.z()) << ',' << FormatDouble(q.w()) << ',' << FormatDouble(q.x())
              << ',' << FormatDouble(q.y()) << ',' << FormatDouble(q.z());
        } else {
          csv << ",,,,,,,";
        }
      }
      csv << '\n';
    }
    WriteFileAtomic((root / "frames.csv").string(), csv.str());
  }
  for (const auto& [name, text] : impl_->text_files) WriteFileAtomic((root / name).string(), text);
  impl_->staging.Commit();
}

}  // namespace forsense3d
