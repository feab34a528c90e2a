// Point clouds, PCD: ReadPointCloud on the input saved as input.pcd, which goes to ReadPcdOrPly
// (its own header check first, then PCL's loadPCDFile: ASCII, binary and binary_compressed) and
// computes the points' bounds.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return forsense3d::fuzz::FuzzPointCloud(data, size, "pcd");
}
