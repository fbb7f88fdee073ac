#include "app/cli_util.h"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "app/field_flags.h"
#include "core/fields.h"

namespace qocsim::app {

core::Error AsFlag(core::Error e) {
  if (!e.AtField()) return e;
  e.where = FlagName(e.where);
  e.kind = core::WhereKind::kFlag;
  return e;
}

core::Result<std::vector<std::string>> SeedAndModelOverrides(const std::string& seed,
                                                             const std::string& model) {
  std::vector<std::string> overrides;
  if (!seed.empty()) {  // checked here: CLI11 would wrap -3 to 2^64 - 3
    if (auto s = core::fields::Unsigned().parse(seed); !s.ok()) {
      return core::BadInput(s.error().message, core::AtFlag("--seed"));
    }
    overrides.push_back("simulation.seed=" + seed);
  }
  if (!model.empty()) {
    if (auto m = sim::ParseRobotModel(model); !m.ok()) {
      return core::BadInput(m.error().message, core::AtFlag("--model"));
    }
    overrides.push_back("robots.model=" + model);
  }
  return overrides;
}

core::Result<sim::SceneConfig> LoadSceneWithFlags(const std::string& scene,
                                                  const std::vector<std::string>& set,
                                                  const std::string& seed,
                                                  const std::string& model) {
  auto flags = SeedAndModelOverrides(seed, model);
  if (!flags.ok()) return flags.error();
  std::vector<std::string> overrides = set;
  overrides.insert(overrides.end(), flags->begin(), flags->end());
  return sim::LoadScene(scene, overrides);
}

void AddForceFlag(CLI::App& app, bool& force) {
  app.add_flag("--force", force,
               "Run work estimated above the limits (3/4 of the memory, 12 h on one core)");
}

int ReportError(const core::Error& error) {
  std::fprintf(stderr, "qocsim: error: %s\n", error.What().c_str());
  return static_cast<int>(error.code);
}

namespace {
bool quiet_progress = false;
}  // namespace

void SetQuiet(bool quiet) { quiet_progress = quiet; }

void Note(const std::string& line) {
  if (!quiet_progress) std::fprintf(stderr, "%s\n", line.c_str());
}

Progress::Progress(std::string label, std::string unit, std::size_t already)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      already_(already),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void Progress::Update(std::size_t done, std::size_t total) {
  if (quiet_progress) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int decile = total ? static_cast<int>(10 * done / total) : 10;
  std::string eta;
  if (done > already_ && done < total) {
    const double left =
        elapsed / static_cast<double>(done - already_) * static_cast<double>(total - done);
    eta = left < 120    ? fmt::format(", ETA {:.0f} s", left)
          : left < 7200 ? fmt::format(", ETA {:.0f} min", left / 60)
                        : fmt::format(", ETA {:.1f} h", left / 3600);
  }
  if (tty_) {
    if (done != total && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    std::fprintf(stderr, "\r%s: %zu/%zu %s (%d%%, %.1f s%s)   %s", label_.c_str(), done, total,
                 unit_.c_str(), total ? static_cast<int>(100 * done / total) : 100, elapsed,
                 eta.c_str(), done == total ? "\n" : "");
  } else if (decile != last_decile_) {
    // Work done within a second needs no progress: only its last line.
    if (done != total && elapsed < 1.0) return;
    last_decile_ = decile;
    std::fprintf(stderr, "%s: %zu/%zu %s (%d%%, %.1f s%s)\n", label_.c_str(), done, total,
                 unit_.c_str(), decile * 10, elapsed, eta.c_str());
  }
}

std::string NearestName(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::min<std::size_t>(2, (word.size() + 1) / 2);
  for (const std::string& c : candidates) {
    // Levenshtein distance, one row at a time.
    std::vector<std::size_t> row(c.size() + 1);
    for (std::size_t j = 0; j <= c.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= c.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (word[i - 1] != c[j - 1])});
        diagonal = up;
      }
    }
    if (row[c.size()] < best_d || (best.empty() && row[c.size()] == best_d)) {
      best = c, best_d = row[c.size()];
    }
  }
  return best;
}

namespace {

// Splits `text` at commas and parses each item, each above the one before.
template <typename T, typename Parse>
core::Result<std::vector<T>> ParseIncreasing(const std::string& text, const char* flag,
                                             Parse parse) {
  std::vector<T> out;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    core::Result<T> v = parse(item);
    if (!v.ok())
      return core::BadInput(fmt::format("'{}': {}", item, v.error().message), core::AtFlag(flag));
    if (!out.empty() && !(*v > out.back())) {
      return core::BadInput(fmt::format("'{}' is not above the value before it", item),
                            core::AtFlag(flag));
    }
    out.push_back(*v);
  }
  if (out.empty()) return core::BadInput("no value given", core::AtFlag(flag));
  return out;
}

}  // namespace

core::Result<std::vector<core::TimeNs>> ParsePeriodList(const std::string& text,
                                                        core::TimeNs quantum, const char* flag) {
  return ParseIncreasing<core::TimeNs>(text, flag, [&](const std::string& item) {
    auto d = core::ParseDuration(item);
    if (d.ok() && (*d <= 0 || *d % quantum != 0)) {
      return core::Result<core::TimeNs>(core::BadInput(
          fmt::format("is not a positive whole number of {} slots", core::FormatDuration(quantum)),
          core::AtKey("")));
    }
    return d;
  });
}

core::Result<std::vector<double>> ParsePositiveList(const std::string& text, const char* flag) {
  return ParseIncreasing<double>(text, flag, [](const std::string& item) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !(v > 0.0) || !std::isfinite(v)) {
      return core::Result<double>(core::BadInput("must be a number > 0", core::AtKey("")));
    }
    return core::Result<double>(v);
  });
}

}  // namespace qocsim::app
