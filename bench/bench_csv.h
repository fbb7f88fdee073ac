#pragma once
// A bench program's CSV through the project's one column writer (core/columns.h): each program
// declares its row's columns once, so a header cannot drift from its values.
#include <cmath>
#include <cstdio>

#include "core/columns.h"

namespace qocsim::bench {

// A measured value to `decimals` places: more digits of a timing are noise.
inline core::Cell Rounded(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return core::Cell(std::round(v * scale) / scale);
}

template <class Row>
void PrintHeader(const core::Columns<Row>& columns) {
  std::printf("%s\n", core::CsvHeader(columns).c_str());
}
template <class Row>
void PrintRow(const core::Columns<Row>& columns, const Row& row) {
  std::printf("%s\n", core::CsvLine(columns, row).c_str());
  std::fflush(stdout);  // rows appear as they are measured
}

}  // namespace qocsim::bench
