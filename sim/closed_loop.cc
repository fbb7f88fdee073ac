#include "sim/closed_loop.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "agv/drive.h"
#include "control/period.h"
#include "control/segment.h"
#include "core/enum_names.h"

namespace qocsim::sim {
namespace {

// One closed-loop run: the period stages of control/ with sampling, loss accounting, frames and
// the robots' motion (exact for ideal robots, stepped physics otherwise) in between.
class ClosedLoop {
 public:
  ClosedLoop(const ClosedLoopSetup& su, const control::ConsensusModel& model,
             std::unique_ptr<agv::Fleet> fleet)
      : su_(su),
        c_(model.config()),
        model_(model),
        s_(model, {&su.initial, &su.offsets, &su.loops}),
        fleet_(std::move(fleet)),
        frames_(su.frame_interval_ns, c_.horizon_ns),
        heading_(s_.n, 0.0),
        body_forward_(s_.n, 0.0),
        forward_history_(s_.n, std::vector<double>(WindowSteps(su))),
        track_(agv::DriveTrack(su.agv)),
        lost_(s_.n, 0),
        commands_(s_.n),
        sensed_(s_.n),
        motion_(s_.n),
        footprints_(s_.n),
        samples_(s_.n),
        channel_rng_(su.channel_seed, {}) {
    out_.robots.resize(s_.n);
    out_.delta.assign(s_.n, {});
    if (su.measured || su.replay) {
      timed_.emplace(c_, s_.n, su.keep_trace);
      fates_.resize(s_.n);
    }
    if (fleet_) {
      for (RobotOutcome& o : out_.robots) o.least_gap = kGapCap;
      if (su.safety.mode != agv::SafetyMode::kOff) safety_.emplace(su.safety, su.agv, s_.n);
    }
  }

  ClosedLoopResult Run(core::RandomLanes& rng) {
    Sample(0.0);
    Rest();
    for (std::int64_t k = 0;; ++k) {
      const core::TimeNs tk_ns = c_.sample_offset_ns + k * c_.period_ns;
      if (tk_ns >= c_.horizon_ns) break;
      if (su_.before_period) su_.before_period();
      const core::TimeNs len_ns = std::min(c_.period_ns, c_.horizon_ns - tk_ns);
      if (k > 0) Sample(core::ToSeconds(tk_ns));
      if (timed_) {
        DrawFates(k, rng);
        const control::EdgeSums sums = timed_->Receive(s_, fates_);
        control::ComputeCommands(s_, sums);
        timed_->Send(s_, k, tk_ns, fates_);
        CountTimedLosses();
      } else {
        if (!su_.uplink_channels.empty()) StepChannels();
        control::DrawOutcomes(s_, rng);
        const control::EdgeSums sums = control::ReceiveUplinks(s_);
        CountLosses();
        control::ComputeCommands(s_, sums);
      }
      fleet_ ? MovePhysics(tk_ns, len_ns) : MoveIdeal(tk_ns, len_ns);
      if (timed_) timed_->EndPeriod(s_);
      const double t_end = core::ToSeconds(tk_ns + len_ns);
      if (control::CheckDivergence(s_, control::SquaredNorm(s_), t_end)) break;
    }
    return Finish();
  }

 private:
  void Sample(double t) {
    out_.times.push_back(t);
    FleetIntegrals sums;
    for (int i = 0; i < s_.n; ++i) {
      samples_[i].push_back({s_.yx[i], s_.yy[i]});
      sums.s2 += s_.s2[i], sums.s1x += s_.s1x[i], sums.s1y += s_.s1y[i];
    }
    integrals_.push_back(sums);
  }

  std::vector<core::Point2> WorldPoints() const {
    std::vector<core::Point2> pts(s_.n);
    for (int i = 0; i < s_.n; ++i) pts[i] = s_.World(i, s_.yx[i], s_.yy[i]);
    return pts;
  }

