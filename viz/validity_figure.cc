#include "viz/validity_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace qocsim::viz {

// Two heatmaps over (spread, gain): physical / ideal fleet AUC with the validity region
// outlined, and the physical fleet's Q_net.
render::Figure ValidityFigure(const studies::ValidityMap& m) {
  render::Figure fig;
  fig.title = fmt::format("Validity map of the QoC abstraction: {} ({} robots, {})", m.scene,
                          m.robots, m.model);
  render::Heatmap ratio, qnet;
  for (double s : m.spreads) ratio.columns.push_back(fmt::format("x{:g}", s));
  for (double g : m.gains) ratio.rows.push_back(fmt::format("{:g}", g));
  qnet.columns = ratio.columns;
  qnet.rows = ratio.rows;
  ratio.log_scale = true;
  ratio.low_is_good = true;  // a ratio of 1: the table predicts the AGVs
  ratio.value_label = "physical / ideal fleet AUC";
  qnet.value_label = "Q_net";
  for (const studies::ValidityCell& v : m.cells) {
    // A growing loop has no ratio the table could predict: grey, labelled with its growth.
    ratio.values.push_back(v.unstable ? std::nan("") : v.ratio);
    ratio.text.push_back(v.unstable ? fmt::format("unstable {:+.2f}/s", v.growth_rate) : "");
    ratio.marked.push_back(v.valid);
    qnet.values.push_back(v.q_net_physical);
    qnet.marked.push_back(v.q_net_physical < 0.95);
  }
  ratio.mark_legend = fmt::format("ratio <= {:g}: the table predicts the AGVs", m.valid_ratio);
  qnet.mark_legend = "Q_net < 0.95: the network matters";
  render::Panel a{
      "physical / ideal fleet AUC", "initial spread (x the scene's)", "kappa N tau", false, {}};
  a.heatmap = ratio;
  render::Panel b{"Q_net of the physical fleet (perfect / scene's network)",
                  "initial spread (x the scene's)",
                  "kappa N tau",
                  false,
                  {}};
  b.heatmap = qnet;
  fig.panels = {a, b};
  fig.panel_width = 620;
  fig.height = 460;
  return fig;
}

}  // namespace qocsim::viz
