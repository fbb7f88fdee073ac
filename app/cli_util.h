#pragma once
// Helpers shared by the subcommands: unit-carrying options, error reporting, progress.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/units.h"
#include "sim/scene.h"

namespace CLI {
class App;
}

namespace qocsim::app {

// Library errors name their own field ("mcs_table"); on the command line that is the flag of the
// same name ("--mcs-table", app/field_flags.h). Leaves an error that names a flag or a file alone.
core::Error AsFlag(core::Error error);

// Exit codes: 0 done, 2 bad input, 1 a runtime failure or a diverged run, 3 a run that completed
// with a physical fault (a body left the floor; its outputs are written and flagged).
inline constexpr int kExitPhysicalFault = 3;
// The exit codes as every --help ends with them.
inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 done; 1 a runtime failure, a diverged run or a regressed benchmark; 2 bad "
    "input (the message names the flag or field, with file:line for files; nothing is "
    "written); 3 a run that completed with a physical fault (its outputs are written and "
    "flagged).";

// Prints "qocsim: error: <where>: <message>" to stderr; returns the exit code (2 bad input, 1
// runtime).
int ReportError(const core::Error& error);

// --seed and --model as scene overrides (simulation.seed=..., robots.model=...), checked here so
// an error names the flag the user gave.
core::Result<std::vector<std::string>> SeedAndModelOverrides(const std::string& seed,
                                                             const std::string& model);
// Loads a scene with the command's overrides: --set key=value, then --seed and --model (checked
// here, so an error names the flag the user gave).
core::Result<sim::SceneConfig> LoadSceneWithFlags(const std::string& scene,
                                                  const std::vector<std::string>& set,
                                                  const std::string& seed,
                                                  const std::string& model);

// A comma-separated, increasing list of control periods for `flag`, each a positive whole number
// of `quantum` (the slot).
core::Result<std::vector<core::TimeNs>> ParsePeriodList(const std::string& text,
                                                        core::TimeNs quantum, const char* flag);
// A comma-separated, increasing list of positive numbers for `flag`.
core::Result<std::vector<double>> ParsePositiveList(const std::string& text, const char* flag);

// --force: run work above the resource limits (core/resources.h).
void AddForceFlag(CLI::App& app, bool& force);

// The candidate nearest `word` by edit distance, if it is near enough to be a typo (at most 2
// edits, and fewer than half the word's letters); empty otherwise.
std::string NearestName(const std::string& word, const std::vector<std::string>& candidates);

// --quiet: no progress lines (results and errors are still printed).
void SetQuiet(bool quiet);
// A stage of the work on stderr ("qocsim run: closed loop, 80 robots..."), unless --quiet.
void Note(const std::string& line);

// Rate-limited progress on stderr with an ETA: a live line on a terminal, a line per 10%
// otherwise (from the first second on: faster work prints only its last line). `already` units were
// done before (a resumed sweep): the ETA counts only this run's.
class Progress {
 public:
  Progress(std::string label, std::string unit, std::size_t already = 0);
  void Update(std::size_t done, std::size_t total);
  // Update as a library progress callback (it refers to this Progress).
  std::function<void(std::size_t done, std::size_t total)> Callback() {
    return [this](std::size_t done, std::size_t total) { Update(done, total); };
  }

 private:
  std::string label_, unit_;
  std::size_t already_;
  bool tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace qocsim::app
