#include "core/random.h"

#include <cmath>

#include "core/special.h"

namespace qocsim::core {
namespace {

std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Folds a key through SplitMix64 so (1, 2) and (2, 1) differ; `extra` (if >= 0) is one more
// index (the lane of RandomLanes). Returns the SplitMix64 state that expands to 256 bits.
template <typename Indices>
std::uint64_t FoldKey(std::uint64_t seed, const Indices& indices, long extra = -1) {
  std::uint64_t state = seed;
  std::uint64_t h = SplitMix64(state);
  auto fold = [&](std::uint64_t index) {
    state = h ^ (index + 0x632BE59BD9B4E019ULL);
    h = SplitMix64(state);
  };
  for (std::uint64_t index : indices) fold(index);
  if (extra >= 0) fold(static_cast<std::uint64_t>(extra));
  return h;
}

}  // namespace

RandomStream::RandomStream(std::uint64_t seed, std::initializer_list<std::uint64_t> indices) {
  std::uint64_t state = FoldKey(seed, indices);
  for (auto& word : s_) word = SplitMix64(state);
}

double RandomStream::Normal() { return NormalQuantile(UniformOpen()); }

}  // namespace qocsim::core

#include <cstring>

#include "core/simd.h"

namespace qocsim::core {

RandomLanes::RandomLanes(std::uint64_t seed, std::initializer_list<std::uint64_t> indices) {
  for (int lane = 0; lane < 8; ++lane) {  // lane l is the stream (seed, indices..., l)
    std::uint64_t state = FoldKey(seed, indices, lane);
    for (auto& word : s_) word[lane] = SplitMix64(state);
  }
}

QOCSIM_SIMD_CLONES void RandomLanes::NextUniforms(double* out) {
  using simd::U64x8;
  U64x8 s0, s1, s2, s3;
  std::memcpy(&s0, s_[0], sizeof s0);
  std::memcpy(&s1, s_[1], sizeof s1);
  std::memcpy(&s2, s_[2], sizeof s2);
  std::memcpy(&s3, s_[3], sizeof s3);
  const U64x8 sum = s0 + s3;
  const U64x8 result = ((sum << 23) | (sum >> 41)) + s0;
  const U64x8 t = s1 << 17;
  s2 ^= s0;
  s3 ^= s1;
  s1 ^= s2;
  s0 ^= s3;
  s2 ^= t;
  s3 = (s3 << 45) | (s3 >> 19);
  std::memcpy(s_[0], &s0, sizeof s0);
  std::memcpy(s_[1], &s1, sizeof s1);
  std::memcpy(s_[2], &s2, sizeof s2);
  std::memcpy(s_[3], &s3, sizeof s3);
  // 52 bits into the mantissa of a double in [1, 2), minus 1: exact, no int->float conversion.
  const U64x8 bits = (result >> 12) | 0x3FF0000000000000ULL;
  simd::F64x8 u;
  std::memcpy(&u, &bits, sizeof u);
  u -= 1.0;
  std::memcpy(out, &u, sizeof u);
}

}  // namespace qocsim::core
