#pragma once
// A result row's fields declared once, with name, unit and value: every CSV header, CSV row,
// JSON object, Python column and docs table of that row type is generated from the one list,
// so a column's name cannot drift from its value.
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/json.h"

namespace qocsim::core {

// Empty (no value: a CSV cell left blank, JSON null, NaN in a numeric Python column).
struct NoValue {};
using Cell = std::variant<NoValue, double, std::int64_t, bool, std::string>;

enum class CellKind { kNumber, kInteger, kFlag, kText };

// NaN: the quantity does not apply to the row.
inline Cell IfApplies(double v) { return std::isnan(v) ? Cell(NoValue{}) : Cell(v); }
// Not finite: no estimate exists (a Monte-Carlo mean over runs of which one diverged).
inline Cell IfFinite(double v) { return std::isfinite(v) ? Cell(v) : Cell(NoValue{}); }

template <class Row>
struct Column {
  std::string name;  // the CSV header and JSON key
  std::string unit;  // "" when dimensionless
  CellKind kind;
  std::string meaning;  // one line for the docs table
  std::function<Cell(const Row&)> value;
};

template <class Row>
using Columns = std::vector<Column<Row>>;

// Shortest round-trip decimal; non-finite values as text a CSV reader parses back.
inline std::string CsvNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}

// A text field, quoted as RFC 4180 asks when it holds a comma, a quote or a line break.
inline std::string CsvText(const std::string& v) {
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string q = "\"";
  for (char c : v) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

inline std::string CsvCell(const Cell& c) {
  struct {
    std::string operator()(NoValue) const { return ""; }
    std::string operator()(double v) const { return CsvNumber(v); }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "1" : "0"; }  // JSON: true, false
    std::string operator()(const std::string& v) const { return CsvText(v); }
  } visit;
  return std::visit(visit, c);
}

inline nlohmann::ordered_json JsonCell(const Cell& c) {
  struct {
    nlohmann::ordered_json operator()(NoValue) const { return nullptr; }
    nlohmann::ordered_json operator()(double v) const { return JsonNumber(v); }
    nlohmann::ordered_json operator()(std::int64_t v) const { return v; }
    nlohmann::ordered_json operator()(bool v) const { return v; }
    nlohmann::ordered_json operator()(const std::string& v) const { return v; }
  } visit;
  return std::visit(visit, c);
}

template <class Row>
std::string CsvHeader(const Columns<Row>& columns) {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    out += (i > 0 ? "," : "") + CsvText(columns[i].name);
  }
  return out;
}

template <class Row>
std::string CsvLine(const Columns<Row>& columns, const Row& row) {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) out += ',';
    out += CsvCell(columns[i].value(row));
  }
  return out;
}

// The header line and one line per row, each ending in a newline.
template <class Row, class Rows>
std::string Csv(const Columns<Row>& columns, const Rows& rows) {
  std::string out = CsvHeader(columns) + "\n";
  for (const Row& r : rows) out += CsvLine(columns, r) + "\n";
  return out;
}

template <class Row>
nlohmann::ordered_json JsonObject(const Columns<Row>& columns, const Row& row) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& c : columns) out[c.name] = JsonCell(c.value(row));
  return out;
}

template <class Row, class Rows>
nlohmann::ordered_json JsonArray(const Columns<Row>& columns, const Rows& rows) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const Row& r : rows) out.push_back(JsonObject(columns, r));
  return out;
}

// The docs table of a row type: name, unit, meaning.
template <class Row>
std::string MarkdownColumns(const Columns<Row>& columns) {
  auto escaped = [](std::string_view text) {  // a | inside a cell would end it
    std::string out;
    for (char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
    return out;
  };
  std::string out = "| column | unit | meaning |\n|---|---|---|\n";
  for (const auto& c : columns) {
    out += fmt::format("| `{}` | {} | {} |\n", c.name, c.unit.empty() ? "-" : c.unit,
                       escaped(c.meaning));
  }
  return out;
}

// Helpers for accessors: an optional number as a cell, an integer of any width as a cell.
template <class T>
Cell Optional(const T& v) {
  return v ? Cell(static_cast<double>(*v)) : Cell(NoValue{});
}
template <class T>
Cell Integer(T v) {
  return Cell(static_cast<std::int64_t>(v));
}

}  // namespace qocsim::core
