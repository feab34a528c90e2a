// consumer CAPTURE: opens a capture or recording with the installed forsense3d and prints its
// tree's DBH, as `forsense3d measure` does.
#include <cstdio>
#include <exception>

#include "forsense3d/core/version.hpp"
#include "forsense3d/io/recording.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer CAPTURE\n");
    return 2;
  }
  try {
    const forsense3d::Capture cap = forsense3d::OpenRecording(argv[1]);
    const forsense3d::CaptureMeasurement m = forsense3d::MeasureCapture(cap);
    std::printf("%s\n", forsense3d::VersionLine().c_str());
    for (const forsense3d::TreeRow& t : m.trees)
      std::printf("tree %s: %d frames, DBH %.2f cm\n",
                  t.tree_id.c_str(),
                  t.n_frames_ok,
                  t.Get(forsense3d::Quantity::kDbh).value);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
