#pragma once
// Internal to control/: a robot's state in the exact recursions, per coordinate: position, the
// edge's last received position, the command in effect in S slots, the running integral of
// position, and the position at t = 0: K = S + 4 components. The command sits in slot m while
// its robot has missed the last m periods in a row (on_loss timeout W: S = W + 1 slots, and a
// miss in the last slot expires it; hold and zero: one slot). A miss moves it on one slot,
// whatever the other robots do, so the state stays linear with coefficients drawn from the
// robot's own period alone (docs/model.md §7).
#include <type_traits>
#include <utility>

#include "control/consensus.h"
#include "control/moments.h"

namespace qocsim::control::slots {

inline constexpr int kY = 0, kH = 1, kC = 2;  // kC: the first command slot
template <int K>
inline constexpr int kI = K - 2;
template <int K>
inline constexpr int kY0 = K - 1;
template <int K>
inline constexpr int kSlots = K - 4;

// The components of this controller's robot state.
inline int Components(const ConsensusConfig& c) {
  const bool timeout = c.on_loss.mode == OnLossConfig::Mode::kTimeout;
  return 5 + (timeout ? c.on_loss.timeout_periods : 0);
}

// What a miss keeps of the command in slot m of S: all but the last slot move on; the last one
// stays under hold and expires otherwise (zero, timeout).
inline double KeptOnMiss(int m, int slots, double hold) { return m + 1 < slots ? 1.0 : hold; }

// Calls f with std::integral_constant<int, K> for `components` (5 up to the longest timeout the
// forms are built for: CheckExactCovers refuses the rest first).
template <int K = 5, typename F>
auto WithComponents(int components, F&& f) {
  if constexpr (K == kMaxExactTimeoutPeriods + 5) {
    return f(std::integral_constant<int, K>{});
  } else {
    if (components == K) return f(std::integral_constant<int, K>{});
    return WithComponents<K + 1>(components, std::forward<F>(f));
  }
}

}  // namespace qocsim::control::slots
