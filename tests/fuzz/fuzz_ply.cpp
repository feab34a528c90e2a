// Point clouds, PLY: ReadPointCloud on the input saved as input.ply, which goes to ReadPly
// (its own header check first, then PCL's loadPLYFile: ASCII and binary) and computes the
// points' bounds.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const forsense3d::fuzz::InputHeapBudget heap_budget(size);
  return forsense3d::fuzz::FuzzPointCloud(data, size, "ply");
}