  // The physical bodies' frame of the current frame: their poses, headings, what the safety
  // layer does to them and whether they touch another robot.
  void AddBodyFrame(core::TimeNs t) {
    std::vector<core::Pose3> bodies(s_.n);
    std::vector<double> yaw(s_.n);
    for (int i = 0; i < s_.n; ++i) bodies[i] = fleet_->BodyPose(i), yaw[i] = bodies[i].yaw;
    Frame& f = frames_.Add(t, WorldPoints(), std::move(yaw), lost_, std::move(bodies));
    f.contact.resize(s_.n);
    for (int i = 0; i < s_.n; ++i) f.contact[i] = fleet_->InContact(i);
    if (safety_) {
      f.safety.resize(s_.n);
      for (int i = 0; i < s_.n; ++i) f.safety[i] = static_cast<char>(safety_->state(i));
    }
  }

  // Robots stand still until the first sample.
  void Rest() {
    const core::TimeNs first_ns = std::min(c_.sample_offset_ns, c_.horizon_ns);
    if (fleet_) {
      RecordFramesUpTo(0);
      StepFleet(std::lround(core::ToSeconds(first_ns) / core::ToSeconds(su_.dt_ns)));
    } else {
      for (core::TimeNs t : frames_.TakeDue(c_.sample_offset_ns, false)) {
        frames_.Add(t, WorldPoints(), heading_, lost_);
      }
      control::Rest(s_, core::ToSeconds(first_ns));
    }
  }

  // The radio outcome of this period's packets from each robot's channels: the loop's radio
  // probabilities become 0 or 1, so the period's uniform decides only the backhaul deadline.
  // The channels start in their stationary state.
  void StepChannels() {
    if (channel_state_.empty()) {
      channel_state_.resize(2 * s_.n);
      for (int i = 0; i < s_.n; ++i) {
        channel_state_[2 * i].bad =
            channel_rng_.Uniform() < network::BadStateProbability(su_.uplink_channels[i]);
        channel_state_[2 * i + 1].bad =
            channel_rng_.Uniform() < network::BadStateProbability(su_.downlink_channels[i]);
      }
    }
    dl_radio_lost_.resize(s_.n);
    for (int i = 0; i < s_.n; ++i) {
      const bool ul_lost =
          network::GilbertElliottLost(su_.uplink_channels[i], channel_state_[2 * i], channel_rng_);
      const bool dl_lost = network::GilbertElliottLost(su_.downlink_channels[i],
                                                       channel_state_[2 * i + 1], channel_rng_);
      s_.q_ul[i] = ul_lost ? 0.0 : 1.0;
      s_.p[i] = ul_lost || dl_lost ? 0.0 : su_.backhaul_ok[i];
      dl_radio_lost_[i] = !ul_lost && dl_lost;
    }
  }

  // The UL-lost / late / DL-lost split of the misses: u < q_ul * F(deadline) beat the deadline
  // (with channels, the downlink's own outcome).
  void CountLosses() {
    PeriodLosses& period = out_.period_losses.emplace_back();
    for (int i = 0; i < s_.n; ++i) {
      RobotOutcome& o = out_.robots[i];
      ++o.sent;
      lost_[i] = s_.delivered[i] == 0.0;
      if (s_.ul_ok[i] == 0.0) {
        ++o.uplink_lost, ++period.uplink;
      } else if (lost_[i]) {
        const bool dl = dl_radio_lost_.empty()
                            ? s_.uniform[i] < su_.loops[i].q_ul * su_.backhaul_ok[i]
                            : dl_radio_lost_[i] != 0;
        ++(dl ? o.downlink_lost : o.late);
        ++(dl ? period.downlink : period.late);
      }
    }
  }

  // Per-packet delays: this period's fates, drawn from the laws or read from the trace.
  void DrawFates(std::int64_t k, core::RandomLanes& rng) {
    if (su_.replay) {
      std::copy_n(su_.replay->begin() + k * s_.n, s_.n, fates_.begin());
      return;
    }
    if (!law_source_) law_source_.emplace(*su_.measured, rng);
    (void)law_source_->Draw(k, fates_);  // drawing from laws cannot fail
  }

