#include "network/delay_law.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

#include "core/enum_names.h"
#include "core/input_file.h"
#include "core/special.h"

namespace qocsim::network {
namespace {

using core::BadInput;
using core::FormatDuration;
using core::ToSeconds;

class ConstantLaw final : public DelayLaw {
 public:
  explicit ConstantLaw(core::TimeNs value) : value_ns_(value), value_(ToSeconds(value)) {}
  double Cdf(double d) const override { return d >= value_ ? 1.0 : 0.0; }
  double Sample(core::RandomStream&) const override { return value_; }
  std::string Describe() const override {
    return fmt::format("constant({})", FormatDuration(value_ns_));
  }

 private:
  core::TimeNs value_ns_;
  double value_;
};

class GaussianLaw final : public DelayLaw {
 public:
  explicit GaussianLaw(const DelayLawConfig& c)
      : c_(c),
        mean_(ToSeconds(c.mean_ns)),
        sigma_(ToSeconds(c.sigma_ns)),
        lo_(ToSeconds(c.lo_ns)),
        hi_(ToSeconds(c.hi_ns)),
        cdf_lo_(core::NormalCdf((lo_ - mean_) / sigma_)),
        cdf_hi_(core::NormalCdf((hi_ - mean_) / sigma_)) {}

  double Cdf(double d) const override {
    if (d < lo_) return 0.0;
    if (d >= hi_) return 1.0;
    const double phi = core::NormalCdf((d - mean_) / sigma_);
    if (c_.bound == BoundMode::kClip) return phi;  // the atom at lo is P(N <= lo)
    return (phi - cdf_lo_) / (cdf_hi_ - cdf_lo_);
  }

  double Sample(core::RandomStream& rng) const override {
    if (c_.bound == BoundMode::kClip) return std::clamp(mean_ + sigma_ * rng.Normal(), lo_, hi_);
    const double u = cdf_lo_ + (cdf_hi_ - cdf_lo_) * rng.UniformOpen();
    return std::clamp(mean_ + sigma_ * core::NormalQuantile(u), lo_, hi_);
  }

  std::string Describe() const override {
    return fmt::format("gaussian(mean={}, sigma={}, {} [{}, {}])", FormatDuration(c_.mean_ns),
                       FormatDuration(c_.sigma_ns), ToString(c_.bound), FormatDuration(c_.lo_ns),
                       FormatDuration(c_.hi_ns));
  }

 private:
  DelayLawConfig c_;
  double mean_, sigma_, lo_, hi_, cdf_lo_, cdf_hi_;
};

class ExponentialLaw final : public DelayLaw {
 public:
  explicit ExponentialLaw(const DelayLawConfig& c)
      : c_(c), shift_(ToSeconds(c.shift_ns)), mean_(ToSeconds(c.mean_ns)) {}
  double Cdf(double d) const override {
    return d < shift_ ? 0.0 : -std::expm1(-(d - shift_) / mean_);
  }
  double Sample(core::RandomStream& rng) const override {
    return shift_ - mean_ * std::log(rng.UniformOpen());
  }
  std::string Describe() const override {
    return fmt::format("exponential(shift={}, mean={})", FormatDuration(c_.shift_ns),
                       FormatDuration(c_.mean_ns));
  }

 private:
  DelayLawConfig c_;
  double shift_, mean_;
};

class ShiftedGammaLaw final : public DelayLaw {
 public:
  explicit ShiftedGammaLaw(const DelayLawConfig& c)
      : c_(c), shift_(ToSeconds(c.shift_ns)), scale_(ToSeconds(c.scale_ns)) {}
  double Cdf(double d) const override { return core::GammaP(c_.shape, (d - shift_) / scale_); }
  double Sample(core::RandomStream& rng) const override {
    return shift_ + scale_ * core::GammaPInverse(c_.shape, rng.UniformOpen());
  }
  std::string Describe() const override {
    return fmt::format("shifted_gamma(shift={}, shape={}, scale={})", FormatDuration(c_.shift_ns),
                       c_.shape, FormatDuration(c_.scale_ns));
  }

