#include "forsense3d/core/pixel_mask.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

TEST(PixelMask, CountsAndIndexesRowMajor) {
  PixelMask m(4, 3);
  EXPECT_EQ(m.Count(), 0);
  EXPECT_FALSE(m.empty());
  m.data[1 * 4 + 2] = 1;
  m.data[2 * 4 + 0] = 7;  // any non-zero value is in the region
  EXPECT_TRUE(m.at(2, 1));
  EXPECT_TRUE(m.at(0, 2));
  EXPECT_FALSE(m.at(1, 1));
  EXPECT_EQ(m.Count(), 2);
  EXPECT_TRUE(PixelMask().empty());
}

TEST(PixelMask, CountsEverySetByteWhateverItsValueAndTheMasksSize) {
  // Sizes about the 255-byte runs the count is made in (one more byte than a run would
  // overflow it), every byte set with values 1 to 255, and random masks: the plain count.
  Random rng(5);
  for (const int w : {1, 254, 255, 256, 511, 1021})
    for (const int h : {1, 3, 480}) {
      PixelMask full(w, h), random(w, h);
      int expected = 0;
      for (size_t i = 0; i < full.data.size(); ++i) {
        full.data[i] = static_cast<uint8_t>(1 + i % 255);
        random.data[i] = rng.Uniform() < 0.4 ? static_cast<uint8_t>(1 + rng.NextU64() % 255) : 0;
        expected += random.data[i] != 0;
      }
      EXPECT_EQ(full.Count(), w * h) << w << "x" << h;
      EXPECT_EQ(random.Count(), expected) << w << "x" << h;
    }
}

TEST(FirstSet, FindsTheFirstSetByteWhereverItLies) {
  // Ranges of every length up to 37 and a set byte at every position (or none): the first one
  // is found, whether it falls in the eight-byte steps or in the tail.
  for (size_t len = 0; len <= 37; ++len)
    for (size_t at = 0; at <= len; ++at) {
      std::vector<uint8_t> bytes(len + 1, 0);
      if (at < len) bytes[at] = 1;
      bytes[len] = 1;  // beyond the range: never found
      const uint8_t* begin = bytes.data();
      EXPECT_EQ(FirstSet(begin, begin + len), begin + at) << len << " " << at;
      if (at + 1 < len) {
        bytes[at + 1] = 3;
        EXPECT_EQ(FirstSet(begin, begin + len), begin + at);
        EXPECT_EQ(FirstSet(begin + at + 1, begin + len), begin + at + 1);
      }
    }
}

}  // namespace
}  // namespace forsense3d
