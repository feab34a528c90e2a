#include "forsense3d/io/convert.hpp"

#include "forsense3d/core/enum_names.hpp"
#include "forsense3d/io/capture_writer.hpp"
#include "forsense3d/io/text.hpp"

namespace forsense3d {

constexpr EnumName<ConvertLayout> kConvertLayoutNames[] = {
    {ConvertLayout::kCapture, "capture"},
    {ConvertLayout::kBag, "bag"},
    {ConvertLayout::kStray, "stray"},
    {ConvertLayout::kTum, "tum"},
    {ConvertLayout::kScanner3d, "scanner3d"},
};

const char* ToString(ConvertLayout layout) { return NameOf(kConvertLayoutNames, layout); }

ConvertLayout ParseConvertLayout(const std::string& name) {
  return ValueOf(kConvertLayoutNames, name, "output layout");
}

FramesWritten ForEachReadableFrame(const Capture& capture,
                                   bool with_rgb,
                                   const std::function<void(const FrameForWriting&)>& write,
                                   const std::function<void(int, int)>& progress) {
  FramesWritten out;
  const int total = static_cast<int>(capture.frames.size());
  for (size_t i = 0; i < capture.frames.size(); ++i) {
    FrameForWriting f;
    f.index = i;
    f.info = &capture.frames[i];
    try {
      f.depth = ReadDepthFrame(capture, i);
    } catch (const CaptureError& e) {
      out.skipped.push_back(e.what());
      if (progress) progress(static_cast<int>(i + 1), total);
      continue;
    }
    if (with_rgb && !f.info->rgb_path.empty()) {
      try {
        f.rgb = ReadRgbFrame(capture, i);
      } catch (const CaptureError& e) {
        out.colour_left_out.push_back(e.what());
      }
    }
    write(f);
    ++out.written;
    if (progress) progress(static_cast<int>(i + 1), total);
  }
  return out;
}

FramesWritten WriteCaptureFolder(const Capture& capture,
                                 const std::string& dir,
                                 bool overwrite,
                                 const std::function<void(int, int)>& progress) {
  CaptureWriter w(dir, capture.info, overwrite);
  const bool with_rgb = capture.info.rgb.has_value();
  FramesWritten out = ForEachReadableFrame(
      capture,
      with_rgb,
      [&](const FrameForWriting& f) {
        FrameToWrite fw;
        fw.name = f.info->name;
        fw.depth = &f.depth;
        fw.timestamp_s = f.info->timestamp_s;
        // The frame's own gravity (a recording's may be read only now), not the capture's.
        GravitySource origin = GravitySource::kNone;
        const std::optional<Eigen::Vector3d> g = capture.Gravity(f.index, &origin);
        if (origin == GravitySource::kFrame) fw.gravity_in_camera = g;
        fw.world_from_camera = f.info->world_from_camera;
        w.AddFrame(fw);
        if (f.rgb) w.AddRgbFrame(f.info->name, *f.rgb);
      },
      progress);
  if (out.written == 0) return out;  // the writer removes its partial folder
  if (!capture.truth_path.empty())
    if (const std::optional<std::string> truth = ReadFileIfPresent(capture.truth_path))
      w.AddTextFile("truth.json", *truth);
  w.Commit();
  return out;
}

}  // namespace forsense3d
