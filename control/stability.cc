#include "control/stability.h"

#include <cmath>
#include <limits>

#include "control/moments.h"
#include "network/slot_grid.h"

namespace qocsim::control {

core::Result<std::vector<StabilityRow>> ComputeStability(const StabilityConfig& c) {
  if (c.gains.empty()) return core::BadInput("give at least one gain", core::AtKey("gains"));
  auto grid = network::SlotGrid::Make({c.mu, c.period_ns, "UD"});  // only the slot length is used
  if (!grid.ok()) return grid.error();
  auto law = network::MakeDelayLaw(network::BackhaulWithinPeriod(c.backhaul, c.period_ns));
  if (!law.ok()) return law.error();
  std::vector<StabilityRow> rows;
  for (double gain : c.gains) {
    ConsensusConfig k;
    k.robots = c.robots;
    k.period_ns = c.period_ns;
    k.kappa = gain / (c.robots * core::ToSeconds(c.period_ns));
    k.on_loss = c.on_loss;
    auto model = ConsensusModel::Make(k);
    if (!model.ok()) return model.error();
    QOCSIM_TRY(CheckExactCovers(k));
    for (int j = 0; j <= grid->slots_per_period(); ++j) {
      const core::TimeNs d = j * grid->slot_ns();
      auto rho = [&](double p) { return *MeanSquareRadius(*model, LoopParams::SingleP(d, p)); };
      StabilityRow row{gain, d, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
      if (rho(1.0) < 1.0) {
        // p = 0 never moves (radius 1); below p* losses make the loop diverge.
        double lo = 1e-9, hi = 1.0;
        if (rho(lo) < 1.0) {
          hi = lo;
        } else {
          for (int it = 0; it < 50; ++it) {
            const double mid = 0.5 * (lo + hi);
            (rho(mid) < 1.0 ? hi : lo) = mid;
          }
        }
        row.p_star = hi;
      }
      const LoopParams loop =
          LoopParams::Decomposed(d, c.q_ul, (*law)->Cdf(core::ToSeconds(d)), c.q_dl);
      row.p_law = loop.p;
      row.rho_law = *MeanSquareRadius(*model, loop);
      rows.push_back(row);
    }
  }
  return rows;
}

const core::Columns<StabilityRow>& StabilityColumns() {
  using core::Cell, core::CellKind;
  using R = StabilityRow;
  static const core::Columns<StabilityRow> columns = {
      {"gain", "", CellKind::kNumber, "kappa N tau", [](const R& r) { return Cell(r.gain); }},
      {"d_ms", "ms", CellKind::kNumber, "the loop delay",
       [](const R& r) { return Cell(core::ToMs(r.delay_ns)); }},
      {"p_star", "", CellKind::kNumber, "smallest stable reliability (nan: none)",
       [](const R& r) { return Cell(r.p_star); }},
      {"p_law", "", CellKind::kNumber, "q_ul F_back(d) q_dl",
       [](const R& r) { return Cell(r.p_law); }},
      {"rho_law", "", CellKind::kNumber, "mean-square radius at p_law",
       [](const R& r) { return Cell(r.rho_law); }},
      {"law_stable", "", CellKind::kFlag, "rho_law < 1",
       [](const R& r) { return Cell(r.rho_law < 1.0); }},
  };
  return columns;
}

}  // namespace qocsim::control
