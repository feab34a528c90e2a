#include "video.hpp"

#include <stdexcept>

#include "forsense3d/core/module.hpp"

namespace forsense3d::detail {
namespace {

struct VideoEntries {
  void* (*open)(const std::string&, int, int, double);
  void (*write)(void*, const cv::Mat&);
  void (*close)(void*);
};

const VideoEntries& Entries() {
  static const VideoEntries entries{
      ModuleFunction<void*(const std::string&, int, int, double)>("video", "forsense3d_mp4_open"),
      ModuleFunction<void(void*, const cv::Mat&)>("video", "forsense3d_mp4_write"),
      ModuleFunction<void(void*)>("video", "forsense3d_mp4_close")};
  return entries;
}

}  // namespace

Mp4Writer::Mp4Writer(
    const std::string& path, int width_px, int height_px, double fps, const std::string& shown_as) {
  writer_ = Entries().open(path, width_px, height_px, fps);
  if (!writer_) throw std::runtime_error(shown_as + ": cannot be written (no MP4 encoder)");
}

Mp4Writer::~Mp4Writer() { Close(); }

void Mp4Writer::Write(const cv::Mat& bgr) { Entries().write(writer_, bgr); }

void Mp4Writer::Close() {
  if (writer_) Entries().close(writer_);
  writer_ = nullptr;
}

}  // namespace forsense3d::detail
