// Point clouds, PCD: ReadPointCloud on the input saved as input.pcd, which goes to ReadPcd
// (its own reader: ASCII, binary and binary_compressed, the header checked against the bytes
// after it) and computes the points' bounds.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const forsense3d::fuzz::InputHeapBudget heap_budget(size);
  return forsense3d::fuzz::FuzzPointCloud(data, size, "pcd");
}
