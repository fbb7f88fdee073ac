// qocsim sweep / merge: a sweep spec's work items, locally, as shards, or as a Slurm job array;
// shards merged into the bytes of one run.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "batch/shard.h"
#include "batch/slurm.h"
#include "batch/sweep.h"
#include "core/atomic_file.h"
#include "core/input_file.h"
#include "core/journal.h"
#include "core/resources.h"
#include "render/plot.h"
#include "viz/html_report.h"
#include "viz/sweep_figure.h"

namespace qocsim::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

constexpr const char* kSlurmMarker = ".qocsim-slurm";

struct SweepOptions {
  std::string spec, out, shard;
  int threads = 0;
  bool yes = false, slurm = false, submit = false;
  SlurmOptions slurm_options;
  std::vector<const CLI::Option*> slurm_only;  // refused without --slurm
};

// The merged files into `out` (an output directory, published whole).
core::Status WriteResults(const batch::SweepSpec& spec, const batch::RecordIndex& index,
                          const fs::path& out, const ordered_json& provenance) {
  auto outputs = core::OutputDir::Open(out);
  if (!outputs.ok()) return outputs.error();
  auto summary = batch::WriteSweepResults(
      spec, index, [&](const std::string& name, const std::string& content, bool append) {
        return append ? outputs->Append(name, content) : outputs->Write(name, content);
      });
  if (!summary.ok()) return summary.error();
  if (spec.compute == batch::SweepCompute::kRun) {
    QOCSIM_TRY(outputs->Write("sweep.svg", render::RenderSvg(viz::SweepFigure(spec, *summary))));
  }
  QOCSIM_TRY(outputs->Write("provenance.json", provenance.dump(2) + "\n"));
  return outputs->Publish();
}

std::string SelfPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "qocsim" : self.string();
}

