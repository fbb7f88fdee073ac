#include "core/time.h"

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
    return BadInput(fmt::format("'{}' has no unit; a {} needs one (write e.g. {})", text, what,
                                example));
  }
  for (const Unit& u : units) {
    if (u.name == unit) {
      if (!std::isfinite(value) || value < 0.0) {
        return BadInput(fmt::format("'{}': a {} must be finite and >= 0", text, what));
      }
      return value * u.scale;
    }
  }
  return BadInput(fmt::format("'{}': unknown unit '{}' for a {} (write e.g. {})", text, unit,
                              what, example));
}

constexpr std::array<Unit, 5> kDurationUnits{{
    {"ns", 1.0}, {"us", 1e3}, {"ms", 1e6}, {"s", 1e9}, {"min", 60e9}}};
constexpr std::array<Unit, 4> kFrequencyUnits{{
    {"Hz", 1.0}, {"kHz", 1e3}, {"MHz", 1e6}, {"GHz", 1e9}}};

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

std::string FormatDuration(TimeNs t) {
  constexpr std::array<std::pair<TimeNs, std::string_view>, 3> kUnits{
      {{kNsPerS, "s"}, {kNsPerMs, "ms"}, {kNsPerUs, "us"}}};
  for (auto [scale, name] : kUnits) {
    if (t != 0 && t % scale == 0) return fmt::format("{}{}", t / scale, name);
  }
  if (t != 0 && std::abs(t) >= kNsPerUs) {
    // Non-integer multiple: shortest round-trip decimal in ms.
    return fmt::format("{}ms", static_cast<double>(t) / static_cast<double>(kNsPerMs));
  }
  return fmt::format("{}ns", t);
}

}  // namespace qocsim::core
