#include "decompress.hpp"

#include <bzlib.h>
#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>

#include <string>
#include <vector>

#include "forsense3d/core/random.hpp"

namespace forsense3d::detail {
namespace {

std::vector<uint8_t> Bz2Compress(const std::vector<uint8_t>& in) {
  std::vector<char> out(in.size() + in.size() / 100 + 600);
  unsigned int n = static_cast<unsigned int>(out.size());
  char none = 0;  // bzip2 refuses a null source, even of 0 bytes
  char* source = in.empty() ? &none : const_cast<char*>(reinterpret_cast<const char*>(in.data()));
  EXPECT_EQ(BZ2_bzBuffToBuffCompress(
                out.data(), &n, source, static_cast<unsigned int>(in.size()), 9, 0, 0),
            BZ_OK);
  return std::vector<uint8_t>(out.begin(), out.begin() + n);
}
std::vector<uint8_t> Lz4Compress(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(LZ4F_compressFrameBound(in.size(), nullptr));
  const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
  EXPECT_FALSE(LZ4F_isError(n));
  out.resize(n);
  return out;
}
std::vector<uint8_t> ZstdCompress(const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out(ZSTD_compressBound(in.size()));
  const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
  EXPECT_FALSE(ZSTD_isError(n));
  out.resize(n);
  return out;
}
std::vector<uint8_t> Compress(const std::string& method, const std::vector<uint8_t>& in) {
  if (method == "bz2") return Bz2Compress(in);
  if (method == "lz4") return Lz4Compress(in);
  return ZstdCompress(in);
}

/// `n` bytes: seeded noise in the first `noise` of them, zeros after (a depth frame's empty
/// background compresses to almost nothing).
std::vector<uint8_t> Payload(size_t n, size_t noise) {
  Random rng(7);
  std::vector<uint8_t> v(n, 0);
  for (size_t i = 0; i < noise && i < n; ++i) v[i] = static_cast<uint8_t>(rng.NextU64());
  return v;
}

std::string ErrorOf(const std::string& method,
                    const std::vector<uint8_t>& payload,
                    size_t expected) {
  try {
    Decompress(method, payload.data(), payload.size(), expected);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Decompress, EachMethodRoundTripsNoiseAndLongRuns) {
  for (const char* method : {"bz2", "lz4", "zstd"}) {
    for (const auto& [n, noise] :
         {std::pair<size_t, size_t>{100000, 100000}, {3000000, 5000}, {0, 0}, {1, 1}}) {
      const std::vector<uint8_t> in = Payload(n, noise);
      const std::vector<uint8_t> packed = Compress(method, in);
      EXPECT_EQ(Decompress(method, packed.data(), packed.size(), n), in)
          << method << ", " << n << " bytes";
    }
  }
  const std::vector<uint8_t> raw = Payload(500, 500);
  EXPECT_EQ(Decompress("none", raw.data(), raw.size(), raw.size()), raw);
}

TEST(Decompress, ASizeOtherThanTheHeadersIsAnError) {
  const std::vector<uint8_t> in = Payload(200000, 1000);
  for (const char* method : {"bz2", "lz4", "zstd"}) {
    const std::vector<uint8_t> packed = Compress(method, in);
    EXPECT_NE(ErrorOf(method, packed, in.size() - 1).find("more than"), std::string::npos)
        << method << ": " << ErrorOf(method, packed, in.size() - 1);
    EXPECT_NE(ErrorOf(method, packed, in.size() + 1), "") << method;
    const std::vector<uint8_t> cut(packed.begin(), packed.begin() + packed.size() / 2);
    EXPECT_NE(ErrorOf(method, cut, in.size()), "") << method;
  }
  EXPECT_NE(ErrorOf("none", in, in.size() + 1).find("uncompressed payload"), std::string::npos);
  EXPECT_NE(ErrorOf("gzip", in, in.size()).find("unknown compression"), std::string::npos);
}

TEST(Decompress, AClaimThePayloadCannotHoldIsRefusedBeforeItIsAllocated) {
  // A few hundred bytes that claim 240 MiB (a fuzzer's MCAP chunk): LZ4 and zstd cannot
  // decode that far from so little, and bz2's output only grows as it decodes.
  const size_t claim = 240u << 20;
  const std::vector<uint8_t> in = Payload(4000, 300);
  for (const char* method : {"lz4", "zstd"}) {
    const std::string e = ErrorOf(method, Compress(method, in), claim);
    EXPECT_NE(e.find("cannot decode to the 251658240 bytes"), std::string::npos) << e;
  }
  EXPECT_NE(ErrorOf("bz2", Compress("bz2", in), claim).find("decodes to 4000 bytes"),
            std::string::npos);
}

TEST(DecompressionBudget, SpendingPastTheLimitThrows) {
  DecompressionBudget budget(1000, 10);
  budget.Spend(600);
  budget.Spend(400);
  EXPECT_THROW(budget.Spend(1), std::runtime_error);
  EXPECT_EQ(DecompressionBudget(0, 1000).limit_bytes(), 64000u + (1u << 30));
  EXPECT_NO_THROW(CheckMessageCount(9, 10));
  EXPECT_THROW(CheckMessageCount(10, 10), std::runtime_error);
}

}  // namespace
}  // namespace forsense3d::detail
