#include "control/consensus.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "control/period.h"

namespace qocsim::control {

using core::AtKey;
using core::BadInput;

std::string Describe(const OnLossConfig& loss) {
  if (loss.mode != OnLossConfig::Mode::kTimeout) return ToString(loss.mode);
  return fmt::format("timeout {}", loss.timeout_periods);
}

core::Result<ConsensusModel> ConsensusModel::Make(const ConsensusConfig& c) {
  if (c.robots < 2) return BadInput(fmt::format("must be >= 2, got {}", c.robots), AtKey("robots"));
  if (!(c.kappa > 0.0) || !std::isfinite(c.kappa)) {
    return BadInput(fmt::format("must be > 0, got {}", c.kappa), AtKey("kappa"));
  }
  if (c.period_ns <= 0) return BadInput("must be > 0", AtKey("period"));
  if (c.horizon_ns <= 0) return BadInput("must be > 0", AtKey("horizon"));
  if (c.horizon_ns / c.period_ns > 1'000'000'000)
    return BadInput("more than 1e9 periods", AtKey("horizon"));
  if (c.sample_offset_ns < 0 || c.sample_offset_ns >= c.period_ns) {
    return BadInput("must be in [0, period)", AtKey("sample_offset"));
  }
  if (c.on_loss.mode == OnLossConfig::Mode::kTimeout && c.on_loss.timeout_periods < 0) {
    return BadInput("must be >= 0", AtKey("timeout_periods"));
  }
  if (c.topology.kind == TopologyKind::kRandomGeometric && !(c.topology.radius > 0.0)) {
    return BadInput("must be > 0", AtKey("radius"));
  }
  if (!(c.unstable_auc > 0.0)) return BadInput("must be > 0", AtKey("unstable_auc"));
  if (c.command_deadline_ns < 0)
    return BadInput("must be >= 0 (0: none)", AtKey("command_deadline"));
  ConsensusModel m;
  m.config_ = c;
  m.horizon_s_ = core::ToSeconds(c.horizon_ns);
  switch (c.on_loss.mode) {
    case OnLossConfig::Mode::kHold:
      m.missed_limit_ = std::numeric_limits<double>::infinity();
      break;
    case OnLossConfig::Mode::kZero:
      m.missed_limit_ = 0.0;
      break;
    case OnLossConfig::Mode::kTimeout:
      m.missed_limit_ = c.on_loss.timeout_periods;
      break;
  }
  return m;
}

double RunMetrics::MeanAuc() const {
  double sum = 0.0;
  int n = 0;
  for (const auto& r : robots) {
    if (!r.excluded) {
      sum += r.auc;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

RunMetrics::FleetSums RunMetrics::Fleet() const {
  FleetSums s;
  for (const auto& r : robots) {
    s.cost += diverged ? std::numeric_limits<double>::infinity() : r.auc * r.delta0_sq;
    s.delta0_sq += r.delta0_sq;
  }
  return s;
}

double RobotQoc(double auc, double auc_max, double unstable_auc) {
  if (!std::isfinite(auc) || auc > unstable_auc || !(auc_max > 0.0)) return 0.0;
  return std::clamp((auc_max - auc) / auc_max, 0.0, 1.0);
}

RunMetrics SimulateRun(const ConsensusModel& model, const RunInputs& in, core::RandomLanes& rng,
                       std::vector<std::vector<PathPoint>>* paths) {
  const ConsensusConfig& c = model.config();
  RunState s(model, in);
  const int n = s.n;
  if (paths) {
    paths->assign(n, {});
    for (int i = 0; i < n; ++i) (*paths)[i].push_back({0.0, {s.yx[i], s.yy[i]}});
  }
  // Before the first sample the robots stand still.
  Rest(s, std::min(core::ToSeconds(c.sample_offset_ns), model.horizon_s()));
  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const double tk = core::ToSeconds(tk_ns);
    const double len = core::ToSeconds(std::min(c.period_ns, c.horizon_ns - tk_ns));
    DrawOutcomes(s, rng);
    ComputeCommands(s, ReceiveUplinks(s));
    double norm2 = 0.0;
    if (paths) {
      for (int i = 0; i < n; ++i) {
        const RobotSegments seg = MoveRobot(s, i, len);
        if (seg.switch_at > 0.0) {
          (*paths)[i].push_back({tk + seg.switch_at,
                                 {seg.start.x + seg.v_before.x * seg.switch_at,
                                  seg.start.y + seg.v_before.y * seg.switch_at}});
        }
        if (len - seg.switch_at > 0.0) (*paths)[i].push_back({tk + len, {s.yx[i], s.yy[i]}});
      }
      norm2 = SquaredNorm(s);
    } else {
      norm2 = MovePeriod(s, len);
    }
    if (CheckDivergence(s, norm2, tk + len)) break;
  }
  RunMetrics out = FinishRun(model, s);
  if (paths) {
    for (int i = 0; i < n && !out.diverged; ++i) {
      out.robots[i].settling_time = SettlingTime((*paths)[i], s.centre, 0.01);
    }
    for (auto& path : *paths) {  // report paths in world coordinates of x - r
      for (auto& p : path) p.y = {p.y.x + s.shift.x, p.y.y + s.shift.y};
    }
  }
  return out;
}

std::vector<Point2> UniformSquareLayout(int robots, double side, core::RandomStream& rng) {
  std::vector<Point2> pts(robots);
  for (auto& p : pts) {
    p.x = rng.Uniform(-0.5 * side, 0.5 * side);
    p.y = rng.Uniform(-0.5 * side, 0.5 * side);
  }
  return pts;
}

double SettlingTime(const std::vector<PathPoint>& path, Point2 xc, double fraction) {
  if (path.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto delta = [&](const PathPoint& p) { return Point2{p.y.x - xc.x, p.y.y - xc.y}; };
  const Point2 d0 = delta(path.front());
  const double thr2 = fraction * fraction * (d0.x * d0.x + d0.y * d0.y);
  const Point2 end = delta(path.back());
  if (end.x * end.x + end.y * end.y >= thr2) return std::numeric_limits<double>::quiet_NaN();
  // Walk back while points are inside the ball (a ball is convex: a segment between two inside
  // points stays inside); the segment from the last outside point enters the ball at the
  // smaller root of |a + s e|^2 = thr^2.
  for (std::size_t k = path.size() - 1; k > 0; --k) {
    const Point2 a = delta(path[k - 1]), b = delta(path[k]);
    const double cc = a.x * a.x + a.y * a.y - thr2;
    if (cc < 0.0) continue;
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double aa = ex * ex + ey * ey, bb = 2.0 * (a.x * ex + a.y * ey);
    const double s_cross = (-bb - std::sqrt(std::max(bb * bb - 4.0 * aa * cc, 0.0))) / (2.0 * aa);
    return path[k - 1].t + std::clamp(s_cross, 0.0, 1.0) * (path[k].t - path[k - 1].t);
  }
  return 0.0;
}

}  // namespace qocsim::control
