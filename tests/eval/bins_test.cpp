#include "forsense3d/eval/bins.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace forsense3d {
namespace {

TEST(DistanceBin, MetreBinsWithOpenEnds) {
  EXPECT_EQ(DistanceBin(0.4), "<1 m");
  EXPECT_EQ(DistanceBin(1.0), "1-2 m");
  EXPECT_EQ(DistanceBin(4.99), "4-5 m");
  EXPECT_EQ(DistanceBin(5.0), ">=5 m");
  EXPECT_EQ(DistanceBin(NAN), "unknown");
}

TEST(TiltBin, FiveDegreeBins) {
  EXPECT_EQ(TiltBin(0.0), "0-5 deg");
  EXPECT_EQ(TiltBin(12.0), "10-15 deg");
  EXPECT_EQ(TiltBin(25.0), ">=25 deg");
  EXPECT_EQ(TiltBin(NAN), "unknown");
}

TEST(SweepBin, BowsByTheirDirectionSeenFromTheCamera) {
  EXPECT_EQ(SweepBin(0.3, 90.0), "straight");
  EXPECT_EQ(SweepBin(2.0, 10.0), "towards/away");
  EXPECT_EQ(SweepBin(2.0, 190.0), "towards/away");
  EXPECT_EQ(SweepBin(2.0, 350.0), "towards/away");
  EXPECT_EQ(SweepBin(2.0, 80.0), "across");
  EXPECT_EQ(SweepBin(2.0, 265.0), "across");
  EXPECT_EQ(SweepBin(2.0, 45.0), "oblique");
  EXPECT_EQ(SweepBin(2.0, -40.0), "oblique");
  EXPECT_EQ(SweepBin(NAN, 45.0), "unknown");
  EXPECT_EQ(SweepBin(2.0, NAN), "unknown");
}

TEST(BinLess, ReadingOrder) {
  std::vector<std::string> bins = {"unknown", "10-15 deg", ">=25 deg", "5-10 deg", "0-5 deg"};
  std::sort(bins.begin(), bins.end(), BinLess);
  EXPECT_EQ(bins,
            (std::vector<std::string>{"0-5 deg", "5-10 deg", "10-15 deg", ">=25 deg", "unknown"}));
  std::vector<std::string> d = {"2-3 m", "<1 m", "1-2 m"};
  std::sort(d.begin(), d.end(), BinLess);
  EXPECT_EQ(d, (std::vector<std::string>{"<1 m", "1-2 m", "2-3 m"}));
}

}  // namespace
}  // namespace forsense3d