int Slurm(const SweepOptions& o, const batch::SweepSpec& spec) {
  if (auto st = CheckSlurmOptions(o.slurm_options, spec.items()); !st.ok())
    return ReportError(st.error());
  const fs::path dir = fs::absolute(o.out).lexically_normal();
  const std::string id = batch::SweepId(spec);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      return ReportError(core::BadInput("exists and is not a directory", core::AtFlag("--out")));
    if (fs::exists(dir / kSlurmMarker, ec)) {
      auto held = core::ReadInputFile((dir / kSlurmMarker).string(), core::kMiB, "slurm marker");
      if (!held.ok() || held->find(id) == std::string::npos) {
        return ReportError(core::BadInput(
            fmt::format("{} holds the scripts of another sweep: give another --out", dir.string()),
            core::AtFlag("--out")));
      }
    } else if (!fs::is_empty(dir, ec)) {
      return ReportError(core::BadInput(
          fmt::format("{} is not empty and not a qocsim Slurm sweep: give a new directory",
                      dir.string()),
          core::AtFlag("--out")));
    }
  }
  const std::string spec_path = fs::absolute(o.spec).lexically_normal().string();
  const SlurmScripts scripts = MakeSlurmScripts(o.slurm_options, SelfPath(), spec_path,
                                                dir.string(), fs::current_path().string(), id);
  fs::create_directories(dir / "slurm", ec);
  fs::create_directories(dir / "shards", ec);
  if (ec)
    return ReportError(core::BadInput(
        fmt::format("cannot create {}: {}", dir.string(), ec.message()), core::AtFlag("--out")));
  const fs::path array = dir / "slurm" / "array.sbatch", merge = dir / "slurm" / "merge.sbatch";
  for (const auto& st : {core::WriteFileAtomically(array, scripts.array),
                         core::WriteFileAtomically(merge, scripts.merge),
                         core::WriteFileAtomically(
                             dir / kSlurmMarker,
                             ordered_json{{"sweep_id", id}, {"spec", spec_path}}.dump(2) + "\n")}) {
    if (!st.ok()) return ReportError(st.error());
  }
  fs::permissions(array, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  fs::permissions(merge, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
  std::printf("wrote %s (%d tasks, %zu work items) and %s\n", array.c_str(),
              o.slurm_options.array_size, spec.items(), merge.c_str());
  if (!o.submit) {
    std::printf(
        "submit with:\n  jid=$(sbatch --parsable %s)\n  sbatch --dependency=afterok:$jid %s\n"
        "results: %s/results\n",
        array.c_str(), merge.c_str(), dir.c_str());
    return 0;
  }
  auto job = SubmitSbatch(array.string(), {});
  if (!job.ok()) return ReportError(job.error());
  auto merge_job = SubmitSbatch(merge.string(), {"--dependency=afterok:" + *job});
  if (!merge_job.ok()) return ReportError(merge_job.error());
  std::printf(
      "submitted job array %s (%d tasks) and merge job %s (after all succeed); results: "
      "%s/results\n",
      job->c_str(), o.slurm_options.array_size, merge_job->c_str(), dir.c_str());
  return 0;
}

// The spec's size against its max_points and max_core_hours (--yes passes both); returns each
// point's estimated cost.
core::Result<std::vector<double>> CheckSweepBudget(const SweepOptions& o,
                                                   const batch::SweepSpec& s) {
  const batch::SweepSpec* spec = &s;
  if (spec->points() > spec->max_points && !o.yes) {
    return core::BadInput(
        fmt::format("the spec makes {} points ({} work items), above max_points {}: pass --yes, or "
                    "raise max_points in the spec",
                    spec->points(), spec->items(), spec->max_points),
        core::AtFile(o.spec));
  }
  if (o.threads < 0)
    return core::BadInput("must be >= 0 (0: one per core)", core::AtFlag("--threads"));
  auto costs = batch::PointCosts(*spec);
  if (!costs.ok()) return costs.error();
  double core_seconds = 0;
  for (double c : *costs) core_seconds += c * static_cast<double>(spec->runs());
  if (core_seconds > spec->max_core_hours * 3600 && !o.yes) {
    return core::BadInput(
        fmt::format("the spec's {} work items are estimated at {} on one core, above "
                    "max_core_hours {}: pass --yes, or raise max_core_hours in the spec",
                    spec->items(), core::FormatSeconds(core_seconds), spec->max_core_hours),
        core::AtFile(o.spec));
  }
  return costs;
}

int Sweep(const SweepOptions& o) {
  auto spec = batch::LoadSweepSpec(o.spec);
  if (!spec.ok()) return ReportError(spec.error());
  auto costs = CheckSweepBudget(o, *spec);
  if (!costs.ok()) return ReportError(costs.error());
  if (o.slurm) {
    if (!o.shard.empty()) {
      return ReportError(
          core::BadInput("is set by each Slurm task; not with --slurm", core::AtFlag("--shard")));
    }
    return Slurm(o, *spec);
  }
  for (const CLI::Option* opt : o.slurm_only) {
    if (opt->count() > 0)
      return ReportError(core::BadInput("needs --slurm", core::AtFlag(opt->get_name())));
  }
  std::size_t k = 0, n = 1;
  if (!o.shard.empty()) {
    auto shard = batch::ParseShard(o.shard);
    if (!shard.ok()) return ReportError(shard.error());
    std::tie(k, n) = *shard;
  }
  batch::ShardIdentity id;
  id.sweep_id = batch::SweepId(*spec);
  id.version = QOCSIM_VERSION;
  id.base = spec->base;
  id.command_line = viz::CommandLine();
  id.shard = k, id.shards = n, id.items = spec->items();
  if (n == 1) {
    id.last = spec->items();
  } else {
    const batch::ItemRange r = batch::ShardItems(*costs, spec->runs(), k, n);
    id.first = r.first, id.last = r.last;
  }
  const fs::path dir = fs::absolute(o.out).lexically_normal();
  if (auto st = batch::PrepareShardDir(dir, id, *spec); !st.ok()) return ReportError(st.error());
  Note(fmt::format("qocsim sweep: {} points x {} runs; {} items [{}, {}) into {}", spec->points(),
                   spec->runs(), n == 1 ? std::string("all") : fmt::format("shard {}/{}:", k, n),
                   id.first, id.last, dir.string()));
  batch::RecordIndex index;
  std::optional<Progress> progress;
  auto report = [&](std::size_t done, std::size_t total, bool resumed) {
    if (resumed) {
      if (done > 0) {
        Note(fmt::format("qocsim sweep: resuming: {} of {} items already done", done, total));
      }
      progress.emplace("qocsim sweep", "items", done);
    } else {
      progress->Update(done, total);
    }
  };
  if (auto st = batch::RunShard(*spec, id, dir, o.threads, index, report); !st.ok())
    return ReportError(st.error());
  if (n > 1) {
    std::printf(
        "shard %zu/%zu of sweep %s: %zu items done in %s; merge every shard with qocsim "
        "merge DIR... --out DIR\n",
        k, n, id.sweep_id.c_str(), id.last - id.first, dir.c_str());
    return 0;
  }
  const ordered_json provenance = {{"sweep_id", id.sweep_id},
                                   {"command_line", viz::CommandLine()},
                                   {"shards", ordered_json::array({batch::ToJson(id)})}};
  if (auto st = WriteResults(*spec, index, dir / "results", provenance); !st.ok()) {
    return ReportError(st.error());
  }
  std::printf(
      "sweep %s: %zu points, %zu items; wrote %s/results (sweep.csv, sweep.json, points/)\n",
      id.sweep_id.c_str(), spec->points(), spec->items(), dir.c_str());
  return 0;
}

int Merge(const std::vector<std::string>& dirs, const std::string& out) {
  std::vector<batch::ShardIdentity> ids;
  for (const auto& d : dirs) {
    auto id = batch::ReadIdentity(d);
    if (!id.ok()) return ReportError(id.error());
    ids.push_back(*id);
  }
  const batch::ShardIdentity& first = ids.front();
  auto holders = batch::ShardHolders(ids, dirs);
  if (!holders.ok()) return ReportError(holders.error());
  const std::vector<int>& holder = *holders;
  auto spec = batch::ReadShardSpec(dirs[0], first);
  if (!spec.ok()) return ReportError(spec.error());
  batch::RecordIndex index;
  index.at.assign(spec->items(), {-1, {}});
  ordered_json shards = ordered_json::array();
  for (std::size_t k = 0; k < first.shards; ++k) {
    const std::size_t s = static_cast<std::size_t>(holder[k]);
    const batch::ShardIdentity& id = ids[s];
    auto count = batch::IndexJournal(fs::path(dirs[s]) / "journal.jsonl", id.first, id.last, index);
    if (!count.ok()) return ReportError(count.error());
    if (*count != id.last - id.first) {
      return ReportError(core::BadInput(
          fmt::format("shard {}/{} has {} of its {} items: run it again (the same command resumes "
                      "it) before merging",
                      k, first.shards, *count, id.last - id.first),
          core::AtFile(dirs[s])));
    }
    ordered_json j = batch::ToJson(id);
    j["dir"] = fs::absolute(dirs[s]).lexically_normal().string();
    shards.push_back(j);
  }
  const ordered_json provenance = {
      {"sweep_id", first.sweep_id}, {"command_line", viz::CommandLine()}, {"shards", shards}};
  if (auto st = WriteResults(*spec, index, out, provenance); !st.ok())
    return ReportError(st.error());
  std::printf("merged %zu shards of sweep %s (%zu points, %zu items) into %s\n", first.shards,
              first.sweep_id.c_str(), spec->points(), spec->items(), out.c_str());
  return 0;
}

}  // namespace

