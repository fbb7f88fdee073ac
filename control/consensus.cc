#include "control/consensus.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "control/run_state.h"
#include "control/segment.h"
#include "core/assert.h"
#include "core/simd.h"

namespace qocsim::control {
namespace {

using core::BadInput;

// Positions beyond this many initial spreads count as divergence (a stable run stays within a
// few spreads; an unstable one passes this within a few dozen periods).
constexpr double kDivergenceFactor = 1e6;
// |delta_i(0)| below this fraction of the initial RMS spread: AUC_i is not meaningful.
constexpr double kExcludeFraction = 1e-9;

using core::simd::F64x8;
using core::simd::I64x8;
using core::simd::kLanes;
using core::simd::Load;
using core::simd::Splat;
using core::simd::Store;


// Pass 1 of a period: loop outcomes from this period's uniforms (u < p: delivered;
// p <= u < q_ul: uplink only; else uplink lost), the edge refreshes what arrived, and the sums
// the complete graph needs. Lost packets are counted into `lost` (uplinks, then commands).
struct UplinkSums {
  double hx = 0.0, hy = 0.0, uplinks_lost = 0.0, commands_lost = 0.0;
};

QOCSIM_SIMD_CLONES UplinkSums ReceiveUplinks(RunState& s) {
  const F64x8 one = Splat(1.0), zero = Splat(0.0);
  F64x8 sum_x = zero, sum_y = zero, ul_lost = zero, cmd_lost = zero;
  for (int i = 0; i < s.padded; i += kLanes) {
    const F64x8 u = Load(&s.uniform[i]);
    const I64x8 ul = u < Load(&s.q_ul[i]);
    const I64x8 got = u < Load(&s.p[i]);
    const F64x8 ul_ok = ul ? one : zero, delivered = got ? one : zero;
    Store(&s.ul_ok[i], ul_ok);
    Store(&s.delivered[i], delivered);
    ul_lost += one - ul_ok;
    cmd_lost += ul_ok - delivered;
    const F64x8 hx = ul ? Load(&s.yx[i]) : Load(&s.hx[i]);
    const F64x8 hy = ul ? Load(&s.yy[i]) : Load(&s.hy[i]);
    Store(&s.hx[i], hx);
    Store(&s.hy[i], hy);
    sum_x += hx;
    sum_y += hy;
  }
  return {core::simd::Sum(sum_x), core::simd::Sum(sum_y), core::simd::Sum(ul_lost),
          core::simd::Sum(cmd_lost)};
}

// Commands of a general graph into ux, uy (the complete graph computes them on the fly).
void ComputeGraphCommands(const Graph& g, double kappa, int n, RunState& s) {
  for (int i = 0; i < n; ++i) {
    double ax = 0.0, ay = 0.0;
    for (int k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
      const int z = g.neighbours[k];
      ax += s.hx[z] - s.hx[i];
      ay += s.hy[z] - s.hy[i];
    }
    s.ux[i] = kappa * ax;
    s.uy[i] = kappa * ay;
  }
}

// Pass 2: one period of motion for every robot: the command in effect until the new one takes
// effect (at `delay`, capped at `len`), then the new command, or on_loss after a miss.
// `missed_limit` is how many missed periods a command survives (infinite: hold). With
// kComplete the new command is kappa * (sum - n * h) from pass 1's sums. Returns sum |y|^2.
template <bool kComplete>
QOCSIM_SIMD_CLONES double AdvancePeriod(RunState& s, double len, double missed_limit, double kappa,
                                        double n, UplinkSums sums) {
  const F64x8 vlen = Splat(len), vlimit = Splat(missed_limit), zero = Splat(0.0);
  const F64x8 vkappa = Splat(kappa), vn = Splat(n), vsx = Splat(sums.hx), vsy = Splat(sums.hy);
  F64x8 norm2 = zero;
  for (int i = 0; i < s.padded; i += kLanes) {
    F64x8 x = Load(&s.yx[i]), y = Load(&s.yy[i]), vx = Load(&s.cx[i]), vy = Load(&s.cy[i]);
    F64x8 a2 = Load(&s.s2[i]), ax = Load(&s.s1x[i]), ay = Load(&s.s1y[i]), e = Load(&s.energy[i]);
    const F64x8 d = Load(&s.delay[i]);
    const F64x8 before = d < vlen ? d : vlen;
    Advance(x, y, vx, vy, before, a2, ax, ay, e);
    F64x8 new_x, new_y;
    if constexpr (kComplete) {
      new_x = vkappa * (vsx - vn * Load(&s.hx[i]));
      new_y = vkappa * (vsy - vn * Load(&s.hy[i]));
    } else {
      new_x = Load(&s.ux[i]);
      new_y = Load(&s.uy[i]);
    }
    const I64x8 got = Load(&s.delivered[i]) != zero;
    const F64x8 m = got ? zero : Load(&s.missed[i]) + 1.0;
    const I64x8 stop = m > vlimit;  // never when got: limits are >= 0
    vx = stop ? zero : (got ? new_x : vx);
    vy = stop ? zero : (got ? new_y : vy);
    Advance(x, y, vx, vy, vlen - before, a2, ax, ay, e);
    Store(&s.yx[i], x), Store(&s.yy[i], y), Store(&s.cx[i], vx), Store(&s.cy[i], vy);
    Store(&s.missed[i], m);
    Store(&s.s2[i], a2), Store(&s.s1x[i], ax), Store(&s.s1y[i], ay), Store(&s.energy[i], e);
    norm2 += x * x + y * y;
  }
  return core::simd::Sum(norm2);
}

// The same motion, robot by robot, recording every breakpoint (for settling time and curves).
// Commands come from ux, uy. Returns sum |y|^2.
double AdvancePeriodRecorded(RunState& s, int n, double tk, double len, double missed_limit,
                             std::vector<std::vector<PathPoint>>& paths) {
  double norm2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double before = std::min(s.delay[i], len);
    Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], before, s.s2[i], s.s1x[i], s.s1y[i], s.energy[i]);
    if (before > 0.0) paths[i].push_back({tk + before, {s.yx[i], s.yy[i]}});
    const bool got = s.delivered[i] != 0.0;
    s.missed[i] = got ? 0.0 : s.missed[i] + 1.0;
    if (got) s.cx[i] = s.ux[i], s.cy[i] = s.uy[i];
    if (s.missed[i] > missed_limit) s.cx[i] = 0.0, s.cy[i] = 0.0;
    Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], len - before, s.s2[i], s.s1x[i], s.s1y[i],
            s.energy[i]);
    if (len - before > 0.0) paths[i].push_back({tk + len, {s.yx[i], s.yy[i]}});
    norm2 += s.yx[i] * s.yx[i] + s.yy[i] * s.yy[i];
  }
  return norm2;
}

}  // namespace

