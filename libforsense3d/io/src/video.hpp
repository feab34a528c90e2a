// An MP4 video written through OpenCV's video encoders, which live in the on-demand module
// "video" (video_module.cpp; core/module.hpp): OpenCV's videoio, as Debian builds it, loads
// about 240 shared libraries (FFmpeg, GStreamer), which only a run that writes a video needs.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace forsense3d::detail {

/// An MPEG-4 part 2 ("mp4v") video of `width_px` x `height_px` B, G, R frames at `fps`.
class Mp4Writer {
 public:
  /// Throws std::runtime_error when the module cannot be loaded or the file not opened, naming
  /// the file `shown_as` (the path where it will be once the output is committed).
  Mp4Writer(const std::string& path,
            int width_px,
            int height_px,
            double fps,
            const std::string& shown_as);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;
  /// Appends a frame of the video's size.
  void Write(const cv::Mat& bgr);
  /// Finishes the file (also done by the destructor).
  void Close();

 private:
  void* writer_ = nullptr;
};

}  // namespace forsense3d::detail
