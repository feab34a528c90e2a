// A capture's depth PNG: the input is the one frame of a capture folder (depth/000000.png), whose
// capture.json takes the size the PNG's header gives (up to 1024 x 1024), so that inputs reach
// the decoder past the size check; CheckDepthFrameHeader, then ReadDepthFrame with its no-data
// counts.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/capture_folder.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

namespace {

/// The width and height in a PNG's IHDR, where the input has one of at most 1024 x 1024
/// pixels; 32 x 24 otherwise.
std::pair<int, int> HeaderSize(const uint8_t* data, size_t size) {
  if (size < 24 || std::memcmp(data + 12, "IHDR", 4) != 0) return {32, 24};
  auto be32 = [](const uint8_t* p) {
    return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3];
  };
  const uint32_t w = be32(data + 16), h = be32(data + 20);
  if (w < 1 || h < 1 || w > 1024 || h > 1024) return {32, 24};
  return {static_cast<int>(w), static_cast<int>(h)};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string dir = fuzz::ScratchPath("capture");
  static const std::string png = fuzz::ScratchPath("capture/depth/000000.png");
  static std::pair<int, int> written = {0, 0};
  const std::pair<int, int> wh = HeaderSize(data, size);
  if (wh != written) {
    const std::string json = "{\"format\": \"forsense3d-capture/1\", \"depth\": {\"width\": " +
                             std::to_string(wh.first) +
                             ", \"height\": " + std::to_string(wh.second) +
                             ", \"fx\": 30, \"fy\": 30, \"cx\": 15.5, \"cy\": 11.5, "
                             "\"depth_scale\": 0.001, \"max_range_m\": 10}}\n";
    fuzz::WriteFile(dir + "/capture.json", json);
    written = wh;
  }
  fuzz::WriteFile(png, data, size);
  fuzz::FuzzOpenCapture(dir);
  return 0;
}