  void CountTimedLosses() {
    PeriodLosses& period = out_.period_losses.emplace_back();
    const auto& counts = timed_->counts();
    for (int i = 0; i < s_.n; ++i) {
      RobotOutcome& o = out_.robots[i];
      ++o.sent;
      const bool late = counts[i].late > o.late;
      lost_[i] = !fates_[i].delivered() || late;
      if (!fates_[i].ul_ok) {
        ++o.uplink_lost, ++period.uplink;
      } else if (!fates_[i].dl_ok) {
        ++o.downlink_lost, ++period.downlink;
      } else if (late) {
        o.late = counts[i].late, ++period.late;
      }
    }
  }

  // Ideal robots: exact straight pieces each; frames interpolate them.
  void MoveIdeal(core::TimeNs tk_ns, core::TimeNs len_ns) {
    const std::vector<core::TimeNs> times = frames_.TakeDue(tk_ns + len_ns, false);
    std::vector<std::vector<core::Point2>> due(times.size(), std::vector<core::Point2>(s_.n));
    const double len = core::ToSeconds(len_ns);
    std::vector<control::Piece> pieces;
    for (int i = 0; i < s_.n; ++i) {
      const core::Point2 start{s_.yx[i], s_.yy[i]};
      pieces.clear();
      if (timed_) {
        control::MoveTimedRobot(s_, *timed_, i, tk_ns, len_ns, &pieces);
      } else {
        const control::RobotSegments seg = control::MoveRobot(s_, i, len);
        pieces = {{0.0, seg.v_before}, {seg.switch_at, seg.v_after}};
      }
      RobotOutcome& o = out_.robots[i];  // an ideal robot does what it is told
      for (std::size_t p = 0; p < pieces.size(); ++p) {
        const double t = (p + 1 < pieces.size() ? pieces[p + 1].start : len) - pieces[p].start;
        const core::Point2 v = pieces[p].v;
        o.achieved_energy += (v.x * v.x + v.y * v.y) * t;
        if (t > 0) o.peak_speed = std::max(o.peak_speed, std::hypot(v.x, v.y));
      }
      if (s_.cx[i] != 0.0 || s_.cy[i] != 0.0) heading_[i] = std::atan2(s_.cy[i], s_.cx[i]);
      for (std::size_t f = 0; f < times.size(); ++f) {
        const double u = core::ToSeconds(times[f] - tk_ns);
        core::Point2 y = start;
        for (std::size_t p = 0; p < pieces.size() && pieces[p].start < u; ++p) {
          const double end = p + 1 < pieces.size() ? std::min(pieces[p + 1].start, u) : u;
          y.x += pieces[p].v.x * (end - pieces[p].start);
          y.y += pieces[p].v.y * (end - pieces[p].start);
        }
        due[f][i] = s_.World(i, y.x, y.y);
      }
    }
    for (std::size_t f = 0; f < times.size(); ++f) {
      frames_.Add(times[f], std::move(due[f]), heading_, lost_);
    }
  }

  // Physics: a command takes effect at the first step at or after its arrival.
  void MovePhysics(core::TimeNs tk_ns, core::TimeNs len_ns) {
    const long steps = len_ns / su_.dt_ns;
    if (timed_) {
      for (long m = 0; m < steps; ++m) {
        for (int i = 0; i < s_.n; ++i) timed_->ApplyDue(s_, i, tk_ns + m * su_.dt_ns);
        StepFleet(1);
      }
      return;
    }
    std::vector<long> effect_step(s_.n);
    for (int i = 0; i < s_.n; ++i) {
      effect_step[i] = (su_.loops[i].delay_ns + su_.dt_ns - 1) / su_.dt_ns;
    }
    for (long m = 0; m < steps; ++m) {
      for (int i = 0; i < s_.n; ++i) {
        if (effect_step[i] == m) control::SwitchCommand(s_, i);
      }
      StepFleet(1);
    }
    for (int i = 0; i < s_.n; ++i) {
      if (effect_step[i] >= steps) control::SwitchCommand(s_, i);  // arrives at the period's end
    }
  }

