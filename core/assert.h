#pragma once
// QOCSIM_ASSERT: checked in debug builds only. QOCSIM_DEMAND: always checked.
// Both abort with the condition and location: they guard invariants, not user input.
#include <cstdio>
#include <cstdlib>

namespace qocsim::core {
[[noreturn]] inline void AssertionFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "qocsim: internal error: %s failed at %s:%d\n", cond, file, line);
  std::abort();
}
}  // namespace qocsim::core

#define QOCSIM_DEMAND(cond) \
  ((cond) ? (void)0 : ::qocsim::core::AssertionFailed(#cond, __FILE__, __LINE__))
#ifdef NDEBUG
#define QOCSIM_ASSERT(cond) ((void)0)
#else
#define QOCSIM_ASSERT(cond) QOCSIM_DEMAND(cond)
#endif
