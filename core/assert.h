#pragma once
// QOCSIM_DEMAND: always checked. It aborts with the condition and location: it guards
// invariants, not user input.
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
