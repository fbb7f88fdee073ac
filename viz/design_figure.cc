#include "viz/design_figure.h"

#include <fmt/format.h>

#include <cmath>

namespace qocsim::viz {

render::Figure DesignFigure(const studies::Design& d, const studies::DesignConfig& c,
                            const std::string& title) {
  render::Figure fig;
  fig.title = title;
  for (const studies::PolicyDesign& p : d.policies) {
    render::Heatmap map;
    for (core::TimeNs t : c.periods) map.columns.push_back(fmt::format("{:g}", core::ToMs(t)));
    for (double g : c.products) map.rows.push_back(fmt::format("{:g}", g));
    map.log_scale = true;
    map.low_is_good = true;
    map.value_label = "fleet AUC [s]";
    map.values.assign(map.columns.size() * map.rows.size(), std::nan(""));
    map.marked.assign(map.values.size(), 0);
    map.text.assign(map.values.size(), "");
    for (std::size_t k = 0; k < p.grid.size(); ++k) {
      const studies::PeriodRow& r = p.grid[k];
      // The grid is period-major; the heatmap row-major with kappa N tau upwards.
      const std::size_t column = k / c.products.size(), row = k % c.products.size();
      const std::size_t at = row * map.columns.size() + column;
      const bool stable = studies::Stable(r, d.unstable_auc);
      map.values[at] = std::isfinite(r.measured.auc_mean) ? r.measured.auc_mean : std::nan("");
      map.marked[at] = stable;
      if (!std::isfinite(r.measured.auc_mean)) map.text[at] = "diverged";
    }
    map.mark_legend = "stable (mean-square where exact)";
    const std::string method = control::ToString(p.scene.measured.method);
    std::string best = "no stable point";
    if (p.best) {
      best = fmt::format("best {:g} ms, kappa N tau {:.3g}: {:.3g} s",
                         core::ToMs(p.best->period_ns), p.best->product, p.best->measured.auc_mean);
    }
    render::Panel panel{fmt::format("{} ({}): {}", control::ToString(p.late), method, best),
                        "control period tau [ms]",
                        "kappa N tau",
                        false,
                        {}};
    panel.heatmap = map;
    fig.panels.push_back(panel);
  }
  fig.panel_width = 700;
  return fig;
}

}  // namespace qocsim::viz
