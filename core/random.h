#pragma once
// Seeded random streams addressed by a key (seed, i, j, ...): a run's randomness depends only on
// its key, never on which thread ran it or in which order (as ns-3's run/stream numbers).
// Generator: xoshiro256++ (Blackman & Vigna), seeded by SplitMix64 over the hashed key.
#include <cstdint>
#include <initializer_list>

namespace qocsim::core {

class RandomStream {
 public:
  // The stream for key (seed, indices...). Different keys give independent streams.
  RandomStream(std::uint64_t seed, std::initializer_list<std::uint64_t> indices);

  std::uint64_t NextU64() {
    const std::uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform on [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  // Uniform on [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform on (0, 1): safe for logarithms and quantile functions.
  double UniformOpen() { return (static_cast<double>(NextU64() >> 11) + 0.5) * 0x1.0p-53; }
  // Standard normal by inversion (deterministic across standard libraries).
  double Normal();

 private:
  static constexpr std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace qocsim::core

namespace qocsim::core {

// Eight independent xoshiro256++ streams advanced together: eight uniforms per call at the cost
// of about one, for the Monte-Carlo kernels. Lane l is the stream (seed, indices..., l).
class RandomLanes {
 public:
  RandomLanes(std::uint64_t seed, std::initializer_list<std::uint64_t> indices);
  // Eight uniforms on [0, 1) with 52 random bits each, written to out[0..7].
  void NextUniforms(double* out);

 private:
  std::uint64_t s_[4][8];
};

}  // namespace qocsim::core
