#include "sim/closed_loop.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "control/run_state.h"
#include "control/segment.h"
#include "control/topology.h"
#include "core/simd.h"

namespace qocsim::sim {
namespace {

constexpr double kDivergenceFactor = 1e6;  // as control/
constexpr double kExcludeFraction = 1e-9;


// Sum over the padded array in the fixed 8-lane order of control/'s kernel.
double LaneSum(const std::vector<double>& v) {
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < v.size(); i += 8) {
    for (int j = 0; j < 8; ++j) acc[j] += v[i + j];
  }
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

}  // namespace

core::Result<ClosedLoopResult> RunClosedLoop(const ClosedLoopSetup& su, core::RandomLanes& rng) {
  const auto wall_start = std::chrono::steady_clock::now();
  const control::ConsensusConfig& c = su.consensus;
  const int n = c.robots;
  if (static_cast<int>(su.initial.size()) != n || static_cast<int>(su.loops.size()) != n ||
      static_cast<int>(su.backhaul_ok.size()) != n) {
    return core::BadInput("one initial position, loop and backhaul probability per robot",
                          "robots");
  }
  auto model = control::ConsensusModel::Make(c);
  if (!model.ok()) return model.error();
  const bool ideal = su.model == RobotModel::kIdeal;
  if (!ideal && (c.period_ns % su.dt_ns != 0))
    return core::BadInput("must divide the period", "physics_dt");

  std::unique_ptr<agv::Fleet> fleet;
  if (!ideal) {
    std::vector<double> yaw = su.yaw;
    yaw.resize(n, 0.0);
    const agv::FleetKind kind = su.model == RobotModel::kLimited ? agv::FleetKind::kLimited
                                : su.model == RobotModel::kRigid ? agv::FleetKind::kRigid
                                                                 : agv::FleetKind::kWheeled;
    auto made = agv::MakeFleet(kind, su.agv, su.initial, yaw);
    if (!made.ok()) return made.error();
    fleet = std::move(*made);
  }
  // y = x - r (centred offsets), shifted by the initial centroid, as in control/.
  core::Point2 rmean, shift;
  for (const auto& r : su.offsets) rmean.x += r.x / n, rmean.y += r.y / n;
  auto offset = [&](int i) {
    return su.offsets.empty() ? core::Point2{}
                              : core::Point2{su.offsets[i].x - rmean.x, su.offsets[i].y - rmean.y};
  };
  control::RunState s(n);
  for (int i = 0; i < n; ++i) {
    s.yx[i] = su.initial[i].x - offset(i).x;
    s.yy[i] = su.initial[i].y - offset(i).y;
    shift.x += s.yx[i], shift.y += s.yy[i];
  }
  shift.x /= n, shift.y /= n;
  bool lossless = true;
  for (int i = 0; i < n; ++i) {
    s.yx[i] -= shift.x, s.yy[i] -= shift.y;
    s.hx[i] = s.yx[i], s.hy[i] = s.yy[i];
    lossless = lossless && su.loops[i].q_ul >= 1.0 && su.loops[i].p >= 1.0;
  }
  const std::vector<double> y0x = s.yx, y0y = s.yy;
  double spread2 = 0;
  for (int i = 0; i < n; ++i) spread2 += s.yx[i] * s.yx[i] + s.yy[i] * s.yy[i];
  spread2 /= n;
  const double divergence2 = spread2 * kDivergenceFactor * kDivergenceFactor * n;
  const control::Graph graph = control::MakeGraph(c.topology, su.initial);
  const double missed_limit =
      c.on_loss.mode == control::OnLossConfig::Mode::kHold ? std::numeric_limits<double>::infinity()
      : c.on_loss.mode == control::OnLossConfig::Mode::kZero ? 0.0
                                                             : c.on_loss.timeout_periods;
  ClosedLoopResult out;
  out.robots.resize(n);
  out.delta.assign(n, {});
  const double horizon = core::ToSeconds(c.horizon_ns);
  auto record = [&](double t) {
    out.times.push_back(t);
    for (int i = 0; i < n; ++i) out.delta[i].push_back(0.0);  // |y - m|, filled at the end
  };
  std::vector<std::vector<core::Point2>> samples(n);
  auto sample = [&](double t) {
    record(t);
    for (int i = 0; i < n; ++i) samples[i].push_back({s.yx[i], s.yy[i]});
  };
  // Reads the fleet's controlled points into y (physics models).
  auto read_fleet = [&] {
    for (int i = 0; i < n; ++i) {
      const core::Point2 p = fleet->Position(i);
      s.yx[i] = p.x - offset(i).x - shift.x;
      s.yy[i] = p.y - offset(i).y - shift.y;
    }
  };
  // Frames: controlled points in world coordinates at every frame time.
  const core::TimeNs frame_ns = su.frame_interval_ns;
  core::TimeNs next_frame_ns = 0;
  std::vector<double> heading(n, 0.0);
  std::vector<char> lost_now(n, 0);
  auto world_point = [&](int i, double yx, double yy) {
    return core::Point2{yx + offset(i).x + shift.x, yy + offset(i).y + shift.y};
  };
  auto frame_at = [&](core::TimeNs t_ns, const std::vector<core::Point2>& pts) {
    Frame f;
    f.t = core::ToSeconds(t_ns);
    f.points = pts;
    for (int i = 0; i < n; ++i) f.yaw.push_back(fleet ? fleet->BodyPose(i).yaw : heading[i]);
    f.lost = lost_now;
    out.frames.push_back(std::move(f));
  };
  auto record_fleet_frames = [&](core::TimeNs t_ns) {  // physics: frames due by t_ns
    while (frame_ns > 0 && next_frame_ns <= t_ns && next_frame_ns <= c.horizon_ns) {
      std::vector<core::Point2> pts;
      for (int i = 0; i < n; ++i) pts.push_back(world_point(i, s.yx[i], s.yy[i]));
      frame_at(next_frame_ns, pts);
      next_frame_ns += frame_ns;
    }
  };
  // Robots at rest until the first sample.
  const double t_first = std::min(core::ToSeconds(c.sample_offset_ns), horizon);
  sample(0.0);
  auto rest = [&](double len) {
    for (int i = 0; i < n; ++i)
      control::Advance(s.yx[i], s.yy[i], 0.0, 0.0, len, s.s2[i], s.s1x[i], s.s1y[i], s.energy[i]);
  };
  const double dt = core::ToSeconds(su.dt_ns);
  auto step_fleet = [&](double len_s) {
    // Holds the current commands for `len_s`, stepping physics and integrating the sampled path.
    const long steps = std::lround(len_s / dt);
    for (long m = 0; m < steps; ++m) {
      for (int i = 0; i < n; ++i) fleet->SetCommand(i, {s.cx[i], s.cy[i]});
      std::vector<double> ax = s.yx, ay = s.yy;
      fleet->Step(dt);
      ++out.physics_steps;
      read_fleet();
      record_fleet_frames(out.physics_steps * su.dt_ns);
      for (int i = 0; i < n; ++i) {
        const double bx = s.yx[i], by = s.yy[i];
        s.s2[i] += dt *
                   (ax[i] * ax[i] + ay[i] * ay[i] + ax[i] * bx + ay[i] * by + bx * bx + by * by) /
                   3.0;
        s.s1x[i] += dt * (ax[i] + bx) / 2.0;
        s.s1y[i] += dt * (ay[i] + by) / 2.0;
        s.energy[i] += dt * (s.cx[i] * s.cx[i] + s.cy[i] * s.cy[i]);
      }
    }
  };
  if (!ideal) record_fleet_frames(0);
  if (ideal) {
    // Ideal robots: frames interpolate the straight segments exactly.
    while (frame_ns > 0 && next_frame_ns < c.sample_offset_ns) {
      std::vector<core::Point2> pts;
      for (int i = 0; i < n; ++i) pts.push_back(world_point(i, s.yx[i], s.yy[i]));
      frame_at(next_frame_ns, pts);
      next_frame_ns += frame_ns;
    }
    rest(t_first);
  } else {
    step_fleet(t_first);
  }

  std::vector<char> ul_ok(s.padded, 1), delivered(s.padded, 1);
  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const double tk = core::ToSeconds(tk_ns);
    if (k > 0) sample(tk);
    const core::TimeNs len_ns = std::min(c.period_ns, c.horizon_ns - tk_ns);
    const double len = core::ToSeconds(len_ns);
    // 1. Loop outcomes (one uniform per robot, as control/).
    if (!lossless) {
      for (int i = 0; i < s.padded; i += 8) rng.NextUniforms(&s.uniform[i]);
    }
    for (int i = 0; i < n; ++i) {
      const control::LoopParams& lp = su.loops[i];
      const double u = s.uniform[i];
      RobotOutcome& o = out.robots[i];
      ++o.sent;
      ul_ok[i] = u < lp.q_ul;
      delivered[i] = u < lp.p;
      lost_now[i] = !delivered[i];
      if (!ul_ok[i]) {
        ++o.uplink_lost;
      } else if (!delivered[i]) {
        (u < lp.q_ul * su.backhaul_ok[i] ? o.downlink_lost : o.late)++;
      }
      if (ul_ok[i]) s.hx[i] = s.yx[i], s.hy[i] = s.yy[i];
    }
    // 2. The edge computes every command.
    if (graph.complete) {
      const double sx = LaneSum(s.hx), sy = LaneSum(s.hy), dn = n;
      for (int i = 0; i < n; ++i) {
        s.ux[i] = c.kappa * (sx - dn * s.hx[i]);
        s.uy[i] = c.kappa * (sy - dn * s.hy[i]);
      }
    } else {
      for (int i = 0; i < n; ++i) {
        double ax = 0, ay = 0;
        for (int q = graph.offsets[i]; q < graph.offsets[i + 1]; ++q) {
          ax += s.hx[graph.neighbours[q]] - s.hx[i];
          ay += s.hy[graph.neighbours[q]] - s.hy[i];
        }
        s.ux[i] = c.kappa * ax;
        s.uy[i] = c.kappa * ay;
      }
    }
    auto switch_command = [&](int i) {
      const bool got = delivered[i] != 0;
      s.missed[i] = got ? 0.0 : s.missed[i] + 1.0;
      if (got) s.cx[i] = s.ux[i], s.cy[i] = s.uy[i];
      if (s.missed[i] > missed_limit) s.cx[i] = 0.0, s.cy[i] = 0.0;
    };
    // 3. Robots move: the old command until the new one takes effect.
    if (ideal) {
      // Frames due in this period, from each robot's two straight segments.
      std::vector<core::TimeNs> frame_times;
      for (; frame_ns > 0 && next_frame_ns < tk_ns + len_ns; next_frame_ns += frame_ns) {
        frame_times.push_back(next_frame_ns);
      }
      std::vector<std::vector<core::Point2>> pts(frame_times.size(), std::vector<core::Point2>(n));
      for (int i = 0; i < n; ++i) {
        const double x0 = s.yx[i], y0 = s.yy[i], vx0 = s.cx[i], vy0 = s.cy[i];
        const double before = std::min(core::ToSeconds(su.loops[i].delay_ns), len);
        control::Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], before, s.s2[i], s.s1x[i], s.s1y[i],
                         s.energy[i]);
        switch_command(i);
        if (s.cx[i] != 0.0 || s.cy[i] != 0.0) heading[i] = std::atan2(s.cy[i], s.cx[i]);
        for (std::size_t f = 0; f < frame_times.size(); ++f) {
          const double u = core::ToSeconds(frame_times[f] - tk_ns);
          const double a = std::min(u, before), b = std::max(0.0, u - before);
          pts[f][i] = world_point(i, x0 + vx0 * a + s.cx[i] * b, y0 + vy0 * a + s.cy[i] * b);
        }
        control::Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], len - before, s.s2[i], s.s1x[i],
                         s.s1y[i], s.energy[i]);
      }
      for (std::size_t f = 0; f < frame_times.size(); ++f) frame_at(frame_times[f], pts[f]);
    } else {
      // A command takes effect at the first step at or after its arrival.
      const long steps = len_ns / su.dt_ns;
      std::vector<long> effect_step(n);
      for (int i = 0; i < n; ++i) {
        effect_step[i] = (su.loops[i].delay_ns + su.dt_ns - 1) / su.dt_ns;
      }
      for (long m = 0; m < steps; ++m) {
        for (int i = 0; i < n; ++i) {
          if (effect_step[i] == m) switch_command(i);
        }
        step_fleet(dt);
      }
      for (int i = 0; i < n; ++i) {
        if (effect_step[i] >= steps) switch_command(i);  // arrives at the period's end
      }
    }
    double norm2 = 0;
    for (int i = 0; i < n; ++i) norm2 += s.yx[i] * s.yx[i] + s.yy[i] * s.yy[i];
    if (!(norm2 <= divergence2)) {
      out.diverged = true;
      out.diverged_at = tk + len;
      out.diverged_reason =
          std::isfinite(norm2) ? "positions beyond 1e6 initial spreads" : "non-finite positions";
      break;
    }
  }
  sample(out.diverged ? out.diverged_at : horizon);
  if (ideal && !out.diverged) {  // the frame at T, as the physics models record it
    for (; frame_ns > 0 && next_frame_ns <= c.horizon_ns; next_frame_ns += frame_ns) {
      std::vector<core::Point2> pts;
      for (int i = 0; i < n; ++i) pts.push_back(world_point(i, s.yx[i], s.yy[i]));
      frame_at(next_frame_ns, pts);
    }
  }
  if (fleet) out.collisions = fleet->collisions();

  // 4. Metrics against the final centroid.
  core::Point2 m;
  if (!c.initial_centroid && !out.diverged) {
    for (int i = 0; i < n; ++i) m.x += s.yx[i], m.y += s.yy[i];
    m.x /= n, m.y /= n;
  }
  // Offsets are centred, so the centroid of x is the centroid of y (shifted back).
  out.consensus_point = {m.x + shift.x, m.y + shift.y};
  const double exclude2 = spread2 * kExcludeFraction * kExcludeFraction;
  for (int i = 0; i < n; ++i) {
    RobotOutcome& o = out.robots[i];
    const control::AucVerdict v =
        control::JudgeAuc(s.s2[i], s.s1x[i], s.s1y[i], y0x[i], y0y[i], m.x, m.y, horizon, exclude2,
                          c.unstable_auc, out.diverged);
    o.auc = v.auc;
    o.excluded = v.excluded;
    o.unstable = v.unstable;
    o.energy = s.energy[i];
    const double d0 = (y0x[i] - m.x) * (y0x[i] - m.x) + (y0y[i] - m.y) * (y0y[i] - m.y);
    o.q = o.unstable ? 0.0 : std::clamp((su.auc_max - o.auc) / su.auc_max, 0.0, 1.0);
    // |delta| at the samples; settling: last sample at or above 1% of |delta(0)|.
    o.settling_time = 0.0;
    const double thr = 0.01 * std::sqrt(d0);
    for (std::size_t k = 0; k < samples[i].size(); ++k) {
      const double ex = samples[i][k].x - m.x, ey = samples[i][k].y - m.y;
      out.delta[i][k] = std::sqrt(ex * ex + ey * ey);
      if (out.delta[i][k] >= thr)
        o.settling_time = k + 1 < out.times.size() ? out.times[k + 1] : std::nan("");
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return out;
}

}  // namespace qocsim::sim
