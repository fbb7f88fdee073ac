#include "control/consensus.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/assert.h"

namespace qocsim::control {
namespace {

using core::BadInput;

// Positions beyond this many initial spreads count as divergence (a stable run stays within a
// few spreads; an unstable one passes this within a few dozen periods).
constexpr double kDivergenceFactor = 1e6;
// |delta_i(0)| below this fraction of the initial RMS spread: AUC_i is not meaningful.
constexpr double kExcludeFraction = 1e-9;

// Per-robot state of one run, structure-of-arrays so the robot loops vectorise.
struct RunState {
  explicit RunState(int n)
      : yx(n), yy(n), hx(n), hy(n), ux(n), uy(n), cx(n), cy(n), s2(n), s1x(n), s1y(n), energy(n),
        delay(n), q_ul(n), p(n), uniform(n), ul_ok(n), delivered(n), missed(n) {}
  std::vector<double> yx, yy;    // x - r, shifted by the initial centroid [m]
  std::vector<double> hx, hy;    // x_hat - r at the edge
  std::vector<double> ux, uy;    // command computed this period
  std::vector<double> cx, cy;    // command in effect
  std::vector<double> s2, s1x, s1y, energy;  // integral |y|^2, integral y, integral |u|^2
  std::vector<double> delay, q_ul, p;        // loop parameters: d_e2e [s], probabilities
  std::vector<double> uniform;   // this period's draw per robot
  std::vector<char> ul_ok;
  std::vector<double> delivered;  // 1 or 0: double like the rest, so the motion loop vectorises
  std::vector<double> missed;     // consecutive missed commands (exact integers)
};

// Sum of f(i) over i < n in a fixed order of eight interleaved partial sums: the same bits on
// every run, and the compiler may vectorise it (a plain serial sum is latency-bound).
template <typename F>
inline double FixedOrderSum(int n, F f) {
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    for (int j = 0; j < 8; ++j) acc[j] += f(i + j);
  }
  for (int j = 0; i < n; ++i, ++j) acc[j] += f(i);
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// Exact integrals of y(s) = y0 + v s over [0, len], then the end point.
struct Segment {
  static inline void Advance(double& x, double& y, double vx, double vy, double len, double& s2,
                             double& s1x, double& s1y, double& energy) {
    const double v2 = vx * vx + vy * vy;
    const double len2 = len * len;
    s2 += (x * x + y * y) * len + (x * vx + y * vy) * len2 + v2 * len2 * len * (1.0 / 3.0);
    s1x += x * len + vx * len2 * 0.5;
    s1y += y * len + vy * len2 * 0.5;
    energy += v2 * len;
    x += vx * len;
    y += vy * len;
  }
};

void ComputeCommands(const Graph& g, double kappa, RunState& s, int n) {
  const double* hx = s.hx.data();
  const double* hy = s.hy.data();
  double* ux = s.ux.data();
  double* uy = s.uy.data();
  if (g.complete) {
    const double sx = FixedOrderSum(n, [hx](int i) { return hx[i]; });
    const double sy = FixedOrderSum(n, [hy](int i) { return hy[i]; });
    const double dn = static_cast<double>(n);
    for (int i = 0; i < n; ++i) {
      ux[i] = kappa * (sx - dn * hx[i]);
      uy[i] = kappa * (sy - dn * hy[i]);
    }
    return;
  }
  for (int i = 0; i < n; ++i) {
    double ax = 0.0, ay = 0.0;
    for (int k = g.offsets[i]; k < g.offsets[i + 1]; ++k) {
      const int z = g.neighbours[k];
      ax += hx[z] - hx[i];
      ay += hy[z] - hy[i];
    }
    ux[i] = kappa * ax;
    uy[i] = kappa * ay;
  }
}

// One period of motion for every robot: the command in effect until the new one takes effect
// (at `delay`, capped at `len`), then the new command, or on_loss after a miss. `missed_limit`
// is the number of missed periods a command survives (infinite: hold). Branch-free unless recording, so it vectorises.
template <bool kRecord>
void AdvancePeriod(RunState& s, int n, double tk, double len, double missed_limit,
                   std::vector<std::vector<PathPoint>>* paths) {
  double* __restrict yx = s.yx.data();
  double* __restrict yy = s.yy.data();
  double* __restrict cx = s.cx.data();
  double* __restrict cy = s.cy.data();
  double* __restrict s2 = s.s2.data();
  double* __restrict s1x = s.s1x.data();
  double* __restrict s1y = s.s1y.data();
  double* __restrict energy = s.energy.data();
  double* __restrict missed = s.missed.data();
  const double* __restrict ux = s.ux.data();
  const double* __restrict uy = s.uy.data();
  const double* __restrict delay = s.delay.data();
  const double* __restrict delivered = s.delivered.data();
  for (int i = 0; i < n; ++i) {
    double x = yx[i], y = yy[i], vx = cx[i], vy = cy[i];
    double a2 = s2[i], ax = s1x[i], ay = s1y[i], e = energy[i];
    const double before = delay[i] < len ? delay[i] : len;
    Segment::Advance(x, y, vx, vy, before, a2, ax, ay, e);
    if constexpr (kRecord) {
      if (before > 0.0) (*paths)[i].push_back({tk + before, {x, y}});
    }
    const bool got = delivered[i] != 0.0;
    const double m = got ? 0.0 : missed[i] + 1.0;
    const bool stop = m > missed_limit;  // never when got: limits are >= 0
    const double new_x = ux[i], new_y = uy[i];  // unconditional loads: no branch in the loop
    vx = got ? new_x : vx;
    vy = got ? new_y : vy;
    vx = stop ? 0.0 : vx;
    vy = stop ? 0.0 : vy;
    Segment::Advance(x, y, vx, vy, len - before, a2, ax, ay, e);
    if constexpr (kRecord) {
      if (len - before > 0.0) (*paths)[i].push_back({tk + len, {x, y}});
    }
    yx[i] = x, yy[i] = y, cx[i] = vx, cy[i] = vy, missed[i] = m;
    s2[i] = a2, s1x[i] = ax, s1y[i] = ay, energy[i] = e;
  }
}

}  // namespace

core::Result<ConsensusModel> ConsensusModel::Make(const ConsensusConfig& c) {
  if (c.robots < 2) return BadInput(fmt::format("must be >= 2, got {}", c.robots), "robots");
  if (!(c.kappa > 0.0) || !std::isfinite(c.kappa)) {
    return BadInput(fmt::format("must be > 0, got {}", c.kappa), "kappa");
  }
  if (c.period_ns <= 0) return BadInput("must be > 0", "period");
  if (c.horizon_ns <= 0) return BadInput("must be > 0", "horizon");
  if (c.horizon_ns / c.period_ns > 1'000'000'000) return BadInput("more than 1e9 periods", "horizon");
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
  return static_cast<int>(std::count_if(robots.begin(), robots.end(),
                                        [](const RobotMetrics& r) { return !r.excluded && r.unstable; }));
}

int RunMetrics::IncludedCount() const {
  return static_cast<int>(std::count_if(robots.begin(), robots.end(),
                                        [](const RobotMetrics& r) { return !r.excluded; }));
}

RunMetrics SimulateRun(const ConsensusModel& model, const RunInputs& in, core::RandomStream& rng,
                       std::vector<std::vector<PathPoint>>* paths) {
  const ConsensusConfig& c = model.config();
  const int n = c.robots;
  QOCSIM_DEMAND(in.initial != nullptr && static_cast<int>(in.initial->size()) == n);
  QOCSIM_DEMAND(in.loops != nullptr && (in.loops->size() == 1 || static_cast<int>(in.loops->size()) == n));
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
  const double missed_limit = c.on_loss.mode == OnLossConfig::Mode::kHold
                               ? std::numeric_limits<double>::infinity()
                           : c.on_loss.mode == OnLossConfig::Mode::kZero ? 0
                                                                         : c.on_loss.timeout_periods;
  std::fill(s.ul_ok.begin(), s.ul_ok.end(), 1);
  std::fill(s.delivered.begin(), s.delivered.end(), 1.0);
  if (paths) {
    paths->assign(n, {});
    for (int i = 0; i < n; ++i) (*paths)[i].push_back({0.0, {s.yx[i], s.yy[i]}});
  }

  // Before the first sample the robots stand still.
  const double t_first = std::min(core::ToSeconds(c.sample_offset_ns), horizon);
  for (int i = 0; i < n; ++i) {
    Segment::Advance(s.yx[i], s.yy[i], 0.0, 0.0, t_first, s.s2[i], s.s1x[i], s.s1y[i], s.energy[i]);
  }

  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const double tk = core::ToSeconds(tk_ns);
    const double len = core::ToSeconds(std::min(c.period_ns, c.horizon_ns - tk_ns));

    // 1. Loop outcomes: one uniform per robot decides uplink and delivery together
    //    (u < p: delivered; p <= u < q_ul: uplink only; else uplink lost).
    if (!lossless) {
      for (int i = 0; i < n; ++i) s.uniform[i] = rng.Uniform();
      for (int i = 0; i < n; ++i) {
        s.ul_ok[i] = s.uniform[i] < s.q_ul[i];
        s.delivered[i] = s.uniform[i] < s.p[i] ? 1.0 : 0.0;
      }
      for (int i = 0; i < n; ++i) {
        out.uplinks_lost += !s.ul_ok[i];
        out.commands_lost += s.ul_ok[i] && s.delivered[i] == 0.0;
      }
    }
    out.loops += n;
    // 2. The edge refreshes what arrived and computes every command.
    for (int i = 0; i < n; ++i) {
      s.hx[i] = s.ul_ok[i] ? s.yx[i] : s.hx[i];
      s.hy[i] = s.ul_ok[i] ? s.yy[i] : s.hy[i];
    }
    ComputeCommands(graph, c.kappa, s, n);
    // 3. Robots move.
    if (paths) {
      AdvancePeriod<true>(s, n, tk, len, missed_limit, paths);
    } else {
      AdvancePeriod<false>(s, n, tk, len, missed_limit, nullptr);
    }
    const double* yx = s.yx.data();
    const double* yy = s.yy.data();
    const double norm2 = FixedOrderSum(n, [=](int i) { return yx[i] * yx[i] + yy[i] * yy[i]; });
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
    const double dx = y0x[i] - m.x, dy = y0y[i] - m.y;
    const double d0 = dx * dx + dy * dy;
    r.excluded = !(d0 >= exclude2);
    r.energy = s.energy[i];
    if (out.diverged) {
      r.auc = std::numeric_limits<double>::infinity();
    } else {
      const double num = s.s2[i] - 2.0 * (m.x * s.s1x[i] + m.y * s.s1y[i]) +
                         (m.x * m.x + m.y * m.y) * horizon;
      r.auc = std::max(num, 0.0) / d0;
    }
    r.unstable = !(r.auc <= c.unstable_auc);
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
  // points stays inside); the first outside point's segment crosses out at its larger root.
  for (std::size_t k = path.size() - 1; k > 0; --k) {
    const Point2 a = delta(path[k - 1]), b = delta(path[k]);
    const double cc = a.x * a.x + a.y * a.y - thr2;
    if (cc < 0.0) continue;
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double aa = ex * ex + ey * ey, bb = 2.0 * (a.x * ex + a.y * ey);
    const double s_cross = (-bb + std::sqrt(std::max(bb * bb - 4.0 * aa * cc, 0.0))) / (2.0 * aa);
    return path[k - 1].t + std::clamp(s_cross, 0.0, 1.0) * (path[k].t - path[k - 1].t);
  }
  return 0.0;
}

}  // namespace qocsim::control