 private:
  DelayLawConfig c_;
  double shift_, scale_;
};

// Piecewise-uniform density over bins [lower, upper) with the given weights.
class EmpiricalLaw final : public DelayLaw {
 public:
  EmpiricalLaw(std::string source, std::vector<double> lower, std::vector<double> upper,
               std::vector<double> cumulative)
      : source_(std::move(source)),
        lower_(std::move(lower)),
        upper_(std::move(upper)),
        cumulative_(std::move(cumulative)) {}

  double Cdf(double d) const override {
    double below = 0.0;
    for (std::size_t b = 0; b < lower_.size(); ++b) {
      if (d < lower_[b]) return below;
      if (d < upper_[b]) {
        return below + (cumulative_[b] - below) * (d - lower_[b]) / (upper_[b] - lower_[b]);
      }
      below = cumulative_[b];
    }
    return 1.0;
  }

  double Sample(core::RandomStream& rng) const override {
    const double u = rng.Uniform();
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
    const std::size_t b = std::min<std::size_t>(it - cumulative_.begin(), lower_.size() - 1);
    const double below = b == 0 ? 0.0 : cumulative_[b - 1];
    const double within = (u - below) / (cumulative_[b] - below);
    return lower_[b] + within * (upper_[b] - lower_[b]);
  }

  std::string Describe() const override {
    return fmt::format("empirical({}, {} bins)", source_, lower_.size());
  }

 private:
  std::string source_;
  std::vector<double> lower_, upper_, cumulative_;  // seconds; cumulative weight at bin end
};

core::Result<std::shared_ptr<const DelayLaw>> LoadEmpirical(const std::string& path) {
  auto text = core::ReadInputFile(path, 64 * core::kMiB, "histogram file");
  if (!text.ok()) return text.error();
  std::istringstream in(*text);
  std::vector<double> lower, upper, weight;
  std::string line;
  int line_no = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string where = fmt::format("{}:{}", path, line_no);
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      if (line != "lower_ms,upper_ms,weight" && line != "lower_ms,upper_ms,weight\r") {
        return BadInput("the header must be 'lower_ms,upper_ms,weight'", where);
      }
      continue;
    }
    const auto row = core::ParseCsvNumbers(line, 3);
    if (!row) return BadInput("expected three finite numbers 'lower_ms,upper_ms,weight'", where);
    const double lo = (*row)[0], hi = (*row)[1], w = (*row)[2];
    if (!(lo >= 0.0) || !(hi > lo)) {
      return BadInput(fmt::format("bin [{}, {}) ms: need 0 <= lower < upper", lo, hi), where);
    }
    // Both in seconds: the bins are stored in seconds.
    if (!lower.empty() && lo * 1e-3 < upper.back()) {
      return BadInput(fmt::format("bin [{}, {}) ms starts before the previous one ends ({} ms): "
                                  "bins must be in increasing order and must not overlap",
                                  lo, hi, upper.back() * 1e3),
                      where);
    }
    if (!(w >= 0.0)) return BadInput("weight must be >= 0", where);
    lower.push_back(lo * 1e-3);
    upper.push_back(hi * 1e-3);
    weight.push_back(w);
  }
  const double total = std::accumulate(weight.begin(), weight.end(), 0.0);
  if (!std::isfinite(total)) {
    return BadInput("the weights add up to more than a double holds: scale them down", path);
  }
  if (lower.empty() || !(total > 0.0)) {
    return BadInput("the histogram has no bins with positive weight", path);
  }
  std::vector<double> cumulative(weight.size());
  double running = 0.0;
  for (std::size_t b = 0; b < weight.size(); ++b) {
    running += weight[b];
    cumulative[b] = running / total;
  }
  cumulative.back() = 1.0;
  return std::shared_ptr<const DelayLaw>(std::make_shared<EmpiricalLaw>(
      path, std::move(lower), std::move(upper), std::move(cumulative)));
}

}  // namespace

