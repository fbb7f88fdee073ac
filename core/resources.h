#pragma once
// Resource bounds derived from the work a command is asked for: its memory and time are
// estimated from its parameters before anything is allocated, and work above the stated limits
// is refused (exit 2) unless --force raises them. The estimates are coarse (the costs per unit
// of work are measured on the reference machine, docs/performance.md); their purpose is to
// refuse the absurd (a 10^7 s horizon, 10^6 table points) at once instead of running out of
// memory hours later.
#include <string>

#include "core/result.h"

namespace qocsim::core {

// What a qocsim process holds before any work (the binary and its libraries; OSMesa is loaded
// on first use): measured 16 MiB for `qocsim --version`, 18 MiB for a small table, and a few
// more where Bullet worlds are built (studies). Once per process, not per piece of work, and
// negligible beside the limits, so the checks leave it out; PeakBytes adds it to compare with a
// measured peak RSS.
inline constexpr double kProcessBaseBytes = 24.0 * 1024 * 1024;

struct WorkEstimate {
  double bytes = 0;    // peak memory of the results held (kProcessBaseBytes not included)
  double seconds = 0;  // wall time on one core
  std::string what;    // the work, e.g. "80 robots x 200 periods x 2 runs"
  std::string field;   // the parameter that drives it, named in the refusal (e.g. "--runs")
};

struct ResourceLimits {
  double bytes;    // 3/4 of the physical memory
  double seconds;  // 12 h
};
ResourceLimits DefaultLimits();

// Two pieces of work done one after the other, their results held together.
WorkEstimate Combine(const WorkEstimate& a, const WorkEstimate& b);

// The peak resident memory a process doing `estimate` reaches: its bytes and the base.
inline double PeakBytes(const WorkEstimate& estimate) { return estimate.bytes + kProcessBaseBytes; }

// Refuses an estimate above the limits (exit 2): the error is at `where` (a flag, or a scene's
// file:line) and names the field, the estimate, the limit and --force.
Status CheckResources(const WorkEstimate& estimate, bool force, const Where& where,
                      const ResourceLimits& limits = DefaultLimits());

// The process's peak resident memory [bytes] since the last ResetPeakResident (else since it
// started): Linux's VmHWM, getrusage's maximum elsewhere.
double PeakResidentBytes();
// Starts a new peak from the current resident set, so that the next PeakResidentBytes is one
// piece of work's (Linux: /proc/self/clear_refs). False where the kernel does not allow it: the
// peak then stays the process's.
bool ResetPeakResident();

std::string FormatBytes(double bytes);
std::string FormatSeconds(double seconds);

}  // namespace qocsim::core
