#include "viz/stability_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace qocsim::viz {

render::Figure StabilityFigure(const std::vector<control::StabilityRow>& rows,
                               const control::StabilityConfig& c, const std::string& law) {
  render::Figure fig;
  fig.title = fmt::format("Mean-square stability (N={}, tau {}, on a miss: {}, {})", c.robots,
                          core::FormatDuration(c.period_ns), control::Describe(c.on_loss), law);
  render::Panel p{"stable above each curve", "loop delay d [ms]", "loop reliability p", false, {}};
  p.y_from_zero = true;
  for (double gain : c.gains) {
    render::Series s;
    s.name = fmt::format("p*_MS, kappa N tau = {}", gain);
    for (const auto& r : rows) {
      if (r.gain == gain && !std::isnan(r.p_star)) {
        s.x.push_back(core::ToMs(r.delay_ns));
        s.y.push_back(r.p_star);
      }
    }
    p.series.push_back(std::move(s));
  }
  render::Series law_series;
  law_series.name = "q_ul F_back(d) q_dl";
  law_series.dashed = true;
  for (const auto& r : rows) {
    if (r.gain != c.gains.front()) continue;
    law_series.x.push_back(core::ToMs(r.delay_ns));
    law_series.y.push_back(r.p_law);
  }
  p.series.push_back(std::move(law_series));
  fig.panels.push_back(std::move(p));
  fig.panel_width = 760;
  return fig;
}

}  // namespace qocsim::viz