  // Holds the current commands for `steps` physics steps, integrating the sampled path.
  void StepFleet(long steps) {
    const double dt = core::ToSeconds(su_.dt_ns);
    for (long m = 0; m < steps; ++m) {
      for (int i = 0; i < s_.n; ++i) commands_[i] = {s_.cx[i], s_.cy[i]};
      if (safety_) {  // it senses the bodies as the last step left them
        if (out_.physics_steps == 0) ObserveBodies();
        safety_->Filter(core::ToSeconds(out_.physics_steps * su_.dt_ns), dt, sensed_, commands_);
      }
      for (int i = 0; i < s_.n; ++i) fleet_->SetCommand(i, commands_[i]);
      const std::vector<double> ax = s_.yx, ay = s_.yy;
      fleet_->Step(dt);
      ++out_.physics_steps;
      ObserveBodies();
      MeasureGaps();
      for (int i = 0; i < s_.n; ++i) {
        const core::Point2 p = sensed_[i].point;
        s_.yx[i] = p.x - s_.offset[i].x - s_.shift.x;
        s_.yy[i] = p.y - s_.offset[i].y - s_.shift.y;
        control::AdvanceChord(ax[i], ay[i], s_.yx[i], s_.yy[i], s_.cx[i], s_.cy[i], dt, s_.s2[i],
                              s_.s1x[i], s_.s1y[i], s_.energy[i]);
        RobotOutcome& o = out_.robots[i];
        const double speed = std::hypot(s_.yx[i] - ax[i], s_.yy[i] - ay[i]) / dt;
        o.achieved_energy += speed * speed * dt;
        o.peak_speed = std::max(o.peak_speed, speed);
        if (std::hypot(s_.cx[i], s_.cy[i]) > su_.agv.v_max) o.saturated_s += dt;
        CheckBody(i, dt);
      }
      RecordFramesUpTo(out_.physics_steps * su_.dt_ns);
    }
  }

  // Each body's controlled point, heading, motion and footprint, read once per physics step:
  // the safety layer's sensing, the gaps and the limit checks share them.
  void ObserveBodies() {
    for (int i = 0; i < s_.n; ++i) {
      const core::Point2 p = fleet_->Position(i);
      const double yaw = fleet_->BodyPose(i).yaw;
      motion_[i] = fleet_->Motion(i);
      sensed_[i] = {p, yaw, motion_[i].forward, motion_[i].yaw_rate};
      footprints_[i] = agv::BodyFootprint(su_.agv, p, yaw);
    }
  }

  // The least gap of each body to any other after a physics step (exact rectangles).
  void MeasureGaps() {
    least_.assign(s_.n, kGapCap);
    agv::LowerLeastGaps(footprints_, kGapCap, least_);
    for (int i = 0; i < s_.n; ++i) {
      out_.robots[i].least_gap = std::min(out_.robots[i].least_gap, least_[i]);
    }
  }

