#pragma once
// ParallelFor: runs body(i) for i in [0, count) on `threads` workers taking indices from a shared
// counter. Results must be written to slots indexed by i, so the outcome never depends on which
// worker ran which index.
#include <cstddef>
#include <functional>

namespace qocsim::core {

// An exception from body or on_done (a cancelled progress report) stops the loop: the workers
// take no further index, and the first exception is rethrown to the caller once they joined.
// threads == 0 means one per hardware core; more than the cores are capped to them. on_done
// (optional) is called, serialised, after each index completes with the number completed so far
// (for progress reports).
void ParallelFor(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& body,
                 const std::function<void(std::size_t)>& on_done = {});

// The cores this process may run on (its CPU affinity mask), at least 1.
unsigned DefaultThreadCount();

}  // namespace qocsim::core
