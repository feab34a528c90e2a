// A recording file of chunks (ROS 1 bags, MCAP), private to io/: the one core under both
// readers. The file is read at offsets with every read checked, each chunk is decompressed
// within the recording's budget, the chunks read last are kept, messages are listed within a
// bound, and an error at an offset becomes the file's.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "bounded_file.hpp"
#include "byte_reader.hpp"
#include "decompress.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d::detail {

class ChunkedFile {
 public:
  /// Opens `path` (see BoundedFile::Open). `max_total_decompressed_bytes` (0: the default, 64
  /// times the file's size plus 1 GiB) bounds the bytes decompressed over the file's life,
  /// `max_messages` the messages listed, `cached_chunks` the decompressed chunks kept.
  void Open(const std::string& path,
            const void* magic,
            size_t magic_size,
            const std::string& not_this,
            uint64_t max_total_decompressed_bytes,
            uint64_t max_messages,
            int cached_chunks) {
    path_ = path;
    file_.Open(path, magic, magic_size, not_this);
    budget_ = std::make_unique<DecompressionBudget>(max_total_decompressed_bytes, file_.size());
    max_messages_ = max_messages;
    cached_chunks_ = std::max(1, cached_chunks);
  }
  const std::string& path() const { return path_; }
  uint64_t size() const { return file_.size(); }

  /// `n` bytes at `offset` (ByteError past the end).
  std::vector<uint8_t> ReadAt(uint64_t offset, uint64_t n) const { return file_.ReadAt(offset, n); }

  /// The `size` bytes the `stored` bytes at `offset` decompress to (`compression`: "none",
  /// "lz4", "bz2", "zstd"), taken from the budget. ByteError at `offset`, "WHAT: why", when
  /// they do not.
  std::vector<uint8_t> DecompressAt(const std::string& compression,
                                    uint64_t offset,
                                    uint64_t stored,
                                    uint64_t size,
                                    const char* what) const {
    const std::vector<uint8_t> raw = ReadAt(offset, stored);
    try {
      budget_->Spend(size);
      return Decompress(compression, raw.data(), raw.size(), size);
    } catch (const std::runtime_error& e) {
      throw ByteError(offset, std::string(what) + ": " + e.what());
    }
  }

  /// Throws ByteError at `at` when `listed` messages already fill the bound.
  void CheckMessageBound(size_t listed, uint64_t at) const {
    try {
      CheckMessageCount(listed, max_messages_);
    } catch (const std::runtime_error& e) {
      throw ByteError(at, e.what());
    }
  }

  /// Chunk `k`'s bytes through the cache: `decode()` where it is not kept (the least recently
  /// used chunk then leaves). Call under Locked.
  std::shared_ptr<const std::vector<uint8_t>> Chunk(
      int k, const std::function<std::vector<uint8_t>()>& decode) const {
    for (size_t i = 0; i < cache_.size(); ++i)
      if (cache_[i].first == k) {
        auto hit = cache_[i];
        cache_.erase(cache_.begin() + static_cast<std::ptrdiff_t>(i));
        cache_.push_back(hit);
        return hit.second;
      }
    auto data = std::make_shared<const std::vector<uint8_t>>(decode());
    if (static_cast<int>(cache_.size()) >= cached_chunks_) cache_.erase(cache_.begin());
    cache_.emplace_back(k, data);
    return data;
  }

  /// `read()` under the file's lock, a ByteError turned into CaptureError naming the file and
  /// the byte.
  template <class F>
  auto Locked(F read) const -> decltype(read()) {
    std::lock_guard<std::mutex> lock(mutex_);
    try {
      return read();
    } catch (const ByteError& e) {
      throw CaptureError(path_, "byte " + std::to_string(e.offset()) + ": " + e.what());
    }
  }

 private:
  std::string path_;
  BoundedFile file_;
  std::unique_ptr<DecompressionBudget> budget_;
  uint64_t max_messages_ = 0;
  int cached_chunks_ = 1;
  mutable std::mutex mutex_;
  /// Decompressed chunks, most recently used last.
  mutable std::vector<std::pair<int, std::shared_ptr<const std::vector<uint8_t>>>> cache_;
};

}  // namespace forsense3d::detail
