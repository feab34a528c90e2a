// ROS 1 bag files (format 2.0: http://wiki.ros.org/Bags/Format/2.0), read by a bounded record
// scanner: every length is checked against the bytes left in its record, chunk, or file;
// decompressed chunks are capped; an unindexed bag (a recording cut off before its index was
// written) is read record by record, and a damaged one up to its first bad record, whose byte
// offset the index reports. Debian's ROS storage library writes bags (io/ros1_bag_writer.hpp);
// it trusts the file's length fields and cannot open an unindexed bag, so it does not read them.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace forsense3d {

struct Ros1BagParams {
  /// The largest decompressed chunk accepted (the ROS writer's chunks are about 768 KiB; one
  /// 1920x1440 depth image is 5.5 MB).
  uint64_t max_chunk_bytes = 256ull << 20;
  /// All the bytes decompressed from the bag, opening and reading (0: 64 times the file's
  /// size plus 1 GiB). The messages listed are bounded with it (each is a record of 30 bytes
  /// or more).
  uint64_t max_total_decompressed_bytes = 0;
  /// The most messages listed (0: 50 million); the messages past it are the bag's damage.
  uint64_t max_messages = 0;
  /// A closed bag (its header points at its index) is listed from its index records, without
  /// decompressing its chunks; a damaged chunk is then found when one of its messages is read.
  /// Off: every chunk is decompressed and checked while opening.
  bool use_index = true;
  /// Decompressed chunks kept for reading, the least recently used leaving first: enough for
  /// two workers that each read frames in order, a frame's depth and the accelerometer samples
  /// around it (a window over several chunks where a chunk holds a frame). With 8 or 12, the
  /// walk-by benchmark's 1,000 frames on estimated poses decompressed about 7,600 chunks; with
  /// 16, about 2,000 (docs/walk-by.md).
  int cached_chunks = 16;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

struct BagConnection {
  uint32_t id = 0;
  std::string topic;
  std::string type;  ///< e.g. sensor_msgs/Image
  std::string md5sum;
};

struct BagMessage {
  uint32_t connection = 0;  ///< BagConnection::id
  uint64_t time_ns = 0;     ///< the record's receive time
  int chunk = -1;           ///< index into Ros1BagIndex::chunks; -1 outside any chunk
  /// Of the data in the decompressed chunk, or in the file; listed from the index, of the
  /// message's record in its decompressed chunk (size 0 until read).
  uint64_t offset = 0;
  uint32_t size = 0;  ///< bytes of serialised message (0 when listed from the index)
};

struct BagChunk {
  uint64_t data_offset = 0;  ///< in the file: the compressed payload's first byte
  uint32_t data_size = 0;    ///< compressed
  uint32_t size = 0;         ///< decompressed, from the chunk's header
  std::string compression;   ///< none, bz2 or lz4
};

/// Where and why reading stopped early.
struct BagProblem {
  uint64_t offset = 0;  ///< byte offset of the bad record (or chunk payload) in the file
  std::string message;
};

struct Ros1BagIndex {
  std::vector<BagConnection> connections;
  std::vector<BagMessage> messages;  ///< in file order (chunk by chunk)
  std::vector<BagChunk> chunks;
  std::vector<uint64_t> record_offsets;  ///< of every top-level record read, in file order
  bool has_index = false;             ///< the bag header points at an index section (a closed bag)
  bool from_index = false;            ///< the messages were listed from the index records
  std::optional<BagProblem> problem;  ///< the first damage; the messages before it are listed
  uint64_t file_size = 0;

  const BagConnection* Connection(uint32_t id) const;  ///< null when unknown
};

/// An opened bag: its index and message reading. Reading is safe from several threads.
class Ros1Bag {
 public:
  /// Scans `path`. Throws CaptureError (io/capture.hpp) naming the file when it cannot be
  /// opened or is not a bag 2.0 file; damage after the file header is reported in
  /// index().problem instead, with everything before it still readable.
  static Ros1Bag Open(const std::string& path, const Ros1BagParams& params = {});

  const std::string& path() const;
  const Ros1BagIndex& index() const;
  /// The serialised bytes of message `i` (ROS 1 serialisation). Throws CaptureError naming the
  /// file and the byte offset when its chunk cannot be read.
  std::vector<uint8_t> ReadMessage(size_t i) const;

  Ros1Bag(Ros1Bag&&) noexcept;
  Ros1Bag& operator=(Ros1Bag&&) noexcept;
  ~Ros1Bag();

 private:
  struct Impl;
  explicit Ros1Bag(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace forsense3d
