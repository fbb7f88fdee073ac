#pragma once
// The benchmark suite (assets/benchmarks/, described in assets/benchmarks/README.md): fixed scenes,
// each run over a stated number of seeds, their fleet metrics with 95% CIs compared with a
// reference in the repository. A difference beyond the combined uncertainty of the two is a
// regression; inside it is noise. Performance is reported as ratios to the reference, never judged:
// it depends on the machine.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/result.h"

namespace qocsim::batch {

struct Benchmark {
  std::string name;
  std::string purpose;
  std::string scene;                                     // absolute
  std::vector<std::pair<std::string, std::string>> set;  // scene overrides
  int seeds = 5;                                         // seeds 1..seeds
  bool quick = false;                                    // in the quick suite (all are in full)
  std::vector<std::string> metrics;                      // fleet metrics (SweepMetricNames)
  std::string where;                                     // suite.yaml:line
};

struct BenchmarkSuite {
  std::string path;
  std::vector<Benchmark> benchmarks;  // in file order
};

// Reads suite.yaml: every scene loaded with its overrides, every metric known. Errors name the
// key with path:line.
core::Result<BenchmarkSuite> LoadBenchmarkSuite(const std::string& path);
// The benchmarks of suite "quick" or "full", or only `only` (a name of the suite file).
core::Result<std::vector<const Benchmark*>> SelectBenchmarks(const BenchmarkSuite& suite,
                                                             const std::string& suite_name,
                                                             const std::string& only);

// A mean with its 95% CI half-width over the seeds; NaN mean: undefined (a diverged run).
struct Measured {
  double mean = 0, ci95 = 0;
};

struct BenchmarkResult {
  std::string name;
  int seeds = 0, robots = 0;
  std::map<std::string, Measured> metrics;  // the benchmark's metrics and plan_objective
  // Performance: simulated over wall-clock time, wall-clock per robot and control period, the
  // peak resident memory while it ran (the process's where the kernel cannot reset the peak).
  double real_time_factor = 0, us_per_robot_period = 0, peak_rss_mib = 0;
};

// Runs one benchmark's seeds on `threads` workers (results do not depend on them).
// `progress(done)` after each seed.
core::Result<BenchmarkResult> RunBenchmark(const Benchmark& benchmark, unsigned threads,
                                           const std::function<void()>& progress = {});

// The reference file: per benchmark its metrics and performance, and the machine it was
// measured on. Checked against the suite: every benchmark of the suite with exactly its metrics.
struct BenchmarkReference {
  std::string machine, qocsim_version;
  std::map<std::string, BenchmarkResult> results;
};
core::Result<BenchmarkReference> LoadBenchmarkReference(const std::string& path,
                                                        const BenchmarkSuite& suite);
std::string BenchmarkReferenceJson(const std::vector<BenchmarkResult>& results,
                                   const std::string& machine);

// One metric against its reference.
struct MetricVerdict {
  std::string metric;
  Measured now, reference;
  double tolerance = 0;    // sqrt(ci^2 + ci_ref^2), or 1e-9 relative when both are exact
  bool regressed = false;  // Deviation() > 1
  // |now - reference| in tolerances: 0 when both are undefined (NaN), infinite when one is.
  double Deviation() const;
};
struct BenchmarkVerdict {
  BenchmarkResult result;
  std::vector<MetricVerdict> metrics;
  bool regressed = false;
  double rtf_ratio = 0, time_ratio = 0;  // now / reference
};
BenchmarkVerdict Compare(const BenchmarkResult& now, const BenchmarkResult& reference);

// benchmark.json and benchmark.md: one verdict per benchmark, the metrics beside their
// references, the performance ratios, the machine of the reference and of this run.
std::string BenchmarkJson(const std::vector<BenchmarkVerdict>& verdicts,
                          const BenchmarkReference& reference, const std::string& machine);
std::string BenchmarkMarkdown(const std::vector<BenchmarkVerdict>& verdicts,
                              const BenchmarkReference& reference, const std::string& machine);

// "model name, cores, memory" of this machine (/proc).
std::string DescribeMachine();

}  // namespace qocsim::batch
