// The module "video" (video.hpp): OpenCV's VideoWriter behind a C entry per call.
#include <opencv2/videoio.hpp>
#include <string>

#include "forsense3d/core/module.hpp"

FORSENSE3D_MODULE_BUILD_ENTRY

extern "C" __attribute__((visibility("default"))) void* forsense3d_mp4_open(const std::string& path,
                                                                            int width_px,
                                                                            int height_px,
                                                                            double fps) {
  auto* writer = new cv::VideoWriter(
      path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(width_px, height_px));
  if (writer->isOpened()) return writer;
  delete writer;
  return nullptr;
}

extern "C" __attribute__((visibility("default"))) void forsense3d_mp4_write(void* writer,
                                                                            const cv::Mat& bgr) {
  static_cast<cv::VideoWriter*>(writer)->write(bgr);
}

extern "C" __attribute__((visibility("default"))) void forsense3d_mp4_close(void* writer) {
  delete static_cast<cv::VideoWriter*>(writer);  // releases, finishing the file
}
