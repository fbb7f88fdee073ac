#include "batch/slurm.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <nlohmann/json.hpp>
#include <regex>

#include "core/atomic_file.h"
#include "core/input_file.h"

extern char** environ;

namespace qocsim::batch {
namespace {

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Header(const SlurmOptions& o, const std::string& name, const std::string& log,
                   const std::string& workdir) {
  std::string h = "#!/bin/bash\n";
  h += fmt::format("#SBATCH --job-name={}\n", name);
  if (!o.partition.empty()) h += fmt::format("#SBATCH --partition={}\n", o.partition);
  h += fmt::format("#SBATCH --time={}\n", o.time);
  h += fmt::format("#SBATCH --chdir={}\n", workdir);
  h += fmt::format("#SBATCH --output={}\n", log);
  return h;
}

// Reads a whole pipe.
std::string Drain(int fd) {
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    out.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return out;
}

}  // namespace

core::Status CheckSlurmOptions(const SlurmOptions& o, std::size_t items) {
  // sbatch's partition names: letters, digits, _ . - (a comma-separated list is allowed).
  static const std::regex partition(R"([A-Za-z0-9_.\-]+(,[A-Za-z0-9_.\-]+)*)");
  if (!o.partition.empty() && !std::regex_match(o.partition, partition)) {
    return core::BadInput(
        fmt::format("'{}' is not a partition name (letters, digits, _ . -)", o.partition),
        core::AtFlag("--partition"));
  }
  // sbatch --time: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
  // days-hours:minutes, days-hours:minutes:seconds, or UNLIMITED.
  static const std::regex plain(R"((\d+)(:(\d+))?(:(\d+))?)"),
      days(R"((\d+)-(\d+)(:(\d+))?(:(\d+))?)");
  std::smatch m;
  bool ok = o.time == "UNLIMITED" || o.time == "INFINITE";
  long total = ok ? 1 : 0;
  auto part = [&](int i) { return m[i].matched ? std::stol(m[i].str()) : 0L; };
  if (!ok && o.time.size() < 20 && std::regex_match(o.time, m, days)) {
    ok = part(2) < 24 && part(4) < 60 && part(6) < 60;
    total = part(1) + part(2) + part(4) + part(6);
  } else if (!ok && o.time.size() < 20 && std::regex_match(o.time, m, plain)) {
    const bool hms = m[5].matched;
    ok = hms ? part(3) < 60 && part(5) < 60 : (!m[3].matched || part(3) < 60);
    total = part(1) + part(3) + part(5);
  }
  if (!ok) {
    return core::BadInput(fmt::format("'{}' is not a Slurm time limit (minutes, MM:SS, HH:MM:SS, "
                                      "D-HH, D-HH:MM or D-HH:MM:SS)",
                                      o.time),
                          core::AtFlag("--time"));
  }
  if (total == 0) return core::BadInput("must be longer than 0", core::AtFlag("--time"));
  if (o.cpus < 1 || o.cpus > 4096) {
    return core::BadInput(fmt::format("must be 1..4096, got {}", o.cpus), core::AtFlag("--cpus"));
  }
  // Slurm's default MaxArraySize is 1001 (task ids 0..1000).
  if (o.array_size < 1 || o.array_size > 1001) {
    return core::BadInput(
        fmt::format("must be 1..1001 (Slurm's MaxArraySize), got {}", o.array_size),
        core::AtFlag("--array-size"));
  }
  if (static_cast<std::size_t>(o.array_size) > items) {
    return core::BadInput(fmt::format("{} tasks for {} work items: some would have nothing to do",
                                      o.array_size, items),
                          core::AtFlag("--array-size"));
  }
  return core::Ok{};
}

SlurmScripts MakeSlurmScripts(const SlurmOptions& o, const std::string& qocsim,
                              const std::string& spec, const std::string& dir,
                              const std::string& workdir, const std::string& sweep_id) {
  const std::string tag = sweep_id.substr(0, 8);
  const int n = o.array_size;
  SlurmScripts s;
  s.array = Header(o, "qocsim-sweep-" + tag, dir + "/slurm/shard-%a.log", workdir);
  s.array += fmt::format("#SBATCH --array=0-{}\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={}\n",
                         n - 1, o.cpus);
  s.array += fmt::format(
      "# One shard of sweep {} per task; a task run again resumes its shard.\n"
      "set -euo pipefail\n"
      "exec {} sweep {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{}\" --threads "
      "\"${{SLURM_CPUS_PER_TASK:-{}}}\" --out {}/shards/\"${{SLURM_ARRAY_TASK_ID}}\"\n",
      sweep_id, ShellQuote(qocsim), ShellQuote(spec), n, o.cpus, ShellQuote(dir));
  s.merge = Header(o, "qocsim-merge-" + tag, dir + "/slurm/merge.log", workdir);
  s.merge += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  std::string shards;
  for (int k = 0; k < n; ++k) shards += " " + ShellQuote(fmt::format("{}/shards/{}", dir, k));
  s.merge += fmt::format(
      "# Runs after every task of the array succeeded (--dependency=afterok).\n"
      "set -euo pipefail\n"
      "exec {} merge{} --out {}/results\n",
      ShellQuote(qocsim), shards, ShellQuote(dir));
  return s;
}

core::Result<std::string> SubmitSbatch(const std::string& script,
                                       const std::vector<std::string>& extra) {
  std::vector<std::string> args{"sbatch", "--parsable"};
  args.insert(args.end(), extra.begin(), extra.end());
  args.push_back(script);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int out[2], err[2];
  if (pipe2(out, O_CLOEXEC) != 0)
    return core::RuntimeFailure("cannot open a pipe", core::AtStage("sbatch"));
  if (pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]), ::close(out[1]);
    return core::RuntimeFailure("cannot open a pipe", core::AtStage("sbatch"));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "sbatch", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]), ::close(err[1]);
  if (spawned != 0) {
    ::close(out[0]), ::close(err[0]);
    return core::RuntimeFailure("cannot start sbatch (is slurm-client installed and on PATH?)",
                                core::AtFlag("--submit"));
  }
  const std::string stdout_text = Drain(out[0]);  // sbatch prints a few bytes on each
  const std::string stderr_text = Drain(err[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) == -1 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string why = stderr_text;
    while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
    return core::BadInput(fmt::format("sbatch refused {}: {}", script, why),
                          core::AtFlag("--submit"));
  }
  const std::string id = stdout_text.substr(0, stdout_text.find_first_of(";\n"));
  if (id.empty()) return core::RuntimeFailure("sbatch printed no job id", core::AtFlag("--submit"));
  return id;
}

