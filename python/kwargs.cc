#include "python/kwargs.h"

#include <fmt/format.h>

#include <algorithm>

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
  if (error.code == core::ErrorCode::kBadInput) throw py::value_error(what);
  throw std::runtime_error(what);
}

std::string ToText(py::handle value, const char* si_unit, const std::string& argument) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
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
      fmt::format("{}: expected a str, a number or a bool, got {}", argument,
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

}  // namespace qocsim::python
