#include "decompress.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>
#include <zstd_errors.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace forsense3d::detail {
namespace {

/// The output's first size: what the payload can plausibly hold, so that a header's claim is
/// not allocated before the data bears it out. The buffer then grows as the data decodes, to
/// one byte past the expected size (a byte there means the payload decodes to more).
size_t FirstOutputBytes(size_t payload_bytes, size_t expected) {
  const size_t guess = payload_bytes > (SIZE_MAX >> 4) ? SIZE_MAX : (payload_bytes << 4) + 65536;
  return std::min(guess, expected + 1);
}
/// Doubles `out` (to expected + 1 at most); false when it is that size already.
bool Grow(std::vector<uint8_t>* out, size_t expected) {
  if (out->size() > expected) return false;
  out->resize(out->size() > expected / 2 ? expected + 1 : std::max<size_t>(out->size() * 2, 1));
  return true;
}

std::vector<uint8_t> Bz2(const uint8_t* data, size_t size, size_t expected) {
  if (size > UINT_MAX || expected >= UINT_MAX) throw std::runtime_error("bz2 payload over 4 GiB");
  // bzip2 packs runs so tightly (a 900 kB block of one byte in some 40 bytes) that no ratio
  // bounds the output: it is decoded into a buffer that grows as the stream yields bytes.
  bz_stream z{};
  if (BZ2_bzDecompressInit(&z, 0, 0) != BZ_OK)
    throw std::runtime_error("bz2: cannot start a decompression");
  std::vector<uint8_t> out(FirstOutputBytes(size, expected));
  z.next_in = const_cast<char*>(reinterpret_cast<const char*>(data));
  z.avail_in = static_cast<unsigned int>(size);
  size_t pos = 0;
  int rc = BZ_OK;
  while (true) {
    if (pos == out.size() && !Grow(&out, expected)) break;
    z.next_out = reinterpret_cast<char*>(out.data() + pos);
    z.avail_out = static_cast<unsigned int>(out.size() - pos);
    rc = BZ2_bzDecompress(&z);
    pos = out.size() - z.avail_out;
    if (rc != BZ_OK) break;
    if (z.avail_in == 0 && z.avail_out > 0) break;  // the payload ends before its stream does
  }
  BZ2_bzDecompressEnd(&z);
  if (pos > expected)
    throw std::runtime_error("bz2 payload decodes to more than the " + std::to_string(expected) +
                             " bytes its header gives");
  if (rc != BZ_STREAM_END && rc != BZ_OK)
    throw std::runtime_error("corrupt bz2 payload (bzip2 error " + std::to_string(rc) + ")");
  if (rc != BZ_STREAM_END) throw std::runtime_error("bz2 payload ends before its stream does");
  if (pos != expected)
    throw std::runtime_error("bz2 payload decodes to " + std::to_string(pos) +
                             " bytes, its header gives " + std::to_string(expected));
  out.resize(expected);
  return out;
}

/// Throws when `size` bytes of `method` cannot decode to `expected`: LZ4 adds at most 255 bytes
/// of a match per byte, a zstd block (3 bytes of header and 1 of data at least) at most 128 KiB.
void CheckRatio(const char* method, size_t size, size_t expected, size_t per_byte, size_t slack) {
  if (size < (SIZE_MAX - slack) / per_byte && expected > size * per_byte + slack)
    throw std::runtime_error(std::string(method) + " payload of " + std::to_string(size) +
                             " bytes cannot decode to the " + std::to_string(expected) +
                             " bytes its header gives");
}

std::vector<uint8_t> Lz4(const uint8_t* data, size_t size, size_t expected) {
  CheckRatio("lz4", size, expected, 256, 65536);
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
    throw std::runtime_error("lz4: cannot create a decompression context");
  std::vector<uint8_t> out(expected);
  size_t in_pos = 0, out_pos = 0;
  size_t hint = 1;
  while (in_pos < size && hint != 0) {
    size_t in_n = size - in_pos, out_n = expected - out_pos;
    hint = LZ4F_decompress(ctx, out.data() + out_pos, &out_n, data + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      const std::string why = LZ4F_getErrorName(hint);
      LZ4F_freeDecompressionContext(ctx);
      throw std::runtime_error("corrupt lz4 payload (" + why + ")");
    }
    in_pos += in_n;
    out_pos += out_n;
    if (in_n == 0 && out_n == 0) break;  // no progress: the output is full
  }
  LZ4F_freeDecompressionContext(ctx);
  if (hint != 0)
    throw std::runtime_error(out_pos == expected
                                 ? "lz4 payload decodes to more than the " +
                                       std::to_string(expected) + " bytes its header gives"
                                 : "lz4 payload ends before its frame does");
  if (out_pos != expected)
    throw std::runtime_error("lz4 payload decodes to " + std::to_string(out_pos) +
                             " bytes, its header gives " + std::to_string(expected));
  return out;
}

std::vector<uint8_t> Zstd(const uint8_t* data, size_t size, size_t expected) {
  CheckRatio("zstd", size, expected, 32768, 131072);
  std::vector<uint8_t> out(expected);
  const size_t n = ZSTD_decompress(out.data(), expected, data, size);
  if (ZSTD_isError(n) && ZSTD_getErrorCode(n) == ZSTD_error_dstSize_tooSmall)
    throw std::runtime_error("zstd payload decodes to more than the " + std::to_string(expected) +
                             " bytes its header gives");
  if (ZSTD_isError(n))
    throw std::runtime_error(std::string("corrupt zstd payload (") + ZSTD_getErrorName(n) + ")");
  if (n != expected)
    throw std::runtime_error("zstd payload decodes to " + std::to_string(n) +
                             " bytes, its header gives " + std::to_string(expected));
  return out;
}

}  // namespace

std::vector<uint8_t> Decompress(const std::string& method,
                                const uint8_t* data,
                                size_t size,
                                size_t expected_size) {
  if (method == "none" || method.empty()) {
    if (size != expected_size)
      throw std::runtime_error("uncompressed payload of " + std::to_string(size) +
                               " bytes, its header gives " + std::to_string(expected_size));
    return std::vector<uint8_t>(data, data + size);
  }
  if (method == "bz2") return Bz2(data, size, expected_size);
  if (method == "lz4") return Lz4(data, size, expected_size);
  if (method == "zstd") return Zstd(data, size, expected_size);
  throw std::runtime_error("unknown compression \"" + method + "\"");
}

}  // namespace forsense3d::detail
