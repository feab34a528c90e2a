// Point clouds, LAS: ReadPointCloud on the input saved as input.las, which goes to ReadLas
// (LAS 1.0-1.4, point formats 0-3 and 6-8, a 1.4 header's 64-bit point count; LAZ refused) and
// computes the points' bounds. An empty cloud is documented as an error, never a result.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = fuzz::ScratchPath("input.las");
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
