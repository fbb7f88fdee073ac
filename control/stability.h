#pragma once
// The mean-square stability region of the consensus loop in the (delay, reliability) plane: for
// each gain kappa N tau and each delay on the slot grid, the smallest loop reliability p*_MS(d)
// above which the disagreement's second moments decay (control/moments.h), and the reliability a
// backhaul law gives at that delay (the stochastic curve) with its own radius.
#include <vector>

#include "control/consensus.h"
#include "core/columns.h"
#include "core/fields.h"
#include "network/delay_law.h"
#include "network/dimensioning.h"

namespace qocsim::control {

struct StabilityConfig {
  int robots = 80;                                     // N
  std::vector<double> gains = {0.5, 1.0, 1.5};         // kappa N tau
  core::TimeNs period_ns = network::kDefaultPeriodNs;  // tau
  int mu = 1;                                          // the delay step: one slot
  OnLossConfig on_loss;
  double q_ul = 0.99, q_dl = 0.99;  // the law's loops: q_ul F_back(d) q_dl
  network::DelayLawConfig backhaul;
};

struct StabilityRow {
  double gain = 0.0;          // kappa N tau
  core::TimeNs delay_ns = 0;  // loop delay d
  // Smallest p (single-p loops) with a radius below 1 for every p above it; NaN: none is stable.
  double p_star = 0.0;
  double p_law = 0.0;    // q_ul F_back(d) q_dl
  double rho_law = 0.0;  // the radius of that loop (decomposed)
};

core::Result<std::vector<StabilityRow>> ComputeStability(const StabilityConfig& config);

// stability.csv's columns.
const core::Columns<StabilityRow>& StabilityColumns();

template <typename A>
void Fields(A& a, StabilityConfig& c) {
  namespace f = core::fields;
  network::FleetSizeField(a, c.robots);
  a.List("gains", c.gains, f::Real(1e-6, 1e6), "kappa N tau, one curve each (comma-separated)");
  network::PeriodField(a, c.period_ns);
  a.Field("mu", c.mu, f::Int(0, 4), "NR numerology: the delay step is one slot, 1 ms / 2^mu");
  a.Field("on_loss", c.on_loss.mode, f::Choice(kOnLossNames, "loss policy"),
          "on a missed command: hold | zero | timeout");
  a.Field("timeout_periods", c.on_loss.timeout_periods, f::Int(0, 1'000'000),
          "timeout: missed periods a command is held");
  LinkReliabilityFields(a, c.q_ul, c.q_dl);  // the law's curve
  a.Section("backhaul", [&] { network::Fields(a, c.backhaul); });
}

}  // namespace qocsim::control
