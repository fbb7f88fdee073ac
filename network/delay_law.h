#pragma once
// Laws of the backhaul + compute delay D_back (docs/model.md §4). Times are seconds in Cdf/Sample,
// integer nanoseconds in the config.
#include <memory>
#include <string>
#include <vector>

#include "core/fields.h"
#include "core/random.h"
#include "core/result.h"
#include "core/units.h"
#include "network/slot_grid.h"

namespace qocsim::network {

enum class DelayLawKind { kConstant, kGaussian, kExponential, kShiftedGamma, kEmpirical };
// How a Gaussian is confined to [lo, hi]: truncated and renormalised, or clipped (mass piled at
// the bounds). At sigma = 1 ms, clipping puts 30.9% of the mass at 0 (docs/model.md §4).
enum class BoundMode { kTruncate, kClip };

struct DelayLawConfig {
  DelayLawKind kind = DelayLawKind::kGaussian;
  core::TimeNs mean_ns =
      500 * core::kNsPerUs;  // constant: the delay; gaussian mean; exponential mean above shift
  core::TimeNs sigma_ns = 1 * core::kNsPerMs;  // gaussian standard deviation (> 0)
  core::TimeNs lo_ns = 0;                      // gaussian bounds, lo < hi
  core::TimeNs hi_ns = kDefaultPeriodNs;       // the control period
  BoundMode bound = BoundMode::kTruncate;
  double shape = 2.0;                            // gamma shape k (> 0)
  core::TimeNs scale_ns = 250 * core::kNsPerUs;  // gamma scale theta (> 0)
  core::TimeNs shift_ns = 0;                     // exponential / gamma shift (>= 0)
  std::string histogram_csv;                     // empirical: CSV lower_ms,upper_ms,weight
};

class DelayLaw {
 public:
  virtual ~DelayLaw() = default;
  // P(D <= d), d in seconds.
  virtual double Cdf(double d) const = 0;
  // One draw, in seconds.
  virtual double Sample(core::RandomStream& rng) const = 0;
  // Human-readable, with every parameter: "gaussian(mean=0.5ms, sigma=1ms, truncate [0ns, 10ms])".
  virtual std::string Describe() const = 0;
};

// Validates the config (naming the field) and builds the law.
core::Result<std::shared_ptr<const DelayLaw>> MakeDelayLaw(const DelayLawConfig& config);

// Parses "truncate" / "clip".
core::Result<BoundMode> ParseBoundMode(const std::string& text);
const char* ToString(BoundMode mode);
const char* ToString(DelayLawKind kind);
core::Result<DelayLawKind> ParseDelayLawKind(const std::string& text);

// D_back's fields (scene section network.backhaul; the flags of table, schedule and paper). The
// bounds lo, hi are the control period's, set by whoever owns the period.
template <typename A>
void Fields(A& a, DelayLawConfig& c) {
  namespace f = core::fields;
  a.Field("law", c.kind,
          f::Parsed<DelayLawKind>(ParseDelayLawKind, [](DelayLawKind k) { return ToString(k); }),
          "backhaul delay law: gaussian | constant | exponential | shifted_gamma | empirical");
  a.Field("mean", c.mean_ns, f::Duration(), "gaussian / exponential mean, constant value");
  a.Field("sigma", c.sigma_ns, f::Duration(), "gaussian standard deviation");
  a.Field("bound", c.bound,
          f::Parsed<BoundMode>(ParseBoundMode, [](BoundMode m) { return ToString(m); }),
          "gaussian kept in [0, period]: truncate (renormalised) | clip (mass at the bounds)");
  a.Field("shape", c.shape, f::Real(1e-9, 1e300), "shifted_gamma shape k");
  a.Field("scale", c.scale_ns, f::Duration(), "shifted_gamma scale theta");
  a.Field("shift", c.shift_ns, f::Duration(), "exponential / shifted_gamma shift");
  a.Field("histogram", c.histogram_csv, f::Path(), "empirical: CSV lower_ms,upper_ms,weight");
}

}  // namespace qocsim::network
