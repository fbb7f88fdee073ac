#include "python/kwargs.h"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

namespace qocsim::python {

// A keyword argument from its field key: "on_loss.timeout" -> "on_loss_timeout".
std::string ArgumentName(const std::string& key) {
  std::string name = key;
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

core::Error AsArgument(core::Error error) {
  if (error.AtField()) {
    error.where = ArgumentName(error.where);
  } else if (error.kind == core::WhereKind::kFlag && error.where.rfind("--", 0) == 0) {
    std::string name = error.where.substr(2);  // a flag the library named: --ul-symbols
    std::replace(name.begin(), name.end(), '-', '_');
    error.where = name;
  }
  return error;
}

void Raise(const core::Error& error, bool as_argument) {
  const std::string what = (as_argument ? AsArgument(error) : error).What();
  if (error.os_error != 0) {  // OSError(errno, ...) is the errno's subclass: FileNotFoundError
    const py::object e =
        py::module_::import("builtins").attr("OSError")(error.os_error, what, error.where);
    PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
    throw py::error_already_set();
  }
  if (error.code == core::ErrorCode::kBadInput) throw py::value_error(what);
  throw std::runtime_error(what);
}

std::string ToText(py::handle value, const char* si_unit, const std::string& argument) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) {  // a pathlib.Path, for a file or directory
    return py::module_::import("os").attr("fspath")(value).cast<std::string>();
  }
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  // An integer (numpy's too) is exact; a float's repr is the shortest text that reads back to
  // it ("0.01", "1e-05").
  if (PyIndex_Check(value.ptr())) {
    const py::int_ number = py::reinterpret_borrow<py::object>(value);
    return number.attr("__str__")().cast<std::string>() + si_unit;
  }
  if (PyFloat_Check(value.ptr()) || py::hasattr(value, "__float__")) {
    const py::float_ number = py::reinterpret_borrow<py::object>(value);
    return number.attr("__repr__")().cast<std::string>() + si_unit;
  }
  throw py::type_error(
      fmt::format("{}: expected a str, a path, a number or a bool, got {}", argument,
                  py::str(py::type::of(value).attr("__name__")).cast<std::string>()));
}

void KwargsBinder::Apply(const py::kwargs& kwargs, const char* function,
                         const std::set<std::string>& own) const {
  for (const auto& [key, value] : kwargs) {
    const std::string name = key.cast<std::string>();
    if (own.count(name)) continue;
    const auto setter = setters_.find(name);
    if (setter == setters_.end()) {
      throw py::type_error(
          fmt::format("{}() got an unexpected keyword argument '{}'", function, name));
    }
    if (auto st = setter->second(value); !st.ok()) Raise(st.error());
  }
}

std::string KwargsBinder::Doc() const {
  std::string out =
      "\n\nKeyword arguments (the command's flags; a str is read as on the command line, a bare "
      "number in the unit shown):\n";
  for (const ArgumentDoc& d : docs_) {
    // A quantity with a unit is text with its unit ("10ms") or a number in the SI unit.
    const std::string type =
        d.si_unit.empty() ? d.type : fmt::format("str or float [{}]", d.si_unit);
    std::string allowed;
    const auto schema = nlohmann::json::parse(d.schema, nullptr, false);
    const nlohmann::json* one = &schema;
    if (schema.contains("items")) one = &schema["items"];
    if (one->contains("enum")) {
      for (const auto& name : (*one)["enum"]) {
        allowed += (allowed.empty() ? "one of " : ", ") +
                   (name.is_string() ? name.get<std::string>() : name.dump());
      }
    } else if (one->contains("minimum") && one->contains("maximum")) {
      allowed = fmt::format("in [{}, {}]", (*one)["minimum"].dump(), (*one)["maximum"].dump());
    }
    out += fmt::format("    {} ({}{}{}): {}\n", d.name, type, allowed.empty() ? "" : "; ", allowed,
                       d.help);
    out += fmt::format("        default: {}\n", d.default_text.empty() ? "none" : d.default_text);
  }
  return out;
}

std::vector<std::tuple<std::string, std::string, std::string>> KwargsBinder::Arguments() const {
  std::vector<std::tuple<std::string, std::string, std::string>> out;
  for (const ArgumentDoc& d : docs_) {
    const bool list = d.type.rfind("list of ", 0) == 0;
    std::string one = list ? d.type.substr(8) : d.type;
    if (!d.si_unit.empty()) one = "float";
    if (one != "str") one += " | str";  // any value may be given as the command line's text
    out.emplace_back(d.name, list ? "Sequence[" + one + "] | str" : one, d.default_text);
  }
  return out;
}

}  // namespace qocsim::python
