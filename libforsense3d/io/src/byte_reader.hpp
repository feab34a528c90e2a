// Bounded little-endian reading of a byte buffer (private to the recording readers): every read
// checks the bytes left first, so no length field in a file can send a reader past its buffer.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace forsense3d::detail {

/// A read past the end of its buffer, or a field the caller rejected; `offset` is where it
/// began, counted from the start of the file (the buffer's base offset plus the position).
class ByteError : public std::runtime_error {
 public:
  ByteError(uint64_t offset, const std::string& what) : std::runtime_error(what), offset_(offset) {}
  uint64_t offset() const { return offset_; }

 private:
  uint64_t offset_;
};

class ByteReader {
 public:
  /// `base_offset` is the buffer's first byte's offset in its file (for messages); `origin` the
  /// position alignment counts from (CDR aligns to the byte after its 4-byte header).
  ByteReader(const uint8_t* data, size_t size, uint64_t base_offset = 0, size_t origin = 0)
      : data_(data), size_(size), base_(base_offset), origin_(origin) {}

  size_t position() const { return pos_; }
  size_t left() const { return size_ - pos_; }
  uint64_t offset() const { return base_ + pos_; }
  const uint8_t* here() const { return data_ + pos_; }

  void Need(size_t n, const char* what) const {
    if (n > left())
      throw ByteError(offset(),
                      std::string(what) + ": needs " + std::to_string(n) + " bytes, " +
                          std::to_string(left()) + " left");
  }
  void Skip(size_t n, const char* what) {
    Need(n, what);
    pos_ += n;
  }
  /// Pads to a multiple of `n` bytes from the origin (CDR alignment).
  void Align(size_t n) {
    const size_t rel = pos_ - origin_;
    const size_t pad = (n - rel % n) % n;
    Skip(pad, "alignment");
  }
  const uint8_t* Bytes(size_t n, const char* what) {
    Need(n, what);
    const uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  template <typename T>
  T Le(const char* what) {
    static_assert(std::is_trivially_copyable<T>::value, "plain values only");
    Need(sizeof(T), what);
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));  // the machines this runs on are little-endian
    pos_ += sizeof(T);
    return v;
  }
  uint8_t U8(const char* what) { return Le<uint8_t>(what); }
  uint16_t U16(const char* what) { return Le<uint16_t>(what); }
  uint32_t U32(const char* what) { return Le<uint32_t>(what); }
  uint64_t U64(const char* what) { return Le<uint64_t>(what); }
  int32_t I32(const char* what) { return Le<int32_t>(what); }
  float F32(const char* what) { return Le<float>(what); }
  double F64(const char* what) { return Le<double>(what); }
  /// A count or length field: at most what the bytes left could hold at `min_bytes_each`.
  uint32_t Count(const char* what, size_t min_bytes_each) {
    const uint64_t at = offset();
    const uint32_t n = U32(what);
    if (min_bytes_each > 0 && n > left() / min_bytes_each)
      throw ByteError(at,
                      std::string(what) + ": " + std::to_string(n) + " elements of at least " +
                          std::to_string(min_bytes_each) + " bytes, but only " +
                          std::to_string(left()) + " bytes left");
    return n;
  }

 private:
  const uint8_t* data_;
  size_t size_;
  uint64_t base_;
  size_t origin_;
  size_t pos_ = 0;
};

}  // namespace forsense3d::detail
