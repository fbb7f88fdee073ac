#pragma once
// The one Monte-Carlo driver: `points` x `runs` independent work items on a thread pool, each a
// pure function of (point, run), with results in item order whatever the thread count; and the
// one estimate of a mean with its 95% confidence interval. The QoC table, the plan evaluation
// and the physical-effects ablation all run through it.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "core/parallel.h"
#include "core/random.h"

namespace qocsim::control {

// Stream labels: position draws, loop-outcome draws and headings never share a stream.
inline constexpr std::uint64_t kLayoutStream = 0x4C41594F5554ULL;  // "LAYOUT"
inline constexpr std::uint64_t kLoopStream = 0x4C4F4F50ULL;        // "LOOP"

// The layout of run r depends on (seed, r) only: every point of a table, every scheme of an
// evaluation and every level of an ablation sees the same layouts (common random numbers).
inline core::RandomStream LayoutStream(std::uint64_t seed, std::uint64_t run) {
  return core::RandomStream(seed, {kLayoutStream, run});
}

using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

// results[point * runs + run] = run_one(point, run). `threads` 0: one per core.
template <typename Sample>
std::vector<Sample> RunMonteCarlo(std::size_t points, std::size_t runs, unsigned threads,
                                  const std::function<Sample(std::size_t, std::size_t)>& run_one,
                                  const ProgressFn& progress = {}) {
  const std::size_t total = points * runs;
  std::vector<Sample> results(total);
  core::ParallelFor(
      total, threads, [&](std::size_t item) { results[item] = run_one(item / runs, item % runs); },
      [&](std::size_t done) {
        if (progress) progress(done, total);
      });
  return results;
}

// Mean of independent samples and the half-width of its 95% confidence interval
// (1.96 s / sqrt(R), normal approximation; NaN for fewer than two samples).
struct Estimate {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double ci95 = std::numeric_limits<double>::quiet_NaN();
  std::size_t samples = 0;
};
Estimate EstimateMean(const std::vector<double>& samples);

// The ratio of means sum(a) / sum(b) of paired samples and its 95% CI (the delta method: the CI
// of the mean of (a_r - R b_r) / mean(b)).
Estimate EstimateRatio(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace qocsim::control
