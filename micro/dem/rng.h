// A small, portable, deterministic random number generator (SplitMix64).
// std::uniform_real_distribution is implementation-defined, so samples drawn
// with it would differ between standard libraries; this one does not.
#pragma once

#include <cmath>
#include <cstdint>

namespace mhbs::micro::dem
{
  class Rng
  {
  public:
    explicit Rng(std::uint64_t seed)
      : state_(seed)
    {}

    std::uint64_t next()
    {
      std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
      z               = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z               = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      return z ^ (z >> 31);
    }
    /// Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }
    /// Standard normal by Box–Muller (one of the pair; 1 − u keeps the log finite).
    double normal()
    {
      const double u = 1.0 - uniform(), v = uniform();
      return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * 3.141592653589793 * v);
    }
    /// Uniform integer in [0, n).
    std::uint64_t below(std::uint64_t n) { return next() % n; }

  private:
    std::uint64_t state_;
  };
} // namespace mhbs::micro::dem
