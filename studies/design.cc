#include "studies/design.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/json.h"

namespace qocsim::studies {
namespace {

// The finer grid's axis around `at`, one coarse step either side, `points` values; periods are
// snapped to whole slots and kept positive, products kept positive.
std::vector<double> Around(double at, double step, int points) {
  std::vector<double> out;
  for (int k = 0; k < points; ++k) {
    out.push_back(at + step * (2.0 * k / (points - 1) - 1.0));
  }
  return out;
}

double Step(const std::vector<double>& axis, std::size_t at) {
  if (axis.size() < 2) return axis[at] / 4.0;
  return at + 1 < axis.size() ? axis[at + 1] - axis[at] : axis[at] - axis[at - 1];
}

}  // namespace

core::Result<Design> ComputeDesign(const sim::SceneConfig& scene, const DesignConfig& c,
                                   const std::function<void(std::size_t, std::size_t)>& progress) {
  Design d;
  d.unstable_auc = scene.scenario.table.consensus.unstable_auc;
  // Finer periods are whole slots and whole physics steps (every period the scene accepts).
  d.slot_ns = std::lcm(network::SlotLengthNs(scene.scenario.cell.grid.mu), scene.physics_dt_ns);
  const double scene_product = GainProduct(scene);
  const std::size_t per_policy =
      c.periods.size() * c.products.size() + static_cast<std::size_t>(c.refine * c.refine) + 1;
  const std::size_t total = per_policy * c.policies.size();
  std::size_t done = 0;
  auto point = [&](core::TimeNs period, double product,
                   control::LateCommand late) -> core::Result<PeriodRow> {
    auto row = ComputeRow(scene, period, product, late);
    if (progress) progress(++done, total);
    return row;
  };
  for (control::LateCommand late : c.policies) {
    PolicyDesign p;
    p.late = late;
    auto keep_best = [&](const PeriodRow& r) {
      if (!Stable(r, d.unstable_auc)) return;
      if (!p.best || r.measured.auc_mean < p.best->measured.auc_mean) p.best = r;
    };
    for (core::TimeNs period : c.periods) {
      for (double product : c.products) {
        auto row = point(period, product, late);
        if (!row.ok()) return row.error();
        keep_best(*row);
        p.grid.push_back(*row);
      }
    }
    if (p.best) {  // a finer grid around the best cell, one coarse step either side
      std::vector<double> ms, gains = c.products;
      for (core::TimeNs t : c.periods) ms.push_back(core::ToSeconds(t));
      const auto i = static_cast<std::size_t>(
          std::find(ms.begin(), ms.end(), core::ToSeconds(p.best->period_ns)) - ms.begin());
      const auto j = static_cast<std::size_t>(
          std::find(gains.begin(), gains.end(), p.best->product) - gains.begin());
      std::vector<core::TimeNs> periods;
      for (double t : Around(ms[i], Step(ms, i), c.refine)) {
        const auto slots = std::llround(t * 1e9 / static_cast<double>(d.slot_ns));
        if (slots < 1) continue;
        const core::TimeNs snapped = slots * d.slot_ns;
        if (periods.empty() || periods.back() != snapped) periods.push_back(snapped);
      }
      const PeriodRow centre = *p.best;
      for (core::TimeNs period : periods) {
        for (double product : Around(gains[j], Step(gains, j), c.refine)) {
          if (!(product > 0.0)) continue;
          if (period == centre.period_ns && product == centre.product) continue;  // on the grid
          auto row = point(period, product, late);
          if (!row.ok()) return row.error();
          keep_best(*row);
          p.refined.push_back(*row);
        }
      }
    }
    auto own = point(scene.period_ns(), scene_product, late);
    if (!own.ok()) return own.error();
    p.scene = *own;
    d.policies.push_back(std::move(p));
  }
  if (progress) progress(done, done);  // the finer grids skip what is off the slot grid
  return d;
}

std::string DesignCsv(const Design& d) {
  std::vector<PeriodRow> rows;
  for (const PolicyDesign& p : d.policies) {
    rows.insert(rows.end(), p.grid.begin(), p.grid.end());
    rows.insert(rows.end(), p.refined.begin(), p.refined.end());
  }
  return PeriodsCsv(rows);
}

std::string DesignJson(const Design& d, const std::string& command_line) {
  using nlohmann::ordered_json;
  auto point = [&](const PeriodRow& r) {
    return ordered_json{{"period_ms", core::ToMs(r.period_ns)},
                        {"gain_product", r.product},
                        {"kappa", r.kappa},
                        {"method", control::ToString(r.measured.method)},
                        {"fleet_auc_s", core::JsonNumber(r.measured.auc_mean)},
                        {"auc_ci95_s", core::JsonNumber(r.measured.auc_ci95)},
                        {"ms_radius", core::JsonNumber(r.measured.ms_radius)},
                        {"stable", Stable(r, d.unstable_auc)}};
  };
  ordered_json policies = ordered_json::array();
  for (const PolicyDesign& p : d.policies) {
    ordered_json j{{"late_command", control::ToString(p.late)},
                   {"points", p.grid.size() + p.refined.size()},
                   {"best", p.best ? point(*p.best) : ordered_json(nullptr)},
                   {"scene", point(p.scene)}};
    j["scene_over_best"] =
        p.best ? core::JsonNumber(p.scene.measured.auc_mean / p.best->measured.auc_mean)
               : ordered_json(nullptr);
    policies.push_back(j);
  }
  ordered_json doc{{"qocsim_version", QOCSIM_VERSION},
                   {"command", command_line},
                   {"unstable_auc_s", d.unstable_auc},
                   {"policies", policies}};
  return doc.dump(2) + "\n";
}

}  // namespace qocsim::studies
