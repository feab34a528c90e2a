// MCAP files (https://mcap.dev/spec; rosbag2's default storage since ROS 2 Iron), read by a
// bounded record scanner: every length is checked against the bytes left in its record, chunk
// or file; decompressed chunks (none, lz4 frames, zstd) are capped and checked against their
// CRC where the writer gave one; a file cut short is read up
// to its first bad record, whose byte offset the index reports. Debian 12 ships no MCAP library.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace forsense3d {

struct McapParams {
  uint64_t max_chunk_bytes = 256ull << 20;  ///< the largest decompressed chunk accepted
  /// All the bytes decompressed from the file, opening and reading (0: 64 times the file's
  /// size plus 1 GiB).
  uint64_t max_total_decompressed_bytes = 0;
  /// The most messages listed (0: 50 million); the messages past it are the file's damage.
  uint64_t max_messages = 0;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

struct McapChannel {
  uint16_t id = 0;
  std::string topic;
  std::string message_encoding;  ///< "cdr" for ROS 2
  std::string schema_name;       ///< e.g. sensor_msgs/msg/Image
};

struct McapMessage {
  uint16_t channel = 0;
  uint64_t log_time_ns = 0;
  int chunk = -1;       ///< index into McapIndex::chunks; -1 outside any chunk
  uint64_t offset = 0;  ///< of the data: in the decompressed chunk, or in the file
  uint64_t size = 0;
};

struct McapChunk {
  uint64_t data_offset = 0;  ///< the compressed records' first byte in the file
  uint64_t data_size = 0;
  uint64_t size = 0;        ///< decompressed
  uint32_t crc = 0;         ///< of the decompressed records; 0 when the writer gave none
  std::string compression;  ///< "" (none), "lz4" or "zstd"
};

struct McapIndex {
  std::vector<McapChannel> channels;
  std::vector<McapMessage> messages;  ///< in file order
  std::vector<McapChunk> chunks;
  bool has_footer = false;  ///< the file ends with its footer and magic (it was closed)
  struct Problem {
    uint64_t offset = 0;
    std::string message;
  };
  std::optional<Problem> problem;  ///< the first damage; what came before it is listed
  uint64_t file_size = 0;
  const McapChannel* Channel(uint16_t id) const;  ///< null when unknown
};

class McapFile {
 public:
  /// Scans `path`. Throws CaptureError (io/capture.hpp) naming the file when it cannot be
  /// opened or does not start with the MCAP magic; later damage is in index().problem.
  static McapFile Open(const std::string& path, const McapParams& params = {});
  const std::string& path() const;
  const McapIndex& index() const;
  /// Message i's bytes. Throws CaptureError naming the file and the byte offset.
  std::vector<uint8_t> ReadMessage(size_t i) const;

  McapFile(McapFile&&) noexcept;
  McapFile& operator=(McapFile&&) noexcept;
  ~McapFile();

 private:
  struct Impl;
  explicit McapFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace forsense3d
