#include "control/period.h"

#include <algorithm>
#include <cmath>

#include "control/segment.h"
#include "core/assert.h"
#include "core/simd.h"

namespace qocsim::control {
namespace {

using core::simd::F64x8;
using core::simd::I64x8;
using core::simd::kLanes;
using core::simd::Load;
using core::simd::Splat;
using core::simd::Store;

// Positions beyond this many initial spreads count as divergence (a stable run stays within a
// few spreads; an unstable one passes this within a few dozen periods).
constexpr double kDivergenceFactor = 1e6;
// |delta_i(0)| below this fraction of the initial RMS spread: AUC_i is not meaningful.
constexpr double kExcludeFraction = 1e-9;

QOCSIM_SIMD_CLONES EdgeSums ReceiveLanes(RunState& s, std::int64_t& ul_lost_out,
                                         std::int64_t& cmd_lost_out) {
  const F64x8 one = Splat(1.0), zero = Splat(0.0);
  F64x8 sum_x = zero, sum_y = zero, ul_lost = zero, cmd_lost = zero;
  for (int i = 0; i < s.padded; i += kLanes) {
    const F64x8 u = Load(&s.uniform[i]), active = Load(&s.active[i]);
    const I64x8 ul = u < Load(&s.q_ul[i]);
    const I64x8 got = u < Load(&s.p[i]);
    const F64x8 ul_ok = ul ? one : zero, delivered = got ? one : zero;
    Store(&s.ul_ok[i], ul_ok);
    Store(&s.delivered[i], delivered);
    ul_lost += active - ul_ok * active;
    cmd_lost += ul_ok - delivered;  // padding: 0 - 0
    const F64x8 hx = ul ? Load(&s.yx[i]) : Load(&s.hx[i]);
    const F64x8 hy = ul ? Load(&s.yy[i]) : Load(&s.hy[i]);
    Store(&s.hx[i], hx);
    Store(&s.hy[i], hy);
    sum_x += hx;
    sum_y += hy;
  }
  ul_lost_out += static_cast<std::int64_t>(core::simd::Sum(ul_lost));
  cmd_lost_out += static_cast<std::int64_t>(core::simd::Sum(cmd_lost));
  return {core::simd::Sum(sum_x), core::simd::Sum(sum_y)};
}

QOCSIM_SIMD_CLONES void CompleteGraphCommands(RunState& s, EdgeSums sums) {
  const F64x8 vkappa = Splat(s.kappa), vn = Splat(s.n);
  const F64x8 vsx = Splat(sums.hx), vsy = Splat(sums.hy);
  for (int i = 0; i < s.padded; i += kLanes) {  // padding lanes are never delivered
    Store(&s.ux[i], vkappa * (vsx - vn * Load(&s.hx[i])));
    Store(&s.uy[i], vkappa * (vsy - vn * Load(&s.hy[i])));
  }
}

QOCSIM_SIMD_CLONES double MoveLanes(RunState& s, double len) {
  const F64x8 vlen = Splat(len), vlimit = Splat(s.missed_limit), zero = Splat(0.0);
  F64x8 norm2 = zero;
  for (int i = 0; i < s.padded; i += kLanes) {
    F64x8 x = Load(&s.yx[i]), y = Load(&s.yy[i]), vx = Load(&s.cx[i]), vy = Load(&s.cy[i]);
    F64x8 a2 = Load(&s.s2[i]), ax = Load(&s.s1x[i]), ay = Load(&s.s1y[i]), e = Load(&s.energy[i]);
    F64x8 m = Load(&s.missed[i]);
    const F64x8 d = Load(&s.delay[i]);
    const F64x8 before = d < vlen ? d : vlen;
    Advance(x, y, vx, vy, before, a2, ax, ay, e);
    SwitchCommand(Load(&s.delivered[i]) != zero, vlimit, Load(&s.ux[i]), Load(&s.uy[i]), m, vx, vy);
    Advance(x, y, vx, vy, vlen - before, a2, ax, ay, e);
    Store(&s.yx[i], x), Store(&s.yy[i], y), Store(&s.cx[i], vx), Store(&s.cy[i], vy);
    Store(&s.missed[i], m);
    Store(&s.s2[i], a2), Store(&s.s1x[i], ax), Store(&s.s1y[i], ay), Store(&s.energy[i], e);
    norm2 += x * x + y * y;
  }
  return core::simd::Sum(norm2);
}

}  // namespace

RunState::RunState(const ConsensusModel& model, const RunInputs& in) {
  const ConsensusConfig& c = model.config();
  n = c.robots;
  QOCSIM_DEMAND(in.initial != nullptr && static_cast<int>(in.initial->size()) == n);
  QOCSIM_DEMAND(in.loops != nullptr &&
                (in.loops->size() == 1 || static_cast<int>(in.loops->size()) == n));
  QOCSIM_DEMAND(in.offsets == nullptr || in.offsets->empty() ||
                static_cast<int>(in.offsets->size()) == n);
  padded = core::simd::Padded(n);
  kappa = c.kappa;
  missed_limit = model.missed_limit();
  for (auto* v : {&yx, &yy, &hx, &hy, &ux, &uy, &cx, &cy, &s2, &s1x, &s1y, &energy, &delay, &q_ul,
                  &p, &active, &uniform, &missed}) {
    v->assign(padded, 0.0);
  }
  ul_ok.assign(padded, 1.0);
  delivered.assign(padded, 1.0);

  offset.assign(n, {});
  if (in.offsets && !in.offsets->empty()) {
    Point2 mean;
    for (const Point2& r : *in.offsets) mean.x += r.x / n, mean.y += r.y / n;
    for (int i = 0; i < n; ++i)
      offset[i] = {(*in.offsets)[i].x - mean.x, (*in.offsets)[i].y - mean.y};
  }
  const std::vector<Point2>& x0 = *in.initial;
  for (int i = 0; i < n; ++i) {
    yx[i] = x0[i].x - offset[i].x;
    yy[i] = x0[i].y - offset[i].y;
    shift.x += yx[i], shift.y += yy[i];
  }
  shift.x /= n, shift.y /= n;
  const std::vector<LoopParams>& params = *in.loops;
  for (int i = 0; i < n; ++i) {
    yx[i] -= shift.x, yy[i] -= shift.y;
    hx[i] = yx[i], hy[i] = yy[i];
    const LoopParams& lp = params.size() == 1 ? params[0] : params[i];
    QOCSIM_DEMAND(lp.delay_ns >= 0 && lp.delay_ns <= c.period_ns);
    QOCSIM_DEMAND(lp.p <= lp.q_ul);
    delay[i] = core::ToSeconds(lp.delay_ns);
    q_ul[i] = lp.q_ul;
    p[i] = lp.p;
    active[i] = 1.0;
    lossless = lossless && lp.q_ul >= 1.0 && lp.p >= 1.0;
  }
  y0x = yx, y0y = yy;
  for (int i = 0; i < n; ++i) spread2 += yx[i] * yx[i] + yy[i] * yy[i];
  spread2 /= n;
  divergence2 = spread2 * kDivergenceFactor * kDivergenceFactor * n;
  graph = MakeGraph(c.topology, x0);
}

void DrawOutcomes(RunState& s, core::RandomLanes& rng) {
  if (s.lossless) return;
  for (int i = 0; i < s.padded; i += kLanes) rng.NextUniforms(&s.uniform[i]);
}

EdgeSums ReceiveUplinks(RunState& s) {
  s.loops += s.n;
  return ReceiveLanes(s, s.uplinks_lost, s.commands_lost);
}

void ComputeCommands(RunState& s, EdgeSums sums) {
  if (s.graph.complete) return CompleteGraphCommands(s, sums);
  const Graph& g = s.graph;
  for (int i = 0; i < s.n; ++i) {
    double ax = 0.0, ay = 0.0;
    for (int k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
      const int z = g.neighbours[k];
      ax += s.hx[z] - s.hx[i];
      ay += s.hy[z] - s.hy[i];
    }
    s.ux[i] = s.kappa * ax;
    s.uy[i] = s.kappa * ay;
  }
}

double MovePeriod(RunState& s, double len) { return MoveLanes(s, len); }

RobotSegments MoveRobot(RunState& s, int i, double len) {
  RobotSegments seg{{s.yx[i], s.yy[i]}, {s.cx[i], s.cy[i]}, {}, std::min(s.delay[i], len)};
  Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], seg.switch_at, s.s2[i], s.s1x[i], s.s1y[i],
          s.energy[i]);
  SwitchCommand(s, i);
  seg.v_after = {s.cx[i], s.cy[i]};
  Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], len - seg.switch_at, s.s2[i], s.s1x[i], s.s1y[i],
          s.energy[i]);
  return seg;
}