core::Result<std::shared_ptr<const DelayLaw>> MakeDelayLaw(const DelayLawConfig& c) {
  auto positive = [](core::TimeNs v, const char* field) -> core::Status {
    if (v <= 0) return BadInput(fmt::format("must be > 0, got {}", FormatDuration(v)), field);
    return core::Ok{};
  };
  auto non_negative = [](core::TimeNs v, const char* field) -> core::Status {
    if (v < 0) return BadInput(fmt::format("must be >= 0, got {}", FormatDuration(v)), field);
    return core::Ok{};
  };
  // A histogram given to another law would be silently unused: the user meant the empirical law.
  if (c.kind != DelayLawKind::kEmpirical && !c.histogram_csv.empty()) {
    return BadInput("is read only by the empirical law: set the law to empirical, or drop it",
                    "histogram");
  }
  switch (c.kind) {
    case DelayLawKind::kConstant:
      QOCSIM_TRY(non_negative(c.mean_ns, "mean"));
      return std::shared_ptr<const DelayLaw>(std::make_shared<ConstantLaw>(c.mean_ns));
    case DelayLawKind::kGaussian:
      QOCSIM_TRY(positive(c.sigma_ns, "sigma"));
      QOCSIM_TRY(non_negative(c.lo_ns, "lo"));
      if (c.hi_ns <= c.lo_ns) {
        return BadInput(fmt::format("must be > lo ({}), got {}", FormatDuration(c.lo_ns),
                                    FormatDuration(c.hi_ns)),
                        "hi");
      }
      return std::shared_ptr<const DelayLaw>(std::make_shared<GaussianLaw>(c));
    case DelayLawKind::kExponential:
      QOCSIM_TRY(positive(c.mean_ns, "mean"));
      QOCSIM_TRY(non_negative(c.shift_ns, "shift"));
      return std::shared_ptr<const DelayLaw>(std::make_shared<ExponentialLaw>(c));
    case DelayLawKind::kShiftedGamma:
      if (!(c.shape > 0.0) || !std::isfinite(c.shape)) {
        return BadInput(fmt::format("must be > 0, got {}", c.shape), "shape");
      }
      QOCSIM_TRY(positive(c.scale_ns, "scale"));
      QOCSIM_TRY(non_negative(c.shift_ns, "shift"));
      return std::shared_ptr<const DelayLaw>(std::make_shared<ShiftedGammaLaw>(c));
    case DelayLawKind::kEmpirical:
      if (c.histogram_csv.empty()) return BadInput("needs a CSV file", "histogram");
      return LoadEmpirical(c.histogram_csv);
  }
  return BadInput("unknown delay law", "law");
}

namespace {
constexpr core::EnumName<BoundMode> kBoundNames[] = {{BoundMode::kTruncate, "truncate"},
                                                     {BoundMode::kClip, "clip"}};
constexpr core::EnumName<DelayLawKind> kLawNames[] = {
    {DelayLawKind::kConstant, "constant"},
    {DelayLawKind::kGaussian, "gaussian"},
    {DelayLawKind::kExponential, "exponential"},
    {DelayLawKind::kShiftedGamma, "shifted_gamma"},
    {DelayLawKind::kEmpirical, "empirical"}};
}  // namespace

core::Result<BoundMode> ParseBoundMode(const std::string& text) {
  return core::ParseName(kBoundNames, text, "bound mode");
}
const char* ToString(BoundMode mode) { return core::NameOf(kBoundNames, mode); }
const char* ToString(DelayLawKind kind) { return core::NameOf(kLawNames, kind); }
core::Result<DelayLawKind> ParseDelayLawKind(const std::string& text) {
  return core::ParseName(kLawNames, text, "delay law");
}

}  // namespace qocsim::network
