// Point clouds, ASCII: ReadPointCloud on the input saved as input.xyz, which goes to ReadXyz
// (x y z per line, spaces, tabs, commas or semicolons between; a header line and comments
// skipped) and computes the points' bounds. An empty cloud is documented as an error.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = fuzz::ScratchPath("input.xyz");
  fuzz::WriteFile(path, data, size);
  try {
    const PointCloudData cloud = ReadPointCloud(path);
    if (cloud.points_m.empty()) std::abort();
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
