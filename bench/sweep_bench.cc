// The sweep's cost against the same work done directly, in one run (docs/performance.md).
//  1. Overhead per item: 24 closed-loop items of the paper's d1 scene (80 ideal robots, 2 s,
//     its 300-run QoC table and slot plan; about 25 ms each), on one thread, run (a) directly:
//     scene loaded with the item's overrides, compiled, run, fleet metrics made; and (b) as the
//     sweep does: RunSweepItem, each record appended to a durable journal (fdatasync), then the
//     merge writing sweep.csv and every point's files. Alternating, best of 5 each; the journal
//     and merge are also timed alone (their share of the direct work).
//  2. A 1000-point table sweep (exact tables, one per gain), merged; peak RSS against a
//     100-point one: results are streamed to disk, so memory does not grow with the points.
// Prints CSV: what,items,seconds,per_item_ms,ratio_or_rss_mib
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "batch/sweep.h"
#include "bench/bench_csv.h"
#include "core/atomic_file.h"
#include "core/input_file.h"
#include "core/journal.h"
#include "core/resources.h"
#include "sim/experiment.h"
#include "sim/run_io.h"

namespace {
using namespace qocsim;
namespace fs = std::filesystem;

double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

batch::SweepSpec Spec(const fs::path& dir, const std::string& text) {
  const fs::path p = dir / "spec.yaml";
  std::ofstream(p) << text;
  auto spec = batch::LoadSweepSpec(p.string());
  if (!spec.ok()) {
    std::fprintf(stderr, "%s\n", spec.error().What().c_str());
    std::exit(1);
  }
  return *spec;
}

void Direct(const batch::SweepSpec& spec) {
  for (std::size_t i = 0; i < spec.items(); ++i) {
    auto scene = sim::LoadScene(spec.base, spec.ItemOverrides(i));
    scene->scenario.table.threads = 1;
    auto experiment = sim::CompileExperiment(*scene, sim::Stage::kLoop);
    auto result = sim::RunExperiment(*experiment, scene->robots.model, scene->seed());
    volatile std::size_t keep = sim::FleetMetrics(*experiment, *result).size();
    (void)keep;
  }
}

// The sweep's own bookkeeping, timed apart: the journal's appends and the merge.
struct Bookkeeping {
  double journal = 0, merge = 0;
};

// The sweep's path for every item, then its merge into `out`.
Bookkeeping ThroughSweep(const batch::SweepSpec& spec, const fs::path& work) {
  Bookkeeping b;
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path journal_path = work / "journal.jsonl";
  std::vector<core::RecordSpan> spans(spec.items());
  {
    auto opened = core::Journal::Open(journal_path);
    core::Journal& journal = *opened;
    for (std::size_t i = 0; i < spec.items(); ++i) {
      const std::string record = *batch::RunSweepItem(spec, i);
      b.journal += Seconds([&] {
        if (!journal.Append(record).ok()) std::exit(1);
      });
    }
    b.journal += Seconds([&] {
      if (!journal.Sync().ok()) std::exit(1);
    });
  }
  const auto merge_start = std::chrono::steady_clock::now();
  (void)core::ForEachRecord(journal_path, [&](std::string_view r, core::RecordSpan s) {
    spans[*batch::RecordItem(r)] = s;
    return core::Status(core::Ok{});
  });
  auto opened = core::OutputDir::Open(work / "results");
  core::OutputDir& out = *opened;
  const auto st = batch::WriteSweepResults(
      spec, [&](std::size_t i) { return core::ReadRecord(journal_path, spans[i]); },
      [&](const std::string& n, const std::string& c, bool append) {
        return append ? out.Append(n, c) : out.Write(n, c);
      });
  if (!st.ok() || !out.Publish().ok()) std::exit(1);
  b.merge = std::chrono::duration<double>(std::chrono::steady_clock::now() - merge_start).count();
  return b;
}

double PeakRssMib() { return core::PeakResidentBytes() / static_cast<double>(core::kMiB); }

}  // namespace

int main(int argc, char** argv) {
  const std::string source = argc > 1 ? argv[1] : QOCSIM_SOURCE_DIR;
  const fs::path dir =
      fs::temp_directory_path() / ("qocsim_sweep_bench_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string base = "base: " + source + "/assets/scenes/paper_d1.yaml\n";
  struct Row {
    std::string what;
    std::size_t items;
    double seconds, last;  // last: a ratio to the direct work, or the peak RSS in MiB
  };
  using bench::Rounded, core::CellKind;
  const core::Columns<Row> columns = {
      {"what", "", CellKind::kText, "", [](const Row& r) { return core::Cell(r.what); }},
      {"items", "", CellKind::kInteger, "", [](const Row& r) { return core::Integer(r.items); }},
      {"seconds", "s", CellKind::kNumber, "", [](const Row& r) { return Rounded(r.seconds, 4); }},
      {"per_item_ms", "ms", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(1e3 * r.seconds / static_cast<double>(r.items), 3); }},
      {"ratio_or_rss_mib", "", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.last, 4); }},
  };
  bench::PrintHeader(columns);
  // Items of about 40 ms (the scene as shipped) and of about 10 ms (a shorter run and table).
  for (const char* set : {"", "set: {simulation.horizon: 0.5s, scheduler.table_runs: 40}\n"}) {
    const batch::SweepSpec runs =
        Spec(dir, base + set +
                      "axes:\n  - key: controller.kappa\n    values: [0.75, 1.0, 1.25]\n"
                      "seeds: {from: 1, count: 8}\n");
    // Best of 5, the order alternating (this machine's wall times drift by 10-20% between runs).
    double direct = 1e300, sweep = 1e300, bookkeeping = 1e300, journal = 1e300, merge = 1e300;
    for (int rep = 0; rep < 10; ++rep) {
      if (rep % 2 == 0) {
        direct = std::min(direct, Seconds([&] { Direct(runs); }));
      } else {
        Bookkeeping b;
        sweep = std::min(sweep, Seconds([&] { b = ThroughSweep(runs, dir / "runs"); }));
        bookkeeping = std::min(bookkeeping, b.journal + b.merge);
        journal = std::min(journal, b.journal), merge = std::min(merge, b.merge);
      }
    }
    const auto n = static_cast<double>(runs.items());
    const std::string tag = fmt::format("{:.0f}ms", 1e3 * direct / n);
    auto row = [&](const char* what, double s, double ratio) {
      bench::PrintRow(columns, Row{fmt::format("{}_{}", what, tag), runs.items(), s, ratio});
    };
    row("direct_items", direct, 1);
    row("sweep_items", sweep, sweep / direct);
    // The journal and the merge timed alone: the sweep's own share of the direct work.
    row("sweep_bookkeeping", bookkeeping, bookkeeping / direct);
    row("sweep_journal", journal, journal / direct);
    row("sweep_merge", merge, merge / direct);
  }
  for (int points : {100, 1000}) {
    const batch::SweepSpec table =
        Spec(dir, base + fmt::format("compute: table\naxes:\n  - key: controller.kappa\n    range: "
                                     "{{from: 0.01, to: {}, step: 0.01}}\n",
                                     0.01 * points));
    const double t = Seconds([&] { ThroughSweep(table, dir / "table"); });
    bench::PrintRow(columns, Row{"table_sweep_points", table.items(), t, PeakRssMib()});
  }
  fs::remove_all(dir);
  return 0;
}