  // The body against its limits and the floor after a physics step.
  void CheckBody(int i, double dt) {
    const agv::BodyMotion& m = motion_[i];
    RobotOutcome& o = out_.robots[i];
    o.peak_body_speed = std::max(o.peak_body_speed, std::hypot(m.vx, m.vy));
    // The forward speed's change is what a_max limits (v omega turns the velocity, no wheel
    // accelerates for it).
    o.peak_accel = std::max(o.peak_accel, std::abs(m.forward - body_forward_[i]) / dt);
    body_forward_[i] = m.forward;
    // The forward speed kDriveAccelWindow ago, from a ring of the last steps' speeds.
    std::vector<double>& ring = forward_history_[i];
    const std::size_t slot = out_.physics_steps % ring.size();
    if (out_.physics_steps >= static_cast<long>(ring.size())) {
      o.drive_peak_accel =
          std::max(o.drive_peak_accel, std::abs(m.forward - ring[slot]) / (ring.size() * dt));
    }
    ring[slot] = m.forward;
    o.peak_lateral_accel = std::max(o.peak_lateral_accel, std::abs(m.forward * m.yaw_rate));
    o.peak_wheel_speed =
        std::max(o.peak_wheel_speed, std::abs(m.forward) + std::abs(m.yaw_rate) * track_ / 2);
    const agv::DriveOutput d = fleet_->Drive(i);
    o.drive_energy += std::max(d.power, 0.0) * dt;
    o.peak_motor_torque = std::max(o.peak_motor_torque, d.torque);
    o.peak_yaw_rate = std::max(o.peak_yaw_rate, std::abs(m.yaw_rate));
    o.max_lift = std::max(o.max_lift, m.lift);
    o.max_penetration = std::max(o.max_penetration, m.penetration);
    if (m.lift > kAirborneLift) {
      o.airborne_s += dt;
      if (out_.physical_fault.empty()) {
        out_.physical_fault =
            fmt::format("robot {} left the floor at t = {:.3f} s ({:.3f} m above its rest height)",
                        i, core::ToSeconds(out_.physics_steps * su_.dt_ns), m.lift);
      }
    }
  }

  // The frames due by the physics step that ends at t_ns, stamped with that step's time (the
  // poses are the step's, so finite differences of trajectory.csv are the bodies' own).
  void RecordFramesUpTo(core::TimeNs t_ns) {
    for (std::size_t k = frames_.TakeDue(t_ns, true).size(); k > 0; --k) AddBodyFrame(t_ns);
  }

  ClosedLoopResult Finish() {
    out_.diverged = s_.diverged;
    out_.diverged_at = s_.diverged_at;
    out_.diverged_reason = s_.diverged_reason;
    const double horizon = core::ToSeconds(c_.horizon_ns);
    Sample(out_.diverged ? out_.diverged_at : horizon);
    if (!fleet_ && !out_.diverged) {  // the frame at T, as the physics models record it
      for (core::TimeNs t : frames_.TakeDue(c_.horizon_ns, true)) {
        frames_.Add(t, WorldPoints(), heading_, lost_);
      }
    }
    if (fleet_) {
      out_.contacts = fleet_->Contacts(), out_.wheels = fleet_->Wheels();
      for (const agv::ContactEpisode& e : out_.contacts) {
        ++out_.robots[e.a].contact_episodes, ++out_.robots[e.b].contact_episodes;
      }
    }
    if (safety_) {
      out_.deadlocked_at_end = safety_->deadlocked();
      for (int i = 0; i < s_.n; ++i) out_.robots[i].safety = safety_->stats(i);
    }
    if (timed_) {
      timed_->Finish();
      for (int i = 0; i < s_.n; ++i) {
        out_.robots[i].applied_late = timed_->counts()[i].applied_late;
        out_.robots[i].out_of_order = timed_->counts()[i].out_of_order;
      }
      out_.trace = timed_->records();
    }
    const control::RunMetrics m = control::FinishRun(model_, s_);
    out_.consensus_point = m.consensus_point;
    if (!su_.offsets.empty()) out_.offsets = s_.offset;
    const core::Point2 centre = s_.centre;
    // sum_i J_i(t) = sum_i integral |y_i - m|^2 = S2 - 2 m . S1 + N |m|^2 t, as FinishRun's AUC.
    const double m2 = centre.x * centre.x + centre.y * centre.y;
    for (std::size_t k = 0; k < integrals_.size(); ++k) {
      const FleetIntegrals& g = integrals_[k];
      out_.fleet_cost.push_back(std::max(
          0.0, g.s2 - 2.0 * (centre.x * g.s1x + centre.y * g.s1y) + s_.n * m2 * out_.times[k]));
    }
    for (int i = 0; i < s_.n; ++i) {
      RobotOutcome& o = out_.robots[i];
      static_cast<control::RobotMetrics&>(o) = m.robots[i];
      // A run is unstable when it diverges; the table's 1 s threshold (made for T = 2 s) stays
      // in the paper's Q only.
      o.unstable = out_.diverged || !std::isfinite(o.auc);
      o.qoc = control::RobotQoc(o.auc, su_.auc_max, c_.unstable_auc);
      // |delta| at the samples; settling: last sample at or above 1% of |delta(0)|.
      const double d0x = s_.y0x[i] - centre.x, d0y = s_.y0y[i] - centre.y;
      const double thr = 0.01 * std::sqrt(d0x * d0x + d0y * d0y);
      o.settling_time = 0.0;
      for (std::size_t k = 0; k < samples_[i].size(); ++k) {
        const double ex = samples_[i][k].x - centre.x, ey = samples_[i][k].y - centre.y;
        out_.delta[i].push_back(std::sqrt(ex * ex + ey * ey));
        if (out_.delta[i][k] >= thr) {
          o.settling_time = k + 1 < out_.times.size() ? out_.times[k + 1] : std::nan("");
        }
      }
    }
    out_.frames = frames_.Take();
    return std::move(out_);
  }

