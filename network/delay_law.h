#pragma once
// Delay laws: the backhaul + compute delay D_back (docs/model.md §4) and the measured link's
// one-way radio delays (§4b). Times are seconds in Cdf/Sample/Quantile, integer nanoseconds in
// the config. Measured laws come from files in the formats of the field (§4b): qocsim's own
// bins CSV, two-column bin/relative-count, OMNeT++ histogram XML, sample-count CSV with bin
// bounds, and plain per-packet samples.
#include <memory>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "core/fields.h"
#include "core/random.h"
#include "core/result.h"
#include "core/units.h"
#include "network/slot_grid.h"

namespace qocsim::network {

enum class DelayLawKind { kConstant, kGaussian, kExponential, kShiftedGamma, kEmpirical };
inline constexpr core::EnumName<DelayLawKind> kDelayLawNames[] = {
    {DelayLawKind::kConstant, "constant"},
    {DelayLawKind::kGaussian, "gaussian"},
    {DelayLawKind::kExponential, "exponential"},
    {DelayLawKind::kShiftedGamma, "shifted_gamma"},
    {DelayLawKind::kEmpirical, "empirical"}};

// The file formats of measured delays (docs/model.md §4b).
enum class HistogramFormat {
  kAuto,       // from the content: header, column count, or an XML root
  kBinsCsv,    // qocsim's: header lower_ms,upper_ms,weight; one bin per row
  kTwoColumn,  // bin lower bound, relative count; the last row closes the previous bin (count 0)
  kOmnetXml,   // <histogram><bin low="4.04698ms">13</bin>...; the last bin closes the previous one
  kCountsCsv,  // header; rows count, share, lower bound, upper bound[, ...] (DETERMINISTIC6G)
  kSamples,    // one per-packet delay per line
};
inline constexpr core::EnumName<HistogramFormat> kHistogramFormatNames[] = {
    {HistogramFormat::kAuto, "auto"},
    {HistogramFormat::kBinsCsv, "bins_csv"},
    {HistogramFormat::kTwoColumn, "two_column"},
    {HistogramFormat::kOmnetXml, "omnet_xml"},
    {HistogramFormat::kCountsCsv, "counts_csv"},
    {HistogramFormat::kSamples, "samples"}};
// The unit of a file's numbers when the file does not carry it.
enum class TimeUnit { kUnset, kNs, kUs, kMs, kS };
inline constexpr core::EnumName<TimeUnit> kTimeUnitNames[] = {{TimeUnit::kUnset, "unset"},
                                                              {TimeUnit::kNs, "ns"},
                                                              {TimeUnit::kUs, "us"},
                                                              {TimeUnit::kMs, "ms"},
                                                              {TimeUnit::kS, "s"}};

// A measured delay distribution, in seconds: bins [lower, upper) with weights (piecewise uniform
// within a bin), or per-packet samples (each an atom of weight 1/n).
struct DelayHistogram {
  std::vector<double> lower, upper, weight;
  std::vector<double> samples;  // sorted; non-empty for the samples format only
  double Mean() const;
  // The q-quantile of the piecewise-uniform (or sample) law, q in [0, 1].
  double Quantile(double q) const;
};

// Reads a file of measured delays, naming file:line in every error. `unit` is needed by the
// formats that do not carry one (two-column, counts CSV, samples) and must not contradict those
// that do.
core::Result<DelayHistogram> ReadDelayHistogram(const std::string& path, HistogramFormat format,
                                                TimeUnit unit);
// How a Gaussian is confined to [lo, hi]: truncated and renormalised, or clipped (mass piled at
// the bounds). At sigma = 1 ms, clipping puts 30.9% of the mass at 0 (docs/model.md §4).
enum class BoundMode { kTruncate, kClip };
inline constexpr core::EnumName<BoundMode> kBoundNames[] = {{BoundMode::kTruncate, "truncate"},
                                                            {BoundMode::kClip, "clip"}};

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
  std::string histogram_csv;                     // empirical: the file (any HistogramFormat)
  HistogramFormat format = HistogramFormat::kAuto;
  TimeUnit unit = TimeUnit::kUnset;  // of the file's numbers, when the file does not say
};

