#pragma once
// The cell flags shared by `qocsim dimension`, `schedule` and `paper`: fleet size, bandwidth,
// numerology, period, pattern, MCS, payload and dimensioning method.
#include <CLI/CLI.hpp>
#include <string>

#include "core/result.h"
#include "network/dimensioning.h"

namespace qocsim::app {

struct CellFlags {
  int robots = 80, mu = 1, mcs = 7, mcs_table = 1;
  std::string bandwidth = "50MHz", payload = "640B", period = "10ms";
  std::string pattern = "UUUDD", method = "rate";
};

// `with_pattern`: `qocsim paper` sweeps the pattern itself.
void AddCellOptions(CLI::App& app, CellFlags& f, bool with_pattern);

// The cell config, each parse error naming its flag.
core::Result<network::DimensioningConfig> ToCellConfig(const CellFlags& f);

}  // namespace qocsim::app
