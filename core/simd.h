#pragma once
// Eight-lane double vectors (GCC vector extensions). The compiler lowers them to whatever the
// target has (one AVX-512 op, two AVX2 ops, four SSE2 ops); element-wise IEEE arithmetic gives
// the same bits on every target, so kernels built on these stay reproducible.
#include <cstdint>
#include <cstring>

namespace qocsim::core::simd {

inline constexpr int kLanes = 8;

typedef double F64x8 __attribute__((vector_size(64)));
typedef std::int64_t I64x8 __attribute__((vector_size(64)));
typedef std::uint64_t U64x8 __attribute__((vector_size(64)));

inline F64x8 Load(const double* p) {
  F64x8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store(double* p, F64x8 v) { std::memcpy(p, &v, sizeof v); }
inline F64x8 Splat(double x) { return F64x8{} + x; }
// Fixed-order horizontal sum: ((0+1)+(2+3))+((4+5)+(6+7)).
inline double Sum(F64x8 v) {
  return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7]));
}
// Rounds n up to a whole number of lanes.
constexpr int Padded(int n) { return (n + kLanes - 1) / kLanes * kLanes; }

}  // namespace qocsim::core::simd

// Builds a function for AVX-512, AVX2 and baseline x86-64 and picks one at load time (GCC; not
// under the sanitizers: clang's build rejects the clones' vector ABI, and ThreadSanitizer's
// instrumented resolvers run before its runtime is up and crash at load time).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define QOCSIM_NO_SIMD_CLONES
#endif
#endif
#if defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__) && \
    !defined(QOCSIM_NO_SIMD_CLONES) && !defined(__clang__)
#define QOCSIM_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define QOCSIM_SIMD_CLONES
#endif