// The backhaul delay D_back confined to [lo, tau]: a command that has not left the edge by the
// end of its period is lost (docs/model.md §4). Every backhaul law the loop sees passes here.
inline DelayLawConfig BackhaulWithinPeriod(DelayLawConfig law, core::TimeNs period_ns) {
  law.hi_ns = period_ns;
  return law;
}

// A piece of a law written as a mixture of uniforms: weight on [lower, upper], an atom where
// lower == upper (exact computations on measured laws, network/delay_sum.h).
struct UniformPiece {
  double lower = 0.0, upper = 0.0, weight = 0.0;
};

class DelayLaw {
 public:
  virtual ~DelayLaw() = default;
  // P(D <= d), d in seconds.
  virtual double Cdf(double d) const = 0;
  // One draw, in seconds.
  virtual double Sample(core::RandomStream& rng) const = 0;
  // The inverse CDF at u in (0, 1), in seconds: draws from a uniform given elsewhere.
  virtual double Quantile(double u) const = 0;
  // Human-readable, with every parameter: "gaussian(mean=0.5ms, sigma=1ms, truncate [0ns, 10ms])".
  virtual std::string Describe() const = 0;
  // The law as uniform pieces whose weights sum to 1, for the laws that are one (constant,
  // empirical); empty for the others.
  virtual std::vector<UniformPiece> Pieces() const { return {}; }
};

// Validates the config (naming the field) and builds the law.
core::Result<std::shared_ptr<const DelayLaw>> MakeDelayLaw(const DelayLawConfig& config);

// Parses "truncate" / "clip".
core::Result<BoundMode> ParseBoundMode(const std::string& text);
const char* ToString(BoundMode mode);
const char* ToString(DelayLawKind kind);
core::Result<DelayLawKind> ParseDelayLawKind(const std::string& text);
const char* ToString(HistogramFormat format);
core::Result<HistogramFormat> ParseHistogramFormat(const std::string& text);
const char* ToString(TimeUnit unit);
core::Result<TimeUnit> ParseTimeUnit(const std::string& text);

// The mean of a law [s]: exact for a law of pieces (measured, constant), else by quadrature of
// its quantile function (1e5 midpoints).
double MeanDelay(const DelayLaw& law);

// D_back's fields (scene section network.backhaul; the flags of table, schedule and paper). The
// bounds lo, hi are the control period's, set by whoever owns the period.
template <typename A>
void Fields(A& a, DelayLawConfig& c) {
  namespace f = core::fields;
  a.Field("law", c.kind, f::Choice(kDelayLawNames, "delay law"),
          "backhaul delay law: gaussian | constant | exponential | shifted_gamma | empirical");
  a.Field("mean", c.mean_ns, f::Duration(), "gaussian / exponential mean, constant value");
  a.Field("sigma", c.sigma_ns, f::Duration(), "gaussian standard deviation");
  a.Field("bound", c.bound, f::Choice(kBoundNames, "bound mode"),
          "gaussian kept in [0, period]: truncate (renormalised) | clip (mass at the bounds)");
  a.Field("shape", c.shape, f::Real(1e-9, 1e300), "shifted_gamma shape k");
  a.Field("scale", c.scale_ns, f::Duration(), "shifted_gamma scale theta");
  a.Field("shift", c.shift_ns, f::Duration(), "exponential / shifted_gamma shift");
  a.Field("histogram", c.histogram_csv, f::Path(), "empirical: the file of measured delays");
  a.Field("format", c.format, f::Choice(kHistogramFormatNames, "delay file format"),
          "empirical file: auto | bins_csv | two_column | omnet_xml | counts_csv | samples");
  a.Field("unit", c.unit, f::Choice(kTimeUnitNames, "time unit"),
          "empirical file's unit where it has none: ns | us | ms | s (unset: the file's own)");
}

}  // namespace qocsim::network
