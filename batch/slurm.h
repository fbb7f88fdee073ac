#pragma once
// Slurm job arrays for a sweep (docs/sweeps.md): the options checked as sbatch would, the array
// script (one shard per task, from SLURM_ARRAY_TASK_ID) and the merge job that depends on it.
#include <filesystem>
#include <string>
#include <vector>

#include "core/result.h"

namespace qocsim::batch {

struct SlurmOptions {
  std::string partition;  // empty: the cluster's default
  std::string time = "1:00:00";
  int cpus = 1;
  int array_size = 4;
};

// The options sbatch would reject, named by their flags.
core::Status CheckSlurmOptions(const SlurmOptions& o, std::size_t items);

// The scripts. Paths are absolute: a task runs on another node, from `workdir`.
struct SlurmScripts {
  std::string array, merge;
};
SlurmScripts MakeSlurmScripts(const SlurmOptions& o, const std::string& qocsim,
                              const std::string& spec, const std::string& dir,
                              const std::string& workdir, const std::string& sweep_id);

// The files of a Slurm sweep in its directory.
struct SlurmFiles {
  std::filesystem::path array, merge;
};
// Writes a sweep's scripts into `dir` (slurm/array.sbatch and merge.sbatch, executable) and its
// marker. Refuses a file, a directory of another sweep, or a non-empty one that is not a sweep's
// (each error at --out).
core::Result<SlurmFiles> WriteSlurmSweep(const SlurmOptions& o, const std::string& qocsim,
                                         const std::string& spec, const std::filesystem::path& dir,
                                         const std::string& sweep_id);

// Runs sbatch --parsable [extra...] script: the job id, or sbatch's own message.
core::Result<std::string> SubmitSbatch(const std::string& script,
                                       const std::vector<std::string>& extra);

}  // namespace qocsim::batch
