#pragma once
// Binds a field list (core/fields.h) to Python keyword arguments. An argument is named as the
// command's flag without "--" and with "_" ("--q-ul" is q_ul, "--uplink-law" is uplink_law), and
// takes a str as on the command line ("10ms"), or a number in the field's SI unit (durations in
// seconds, frequencies in Hz, sizes in bits), a bool, or a list for a list field. The text goes
// through the field's own parser, so a bad value raises ValueError with the CLI's message.
#include <pybind11/pybind11.h>

#include <functional>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/fields.h"
#include "core/result.h"

namespace qocsim::python {

namespace py = pybind11;

// "q_ul" -> "q_ul", "on_loss.timeout" -> "on_loss_timeout": the flag's name in Python.
std::string ArgumentName(const std::string& key);

// A library error's field or flag as the Python argument ("mcs_table", "--q-ul" -> "q_ul");
// files and scene locations are left alone.
core::Error AsArgument(core::Error error);

// Raises ValueError (bad input), RuntimeError, or for a file the system refused the OSError
// of its errno (FileNotFoundError, PermissionError): "<where>: <message>", as the CLI prints it,
// `where` as the argument (AsArgument) unless `as_argument` is false (a scene's file:line).
[[noreturn]] void Raise(const core::Error& error, bool as_argument = true);

// The text of a Python value for a field whose bare numbers carry `si_unit`; TypeError names
// `argument` for a type the field cannot take.
std::string ToText(py::handle value, const char* si_unit, const std::string& argument);

class KwargsBinder {
 public:
  // `skip`: keys the function sets itself (paper sweeps pattern and sigma).
  explicit KwargsBinder(std::set<std::string> skip = {}) : skip_(std::move(skip)) {}

  template <typename F>
  void Section(const char* name, F&& visit) {
    const std::string outer = prefix_;
    if (const std::string inner = core::fields::SectionPrefix(name); !inner.empty())
      prefix_ = inner;
    visit();
    prefix_ = outer;
  }

  template <typename T>
  void Field(const char* key, T& value, const core::fields::Kind<T>& kind, const char* help) {
    if (skip_.count(key)) return;
    const std::string name = ArgumentName(prefix_ + key);
    docs_.push_back({name, help, kind.format(value), kind.si_unit, kind.schema, TypeName<T>()});
    setters_[name] = [&value, kind, name](py::handle object) -> core::Status {
      auto parsed = kind.parse(ToText(object, kind.si_unit, name));
      if (!parsed.ok()) return core::BadInput(parsed.error().message, core::AtKey(name));
      value = *parsed;
      return core::Ok{};
    };
  }

  template <typename T>
  void List(const char* key, std::vector<T>& values, const core::fields::Kind<T>& kind,
            const char* help) {
    if (skip_.count(key)) return;
    const std::string name = ArgumentName(prefix_ + key);
    std::string defaults;
    for (const T& v : values) defaults += (defaults.empty() ? "" : ",") + kind.format(v);
    docs_.push_back(
        {name, help, defaults, kind.si_unit, kind.schema, "list of " + std::string(TypeName<T>())});
    setters_[name] = [&values, kind, name](py::handle object) -> core::Status {
      std::vector<py::handle> items;
      if (py::isinstance<py::list>(object) || py::isinstance<py::tuple>(object)) {
        for (py::handle item : object) items.push_back(item);
      } else {
        items.push_back(object);  // one value, or "a,b" as on the command line
      }
      std::vector<T> parsed_values;
      for (py::handle item : items) {
        std::string text = ToText(item, kind.si_unit, name);
        for (std::size_t start = 0;;) {
          const std::size_t comma = text.find(',', start);
          auto parsed = kind.parse(text.substr(start, comma - start));
          if (!parsed.ok()) return core::BadInput(parsed.error().message, core::AtKey(name));
          parsed_values.push_back(*parsed);
          if (comma == std::string::npos) break;
          start = comma + 1;
        }
      }
      values = std::move(parsed_values);
      return core::Ok{};
    };
  }

  // Sets every keyword argument in `kwargs` except `own` (the function's own arguments);
  // an unknown name raises TypeError naming it and `function`.
  void Apply(const py::kwargs& kwargs, const char* function,
             const std::set<std::string>& own = {}) const;

  bool Has(const std::string& name) const { return setters_.count(name) > 0; }

  // Every argument with its type, unit, allowed values or range, default and meaning, from the
  // field list (the docstring's "Keyword arguments" section).
  std::string Doc() const;
  // (name, Python type, default) of every argument: "float | str" where a number carries an SI
  // unit, "Sequence[...] | str" for a list.
  std::vector<std::tuple<std::string, std::string, std::string>> Arguments() const;

 private:
  struct ArgumentDoc {
    std::string name, help, default_text, si_unit, schema, type;
  };
  template <typename T>
  static std::string TypeName() {
    if constexpr (std::is_same_v<T, bool>) return "bool";
    if constexpr (std::is_integral_v<T>) return "int";
    if constexpr (std::is_floating_point_v<T>) return "float";
    return "str";
  }
  std::vector<ArgumentDoc> docs_;
  std::set<std::string> skip_;
  std::map<std::string, std::function<core::Status(py::handle)>> setters_;
  std::string prefix_;
};

}  // namespace qocsim::python
