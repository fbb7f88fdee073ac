#include "core/columns.h"

#include <gtest/gtest.h>

#include <limits>
#include <optional>

namespace qocsim::core {
namespace {

struct Row {
  std::string name;
  double value;
  std::optional<double> maybe;
  int count;
  bool ok;
};

const Columns<Row>& RowColumns() {
  static const Columns<Row> columns = {
      {"name", "", CellKind::kText, "a name", [](const Row& r) { return Cell(r.name); }},
      {"value_ms", "ms", CellKind::kNumber, "a | b", [](const Row& r) { return Cell(r.value); }},
      {"maybe", "", CellKind::kNumber, "absent or not",
       [](const Row& r) { return Optional(r.maybe); }},
      {"count", "", CellKind::kInteger, "n", [](const Row& r) { return Integer(r.count); }},
      {"ok", "", CellKind::kFlag, "flag", [](const Row& r) { return Cell(r.ok); }},
  };
  return columns;
}

TEST(Columns, CsvHeaderAndRowsFollowTheOneList) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Row> rows = {{"a", 0.1, 2.5, 3, true},
                                 {"b", -nan, std::nullopt, -1, false},
                                 {"c", -std::numeric_limits<double>::infinity(), 1e-300, 0, true}};
  // Shortest round-trip decimals; -NaN is "nan" too, so a reader sees one spelling.
  EXPECT_EQ(Csv(RowColumns(), rows),
            "name,value_ms,maybe,count,ok\n"
            "a,0.1,2.5,3,1\n"
            "b,nan,,-1,0\n"
            "c,-inf,1e-300,0,1\n");
}

TEST(Columns, JsonHasNullForNonFiniteAndAbsentAndTypedFlags) {
  const Row r{"x", std::numeric_limits<double>::infinity(), std::nullopt, 7, false};
  EXPECT_EQ(JsonObject(RowColumns(), r).dump(),
            R"({"name":"x","value_ms":null,"maybe":null,"count":7,"ok":false})");
  const Row s{"y", 1.25, 0.5, 0, true};
  EXPECT_EQ(JsonObject(RowColumns(), s).dump(),
            R"({"name":"y","value_ms":1.25,"maybe":0.5,"count":0,"ok":true})");
}

TEST(Columns, MarkdownEscapesAPipeInsideACell) {
  const std::string md = MarkdownColumns(RowColumns());
  EXPECT_NE(md.find("| `value_ms` | ms | a \\| b |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| `name` | - | a name |\n"), std::string::npos) << md;
}

}  // namespace
}  // namespace qocsim::core