// Marks a directory as a Slurm sweep's, with its id: a rerun may rewrite it, another sweep not.
constexpr const char* kSlurmMarker = ".qocsim-slurm";

core::Result<SlurmFiles> WriteSlurmSweep(const SlurmOptions& o, const std::string& qocsim,
                                         const std::string& spec, const std::filesystem::path& dir,
                                         const std::string& sweep_id) {
  namespace fs = std::filesystem;
  const core::Where out = core::AtFlag("--out");
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) return core::BadInput("exists and is not a directory", out);
    if (fs::exists(dir / kSlurmMarker, ec)) {
      auto held = core::ReadInputFile((dir / kSlurmMarker).string(), core::kMiB, "slurm marker");
      if (!held.ok() || held->find(sweep_id) == std::string::npos) {
        return core::BadInput(
            fmt::format("{} holds the scripts of another sweep: give another --out", dir.string()),
            out);
      }
    } else if (!fs::is_empty(dir, ec)) {
      return core::BadInput(
          fmt::format("{} is not empty and not a qocsim Slurm sweep: give a new directory",
                      dir.string()),
          out);
    }
  }
  const SlurmScripts scripts =
      MakeSlurmScripts(o, qocsim, spec, dir.string(), fs::current_path().string(), sweep_id);
  fs::create_directories(dir / "slurm", ec);
  fs::create_directories(dir / "shards", ec);
  if (ec)
    return core::BadInput(fmt::format("cannot create {}: {}", dir.string(), ec.message()), out);
  const SlurmFiles files{dir / "slurm" / "array.sbatch", dir / "slurm" / "merge.sbatch"};
  const std::string marker =
      nlohmann::ordered_json{{"sweep_id", sweep_id}, {"spec", spec}}.dump(2) + "\n";
  for (const auto& st : {core::WriteFileAtomically(files.array, scripts.array),
                         core::WriteFileAtomically(files.merge, scripts.merge),
                         core::WriteFileAtomically(dir / kSlurmMarker, marker)}) {
    QOCSIM_TRY(st);
  }
  for (const fs::path& script : {files.array, files.merge}) {
    fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add,
                    ec);
  }
  return files;
}

}  // namespace qocsim::batch
