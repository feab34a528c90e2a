// ROS 1 bags: Ros1Bag::Open on the input (the bag header, connection, chunk, index data and
// chunk info records; bz2, lz4 and uncompressed chunks), listed from the index where the bag
// points at one and record by record, then every message read (ReadMessage, the first
// kMaxMessages) and decoded as its connection's type. The decompression limits are tighter than
// the defaults so that inputs explore the records rather than spend 256 MiB chunks.
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/ros1_bag.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

namespace {

void ReadAll(const std::string& path, bool use_index) {
  Ros1BagParams params;
  params.max_chunk_bytes = 16u << 20;
  params.max_total_decompressed_bytes = 64u << 20;
  params.use_index = use_index;
  const Ros1Bag bag = Ros1Bag::Open(path, params);
  const Ros1BagIndex& index = bag.index();
  const size_t n = std::min(index.messages.size(), fuzz::kMaxMessages);
  for (size_t i = 0; i < n; ++i) {
    try {
      const std::vector<uint8_t> bytes = bag.ReadMessage(i);
      if (const BagConnection* c = index.Connection(index.messages[i].connection))
        fuzz::DecodeAs(c->type, bytes, RosSerialization::kRos1);
    } catch (const CaptureError&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("input.bag");
  fuzz::WriteFile(path, data, size);
  for (const bool use_index : {true, false}) {
    try {
      ReadAll(path, use_index);
    } catch (const CaptureError&) {
    } catch (const std::exception& e) {
      fuzz::Undocumented(e);
    }
  }
  return 0;
}