void Rest(RunState& s, double len) {
  for (int i = 0; i < s.n; ++i) {
    Advance(s.yx[i], s.yy[i], 0.0, 0.0, len, s.s2[i], s.s1x[i], s.s1y[i], s.energy[i]);
  }
}

double SquaredNorm(const RunState& s) {
  double norm2 = 0.0;
  for (int i = 0; i < s.n; ++i) norm2 += s.yx[i] * s.yx[i] + s.yy[i] * s.yy[i];
  return norm2;
}

bool CheckDivergence(RunState& s, double norm2, double t_end) {
  if (norm2 <= s.divergence2) return false;  // NaN fails this too
  s.diverged = true;
  s.diverged_at = t_end;
  s.diverged_reason =
      std::isfinite(norm2) ? "positions beyond 1e6 initial spreads" : "non-finite positions";
  return true;
}

RunMetrics FinishRun(const ConsensusModel& model, RunState& s) {
  const ConsensusConfig& c = model.config();
  const int n = s.n;
  Point2 m;
  if (!c.initial_centroid && !s.diverged) {
    for (int i = 0; i < n; ++i) m.x += s.yx[i], m.y += s.yy[i];
    m.x /= n, m.y /= n;
  }
  s.centre = m;
  RunMetrics out;
  // Offsets are centred, so the centroid of x is the centroid of y, shifted back.
  out.consensus_point = {m.x + s.shift.x, m.y + s.shift.y};
  out.loops = s.loops;
  out.uplinks_lost = s.uplinks_lost;
  out.commands_lost = s.commands_lost;
  out.diverged = s.diverged;
  out.diverged_at = s.diverged_at;
  out.robots.resize(n);
  const double horizon = model.horizon_s();
  const double exclude2 = s.spread2 * kExcludeFraction * kExcludeFraction;
  for (int i = 0; i < n; ++i) {
    RobotMetrics& r = out.robots[i];
    const AucVerdict v = JudgeAuc(s.s2[i], s.s1x[i], s.s1y[i], s.y0x[i], s.y0y[i], m.x, m.y,
                                  horizon, exclude2, c.unstable_auc, s.diverged);
    r.auc = v.auc;
    r.delta0_sq = v.delta0_sq;
    r.excluded = v.excluded;
    r.unstable = v.unstable;
    r.energy = s.energy[i];
  }
  return out;
}

}  // namespace qocsim::control