core::Result<ConsensusModel> ConsensusModel::Make(const ConsensusConfig& c) {
  if (c.robots < 2) return BadInput(fmt::format("must be >= 2, got {}", c.robots), "robots");
  if (!(c.kappa > 0.0) || !std::isfinite(c.kappa)) {
    return BadInput(fmt::format("must be > 0, got {}", c.kappa), "kappa");
  }
  if (c.period_ns <= 0) return BadInput("must be > 0", "period");
  if (c.horizon_ns <= 0) return BadInput("must be > 0", "horizon");
  if (c.horizon_ns / c.period_ns > 1'000'000'000)
    return BadInput("more than 1e9 periods", "horizon");
  if (c.sample_offset_ns < 0 || c.sample_offset_ns >= c.period_ns) {
    return BadInput("must be in [0, period)", "sample_offset");
  }
  if (c.on_loss.mode == OnLossConfig::Mode::kTimeout && c.on_loss.timeout_periods < 0) {
    return BadInput("must be >= 0", "on_loss.timeout_periods");
  }
  if (c.topology.kind == TopologyKind::kRandomGeometric && !(c.topology.radius > 0.0)) {
    return BadInput("must be > 0", "topology.radius");
  }
  if (!(c.unstable_auc > 0.0)) return BadInput("must be > 0", "unstable_auc");
  ConsensusModel m;
  m.config_ = c;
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

double RunMetrics::MeanEnergy() const {
  double sum = 0.0;
  int n = 0;
  for (const auto& r : robots) {
    if (!r.excluded) {
      sum += r.energy;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
}

int RunMetrics::UnstableCount() const {
  return static_cast<int>(std::count_if(robots.begin(), robots.end(), [](const RobotMetrics& r) {
    return !r.excluded && r.unstable;
  }));
}

int RunMetrics::IncludedCount() const {
  return static_cast<int>(std::count_if(robots.begin(), robots.end(),
                                        [](const RobotMetrics& r) { return !r.excluded; }));
}

RunMetrics SimulateRun(const ConsensusModel& model, const RunInputs& in, core::RandomLanes& rng,
                       std::vector<std::vector<PathPoint>>* paths) {
  const ConsensusConfig& c = model.config();
  const int n = c.robots;
  QOCSIM_DEMAND(in.initial != nullptr && static_cast<int>(in.initial->size()) == n);
  QOCSIM_DEMAND(in.loops != nullptr &&
                (in.loops->size() == 1 || static_cast<int>(in.loops->size()) == n));
  QOCSIM_DEMAND(in.offsets == nullptr || static_cast<int>(in.offsets->size()) == n);
  const std::vector<Point2>& x0 = *in.initial;
  const std::vector<LoopParams>& loops = *in.loops;
  auto loop = [&](int i) -> const LoopParams& { return loops.size() == 1 ? loops[0] : loops[i]; };

  RunState s(n);
  // y = x - r with centred offsets, then shifted by its initial centroid (small numbers keep the
  // final AUC subtraction exact to rounding).
  Point2 offset_mean, shift;
  if (in.offsets) {
    for (const auto& r : *in.offsets) offset_mean.x += r.x, offset_mean.y += r.y;
    offset_mean.x /= n, offset_mean.y /= n;
  }
  for (int i = 0; i < n; ++i) {
    const Point2 r = in.offsets ? (*in.offsets)[i] : Point2{};
    s.yx[i] = x0[i].x - (r.x - offset_mean.x);
    s.yy[i] = x0[i].y - (r.y - offset_mean.y);
    shift.x += s.yx[i], shift.y += s.yy[i];
  }
  shift.x /= n, shift.y /= n;
  bool lossless = true;
  for (int i = 0; i < n; ++i) {
    s.yx[i] -= shift.x, s.yy[i] -= shift.y;
    s.hx[i] = s.yx[i], s.hy[i] = s.yy[i];  // the edge knows the start layout
    const LoopParams& lp = loop(i);
    QOCSIM_DEMAND(lp.delay_ns >= 0 && lp.delay_ns <= c.period_ns);
    QOCSIM_DEMAND(lp.p <= lp.q_ul);
    s.delay[i] = core::ToSeconds(lp.delay_ns);
    s.q_ul[i] = lp.q_ul;
    s.p[i] = lp.p;
    lossless = lossless && lp.q_ul >= 1.0 && lp.p >= 1.0;
  }
  const std::vector<double> y0x = s.yx, y0y = s.yy;
  double spread2 = 0.0;
  for (int i = 0; i < n; ++i) spread2 += s.yx[i] * s.yx[i] + s.yy[i] * s.yy[i];
  spread2 /= n;
  const double divergence2 = spread2 * kDivergenceFactor * kDivergenceFactor * n;

  std::vector<Point2> start_points;
  for (int i = 0; i < n; ++i) start_points.push_back({x0[i].x, x0[i].y});
  const Graph graph = MakeGraph(c.topology, start_points);

  RunMetrics out;
  const double horizon = core::ToSeconds(c.horizon_ns);
  const double missed_limit =
      c.on_loss.mode == OnLossConfig::Mode::kHold   ? std::numeric_limits<double>::infinity()
      : c.on_loss.mode == OnLossConfig::Mode::kZero ? 0
                                                    : c.on_loss.timeout_periods;
  if (paths) {
    paths->assign(n, {});
    for (int i = 0; i < n; ++i) (*paths)[i].push_back({0.0, {s.yx[i], s.yy[i]}});
  }

  // Before the first sample the robots stand still.
  const double t_first = std::min(core::ToSeconds(c.sample_offset_ns), horizon);
  for (int i = 0; i < n; ++i) {
    Advance(s.yx[i], s.yy[i], 0.0, 0.0, t_first, s.s2[i], s.s1x[i], s.s1y[i], s.energy[i]);
  }

  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const double tk = core::ToSeconds(tk_ns);
    const double len = core::ToSeconds(std::min(c.period_ns, c.horizon_ns - tk_ns));

    // 1. Loop outcomes: one uniform per robot decides uplink and delivery together
    //    (u < p: delivered; p <= u < q_ul: uplink only; else uplink lost). Lossless loops
    //    skip the draws (u = 0 always succeeds).
    if (!lossless) {
      for (int i = 0; i < s.padded; i += kLanes) rng.NextUniforms(&s.uniform[i]);
    }
    // 2. The edge refreshes what arrived and computes every command.
    const UplinkSums sums = ReceiveUplinks(s);
    out.loops += n;
    out.uplinks_lost += static_cast<std::int64_t>(sums.uplinks_lost);
    out.commands_lost += static_cast<std::int64_t>(sums.commands_lost);
    // 3. Robots move.
    double norm2 = 0.0;
    if (paths) {
      if (graph.complete) {
        for (int i = 0; i < n; ++i) {
          s.ux[i] = c.kappa * (sums.hx - n * s.hx[i]);
          s.uy[i] = c.kappa * (sums.hy - n * s.hy[i]);
        }
      } else {
        ComputeGraphCommands(graph, c.kappa, n, s);
      }
      norm2 = AdvancePeriodRecorded(s, n, tk, len, missed_limit, *paths);
    } else if (graph.complete) {
      norm2 = AdvancePeriod<true>(s, len, missed_limit, c.kappa, n, sums);
    } else {
      ComputeGraphCommands(graph, c.kappa, n, s);
      norm2 = AdvancePeriod<false>(s, len, missed_limit, c.kappa, n, sums);
    }
    if (!(norm2 <= divergence2)) {  // also catches NaN
      out.diverged = true;
      out.diverged_at = tk + len;
      break;
    }
  }

  // 4. Metrics against the consensus point.
  Point2 m;
  if (!c.initial_centroid && !out.diverged) {
    for (int i = 0; i < n; ++i) m.x += s.yx[i], m.y += s.yy[i];
    m.x /= n, m.y /= n;
  }
  out.consensus_point = {m.x + shift.x, m.y + shift.y};
  out.robots.resize(n);
  const double exclude2 = spread2 * kExcludeFraction * kExcludeFraction;
  for (int i = 0; i < n; ++i) {
    RobotMetrics& r = out.robots[i];
    const AucVerdict v = JudgeAuc(s.s2[i], s.s1x[i], s.s1y[i], y0x[i], y0y[i], m.x, m.y, horizon,
                                  exclude2, c.unstable_auc, out.diverged);
    r.auc = v.auc;
    r.excluded = v.excluded;
    r.unstable = v.unstable;
    r.energy = s.energy[i];
    if (paths && !out.diverged) {
      r.settling_time = SettlingTime((*paths)[i], m, 0.01);
    }
  }
  if (paths) {  // report paths in world coordinates of x - r
    for (auto& path : *paths) {
      for (auto& p : path) p.y = {p.y.x + shift.x, p.y.y + shift.y};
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
