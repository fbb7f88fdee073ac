#include "core/units.h"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <utility>

namespace qocsim::core {
namespace {

struct Unit {
  std::string_view name;
  double scale;
};

// Splits "12.5ms" into 12.5 and "ms"; unit lookup is exact (case-sensitive, as SI writes it).
template <std::size_t N>
Result<double> ParseWithUnit(std::string_view text, const std::array<Unit, N>& units,
                             std::string_view what, std::string_view example) {
  std::size_t begin = 0;
  while (begin < text.size() && text[begin] == ' ') ++begin;
  std::size_t end = text.size();
  while (end > begin && text[end - 1] == ' ') --end;
  std::string_view trimmed = text.substr(begin, end - begin);
  double value = 0.0;
  auto [ptr, ec] = std::from_chars(trimmed.data(), trimmed.data() + trimmed.size(), value);
  if (ec != std::errc() || ptr == trimmed.data()) {
    return BadInput(fmt::format("'{}' is not a {} (write e.g. {})", text, what, example));
  }
  std::string_view unit(ptr, static_cast<std::size_t>(trimmed.data() + trimmed.size() - ptr));
  while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
  if (unit.empty()) {
    return BadInput(
        fmt::format("'{}' has no unit; a {} needs one (write e.g. {})", text, what, example));
  }
  for (const Unit& u : units) {
    if (u.name == unit) {
      if (!std::isfinite(value) || value < 0.0) {
        return BadInput(fmt::format("'{}': a {} must be finite and >= 0", text, what));
      }
      return value * u.scale;
    }
  }
  return BadInput(
      fmt::format("'{}': unknown unit '{}' for a {} (write e.g. {})", text, unit, what, example));
}

constexpr std::array<Unit, 5> kDurationUnits{
    {{"ns", 1.0}, {"us", 1e3}, {"ms", 1e6}, {"s", 1e9}, {"min", 60e9}}};
constexpr std::array<Unit, 4> kFrequencyUnits{
    {{"Hz", 1.0}, {"kHz", 1e3}, {"MHz", 1e6}, {"GHz", 1e9}}};
constexpr std::array<Unit, 7> kDataUnits{{{"bit", 1.0},
                                          {"kbit", 1e3},
                                          {"Mbit", 1e6},
                                          {"B", 8.0},
                                          {"kB", 8e3},
                                          {"KiB", 8.0 * 1024},
                                          {"MB", 8e6}}};

}  // namespace

Result<TimeNs> ParseDuration(std::string_view text) {
  auto ns = ParseWithUnit(text, kDurationUnits, "duration", "10ms, 0.25ms or 2s");
  if (!ns.ok()) return ns.error();
  const double rounded = std::round(*ns);
  if (std::abs(rounded - *ns) > 1e-6 * std::max(1.0, rounded)) {
    return BadInput(fmt::format("'{}' is not a whole number of nanoseconds", text));
  }
  if (rounded > 9.2e18) return BadInput(fmt::format("'{}' is too long a duration", text));
  return static_cast<TimeNs>(rounded);
}

Result<double> ParseFrequency(std::string_view text) {
  return ParseWithUnit(text, kFrequencyUnits, "frequency", "50MHz or 30kHz");
}

Result<double> ParseDataSize(std::string_view text) {
  return ParseWithUnit(text, kDataUnits, "data size", "640B or 5120bit");
}

std::string FormatDuration(TimeNs t) {
  // Seconds from 1 s up, milliseconds below (the unit of this domain), each with at most three
  // decimals: 2s, 1.5s, 10ms, 0.25ms, 34.5ms; finer values in us or ns.
  // A whole number of thousandths of `scale` (t * 1000 would overflow past 106 days).
  auto exact = [t](TimeNs scale) { return t % (scale / 1000) == 0; };
  auto in = [t](TimeNs scale, const char* unit) {
    return fmt::format("{}{}", static_cast<double>(t) / static_cast<double>(scale), unit);
  };
  if (t == 0) return "0s";
  if (std::abs(t) >= kNsPerS && exact(kNsPerS)) return in(kNsPerS, "s");
  if (exact(kNsPerMs)) return in(kNsPerMs, "ms");
  if (std::abs(t) >= kNsPerUs && exact(kNsPerUs)) return in(kNsPerUs, "us");
  return fmt::format("{}ns", t);
}

}  // namespace qocsim::core