CommandRunner RegisterSweepCommand(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  app.add_option("spec", o->spec, "Sweep spec (YAML: base scene, axes, seeds, metrics)")
      ->required();
  app.add_option("--out", o->out,
                 "Sweep directory: journal, then results/ (a shard: its journal only; --slurm: "
                 "the scripts, shards/ and results/)")
      ->required();
  app.add_option("--shard", o->shard, "Run only shard K of N (0 <= K < N), e.g. 2/8");
  app.add_option("--threads", o->threads, "Worker threads (0: one per core)");
  app.add_flag("--yes", o->yes,
               "Run a spec with more points than its max_points or more work than its "
               "max_core_hours");
  app.add_flag("--slurm", o->slurm, "Write a Slurm job array (one shard per task) and merge job");
  o->slurm_only = {
      app.add_option("--partition", o->slurm_options.partition, "--slurm: the partition"),
      app.add_option("--time", o->slurm_options.time,
                     "--slurm: each task's time limit (Slurm's format, default 1:00:00)"),
      app.add_option("--cpus", o->slurm_options.cpus, "--slurm: CPUs (threads) per task"),
      app.add_option("--array-size", o->slurm_options.array_size,
                     "--slurm: tasks (shards), default 4"),
      app.add_flag("--submit", o->submit, "--slurm: submit both jobs with sbatch")};
  return [o] { return Sweep(*o); };
}

CommandRunner RegisterMergeCommand(CLI::App& app) {
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  app.add_option("dirs", *dirs, "Every shard's directory")->required();
  app.add_option("--out", *out, "Output directory of the merged results")->required();
  return [dirs, out] { return Merge(*dirs, *out); };
}

}  // namespace qocsim::app
