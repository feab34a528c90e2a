// MCAP files: McapFile::Open on the input (header, schema, channel, message, chunk and footer
// records; uncompressed, lz4 and zstd chunks, their CRCs), then every message read (ReadMessage,
// the first kMaxMessages) and decoded as CDR of its channel's schema. The decompression limits
// are tighter than the defaults so that inputs explore the records rather than spend 256 MiB
// chunks.
#include <cstddef>
#include <cstdint>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/mcap.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  static const std::string path = fuzz::ScratchPath("input.mcap");
  fuzz::WriteFile(path, data, size);
  try {
    McapParams params;
    params.max_chunk_bytes = 16u << 20;
    params.max_total_decompressed_bytes = 64u << 20;
    const McapFile file = McapFile::Open(path, params);
    const McapIndex& index = file.index();
    const size_t n = std::min(index.messages.size(), fuzz::kMaxMessages);
    for (size_t i = 0; i < n; ++i) {
      try {
        const std::vector<uint8_t> bytes = file.ReadMessage(i);
        if (const McapChannel* c = index.Channel(index.messages[i].channel))
          fuzz::DecodeAs(c->schema_name, bytes, RosSerialization::kCdr);
      } catch (const CaptureError&) {
      }
    }
  } catch (const CaptureError&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
