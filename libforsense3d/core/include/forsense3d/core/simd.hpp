// Per-pixel loops compiled twice: for the x86-64 baseline (SSE2) and for AVX2, the one the
// processor runs chosen once as the program loads (GCC's function multi-versioning).
#pragma once

#include <cstdint>
#include <cstring>

/// Put before a function whose loops vectorise: GCC compiles it for AVX2 and for the baseline,
/// and calls the AVX2 one where the processor has it. The loops do the same IEEE operations
/// (adds, products, quotients, roots, conversions, comparisons, minima and maxima) on wider
/// registers, in the same order per element: FMA is not enabled with AVX2 (no product and sum
/// are fused), and no sum is reassociated (no -ffast-math), so both give the same bits.
/// Not AVX-512: GCC fuses products and sums with it (AVX-512F has FMA instructions of its
/// own), which changes the last bits. Empty where the compiler or platform has no
/// multi-versioning (then the baseline only).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define FORSENSE3D_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FORSENSE3D_AVX2_CLONES
#endif

namespace forsense3d {

/// `a` where `c`, else `b`, chosen on the bits: GCC turns a choice of floats whose operands it
/// has to compute into a branch where computing them may raise a floating-point exception (a
/// NaN converted, a product, a quotient by 0), and a loop with a branch does not vectorise.
/// Both operands are computed: the one not chosen may be a NaN or an infinity.
inline float ChooseFloat(bool c, float a, float b) {
  uint32_t a_bits = 0, b_bits = 0;
  std::memcpy(&a_bits, &a, sizeof a_bits);
  std::memcpy(&b_bits, &b, sizeof b_bits);
  const uint32_t keep = 0u - static_cast<uint32_t>(c);
  const uint32_t bits = (a_bits & keep) | (b_bits & ~keep);
  float out = 0.0f;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

/// ChooseFloat for doubles.
inline double ChooseDouble(bool c, double a, double b) {
  uint64_t a_bits = 0, b_bits = 0;
  std::memcpy(&a_bits, &a, sizeof a_bits);
  std::memcpy(&b_bits, &b, sizeof b_bits);
  const uint64_t keep = uint64_t{0} - static_cast<uint64_t>(c);
  const uint64_t bits = (a_bits & keep) | (b_bits & ~keep);
  double out = 0.0;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

/// Whether the functions marked FORSENSE3D_AVX2_CLONES run as their AVX2 versions here.
inline bool RunsAvx2Clones() {
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

}  // namespace forsense3d
