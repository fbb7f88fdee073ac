// qocsim benchmark: the benchmark suite against its reference, one verdict per benchmark.
#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "batch/benchmark.h"
#include "core/atomic_file.h"
#include "core/parallel.h"
#include "render/plot.h"
#include "viz/benchmark_report.h"

namespace qocsim::app {
namespace {

constexpr int kExitRegressed = 1;

struct BenchmarkOptions {
  std::string suite_file = "assets/benchmarks/suite.yaml";
  std::string reference = "";  // default: reference.json beside the suite
  std::string suite = "quick";
  std::string only;
  std::string out = "out/benchmark";
  std::string write_reference;  // regenerate: the results as a reference file
  int threads = 0;
};

// One line per benchmark (and one per regressed metric); returns how many regressed.
std::size_t PrintVerdicts(const std::vector<batch::BenchmarkVerdict>& verdicts,
                          const std::string& out) {
  std::size_t regressed = 0;
  for (const auto& v : verdicts) {
    std::printf("%-36s %-9s real-time x%.4g (%.3gx the reference's)\n", v.result.name.c_str(),
                v.regressed ? "REGRESSED" : "ok", v.result.real_time_factor, v.rtf_ratio);
    for (const auto& m : v.metrics) {
      if (m.regressed) {
        std::printf("  %s: %.6g, reference %.6g +- %.2g (tolerance %.2g)\n", m.metric.c_str(),
                    m.now.mean, m.reference.mean, m.reference.ci95, m.tolerance);
      }
    }
    regressed += v.regressed ? 1 : 0;
  }
  std::printf(
      "%zu of %zu benchmarks regressed; wrote %s/benchmark.md, benchmark.json, benchmark.html\n",
      regressed, verdicts.size(), out.c_str());
  return regressed;
}

int RunBenchmarkCommand(const BenchmarkOptions& o) {
  if (o.threads < 0) return ReportError(core::BadInput("must be >= 0", core::AtFlag("--threads")));
  auto suite = batch::LoadBenchmarkSuite(o.suite_file);
  if (!suite.ok()) return ReportError(suite.error());
  auto selected = batch::SelectBenchmarks(*suite, o.suite, o.only);
  if (!selected.ok()) return ReportError(selected.error());
  const std::string reference_path =
      !o.reference.empty()
          ? o.reference
          : (std::filesystem::path(o.suite_file).parent_path() / "reference.json").string();
  // A new reference is written from scratch; otherwise the reference must match the suite.
  batch::BenchmarkReference reference;
  if (o.write_reference.empty()) {
    auto loaded = batch::LoadBenchmarkReference(reference_path, *suite);
    if (!loaded.ok()) return ReportError(loaded.error());
    reference = std::move(*loaded);
  } else if (auto st = core::CheckOutputFile(o.write_reference, "--write-reference"); !st.ok()) {
    return ReportError(st.error());
  }
  std::optional<core::OutputDir> outputs;  // a new reference is the one output
  if (o.write_reference.empty()) {
    auto opened = core::OutputDir::Open(o.out);
    if (!opened.ok()) return ReportError(opened.error());
    outputs.emplace(std::move(*opened));
  }

  std::size_t total = 0, done = 0;
  for (const batch::Benchmark* b : *selected) total += static_cast<std::size_t>(b->seeds);
  Progress progress("qocsim benchmark", "runs");
  std::vector<batch::BenchmarkResult> results;
  std::vector<batch::BenchmarkVerdict> verdicts;
  for (const batch::Benchmark* b : *selected) {
    auto r = batch::RunBenchmark(*b, static_cast<unsigned>(o.threads),
                                 [&] { progress.Update(++done, total); });
    if (!r.ok())
      return ReportError(core::Error{r.error().code,
                                     fmt::format("{}: {}", b->name, r.error().What()), b->where,
                                     core::WhereKind::kFile});
    if (o.write_reference.empty())
      verdicts.push_back(batch::Compare(*r, reference.results[b->name]));
    results.push_back(std::move(*r));
  }
  const std::string machine = batch::DescribeMachine();
  if (!o.write_reference.empty()) {
    if (results.size() != suite->benchmarks.size()) {
      std::fprintf(stderr,
                   "qocsim benchmark: note: the reference holds only the benchmarks run (%zu of "
                   "%zu); a reference for the suite needs --suite full\n",
                   results.size(), suite->benchmarks.size());
    }
    if (auto st = core::WriteFileAtomically(o.write_reference,
                                            batch::BenchmarkReferenceJson(results, machine));
        !st.ok()) {
      return ReportError(st.error());
    }
    std::printf("wrote the reference %s (%zu benchmarks)\n", o.write_reference.c_str(),
                results.size());
    return 0;
  }
  const std::string markdown = batch::BenchmarkMarkdown(verdicts, reference, machine);
  const std::string title =
      o.only.empty() ? fmt::format("the {} suite", o.suite) : fmt::format("benchmark {}", o.only);
  for (const auto& st :
       {outputs->Write("benchmark.json", batch::BenchmarkJson(verdicts, reference, machine)),
        outputs->Write("benchmark.md", markdown),
        outputs->Write("benchmark.html", viz::BenchmarkHtml(verdicts, title, markdown))}) {
    if (!st.ok()) return ReportError(st.error());
  }
  if (auto st = outputs->Publish(); !st.ok()) return ReportError(st.error());
  const std::size_t regressed = PrintVerdicts(verdicts, o.out);
  return regressed > 0 ? kExitRegressed : 0;
}

}  // namespace

CommandRunner RegisterBenchmarkCommand(CLI::App& app) {
  auto o = std::make_shared<BenchmarkOptions>();
  app.add_option("--suite", o->suite, "quick (each benchmark < 5 s on 2 cores) or full")
      ->capture_default_str();
  app.add_option("--only", o->only, "Run this benchmark alone");
  app.add_option("--out", o->out, "Output directory (benchmark.md, benchmark.json, benchmark.html)")
      ->capture_default_str();
  app.add_option("--suite-file", o->suite_file, "The suite")->capture_default_str();
  app.add_option("--reference", o->reference,
                 "The reference results (default: reference.json beside the suite file)");
  app.add_option("--write-reference", o->write_reference,
                 "Write the results as a new reference file instead of comparing (a changed "
                 "reference is a reviewed commit)");
  app.add_option("--threads", o->threads, "Worker threads (0: one per core); results do not change")
      ->capture_default_str();
  return [o] { return RunBenchmarkCommand(*o); };
}

}  // namespace qocsim::app
