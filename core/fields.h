#pragma once
// Field lists: each config struct lists its fields once, as Drake's Serialize(Archive*) does:
//   template <typename A> void Fields(A& a, FooConfig& c) {
//     a.Field("runs", c.runs, fields::Int(2, 1'000'000'000), "Monte-Carlo runs per point");
//   }
// and every archive visits that list: the scene reader and writer (sim/scene.cc), the key lister
// (docs), the command-line binder (app/field_flags.h). A field's default is the struct's own
// member initializer; its kind parses and formats the text form, with the unit it must carry.
// An archive provides Field(key, value, kind, help), List(key, values, kind, help) and
// Section(key, visit).
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/result.h"
#include "core/units.h"

namespace qocsim::core::fields {

// What a section adds to its keys' names: "uplink." and "downlink." (the measured link's two
// directions share their field list), nothing for the other sections.
inline std::string SectionPrefix(const std::string& section) {
  return section == "uplink" || section == "downlink" ? section + "." : "";
}

// How a field of type T is read from text and written back (Format(Parse(s)) reads back equal).
template <typename T>
struct Kind {
  std::function<Result<T>(const std::string&)> parse;
  std::function<std::string(const T&)> format;
  bool path = false;  // a file: relative to the scene that names it
  // The SI unit a bare number means where a value is not text (the Python API: durations in s,
  // frequencies in Hz, sizes in bit); empty: a bare number is the value itself.
  const char* si_unit = "";
  // The JSON Schema of one value as YAML writes it (`qocsim schema`), as JSON text.
  std::string schema = "{\"type\": \"string\"}";
};

// The schema of an enumeration's names (a number where a name is one: `scheme: 1`).
std::string EnumSchema(const std::vector<std::string>& names);

Result<double> ParseReal(const std::string& text);
Result<long long> ParseWhole(const std::string& text);
std::string FormatReal(double value);

Kind<int> Int(int min, int max);
Kind<std::uint64_t> Unsigned();
Kind<double> Real(double min, double max);
Kind<TimeNs> Duration();
Kind<double> Seconds();    // a duration with its unit, held as seconds
Kind<double> Frequency();  // "50MHz", held as hertz
Kind<double> DataSize();   // "640B", held as bits
Kind<bool> Bool();
Kind<std::string> Text();
Kind<std::string> Path();

// An enumeration by its names.
template <typename E>
Kind<E> Choice(std::initializer_list<std::pair<const char*, E>> options) {
  std::vector<std::pair<std::string, E>> list(options.begin(), options.end());
  Kind<E> k;
  k.parse = [list](const std::string& s) -> Result<E> {
    std::string names;
    for (const auto& [name, value] : list) {
      if (s == name) return value;
      names += (names.empty() ? "" : ", ") + name;
    }
    return BadInput("'" + s + "' is not one of: " + names);
  };
  k.format = [list](const E& v) {
    for (const auto& [name, value] : list) {
      if (v == value) return name;
    }
    return std::string("unknown");
  };
  std::vector<std::string> names;
  for (const auto& [name, value] : list) names.push_back(name);
  k.schema = EnumSchema(names);
  return k;
}

// An enumeration by its module's Parse function and ToString (found by argument-dependent
// lookup in the enumeration's namespace): the names are the module's one table (core/enum_names.h).
template <typename E, typename P>
Kind<E> Named(P parse) {
  Kind<E> k;
  k.parse = [parse](const std::string& s) -> Result<E> { return parse(s); };
  k.format = [](const E& v) { return std::string(ToString(v)); };
  // The names, by probing the first values for those that read back through `parse`.
  std::vector<std::string> names;
  for (int i = 0; i < 64; ++i) {
    const auto v = static_cast<E>(i);
    const std::string name = ToString(v);
    const auto back = parse(name);
    if (name != "unknown" && back.ok() && *back == v) names.push_back(name);
  }
  if (!names.empty()) k.schema = EnumSchema(names);
  return k;
}

}  // namespace qocsim::core::fields
