#pragma once
// Laws of the backhaul + compute delay D_back (MODEL.md §4). Times are seconds in Cdf/Sample,
// integer nanoseconds in the config.
#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "core/result.h"
#include "core/units.h"

namespace qocsim::network {

enum class DelayLawKind { kConstant, kGaussian, kExponential, kShiftedGamma, kEmpirical };
// How a Gaussian is confined to [lo, hi]: truncated and renormalised, or clipped (mass piled at
// the bounds). MODEL.md §4: at sigma = 1 ms, clipping puts 30.9% of the mass at 0.
enum class BoundMode { kTruncate, kClip };

struct DelayLawConfig {
  DelayLawKind kind = DelayLawKind::kGaussian;
  core::TimeNs mean_ns =
      500 * core::kNsPerUs;  // constant: the delay; gaussian mean; exponential mean above shift
  core::TimeNs sigma_ns = 1 * core::kNsPerMs;  // gaussian standard deviation (> 0)
  core::TimeNs lo_ns = 0;                      // gaussian bounds, lo < hi
  core::TimeNs hi_ns = 10 * core::kNsPerMs;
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

}  // namespace qocsim::network
