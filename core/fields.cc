#include "core/fields.h"

#include <fmt/format.h>

namespace qocsim::core::fields {

Result<double> ParseReal(const std::string& s) {
  std::size_t used = 0;
  try {
    const double v = std::stod(s, &used);
    if (used == s.size() && std::isfinite(v)) return v;
  } catch (...) {
  }
  return BadInput(fmt::format("expected a number, got '{}'", s));
}

Result<long long> ParseWhole(const std::string& s) {
  std::size_t used = 0;
  try {
    const long long v = std::stoll(s, &used);
    if (used == s.size()) return v;
  } catch (...) {
  }
  return BadInput(fmt::format("expected a whole number, got '{}'", s));
}

std::string FormatReal(double v) { return fmt::format("{}", v); }

namespace {

// A number with its unit, as the parsers of core/units.h read it.
std::string UnitSchema(const char* units) {
  return fmt::format(
      "{{\"type\": \"string\", \"pattern\": \"^[0-9]*\\\\.?[0-9]+([eE][-+]?[0-9]+)? ?{}$\"}}",
      units);
}
const std::string kDurationSchema = UnitSchema("(ns|us|ms|s)");

std::string RealSchema(double min, double max) {
  std::string s = "{\"type\": \"number\"";
  if (std::isfinite(min) && min > -1e300) s += fmt::format(", \"minimum\": {}", min);
  if (std::isfinite(max) && max < 1e300) s += fmt::format(", \"maximum\": {}", max);
  return s + "}";
}

}  // namespace

std::string EnumSchema(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) {
    list += (list.empty() ? "" : ", ") + fmt::format("\"{}\"", n);
    const auto number = ParseReal(n);  // YAML reads `scheme: 1` as a number
    if (number.ok()) list += fmt::format(", {}", n);
  }
  return fmt::format("{{\"enum\": [{}]}}", list);
}

Kind<int> Int(int min, int max) {
  return {[min, max](const std::string& s) -> Result<int> {
            auto n = ParseWhole(s);
            if (!n.ok()) return n.error();
            if (*n < min || *n > max) {
              return BadInput(fmt::format("must be in [{}, {}], got {}", min, max, s));
            }
            return static_cast<int>(*n);
          },
          [](const int& v) { return std::to_string(v); }, false, "",
          fmt::format("{{\"type\": \"integer\", \"minimum\": {}, \"maximum\": {}}}", min, max)};
}

Kind<std::uint64_t> Unsigned() {
  return {[](const std::string& s) -> Result<std::uint64_t> {
            try {
              std::size_t used = 0;
              const unsigned long long x = std::stoull(s, &used);
              if (used == s.size() && !s.empty() && s[0] != '-') {
                return static_cast<std::uint64_t>(x);
              }
            } catch (...) {
            }
            return BadInput(fmt::format("expected a whole number >= 0, got '{}'", s));
          },
          [](const std::uint64_t& v) { return std::to_string(v); }, false, "",
          "{\"type\": \"integer\", \"minimum\": 0}"};
}

Kind<double> Real(double min, double max) {
  return {[min, max](const std::string& s) -> Result<double> {
            auto x = ParseReal(s);
            if (!x.ok()) return x.error();
            if (!(*x >= min && *x <= max)) {
              return BadInput(fmt::format("must be in [{}, {}], got {}", min, max, *x));
            }
            return *x;
          },
          [](const double& v) { return FormatReal(v); }, false, "", RealSchema(min, max)};
}

Kind<TimeNs> Duration() {
  return {[](const std::string& s) { return ParseDuration(s); },
          [](const TimeNs& t) { return FormatDuration(t); }, false, "s", kDurationSchema};
}

Kind<double> Seconds() {
  return {[](const std::string& s) -> Result<double> {
            auto d = ParseDuration(s);
            if (!d.ok()) return d.error();
            return ToSeconds(*d);
          },
          [](const double& sec) {
            return FormatDuration(static_cast<TimeNs>(std::llround(sec * 1e9)));
          },
          false, "s", kDurationSchema};
}

Kind<double> Frequency() {
  return {[](const std::string& s) { return ParseFrequency(s); },
          [](const double& hz) { return FormatReal(hz / 1e6) + "MHz"; }, false, "Hz",
          UnitSchema("(Hz|kHz|MHz|GHz)")};
}

Kind<double> DataSize() {
  return {[](const std::string& s) { return ParseDataSize(s); },
          [](const double& bits) { return FormatReal(bits) + "bit"; }, false, "bit",
          UnitSchema("(bit|B|kB|MB|KiB|MiB)")};
}

Kind<bool> Bool() {
  return {[](const std::string& s) -> Result<bool> {
            if (s == "true") return true;
            if (s == "false") return false;
            return BadInput(fmt::format("expected true or false, got '{}'", s));
          },
          [](const bool& b) { return std::string(b ? "true" : "false"); }, false, "",
          "{\"type\": \"boolean\"}"};
}

Kind<std::string> Text() {
  return {[](const std::string& s) -> Result<std::string> { return s; },
          [](const std::string& s) { return s; }};
}

Kind<std::string> Path() {
  Kind<std::string> k = Text();
  k.path = true;
  return k;
}

}  // namespace qocsim::core::fields
