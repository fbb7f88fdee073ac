#include "core/resources.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <fstream>
#include <string>

namespace qocsim::core {

ResourceLimits DefaultLimits() {
  const double pages = static_cast<double>(::sysconf(_SC_PHYS_PAGES));
  const double page = static_cast<double>(::sysconf(_SC_PAGESIZE));
  const double memory = pages > 0 && page > 0 ? pages * page : 4.0 * (1ull << 30);
  return {0.75 * memory, 12 * 3600.0};
}

std::string FormatBytes(double bytes) {
  if (bytes >= 1ull << 30) return fmt::format("{:.1f} GiB", bytes / (1ull << 30));
  if (bytes >= 1ull << 20) return fmt::format("{:.1f} MiB", bytes / (1ull << 20));
  return fmt::format("{:.0f} KiB", bytes / 1024);
}

std::string FormatSeconds(double s) {
  if (s >= 86400) return fmt::format("{:.3g} days", s / 86400);
  if (s >= 3600) return fmt::format("{:.3g} h", s / 3600);
  if (s >= 60) return fmt::format("{:.3g} min", s / 60);
  return fmt::format("{:.3g} s", s);
}

WorkEstimate Combine(const WorkEstimate& a, const WorkEstimate& b) {
  return {a.bytes + b.bytes, a.seconds + b.seconds, a.what + " and " + b.what,
          a.seconds >= b.seconds ? a.field : b.field};
}

Status CheckResources(const WorkEstimate& e, bool force, const Where& where,
                      const ResourceLimits& limits) {
  if (force) return Ok{};
  // NaN or infinite estimates (overflowing parameters) are refused like huge ones.
  const bool memory_ok = e.bytes <= limits.bytes, time_ok = e.seconds <= limits.seconds;
  if (memory_ok && time_ok) return Ok{};
  const std::string need =
      !memory_ok ? fmt::format("about {} of memory, above the limit of {} (3/4 of this machine's)",
                               FormatBytes(e.bytes), FormatBytes(limits.bytes))
                 : fmt::format("about {} on one core, above the limit of {}",
                               FormatSeconds(e.seconds), FormatSeconds(limits.seconds));
  return BadInput(fmt::format("{} needs {}: reduce {}, or pass --force to run it anyway", e.what,
                              need, e.field),
                  where);
}

double PeakResidentBytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) * 1024.0;  // "... kB"
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

bool ResetPeakResident() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";  // reset the peak resident set size to the current one
  clear.flush();
  return clear.good();
}

}  // namespace qocsim::core
