#include "forsense3d/core/random.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace forsense3d {
namespace {

TEST(Random, SameSeedGivesSameStream) {
  Random a(123), b(123), c(124);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const uint64_t x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    differs |= x != c.NextU64();
  }
  EXPECT_TRUE(differs);
}

TEST(Random, KnownFirstValuesPinTheStreamAcrossPlatforms) {
  // The generator is specified bit for bit (splitmix64 seeding, xoshiro256**, Box-Muller), so
  // these values are the same on every platform; a change here changes every synthetic capture.
  Random r(1);
  EXPECT_EQ(r.NextU64(), 12966619160104079557ull);
  EXPECT_EQ(r.NextU64(), 9600361134598540522ull);
  Random q(1);
  EXPECT_NEAR(q.Normal(), -0.83274143446567073, 1e-15);
}

TEST(Random, NormalHasUnitMomentsAndUniformIsInRange) {
  Random r(7);
  double sum = 0.0, sum2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.Normal();
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n), 1.0, 0.01);
  for (int i = 0; i < 10000; ++i) {
    const double u = r.Uniform(2.0, 3.0);
    ASSERT_GE(u, 2.0);
    ASSERT_LT(u, 3.0);
  }
}

TEST(Random, DerivedStreamsDifferByStreamId) {
  Random a = Random::Derived(5, 1), b = Random::Derived(5, 2), a2 = Random::Derived(5, 1);
  const uint64_t x = a.NextU64();
  EXPECT_EQ(x, a2.NextU64());
  EXPECT_NE(x, b.NextU64());
}

}  // namespace
}  // namespace forsense3d
