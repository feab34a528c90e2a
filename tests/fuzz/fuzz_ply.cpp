// Point clouds, PLY: ReadPointCloud on the input saved as input.ply, which goes to ReadPcdOrPly
// (its own header check first, then PCL's loadPLYFile: ASCII and binary) and computes the
// points' bounds. An empty cloud is documented as an error, never a result.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/point_cloud.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = fuzz::ScratchPath("input.ply");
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
