#include "control/timed_loop.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "control/segment.h"
#include "core/enum_names.h"
#include "core/simd.h"

namespace qocsim::control {
namespace {

constexpr core::EnumName<CommandFate> kFateNames[] = {{CommandFate::kUplinkLost, "uplink_lost"},
                                                      {CommandFate::kDownlinkLost, "downlink_lost"},
                                                      {CommandFate::kLate, "late"},
                                                      {CommandFate::kOutOfOrder, "out_of_order"},
                                                      {CommandFate::kApplied, "applied"},
                                                      {CommandFate::kAppliedLate, "applied_late"},
                                                      {CommandFate::kInFlight, "in_flight"}};

constexpr core::TimeNs kNever = std::numeric_limits<core::TimeNs>::max();

// A uniform on [0, 1) moved into (0, 1) for the quantile functions.
double Open(double u) { return u + 0x1.0p-54; }

// Delays are >= 0 (every law's support is), so rounding is one addition and a truncation; a
// draw beyond a century (a heavy tail's) is held there, far past any horizon, not overflowed.
core::TimeNs ToNs(double seconds) {
  return static_cast<core::TimeNs>(std::min(seconds * 1e9 + 0.5, 3.2e18));
}

}  // namespace

const char* ToString(CommandFate fate) { return core::NameOf(kFateNames, fate); }
core::Result<CommandFate> ParseCommandFate(const std::string& text) {
  return core::ParseName(kFateNames, text, "command fate");
}

core::Status LawPacketSource::Draw(std::int64_t, std::vector<PacketFate>& fates) {
  const std::size_t n = fates.size();
  const std::size_t padded = core::simd::Padded(static_cast<int>(n));
  u_.resize(5 * padded);
  for (int draw = 0; draw < 5; ++draw) {
    for (std::size_t i = 0; i < padded; i += core::simd::kLanes) {
      rng_.NextUniforms(&u_[draw * padded + i]);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    PacketFate& f = fates[i];
    f.ul_ok = u_[i] < link_.q_ul;
    f.ul_ns = ToNs(link_.uplink->Quantile(Open(u_[padded + i])));
    f.back_ns = ToNs(link_.backhaul->Quantile(Open(u_[2 * padded + i])));
    f.dl_ok = u_[3 * padded + i] < link_.q_dl;
    f.dl_ns = ToNs(link_.downlink->Quantile(Open(u_[4 * padded + i])));
  }
  return core::Ok{};
}

TimedLoops::TimedLoops(const ConsensusConfig& c, int robots, bool keep_records)
    : period_ns_(c.period_ns),
      deadline_ns_(c.command_deadline_ns > 0 ? c.command_deadline_ns : kNever),
      late_(c.late_command),
      pending_(robots),
      applied_period_(robots, -1),
      took_command_(robots, 0),
      counts_(robots),
      keep_records_(keep_records) {
  if (late_ == LateCommand::kDrop) deadline_ns_ = std::min(deadline_ns_, period_ns_);
}

EdgeSums TimedLoops::Receive(RunState& s, const std::vector<PacketFate>& fates) {
  EdgeSums sums;
  s.loops += s.n;
  for (int i = 0; i < s.n; ++i) {
    s.ul_ok[i] = fates[i].ul_ok ? 1.0 : 0.0;
    s.delivered[i] = fates[i].delivered() ? 1.0 : 0.0;
    if (fates[i].ul_ok) {
      s.hx[i] = s.yx[i], s.hy[i] = s.yy[i];
    } else {
      ++s.uplinks_lost;
    }
    if (fates[i].ul_ok && !fates[i].dl_ok) ++s.commands_lost;
    sums.hx += s.hx[i], sums.hy += s.hy[i];
  }
  return sums;
}

void TimedLoops::Send(const RunState& s, std::int64_t k, core::TimeNs t_k_ns,
                      const std::vector<PacketFate>& fates) {
  current_period_ = k;
  std::fill(took_command_.begin(), took_command_.end(), 0);
  for (int i = 0; i < s.n; ++i) {
    const PacketFate& f = fates[i];
    std::size_t record = records_.size();
    if (keep_records_) records_.push_back({i, k, t_k_ns, f, CommandFate::kApplied});
    if (!f.ul_ok || !f.dl_ok) {
      SetFate(record, f.ul_ok ? CommandFate::kDownlinkLost : CommandFate::kUplinkLost);
      continue;
    }
    if (f.loop_ns() > deadline_ns_) {
      ++counts_[i].late;
      SetFate(record, CommandFate::kLate);
      continue;
    }
    // Kept in arrival order; equal arrivals by period, so the newer one is applied last.
    std::vector<Pending>& queue = pending_[i];
    const Pending p{t_k_ns + f.loop_ns(), k, s.ux[i], s.uy[i], record};
    const auto at =
        std::upper_bound(queue.begin(), queue.end(), p, [](const Pending& a, const Pending& b) {
          return a.arrival_ns != b.arrival_ns ? a.arrival_ns < b.arrival_ns : a.period < b.period;
        });
    queue.insert(at, p);
  }
}

void TimedLoops::SetFate(std::size_t record, CommandFate fate) {
  if (keep_records_) records_[record].command = fate;
}

core::TimeNs TimedLoops::NextArrival(int i) const {
  return pending_[i].empty() ? kNever : pending_[i].front().arrival_ns;
}

void TimedLoops::ApplyDue(RunState& s, int i, core::TimeNs t_ns) {
  std::vector<Pending>& queue = pending_[i];
  if (queue.empty() || queue.front().arrival_ns > t_ns) return;
  std::size_t done = 0;
  for (; done < queue.size() && queue[done].arrival_ns <= t_ns; ++done) {
    const Pending& p = queue[done];
    if (p.period <= applied_period_[i]) {
      ++counts_[i].out_of_order;
      SetFate(p.record, CommandFate::kOutOfOrder);
      continue;
    }
    const bool late = p.period < current_period_;
    ++(late ? counts_[i].applied_late : counts_[i].applied);
    SetFate(p.record, late ? CommandFate::kAppliedLate : CommandFate::kApplied);
    applied_period_[i] = p.period;
    s.cx[i] = p.ux, s.cy[i] = p.uy;
    s.missed[i] = 0.0;
    took_command_[i] = 1;
  }
  queue.erase(queue.begin(), queue.begin() + static_cast<std::ptrdiff_t>(done));
}

void TimedLoops::EndPeriod(RunState& s) {
  for (int i = 0; i < s.n; ++i) {
    if (took_command_[i]) continue;
    s.missed[i] += 1.0;
    if (s.missed[i] > s.missed_limit) s.cx[i] = 0.0, s.cy[i] = 0.0;
  }
}

void TimedLoops::Finish() {
  for (auto& queue : pending_) {
    for (const Pending& p : queue) SetFate(p.record, CommandFate::kInFlight);
  }
}

void MoveTimedRobot(RunState& s, TimedLoops& loops, int i, core::TimeNs t_ns, core::TimeNs len_ns,
                    std::vector<Piece>* pieces) {
  const core::TimeNs end_ns = t_ns + len_ns;
  core::TimeNs at = t_ns;
  for (;;) {
    loops.ApplyDue(s, i, at);
    const core::TimeNs next = std::min(loops.NextArrival(i), end_ns);
    if (pieces) pieces->push_back({core::ToSeconds(at - t_ns), {s.cx[i], s.cy[i]}});
    Advance(s.yx[i], s.yy[i], s.cx[i], s.cy[i], core::ToSeconds(next - at), s.s2[i], s.s1x[i],
            s.s1y[i], s.energy[i]);
    at = next;
    if (at >= end_ns) return;
  }
}

RunMetrics SimulateTimedRun(const ConsensusModel& model, const RunInputs& in,
                            const MeasuredLink& link, core::RandomLanes& rng) {
  const ConsensusConfig& c = model.config();
  RunState s(model, in);
  TimedLoops loops(c, s.n, false);
  LawPacketSource source(link, rng);
  std::vector<PacketFate> fates(s.n);
  Rest(s, std::min(core::ToSeconds(c.sample_offset_ns), model.horizon_s()));
  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const core::TimeNs len_ns = std::min(c.period_ns, c.horizon_ns - tk_ns);
    (void)source.Draw(k, fates);
    ComputeCommands(s, loops.Receive(s, fates));
    loops.Send(s, k, tk_ns, fates);
    for (int i = 0; i < s.n; ++i) MoveTimedRobot(s, loops, i, tk_ns, len_ns);
    loops.EndPeriod(s);
    if (CheckDivergence(s, SquaredNorm(s), core::ToSeconds(tk_ns + len_ns))) break;
  }
  loops.Finish();
  RunMetrics out = FinishRun(model, s);
  for (const CommandCounts& k : loops.counts()) {
    out.commands_late += k.late;
    out.commands_applied_late += k.applied_late;
    out.commands_out_of_order += k.out_of_order;
  }
  return out;
}

}  // namespace qocsim::control
