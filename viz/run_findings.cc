#include "viz/run_findings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "agv/drive.h"

namespace qocsim::viz {
namespace {

// A body peak against its declared limit, beyond 2% (the physics step's resolution).
void CheckLimit(double peak, double limit, const char* what, const char* unit,
                std::vector<Finding>& out) {
  if (peak > 1.02 * limit) {
    out.push_back({Finding::Level::kWarn, fmt::format("{} {:.3g} {} exceeds its limit {:.3g} {}",
                                                      what, peak, unit, limit, unit)});
  }
}

}  // namespace

std::vector<Finding> RunFindings(const sim::FleetRow& row, const agv::AgvParams& limits) {
  using L = Finding::Level;
  const sim::ClosedLoopResult& r = *row.result;
  const sim::FleetSummary& s = row.summary;
  std::vector<Finding> out;
  if (r.diverged) out.push_back({L::kFail, "the run diverged: " + r.diverged_reason});
  if (!r.physical_fault.empty()) out.push_back({L::kFail, "physical fault: " + r.physical_fault});
  if (r.deadlocked_at_end > 0) {
    out.push_back({L::kFail, fmt::format("{} robots ended deadlocked, held by the safety layer",
                                         r.deadlocked_at_end)});
  }
  if (s.contact_episodes > 0) {
    out.push_back({L::kWarn, fmt::format("{} contact episodes between {} pairs, closing up to "
                                         "{:.3g} m/s, peak force {:.3g} N (contacts.csv)",
                                         s.contact_episodes, s.contact_pairs, s.max_closing_speed,
                                         s.peak_contact_force)});
  }
  // The same lateral limit the drive shaper holds (robots.lateral_accel, a_max, traction).
  const double lateral = agv::DriveShaper(limits, agv::DriveTrack(limits)).lateral_accel();
  CheckLimit(s.peak_body_speed, limits.v_max, "body speed", "m/s", out);
  CheckLimit(s.peak_wheel_speed, limits.v_max, "wheel speed", "m/s", out);
  CheckLimit(s.drive_peak_accel, limits.a_max, "drive acceleration", "m/s^2", out);
  CheckLimit(s.peak_lateral_accel, lateral, "lateral acceleration", "m/s^2", out);
  CheckLimit(s.peak_yaw_rate, limits.omega_max, "yaw rate", "rad/s", out);
  if (sim::GrowsUnstably(row.growth_rate)) {
    out.push_back(
        {L::kWarn, fmt::format("the disagreement grows at {:.3g} /s at the end", row.growth_rate)});
  }
  if (s.settled < s.included) {
    out.push_back({L::kWarn, fmt::format("{} of {} robots did not settle to 1% of their initial "
                                         "disagreement by the horizon",
                                         s.included - s.settled, s.included)});
  }
  std::string headline = fmt::format("fleet AUC {:.4g} s", row.fleet_auc);
  if (std::isfinite(row.perfect_auc)) {
    headline +=
        fmt::format(", Q_net {:.4f} (perfect network {:.4g} s)", row.q_net(), row.perfect_auc);
  }
  headline += fmt::format("; {} of {} packets lost", s.ul_lost + s.late + s.dl_lost, s.sent);
  out.push_back({L::kOk, headline});
  if (s.safety_interventions > 0) {
    out.push_back({L::kOk, fmt::format("safety layer: {} interventions, {:.3g} robot-s held, "
                                       "{} deadlocks resolved; least gap {:.3g} m",
                                       s.safety_interventions, s.safety_stopped_s, s.deadlocks,
                                       s.least_gap)});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Finding& a, const Finding& b) { return a.level > b.level; });
  return out;
}

}  // namespace qocsim::viz
