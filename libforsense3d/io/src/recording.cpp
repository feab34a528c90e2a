#include "forsense3d/io/recording.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "forsense3d/io/text.hpp"
#include "recording_readers.hpp"

namespace forsense3d {

constexpr EnumName<RecordingFormat> kRecordingFormatNames[] = {
    {RecordingFormat::kCapture, "capture"},
    {RecordingFormat::kRos1Bag, "bag"},
    {RecordingFormat::kStrayScanner, "stray"},
    {RecordingFormat::kTum, "tum"},
    {RecordingFormat::kRosbag2, "rosbag2"},
    {RecordingFormat::kMcap, "mcap"},
    {RecordingFormat::kScanner3d, "scanner3d"},
};

const char* ToString(RecordingFormat format) { return NameOf(kRecordingFormatNames, format); }

RecordingFormat ParseRecordingFormat(const std::string& name) {
  return ValueOf(kRecordingFormatNames, name, "recording format");
}

void RecordingOptions::Check() const {
  if (first_frame < 0) throw std::invalid_argument("RecordingOptions: first_frame must be >= 0");
  if (end_frame >= 0 && end_frame <= first_frame)
    throw std::invalid_argument("RecordingOptions: end_frame must be after first_frame");
  if (every < 1) throw std::invalid_argument("RecordingOptions: every must be at least 1");
  if (!(gravity_window_s > 0.0))
    throw std::invalid_argument("RecordingOptions: gravity_window_s must be positive");
  if (!(colour_within_s >= 0.0 && colour_within_s <= 3600.0))
    throw std::invalid_argument("RecordingOptions: colour_within_s must be within 0 .. 3600 s");
  if (depth_intrinsics) {
    const auto& k = *depth_intrinsics;
    for (double v : k)
      if (!std::isfinite(v))
        throw std::invalid_argument("RecordingOptions: depth_intrinsics must be finite");
    if (!(k[0] > 0.0 && k[1] > 0.0))
      throw std::invalid_argument("RecordingOptions: depth_intrinsics' fx and fy must be positive");
  }
}

void ParseIntrinsics(const std::string& text, RecordingOptions* options) {
  std::string spaced = text;
  for (char& c : spaced)
    if (c == ',') c = ' ';
  std::istringstream in(spaced);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  const std::string what = "--intrinsics \"" + text + "\": ";
  if (words.size() != 4) throw std::invalid_argument(what + "expected fx,fy,cx,cy (four numbers)");
  std::array<double, 4> k{};
  for (size_t i = 0; i < 4; ++i) {
    const std::optional<double> v = ParseNumber(words[i]);
    if (!v || !std::isfinite(*v))
      throw std::invalid_argument(what + "\"" + words[i] + "\" is not a number");
    k[i] = *v;
  }
  if (!(k[0] > 0.0 && k[1] > 0.0)) throw std::invalid_argument(what + "fx and fy must be positive");
  options->depth_intrinsics = k;
}

void ParseFrameRange(const std::string& range, RecordingOptions* options) {
  const size_t colon = range.find(':');
  if (colon == std::string::npos)
    throw std::invalid_argument("--frames \"" + range + "\": expected A:B (A or B may be empty)");
  auto number = [&](const std::string& s, int fallback) {
    if (s.empty()) return fallback;
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || v < 0)
      throw std::invalid_argument("--frames \"" + range + "\": \"" + s +
                                  "\" is not a frame number");
    return v;
  };
  options->first_frame = number(range.substr(0, colon), 0);
  options->end_frame = number(range.substr(colon + 1), -1);
  if (options->end_frame >= 0 && options->end_frame <= options->first_frame)
    throw std::invalid_argument("--frames \"" + range + "\": B must be after A");
}

