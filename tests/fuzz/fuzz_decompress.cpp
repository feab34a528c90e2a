// The recording readers' chunk decompression on its own (io/decompress.hpp, which ROS 1 bag and
// MCAP chunks go through): the input's first byte picks the method, modulo 6 ("none", "bz2",
// "lz4", "zstd", "" and an unknown one), the next three bytes are the decompressed size the
// chunk's header would give (little endian, at most 1 MiB), the rest is the payload. The
// result must be exactly that size.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "decompress.hpp"
#include "fuzz_util.hpp"

using namespace forsense3d;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fuzz::InputHeapBudget heap_budget(size);
  if (size < 4) return 0;
  static const char* const kMethods[6] = {"none", "bz2", "lz4", "zstd", "", "gzip"};
  const std::string method = kMethods[data[0] % 6];
  const size_t expected =
      (size_t(data[1]) | (size_t(data[2]) << 8) | (size_t(data[3]) << 16)) % ((1u << 20) + 1);
  // A copy of exactly the payload's bytes, so that ASan sees any read past them.
  const std::vector<uint8_t> payload(data + 4, data + size);
  try {
    const std::vector<uint8_t> out =
        detail::Decompress(method, payload.data(), payload.size(), expected);
    if (out.size() != expected) {
      std::fprintf(stderr, "fuzz: %zu bytes decompressed, %zu expected\n", out.size(), expected);
      std::abort();
    }
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    fuzz::Undocumented(e);
  }
  return 0;
}