  const ClosedLoopSetup& su_;
  const control::ConsensusConfig& c_;
  const control::ConsensusModel& model_;
  control::RunState s_;
  std::unique_ptr<agv::Fleet> fleet_;
  FrameRecorder frames_;
  struct FleetIntegrals {
    double s2 = 0, s1x = 0, s1y = 0;  // sums over the robots of integral |y|^2 and integral y
  };
  std::vector<FleetIntegrals> integrals_;  // at each sample
  std::vector<double> heading_;            // ideal robots face their command
  std::vector<double> body_forward_;       // forward body speeds after the last physics step
  static std::size_t WindowSteps(const ClosedLoopSetup& su) {
    const double dt = core::ToSeconds(std::max<core::TimeNs>(su.dt_ns, 1));
    return std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(kDriveAccelWindow / dt)));
  }
  std::vector<std::vector<double>> forward_history_;  // per robot, the last window's speeds
  double track_;
  std::vector<char> lost_;                  // this period's loop failed
  std::optional<agv::SafetyLayer> safety_;  // physics models with a safety layer
  std::vector<core::Point2> commands_;      // this step's commands after the safety layer
  std::vector<agv::SensedBody> sensed_;     // what the safety layer senses this step
  std::vector<agv::BodyMotion> motion_;     // each body's motion after the last step
  std::vector<core::Rectangle> footprints_;
  std::vector<double> least_;  // this step's least gap per robot
  std::vector<std::vector<core::Point2>> samples_;
  ClosedLoopResult out_;
  std::optional<control::TimedLoops> timed_;  // per-packet delays
  std::optional<control::LawPacketSource> law_source_;
  std::vector<control::PacketFate> fates_;
  core::RandomStream channel_rng_;                           // bursty losses
  std::vector<network::GilbertElliottState> channel_state_;  // UL, DL of robot i at 2i, 2i + 1
  std::vector<char> dl_radio_lost_;                          // this period's downlink was lost
};

agv::FleetKind FleetKindOf(RobotModel model) {
  switch (model) {
    case RobotModel::kLimited:
      return agv::FleetKind::kLimited;
    case RobotModel::kRigid:
      return agv::FleetKind::kRigid;
    case RobotModel::kTyre:
      return agv::FleetKind::kTyre;
    default:
      return agv::FleetKind::kWheeled;
  }
}

}  // namespace

const char* ToString(RobotModel model) { return core::NameOf(kModelNames, model); }
core::Result<RobotModel> ParseRobotModel(const std::string& text) {
  return core::ParseName(kModelNames, text, "robot model");
}

