// Chunk decompression for the recording readers (bz2, lz4 frames, zstd), bounded: the output
// never grows past the size the caller expects, and a payload that does not decode to exactly
// that size is an error.
#pragma once

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace forsense3d::detail {

/// Decodes `size` bytes compressed with `method` ("none", "bz2", "lz4": an LZ4 frame, as ROS
/// bags and MCAP write them; "zstd": a zstd frame) to exactly `expected_size` bytes. Throws
/// std::runtime_error saying what is wrong (unknown method, corrupt payload, a size other than
/// expected). The caller caps `expected_size` before calling.
std::vector<uint8_t> Decompress(const std::string& method,
                                const uint8_t* data,
                                size_t size,
                                size_t expected_size);

/// The decompressed bytes one recording may cost in all (its chunks when it is opened and when
/// its messages are read): `limit_bytes`, or where that is 0, 64 times the file's size plus
/// 1 GiB. Without it, a small file of highly compressible chunks would cost its number of
/// chunks times the per-chunk limit. Safe to use from several threads.
class DecompressionBudget {
 public:
  DecompressionBudget(uint64_t limit_bytes, uint64_t file_bytes)
      : limit_(limit_bytes > 0 ? limit_bytes : 64 * file_bytes + (1ull << 30)) {}
  /// Takes `bytes` from the budget; throws std::runtime_error when it would be overspent.
  void Spend(uint64_t bytes) {
    const uint64_t before = used_.fetch_add(bytes);
    if (before + bytes > limit_)
      throw std::runtime_error(
          "the recording's decompressed bytes would pass its budget of " + std::to_string(limit_) +
          " bytes (64 times the file's size plus 1 GiB unless the reader's "
          "max_total_decompressed_bytes, --max-decompressed-gib, says otherwise): a recording "
          "of highly compressible chunks");
  }
  uint64_t limit_bytes() const { return limit_; }

 private:
  uint64_t limit_;
  std::atomic<uint64_t> used_{0};
};

/// The most connections (ROS 1) or channels (MCAP) one file describes: recorders write tens.
constexpr size_t kMaxTopics = 10000;

/// The most messages one recording lists when its reader's max_messages is 0: a day of 30 Hz
/// depth with a 400 Hz accelerometer is 37 million.
constexpr uint64_t kDefaultMaxMessages = 50'000'000;

/// Throws std::runtime_error when a recording that has listed `listed` messages may list no
/// more (`max_messages`, or kDefaultMaxMessages where that is 0).
inline void CheckMessageCount(size_t listed, uint64_t max_messages) {
  const uint64_t limit = max_messages > 0 ? max_messages : kDefaultMaxMessages;
  if (listed >= limit)
    throw std::runtime_error("more than " + std::to_string(limit) +
                             " messages (the reader's max_messages; --max-messages)");
}

}  // namespace forsense3d::detail
