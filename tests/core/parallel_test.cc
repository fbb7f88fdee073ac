// core/parallel.h: every index once, whatever the thread count; the default thread count is the
// cores the process may run on.
#include "core/parallel.h"

#include <gtest/gtest.h>
#include <sched.h>

#include <atomic>
#include <vector>

namespace qocsim::core {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceAndCountsEachCompletion) {
  for (unsigned threads : {0u, 1u, 2u, 64u}) {
    std::vector<std::atomic<int>> hits(1000);
    std::size_t last_done = 0;
    ParallelFor(
        hits.size(), threads, [&](std::size_t i) { ++hits[i]; },
        [&](std::size_t done) { last_done = done; });
    for (const auto& h : hits) ASSERT_EQ(h.load(), 1) << threads;
    EXPECT_EQ(last_done, hits.size()) << threads;
  }
}

// Under `taskset -c 0` (or a one-core Slurm allocation) the machine's core count would
// oversubscribe the one core the process has.
TEST(ParallelFor, DefaultThreadsFollowTheAffinityMask) {
  cpu_set_t saved;
  ASSERT_EQ(sched_getaffinity(0, sizeof(saved), &saved), 0);
  EXPECT_EQ(DefaultThreadCount(), static_cast<unsigned>(CPU_COUNT(&saved)));
  cpu_set_t one;
  CPU_ZERO(&one);
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &saved)) {
      CPU_SET(c, &one);
      break;
    }
  }
  ASSERT_EQ(sched_setaffinity(0, sizeof(one), &one), 0);
  EXPECT_EQ(DefaultThreadCount(), 1u);
  ASSERT_EQ(sched_setaffinity(0, sizeof(saved), &saved), 0);
}

}  // namespace
}  // namespace qocsim::core