ClosedLoopSetup WithPerfectNetwork(ClosedLoopSetup su) {
  for (auto& loop : su.loops) loop = control::LoopParams::SingleP(0, 1.0);
  for (double& f : su.backhaul_ok) f = 1.0;
  su.measured.reset(), su.replay.reset(), su.keep_trace = false;
  su.uplink_channels.clear(), su.downlink_channels.clear();
  return su;
}

double FleetAuc(const ClosedLoopResult& r) {
  double j = 0.0, d0 = 0.0;
  for (const RobotOutcome& o : r.robots) j += o.auc * o.delta0_sq, d0 += o.delta0_sq;
  return j / d0;
}

double FleetAucSoFar(const ClosedLoopResult& r, double t) {
  double d0 = 0.0;
  for (const RobotOutcome& o : r.robots) d0 += o.delta0_sq;
  const std::vector<double>& ts = r.times;
  if (ts.empty() || r.fleet_cost.size() != ts.size() || !(d0 > 0.0)) return std::nan("");
  const auto at = std::upper_bound(ts.begin(), ts.end(), t);
  if (at == ts.begin()) return r.fleet_cost.front() / d0;
  if (at == ts.end()) return r.fleet_cost.back() / d0;
  const std::size_t k = static_cast<std::size_t>(at - ts.begin());
  const double u = (t - ts[k - 1]) / (ts[k] - ts[k - 1]);
  return (r.fleet_cost[k - 1] + u * (r.fleet_cost[k] - r.fleet_cost[k - 1])) / d0;
}

core::Result<ClosedLoopResult> RunClosedLoop(const ClosedLoopSetup& su, core::RandomLanes& rng) {
  const auto wall_start = std::chrono::steady_clock::now();
  const control::ConsensusConfig& c = su.consensus;
  const int n = c.robots;
  if (static_cast<int>(su.initial.size()) != n || static_cast<int>(su.loops.size()) != n ||
      static_cast<int>(su.backhaul_ok.size()) != n ||
      (!su.offsets.empty() && static_cast<int>(su.offsets.size()) != n)) {
    return core::BadInput("one initial position, loop and backhaul probability per robot",
                          core::AtKey("robots"));
  }
  if (su.uplink_channels.size() != su.downlink_channels.size() ||
      (!su.uplink_channels.empty() &&
       (static_cast<int>(su.uplink_channels.size()) != n || su.measured || su.replay))) {
    return core::BadInput(
        "one uplink and one downlink channel per robot, on the slot plan's loops only",
        core::AtKey("loss_model"));
  }
  for (const auto* channels : {&su.uplink_channels, &su.downlink_channels}) {
    for (const network::GilbertElliottConfig& channel : *channels) {
      QOCSIM_TRY(network::Validate(channel));
    }
  }
  auto model = control::ConsensusModel::Make(c);
  if (!model.ok()) return model.error();
  if (su.replay) {
    const std::int64_t periods =
        (c.horizon_ns - c.sample_offset_ns + c.period_ns - 1) / c.period_ns;
    if (static_cast<std::int64_t>(su.replay->size()) < periods * n) {
      return core::BadInput(fmt::format("the trace has {} loops; the run needs {} periods x {} "
                                        "robots",
                                        su.replay->size(), periods, n),
                            core::AtKey("trace"));
    }
  }
  std::unique_ptr<agv::Fleet> fleet;
  if (su.model != RobotModel::kIdeal) {
    if (c.period_ns % su.dt_ns != 0)
      return core::BadInput("must divide the period", core::AtKey("physics_dt"));
    std::vector<double> yaw = su.yaw;
    yaw.resize(n, 0.0);
    auto made = agv::MakeFleet(FleetKindOf(su.model), su.agv, su.initial, yaw);
    if (!made.ok()) return made.error();
    fleet = std::move(*made);
  }
  ClosedLoopResult out = ClosedLoop(su, *model, std::move(fleet)).Run(rng);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return out;
}

}  // namespace qocsim::sim
