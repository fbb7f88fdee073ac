#include "viz/curves_figure.h"

namespace qocsim::viz {

render::Figure CurvesFigure(
    const std::vector<std::pair<std::string, sim::DisagreementCurve>>& curves,
    const std::string& title) {
  render::Figure fig;
  fig.title = title;
  render::Panel panel{"disagreement |x_i - r_i - x_C|", "time [s]", "|delta| [m]", true, {}};
  for (const auto& [name, c] : curves) {
    render::Series s{name + " mean", c.t, c.mean, {}, {}, "", false, false};
    panel.series.push_back(s);
    if (curves.size() == 1) {
      panel.series.push_back({"p50", c.t, c.p50, {}, {}, "", true, false});
      panel.series.push_back({"p90", c.t, c.p90, {}, {}, "", true, false});
      panel.series.push_back({"max", c.t, c.max, {}, {}, "", true, false});
    }
  }
  fig.panels.push_back(panel);
  fig.panel_width = 760;
  return fig;
}

}  // namespace qocsim::viz
