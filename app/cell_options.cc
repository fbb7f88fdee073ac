#include "app/cell_options.h"

#include "app/cli_util.h"

namespace qocsim::app {

void AddCellOptions(CLI::App& app, CellFlags& f, bool with_pattern) {
  app.add_option("--robots", f.robots, "Fleet size")->capture_default_str();
  app.add_option("--bandwidth", f.bandwidth, "Channel bandwidth, e.g. 50MHz")
      ->capture_default_str();
  app.add_option("--mu", f.mu, "NR numerology (SCS 15 * 2^mu kHz)")->capture_default_str();
  app.add_option("--mcs", f.mcs, "MCS index")->capture_default_str();
  app.add_option("--mcs-table", f.mcs_table, "1: 64QAM (38.214 Table 5.1.3.1-1), 2: 256QAM")
      ->capture_default_str();
  app.add_option("--payload", f.payload, "Packet per robot per period and direction, e.g. 640B")
      ->capture_default_str();
  app.add_option("--period", f.period, "Control period, e.g. 10ms")->capture_default_str();
  if (with_pattern) {
    app.add_option("--pattern", f.pattern, "TDD pattern over U/D/S")->capture_default_str();
  }
  app.add_option("--method", f.method, "PRB dimensioning: rate (TS 38.306, the paper's) | tbs")
      ->capture_default_str();
}

core::Result<network::DimensioningConfig> ToCellConfig(const CellFlags& f) {
  network::DimensioningConfig c;
  c.robots = f.robots;
  auto bw = core::ParseFrequency(f.bandwidth);
  if (!bw.ok()) return core::BadInput(bw.error().message, "--bandwidth");
  c.bandwidth_hz = *bw;
  core::TimeNs period = 0;
  QOCSIM_TRY(ReadDurationFlag(f.period, "--period", period));
  c.grid = {f.mu, period, f.pattern};
  auto method = network::ParseDimensioningMethod(f.method);
  if (!method.ok()) return core::BadInput(method.error().message, "--method");
  c.method = *method;
  auto table = network::ParseMcsTable(f.mcs_table);
  if (!table.ok()) return core::BadInput(table.error().message, "--mcs-table");
  c.link.mcs_table = *table;
  c.link.mcs = f.mcs;
  auto payload = core::ParseDataSize(f.payload);
  if (!payload.ok()) return core::BadInput(payload.error().message, "--payload");
  c.link.payload_bits = *payload;
  return c;
}

}  // namespace qocsim::app
