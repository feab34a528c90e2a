// A seeded random source whose streams are identical on every platform and standard library
// (std::normal_distribution is not), so that a seed always gives the same synthetic capture.
#pragma once

#include <cstdint>

namespace forsense3d {

class Random {
 public:
  explicit Random(uint64_t seed);

  uint64_t NextU64();                                     ///< splitmix64-seeded xoshiro256**
  double Uniform();                                       ///< in [0, 1)
  double Uniform(double lo, double hi);                   ///< in [lo, hi)
  double Normal(double mean = 0.0, double stddev = 1.0);  ///< Box-Muller
  bool Bernoulli(double p) { return Uniform() < p; }
  /// A new, independent stream derived from this one's seed and `stream_id`.
  static Random Derived(uint64_t seed, uint64_t stream_id);

 private:
  uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace forsense3d
