#pragma once
// Units: time is integer nanoseconds everywhere (seconds as double only inside integrators);
// parsers for quantities that must carry their unit on the command line and in scenes.
#include <cstdint>
#include <string>
#include <string_view>

#include "core/result.h"

namespace qocsim::core {

using TimeNs = std::int64_t;

inline constexpr TimeNs kNsPerUs = 1'000;
inline constexpr TimeNs kNsPerMs = 1'000'000;
inline constexpr TimeNs kNsPerS = 1'000'000'000;

constexpr double ToSeconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr double ToMs(TimeNs t) { return static_cast<double>(t) * 1e-6; }
constexpr TimeNs Milliseconds(std::int64_t ms) { return ms * kNsPerMs; }

// Parses a duration with its unit: "10ms", "0.25ms", "2s", "500us", "250ns", "1.5 min" is not
// accepted. A bare number is an error that says a unit is needed. The value must be a whole
// number of nanoseconds and non-negative.
Result<TimeNs> ParseDuration(std::string_view text);

// Parses a frequency with its unit: "50MHz", "30kHz", "1.2GHz", "15000Hz"; returns hertz.
Result<double> ParseFrequency(std::string_view text);

// Parses a data size with its unit: "640B", "5120bit", "1.5kB" (1000 B), "2KiB"; returns bits.
Result<double> ParseDataSize(std::string_view text);

// Shortest text that ParseDuration reads back to the same value: 10000000 -> "10ms".
std::string FormatDuration(TimeNs t);

}  // namespace qocsim::core
