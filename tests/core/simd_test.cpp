#include "forsense3d/core/simd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "forsense3d/core/random.hpp"

namespace forsense3d {
namespace {

// The same loop compiled once for the baseline only and once as FORSENSE3D_AVX2_CLONES: sums,
// products, quotients, roots, conversions and choices on NaN and ordinary values alike.
#define FORSENSE3D_TEST_LOOP_BODY                                             \
  for (size_t i = 0; i < n; ++i) {                                            \
    const double d = static_cast<double>(z[i]);                               \
    const double q = std::sqrt(d * d + 0.25) / (d + 3.0);                     \
    out[i] = static_cast<float>(z[i] > 0.0f ? q * d - 0.1 : std::min(d, -q)); \
  }

__attribute__((noinline)) void Baseline(const float* z, size_t n, float* out){
    FORSENSE3D_TEST_LOOP_BODY}

FORSENSE3D_AVX2_CLONES __attribute__((noinline)) void Cloned(const float* z, size_t n, float* out){
    FORSENSE3D_TEST_LOOP_BODY}

TEST(Avx2Clones, GiveTheBaselinesBitsWhicheverVersionRuns) {
  Random rng(3);
  std::vector<float> z(1001);
  for (float& v : z) {
    const double kind = rng.Uniform();
    v = kind < 0.1 ? std::nanf("") : static_cast<float>(rng.Uniform(-5.0, 20.0));
  }
  std::vector<float> a(z.size()), b(z.size());
  Baseline(z.data(), z.size(), a.data());
  Cloned(z.data(), z.size(), b.data());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0)
      << (RunsAvx2Clones() ? "AVX2" : "baseline") << " version";
}

/// `choose(c, a, b)` gives a's bits where c and b's elsewhere, for ordinary values, signed
/// zeros, a NaN and an infinity on either side.
template <typename T, typename Choose>
void ExpectBitsChosen(Choose&& choose) {
  const T nan = std::numeric_limits<T>::quiet_NaN(), inf = std::numeric_limits<T>::infinity();
  for (const T a : {T(1.5), T(-0.0), T(0.0), nan, -inf})
    for (const T b : {T(2.25), T(-0.0), nan}) {
      const T yes = choose(true, a, b), no = choose(false, a, b);
      EXPECT_EQ(std::memcmp(&yes, &a, sizeof a), 0) << a << " " << b;
      EXPECT_EQ(std::memcmp(&no, &b, sizeof b), 0) << a << " " << b;
    }
}

TEST(ChooseFloat, GivesTheChosenOperandsBitsNaNsAndSignedZerosAlike) {
  ExpectBitsChosen<float>(ChooseFloat);
  ExpectBitsChosen<double>(ChooseDouble);
}

}  // namespace
}  // namespace forsense3d
