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
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/enum_names.h"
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

// An enumeration by its one table of names (core/enum_names.h): parsed by ParseName (an error
// lists every name), formatted by NameOf; `what` names the kind in an error ("loss policy").
template <typename E, std::size_t N>
Kind<E> Choice(const EnumName<E> (&names)[N], const char* what) {
  Kind<E> k;
  k.parse = [&names, what](const std::string& s) { return ParseName(names, s, what); };
  k.format = [&names](const E& v) { return std::string(NameOf(names, v)); };
  std::vector<std::string> list;
  for (const auto& n : names) list.emplace_back(n.name);
  k.schema = EnumSchema(list);
  return k;
}

}  // namespace qocsim::core::fields
