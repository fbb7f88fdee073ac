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

}  // namespace

RandomStream::RandomStream(std::uint64_t seed, std::initializer_list<std::uint64_t> indices) {
  // Fold the key through SplitMix64 so (1, 2) and (2, 1) differ, then expand to 256 bits.
  std::uint64_t state = seed;
  std::uint64_t h = SplitMix64(state);
  for (std::uint64_t index : indices) {
    state = h ^ (index + 0x632BE59BD9B4E019ULL);
    h = SplitMix64(state);
  }
  state = h;
  for (auto& word : s_) word = SplitMix64(state);
}

double RandomStream::Normal() { return NormalQuantile(UniformOpen()); }

}  // namespace qocsim::core
