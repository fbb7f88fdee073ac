// qocsim sweep / merge: a sweep spec's work items, locally, as shards, or as a Slurm job array;
// shards merged into the bytes of one run.
#include <fmt/format.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "batch/shard.h"
#include "batch/slurm.h"
#include "batch/sweep.h"
#include "core/atomic_file.h"
#include "core/resources.h"
#include "render/plot.h"
#include "viz/html_report.h"
#include "viz/sweep_figure.h"

namespace qocsim::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

struct SweepOptions {
  std::string spec, out, shard;
  int threads = 0;
  bool yes = false, slurm = false, submit = false;
  batch::SlurmOptions slurm_options;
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
  if (auto st = batch::CheckSlurmOptions(o.slurm_options, spec.items()); !st.ok())
    return ReportError(st.error());
  const fs::path dir = fs::absolute(o.out).lexically_normal();
  auto files = batch::WriteSlurmSweep(o.slurm_options, SelfPath(),
                                      fs::absolute(o.spec).lexically_normal().string(), dir,
                                      batch::SweepId(spec));
  if (!files.ok()) return ReportError(files.error());
  const fs::path &array = files->array, &merge = files->merge;
  std::printf("wrote %s (%d tasks, %zu work items) and %s\n", array.c_str(),
              o.slurm_options.array_size, spec.items(), merge.c_str());
  if (!o.submit) {
    std::printf(
        "submit with:\n  jid=$(sbatch --parsable %s)\n  sbatch --dependency=afterok:$jid %s\n"
        "results: %s/results\n",
        array.c_str(), merge.c_str(), dir.c_str());
    return 0;
  }
  auto job = batch::SubmitSbatch(array.string(), {});
  if (!job.ok()) return ReportError(job.error());
  auto merge_job = batch::SubmitSbatch(merge.string(), {"--dependency=afterok:" + *job});
  if (!merge_job.ok()) return ReportError(merge_job.error());
  std::printf(
      "submitted job array %s (%d tasks) and merge job %s (after all succeed); results: "
      "%s/results\n",
      job->c_str(), o.slurm_options.array_size, merge_job->c_str(), dir.c_str());
  return 0;
}

int Sweep(const SweepOptions& o) {
  auto spec = batch::LoadSweepSpec(o.spec);
  if (!spec.ok()) return ReportError(spec.error());
  if (o.threads < 0) {
    return ReportError(core::BadInput("must be >= 0 (0: one per core)", core::AtFlag("--threads")));
  }
  auto costs = batch::CheckSweepBudget(*spec, o.yes, "--yes");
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
  auto merged = batch::ReadShards(dirs);
  if (!merged.ok()) return ReportError(merged.error());
  const batch::ShardIdentity& first = merged->first;
  const batch::SweepSpec* spec = &merged->spec;
  const ordered_json provenance = {{"sweep_id", first.sweep_id},
                                   {"command_line", viz::CommandLine()},
                                   {"shards", merged->shards}};
  if (auto st = WriteResults(*spec, merged->index, out, provenance); !st.ok())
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
