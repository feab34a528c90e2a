// A recording file read at offsets, every read checked (private to the recording readers).
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "byte_reader.hpp"
#include "forsense3d/io/capture.hpp"

namespace forsense3d::detail {

class BoundedFile {
 public:
  /// Opens `path` and checks that it starts with `magic`. Throws CaptureError naming the file
  /// (`not_this` says what it is not) when it cannot be read or starts otherwise.
  void Open(const std::string& path,
            const void* magic,
            size_t magic_size,
            const std::string& not_this) {
    std::error_code ec;
    size_ = std::filesystem::file_size(path, ec);
    if (ec) throw CaptureError(path, "cannot be read: " + ec.message());
    file_.open(path, std::ios::binary);
    if (!file_) throw CaptureError(path, "cannot be opened");
    std::vector<char> head(magic_size);
    file_.read(head.data(), static_cast<std::streamsize>(magic_size));
    if (file_.gcount() != static_cast<std::streamsize>(magic_size) ||
        std::memcmp(head.data(), magic, magic_size) != 0)
      throw CaptureError(path, not_this);
  }
  uint64_t size() const { return size_; }
  /// `n` bytes at `offset`; ByteError when the file holds fewer (callers check lengths against
  /// size() first, so this is a read error).
  std::vector<uint8_t> ReadAt(uint64_t offset, uint64_t n) const {
    if (offset > size_ || n > size_ - offset)
      throw ByteError(offset, "a read of " + std::to_string(n) + " bytes past the end of the file");
    std::vector<uint8_t> buf(n);
    file_.clear();
    file_.seekg(static_cast<std::streamoff>(offset));
    file_.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(n));
    if (static_cast<uint64_t>(file_.gcount()) != n)
      throw ByteError(offset, "the file ends early (read error)");
    return buf;
  }

 private:
  mutable std::ifstream file_;
  uint64_t size_ = 0;
};

}  // namespace forsense3d::detail
