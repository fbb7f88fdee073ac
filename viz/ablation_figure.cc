#include "viz/ablation_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace qocsim::viz {

// The ablation's network effect: per level, the fleet AUC with a perfect network and with the
// scene's, with their 95% CIs over seeds; and Q_net.
render::Figure AblationNetworkFigure(const studies::AblationResult& r) {
  render::Figure fig;
  fig.title = fmt::format("What the network costs at each effect level ({} seeds)", r.seeds);
  render::Panel auc{"fleet AUC", "effect level", "fleet AUC [s]", false, {}};
  render::Panel qnet{"Q_net = perfect / actual (1: the network costs nothing)",
                     "effect level",
                     "Q_net",
                     false,
                     {}};
  auc.y_from_zero = true;  // bars; Q_net as points, on an axis that shows its differences
  render::Series perfect{"perfect network", {}, {}, {}, {}, "", false, true, true};
  render::Series actual{"scene's network", {}, {}, {}, {}, "", false, true, true};
  render::Series ratio{"Q_net", {}, {}, {}, {}, "", false, true, false};
  auto add = [](render::Series& s, double x, const control::Estimate& e) {
    s.x.push_back(x), s.y.push_back(e.mean);
    s.lo.push_back(e.mean - e.ci95), s.hi.push_back(e.mean + e.ci95);
  };
  for (std::size_t l = 0; l < r.levels.size(); ++l) {
    const double x = static_cast<double>(l + 1);
    add(perfect, x, r.levels[l].fleet_auc_perfect);
    add(actual, x, r.levels[l].fleet_auc);
    add(ratio, x, r.levels[l].q_net);
    auc.x_ticks.emplace_back(x, r.levels[l].level.name);
    qnet.x_ticks.emplace_back(x, r.levels[l].level.name);
  }
  auc.series = {perfect, actual};
  qnet.series = {ratio};
  fig.panels = {auc, qnet};
  return fig;
}

}  // namespace qocsim::viz