RecordingFormat DetectRecordingFormat(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path p(path);
    if (fs::exists(p / "capture.json", ec)) return RecordingFormat::kCapture;
    if (fs::is_directory(p / "depth", ec) &&
        (fs::exists(p / "odometry.csv", ec) || fs::exists(p / "camera_matrix.csv", ec)))
      return RecordingFormat::kStrayScanner;
    if (fs::exists(p / "depth.txt", ec)) return RecordingFormat::kTum;
    if (fs::exists(p / "info.json", ec))
      for (const auto& e : fs::directory_iterator(p, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind("frame_", 0) == 0 && e.path().extension() == ".json")
          return RecordingFormat::kScanner3d;
      }
    if (fs::exists(p / "metadata.yaml", ec)) return RecordingFormat::kRosbag2;
    for (const auto& e : fs::directory_iterator(p, ec))
      if (e.path().extension() == ".db3" || e.path().extension() == ".mcap")
        return RecordingFormat::kRosbag2;
    // Any other folder is a capture: OpenCapture says what is wrong with it.
    return RecordingFormat::kCapture;
  }
  if (!fs::exists(path, ec)) throw CaptureError(path, "no such capture folder or recording");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptureError(path, "cannot be read");
  char head[16] = {};
  in.read(head, sizeof(head));
  if (in.gcount() == 0)
    throw CaptureError(path, "the file is empty (0 bytes): copied half-way or never written?");
  if (std::memcmp(head, "#ROSBAG V2.0", 12) == 0) return RecordingFormat::kRos1Bag;
  if (std::memcmp(head, "SQLite format 3", 16) == 0) return RecordingFormat::kRosbag2;
  if (std::memcmp(head, "\x89MCAP0\r\n", 8) == 0) return RecordingFormat::kMcap;
  if (std::memcmp(head, "#ROSBAG", 7) == 0)
    throw CaptureError(path, "a ROS bag of a version other than 2.0");
  throw CaptureError(
      path,
      "not a recording forsense3d reads (known: capture folders, ROS 1 bags, "
      "rosbag2 folders and .db3 files, MCAP files, Stray Scanner, TUM and 3D Scanner App "
      "folders)");
}

namespace detail {

std::vector<size_t> PickedFrames(size_t n, const RecordingOptions& o) {
  std::vector<size_t> out;
  const size_t end = o.end_frame < 0 ? n : std::min(n, static_cast<size_t>(o.end_frame));
  for (size_t i = static_cast<size_t>(o.first_frame); i < end; i += static_cast<size_t>(o.every))
    out.push_back(i);
  return out;
}

std::string FrameName(size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu", index);
  return name;
}

}  // namespace detail

Capture OpenRecording(const std::string& path, const RecordingOptions& options) {
  options.Check();
  const RecordingFormat format = options.format ? *options.format : DetectRecordingFormat(path);
  Capture cap;
  switch (format) {
    case RecordingFormat::kCapture: {
      cap = OpenCapture(path);
      const std::vector<size_t> keep = detail::PickedFrames(cap.frames.size(), options);
      std::vector<FrameInfo> frames;
      for (size_t i : keep) frames.push_back(cap.frames[i]);
      cap.frames = std::move(frames);
      break;
    }
    case RecordingFormat::kRos1Bag:
      cap = detail::OpenRos1BagRecording(path, options);
      break;
    case RecordingFormat::kStrayScanner:
      cap = detail::OpenStrayScannerRecording(path, options);
      break;
    case RecordingFormat::kTum:
      cap = detail::OpenTumRecording(path, options);
      break;
    case RecordingFormat::kRosbag2:
      cap = detail::OpenRosbag2Recording(path, options);
      break;
    case RecordingFormat::kMcap:
      cap = detail::OpenMcapRecording(path, {path}, options);
      break;
    case RecordingFormat::kScanner3d:
      cap = detail::OpenScanner3dRecording(path, options);
      break;
  }
  // A recording's truth, where there is one: inside a recording folder, else beside the
  // recording file (convert writes it there).
  if (cap.truth_path.empty() && cap.source) {
    std::error_code ec;
    const std::string inside = (std::filesystem::path(path) / "truth.json").string();
    if (std::filesystem::is_directory(path, ec) && std::filesystem::is_regular_file(inside, ec))
      cap.truth_path = inside;
    else if (std::filesystem::is_regular_file(path + ".truth.json", ec))
      cap.truth_path = path + ".truth.json";
  }
  if (cap.frames.empty())
    throw CaptureError(path, "no frames in the range asked for (--frames, --every)");
  if (options.depth_intrinsics && format != RecordingFormat::kTum) {
    // (a TUM folder takes them in place of its own lookup, and says so itself)
    const auto& k = *options.depth_intrinsics;
    Intrinsics& d = cap.info.depth;
    char line[200];
    std::snprintf(line,
                  sizeof(line),
                  "intrinsics: fx %.3f fy %.3f cx %.3f cy %.3f given (--intrinsics), in place of "
                  "the recording's fx %.3f fy %.3f cx %.3f cy %.3f",
                  k[0],
                  k[1],
                  k[2],
                  k[3],
                  d.fx_px,
                  d.fy_px,
                  d.cx_px,
                  d.cy_px);
    cap.streams.emplace_back(line);
    d.fx_px = k[0], d.fy_px = k[1], d.cx_px = k[2], d.cy_px = k[3];
  }
  return cap;
}

}  // namespace forsense3d
