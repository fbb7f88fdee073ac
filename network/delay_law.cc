#include "network/delay_law.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "core/enum_names.h"
#include "core/input_file.h"
#include "core/special.h"

namespace qocsim::network {
namespace {

using core::AtFile;
using core::AtKey;
using core::BadInput;
using core::FormatDuration;
using core::ToSeconds;

class ConstantLaw final : public DelayLaw {
 public:
  explicit ConstantLaw(core::TimeNs value) : value_ns_(value), value_(ToSeconds(value)) {}
  double Cdf(double d) const override { return d >= value_ ? 1.0 : 0.0; }
  double Sample(core::RandomStream&) const override { return value_; }
  double Quantile(double) const override { return value_; }
  std::string Describe() const override {
    return fmt::format("constant({})", FormatDuration(value_ns_));
  }
  std::vector<UniformPiece> Pieces() const override { return {{value_, value_, 1.0}}; }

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

  double Quantile(double u) const override {
    if (c_.bound == BoundMode::kClip) {
      return std::clamp(mean_ + sigma_ * core::NormalQuantile(u), lo_, hi_);
    }
    return std::clamp(mean_ + sigma_ * core::NormalQuantile(cdf_lo_ + (cdf_hi_ - cdf_lo_) * u), lo_,
                      hi_);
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
  double Quantile(double u) const override { return shift_ - mean_ * std::log1p(-u); }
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
  double Quantile(double u) const override {
    return shift_ + scale_ * core::GammaPInverse(c_.shape, u);
  }
  std::string Describe() const override {
    return fmt::format("shifted_gamma(shift={}, shape={}, scale={})", FormatDuration(c_.shift_ns),
                       c_.shape, FormatDuration(c_.scale_ns));
  }

 private:
  DelayLawConfig c_;
  double shift_, scale_;
};

// A measured law: piecewise uniform over bins [lower, upper), or atoms at per-packet samples.
class EmpiricalLaw final : public DelayLaw {
 public:
  EmpiricalLaw(std::string source, DelayHistogram h)
      : source_(std::move(source)), h_(std::move(h)) {
    double running = 0.0;
    const double total = std::accumulate(h_.weight.begin(), h_.weight.end(), 0.0);
    for (double w : h_.weight) cumulative_.push_back((running += w) / total);
    if (!cumulative_.empty()) cumulative_.back() = 1.0;
    // A guide table (Chen and Asau): guide_[j] is the first bin whose cumulative weight exceeds
    // j / size, so a draw starts its search there and scans on average about one bin.
    guide_.resize(4 * cumulative_.size() + 1);
    std::size_t b = 0;
    for (std::size_t j = 0; j < guide_.size(); ++j) {
      const double at = static_cast<double>(j) / static_cast<double>(guide_.size());
      while (b + 1 < cumulative_.size() && cumulative_[b] <= at) ++b;
      guide_[j] = b;
    }
  }

  double Cdf(double d) const override {
    if (!h_.samples.empty()) {
      const auto it = std::upper_bound(h_.samples.begin(), h_.samples.end(), d);
      return static_cast<double>(it - h_.samples.begin()) / h_.samples.size();
    }
    double below = 0.0;
    for (std::size_t b = 0; b < h_.lower.size(); ++b) {
      if (d < h_.lower[b]) return below;
      if (d < h_.upper[b]) {
        return below + (cumulative_[b] - below) * (d - h_.lower[b]) / (h_.upper[b] - h_.lower[b]);
      }
      below = cumulative_[b];
    }
    return 1.0;
  }

  double Sample(core::RandomStream& rng) const override { return Quantile(rng.Uniform()); }

  double Quantile(double u) const override {
    if (!h_.samples.empty()) {
      const auto k = static_cast<std::size_t>(u * static_cast<double>(h_.samples.size()));
      return h_.samples[std::min(k, h_.samples.size() - 1)];
    }
    // The first bin whose cumulative weight exceeds u (upper_bound), from the guide's start.
    const auto j = std::min(static_cast<std::size_t>(u * static_cast<double>(guide_.size())),
                            guide_.size() - 1);
    std::size_t b = guide_[j];
    while (b + 1 < cumulative_.size() && cumulative_[b] <= u) ++b;
    const double below = b == 0 ? 0.0 : cumulative_[b - 1];
    const double within = (u - below) / (cumulative_[b] - below);
    return h_.lower[b] + within * (h_.upper[b] - h_.lower[b]);
  }

  std::string Describe() const override {
    if (!h_.samples.empty()) {
      return fmt::format("empirical({}, {} samples)", source_, h_.samples.size());
    }
    return fmt::format("empirical({}, {} bins)", source_, h_.lower.size());
  }

  std::vector<UniformPiece> Pieces() const override {
    std::vector<UniformPiece> pieces;
    if (!h_.samples.empty()) {
      const double w = 1.0 / static_cast<double>(h_.samples.size());
      for (double x : h_.samples) pieces.push_back({x, x, w});
      return pieces;
    }
    double below = 0.0;  // weights from the cumulative sums the draws use
    for (std::size_t b = 0; b < h_.lower.size(); ++b) {
      if (cumulative_[b] > below)
        pieces.push_back({h_.lower[b], h_.upper[b], cumulative_[b] - below});
      below = cumulative_[b];
    }
    return pieces;
  }

 private:
  std::string source_;
  DelayHistogram h_;
  std::vector<double> cumulative_;  // cumulative weight at each bin's end
  std::vector<std::size_t> guide_;  // where the search for a uniform starts (bins only)
};

double SecondsPer(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kNs:
      return 1e-9;
    case TimeUnit::kUs:
      return 1e-6;
    case TimeUnit::kMs:
      return 1e-3;
    default:
      return 1.0;
  }
}

// Files of measured delays, row by row into bins (or samples), checked as they are read.
class HistogramReader {
 public:
  explicit HistogramReader(std::string path) : path_(std::move(path)) {}

  std::string Where(int line) const { return fmt::format("{}:{}", path_, line); }

  // A bin [lo, hi) in seconds with weight w, read at `line`. A bin of zero width is an atom at
  // that delay (DETERMINISTIC6G's counts files end with one, at their largest sample).
  core::Status AddBin(double lo, double hi, double w, int line) {
    if (!(lo >= 0.0) || !std::isfinite(hi) || !(hi >= lo)) {
      return BadInput(
          fmt::format("bin [{:.9g}, {:.9g}) s: need 0 <= lower <= upper, finite", lo, hi),
          AtFile(Where(line)));
    }
    if (!h_.lower.empty() && lo < h_.upper.back() * (1 - 1e-12)) {
      return BadInput(fmt::format("bin [{:.9g}, {:.9g}) s starts before the previous one ends "
                                  "({:.9g} s): bins must be in increasing order and must not "
                                  "overlap",
                                  lo, hi, h_.upper.back()),
                      AtFile(Where(line)));
    }
    if (!(w >= 0.0) || !std::isfinite(w)) {
      return BadInput(fmt::format("weight {} must be finite and >= 0", w), AtFile(Where(line)));
    }
    h_.lower.push_back(lo), h_.upper.push_back(hi), h_.weight.push_back(w);
    return core::Ok{};
  }

  core::Status AddSample(double d, int line) {
    if (!(d >= 0.0) || !std::isfinite(d)) {
      return BadInput(fmt::format("delay {} must be finite and >= 0", d), AtFile(Where(line)));
    }
    h_.samples.push_back(d);
    return core::Ok{};
  }

  core::Result<DelayHistogram> Finish() {
    if (!h_.samples.empty()) {
      std::sort(h_.samples.begin(), h_.samples.end());
      return std::move(h_);
    }
    const double total = std::accumulate(h_.weight.begin(), h_.weight.end(), 0.0);
    if (!std::isfinite(total)) {
      return BadInput("the weights add up to more than a double holds: scale them down",
                      AtFile(path_));
    }
    if (h_.lower.empty() || !(total > 0.0)) {
      return BadInput("the file has no bins with positive weight (or no samples)", AtFile(path_));
    }
    return std::move(h_);
  }

 private:
  std::string path_;
  DelayHistogram h_;
};

std::vector<std::string_view> Lines(const std::string& text) {
  std::vector<std::string_view> out;
  std::string_view rest(text);
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out.push_back(line);
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  return out;
}

bool Blank(std::string_view line) {
  return line.find_first_not_of(" \t") == std::string_view::npos || line[0] == '#';
}

// Numbers separated by commas, tabs or spaces (exactly `count` of them, all finite).
std::optional<std::vector<double>> ParseRow(std::string_view line, std::size_t count) {
  std::string text(line);
  for (char& ch : text) {
    if (ch == '\t' || ch == ';') ch = ',';
  }
  if (text.find(',') == std::string::npos) {  // space separated
    std::istringstream in(text);
    std::string token, joined;
    while (in >> token) joined += (joined.empty() ? "" : ",") + token;
    text = joined;
  }
  return core::ParseCsvNumbers(text, count);
}

bool StartsNumeric(std::string_view line) {
  const std::size_t k = line.find_first_not_of(" \t");
  return k != std::string_view::npos && (std::isdigit(static_cast<unsigned char>(line[k])) ||
                                         line[k] == '.' || line[k] == '-' || line[k] == '+');
}

std::size_t Columns(std::string_view line) {
  std::string text(line);
  std::size_t n = 0;
  for (char ch : text) n += ch == ',' || ch == '\t' || ch == ';';
  if (n > 0) return n + 1;
  std::istringstream in(text);
  std::string token;
  while (in >> token) ++n;
  return n;
}

core::Result<HistogramFormat> DetectFormat(const std::string& path, const std::string& text) {
  bool header_seen = false;
  for (std::string_view line : Lines(text)) {
    if (Blank(line)) continue;
    const std::string_view t = line.substr(line.find_first_not_of(" \t"));
    if (t.rfind("<", 0) == 0) return HistogramFormat::kOmnetXml;
    if (t.rfind("lower_ms", 0) == 0) return HistogramFormat::kBinsCsv;
    if (t.rfind("number of samples", 0) == 0) return HistogramFormat::kCountsCsv;
    if (!StartsNumeric(t)) {
      if (std::exchange(header_seen, true)) break;
      continue;  // an unknown header: the first data row tells
    }
    switch (Columns(t)) {
      case 1:
        return HistogramFormat::kSamples;
      case 2:
        return HistogramFormat::kTwoColumn;
      case 3:  // qocsim's own bins without their header: the reader says so at this line
        return HistogramFormat::kBinsCsv;
      default:
        if (Columns(t) >= 4) return HistogramFormat::kCountsCsv;
    }
    break;
  }
  const std::vector<std::string_view> lines = Lines(text);
  if (std::all_of(lines.begin(), lines.end(), Blank)) {
    return BadInput("the file is empty: no bins with positive weight", AtFile(path));
  }
  return BadInput(
      "cannot tell the format of this file: set format (bins_csv, two_column, omnet_xml, "
      "counts_csv, samples)",
      AtFile(path));
}

// Needs a unit the caller gives: the format does not carry one.
core::Result<double> GivenUnit(const std::string& path, HistogramFormat format, TimeUnit unit) {
  if (unit == TimeUnit::kUnset) {
    return BadInput(fmt::format("a {} file does not say its unit: set unit (ns, us, ms or s)",
                                ToString(format)),
                    AtFile(path));
  }
  return SecondsPer(unit);
}

core::Result<DelayHistogram> ReadBinsCsv(const std::string& path, const std::string& text,
                                         TimeUnit unit) {
  if (unit != TimeUnit::kUnset && unit != TimeUnit::kMs) {
    return BadInput(
        fmt::format("a bins_csv file is in ms (its header says so), not {}", ToString(unit)),
        AtFile(path));
  }
  HistogramReader r(path);
  bool header_seen = false;
  int line_no = 0;
  for (std::string_view line : Lines(text)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      header_seen = true;
      if (line != "lower_ms,upper_ms,weight") {
        return BadInput("the header must be 'lower_ms,upper_ms,weight'", AtFile(r.Where(line_no)));
      }
      continue;
    }
    const auto row = core::ParseCsvNumbers(line, 3);
    if (!row) {
      return BadInput("expected three finite numbers 'lower_ms,upper_ms,weight'",
                      AtFile(r.Where(line_no)));
    }
    QOCSIM_TRY(r.AddBin((*row)[0] * 1e-3, (*row)[1] * 1e-3, (*row)[2], line_no));
  }
  return r.Finish();
}

core::Result<DelayHistogram> ReadTwoColumn(const std::string& path, const std::string& text,
                                           double scale) {
  HistogramReader r(path);
  struct Row {
    double lower, weight;
    int line;
  };
  std::vector<Row> rows;
  int line_no = 0;
  for (std::string_view line : Lines(text)) {
    ++line_no;
    if (Blank(line)) continue;
    const auto row = ParseRow(line, 2);
    if (!row) {
      return BadInput("expected two finite numbers: bin lower bound, relative count",
                      AtFile(r.Where(line_no)));
    }
    rows.push_back({(*row)[0] * scale, (*row)[1], line_no});
  }
  if (rows.size() < 2) {
    return BadInput("needs at least two rows: a bin and the row that closes it", AtFile(path));
  }
  if (rows.back().weight != 0.0) {
    return BadInput(fmt::format("the last row only closes the previous bin: its count must be 0, "
                                "got {}",
                                rows.back().weight),
                    AtFile(r.Where(rows.back().line)));
  }
  for (std::size_t b = 0; b + 1 < rows.size(); ++b) {
    QOCSIM_TRY(r.AddBin(rows[b].lower, rows[b + 1].lower, rows[b].weight, rows[b].line));
  }
  return r.Finish();
}

// One number with an optional OMNeT++ time unit ("4.04698ms", "12us", "0.1s").
core::Result<double> ParseOmnetTime(std::string_view text, TimeUnit unit) {
  std::size_t k = 0;
  while (k < text.size() && (std::isdigit(static_cast<unsigned char>(text[k])) ||
                             std::strchr(".eE+-", text[k]) != nullptr)) {
    // an 'e' followed by no digit is not an exponent ("1e" is not a number anyway)
    ++k;
  }
  std::string number(text.substr(0, k));
  const std::string_view suffix = text.substr(k);
  const auto value = core::ParseCsvNumbers(number, 1);
  if (!value) return BadInput(fmt::format("'{}' is not a number with a time unit", text));
  double scale = 0.0;
  if (suffix.empty()) {
    if (unit == TimeUnit::kUnset) {
      return BadInput(fmt::format("'{}' has no unit: write one (ms, us) or set unit", text));
    }
    scale = SecondsPer(unit);
  } else {
    for (const auto& [u, name] : kTimeUnitNames) {
      if (u != TimeUnit::kUnset && suffix == name) scale = SecondsPer(u);
    }
    if (scale == 0.0) return BadInput(fmt::format("'{}': unknown time unit", text));
  }
  return (*value)[0] * scale;
}

int LineOf(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

core::Result<DelayHistogram> ReadOmnetXml(const std::string& path, const std::string& text,
                                          TimeUnit unit) {
  HistogramReader r(path);
  const std::size_t root = text.find("<histogram");
  if (root == std::string::npos) return BadInput("no <histogram> element", AtFile(path));
  if (text.find("</histogram>", root) == std::string::npos) {
    return BadInput("<histogram> is not closed", AtFile(r.Where(LineOf(text, root))));
  }
  struct Bin {
    double low, count;
    int line;
  };
  std::vector<Bin> bins;
  std::size_t pos = root;
  while ((pos = text.find("<bin", pos + 1)) != std::string::npos) {
    const int line = LineOf(text, pos);
    const std::size_t close = text.find('>', pos);
    const std::size_t end = text.find("</bin>", pos);
    const std::size_t low = text.find("low=\"", pos);
    if (close == std::string::npos || end == std::string::npos || low == std::string::npos ||
        low > close) {
      return BadInput("expected <bin low=\"VALUE\">COUNT</bin>", AtFile(r.Where(line)));
    }
    const std::size_t quote = text.find('"', low + 5);
    if (quote == std::string::npos || quote > close) {
      return BadInput("unterminated low attribute", AtFile(r.Where(line)));
    }
    auto t = ParseOmnetTime(std::string_view(text).substr(low + 5, quote - low - 5), unit);
    if (!t.ok()) return BadInput(t.error().message, AtFile(r.Where(line)));
    const auto count = core::ParseCsvNumbers(text.substr(close + 1, end - close - 1), 1);
    if (!count) return BadInput("the bin's count must be one finite number", AtFile(r.Where(line)));
    bins.push_back({*t, (*count)[0], line});
    pos = end;
  }
  if (bins.size() < 2) {
    return BadInput("needs at least two <bin> elements: a bin and the one that closes it",
                    AtFile(path));
  }
  if (bins.back().count != 0.0) {
    return BadInput(fmt::format("the last <bin> only closes the previous one: its count must be "
                                "0, got {}",
                                bins.back().count),
                    AtFile(r.Where(bins.back().line)));
  }
  for (std::size_t b = 0; b + 1 < bins.size(); ++b) {
    QOCSIM_TRY(r.AddBin(bins[b].low, bins[b + 1].low, bins[b].count, bins[b].line));
  }
  return r.Finish();
}

core::Result<DelayHistogram> ReadCountsCsv(const std::string& path, const std::string& text,
                                           double scale) {
  HistogramReader r(path);
  int line_no = 0;
  bool header_seen = false;
  for (std::string_view line : Lines(text)) {
    ++line_no;
    if (Blank(line)) continue;
    if (!header_seen) {
      header_seen = true;
      if (!StartsNumeric(line)) continue;  // the header
    }
    // count, share, lower, upper, then any further columns (a rounded lower bound).
    std::string row(line);
    while (!row.empty() && row.back() == ',') row.pop_back();
    const std::size_t columns = Columns(row);
    if (columns < 4) {
      return BadInput(fmt::format("expected at least four columns: count, share, lower bound, "
                                  "upper bound; got {}",
                                  columns),
                      AtFile(r.Where(line_no)));
    }
    const auto numbers = ParseRow(row, columns);
    if (!numbers) {
      return BadInput("every column must be a finite number", AtFile(r.Where(line_no)));
    }
    QOCSIM_TRY(r.AddBin((*numbers)[2] * scale, (*numbers)[3] * scale, (*numbers)[0], line_no));
  }
  return r.Finish();
}

core::Result<DelayHistogram> ReadSamples(const std::string& path, const std::string& text,
                                         double scale) {
  HistogramReader r(path);
  int line_no = 0;
  bool first = true;
  for (std::string_view line : Lines(text)) {
    ++line_no;
    if (Blank(line)) continue;
    if (std::exchange(first, false) && !StartsNumeric(line)) continue;  // a header
    const auto row = ParseRow(line, 1);
    if (!row) return BadInput("expected one finite delay per line", AtFile(r.Where(line_no)));
    QOCSIM_TRY(r.AddSample((*row)[0] * scale, line_no));
  }
  return r.Finish();
}

}  // namespace

double DelayHistogram::Mean() const {
  if (!samples.empty()) {
    return std::accumulate(samples.begin(), samples.end(), 0.0) / samples.size();
  }
  double total = 0.0, moment = 0.0;
  for (std::size_t b = 0; b < lower.size(); ++b) {
    total += weight[b], moment += weight[b] * 0.5 * (lower[b] + upper[b]);
  }
  return moment / total;
}

double DelayHistogram::Quantile(double q) const { return EmpiricalLaw("", *this).Quantile(q); }

core::Result<DelayHistogram> ReadDelayHistogram(const std::string& path, HistogramFormat format,
                                                TimeUnit unit) {
  auto text = core::ReadInputFile(path, 64 * core::kMiB, "delay file");
  if (!text.ok()) return text.error();
  if (format == HistogramFormat::kAuto) {
    auto detected = DetectFormat(path, *text);
    if (!detected.ok()) return detected.error();
    format = *detected;
  }
  switch (format) {
    case HistogramFormat::kBinsCsv:
      return ReadBinsCsv(path, *text, unit);
    case HistogramFormat::kOmnetXml:
      return ReadOmnetXml(path, *text, unit);
    default:
      break;
  }
  auto scale = GivenUnit(path, format, unit);
  if (!scale.ok()) return scale.error();
  if (format == HistogramFormat::kTwoColumn) return ReadTwoColumn(path, *text, *scale);
  if (format == HistogramFormat::kCountsCsv) return ReadCountsCsv(path, *text, *scale);
  return ReadSamples(path, *text, *scale);
}

double MeanDelay(const DelayLaw& law) {
  if (const std::vector<UniformPiece> pieces = law.Pieces(); !pieces.empty()) {
    double mean = 0.0;  // exactly, for a law of pieces
    for (const UniformPiece& p : pieces) mean += p.weight * (p.lower + p.upper) / 2.0;
    return mean;
  }
  constexpr int kPoints = 100000;
  double sum = 0.0;
  for (int k = 0; k < kPoints; ++k) sum += law.Quantile((k + 0.5) / kPoints);
  return sum / kPoints;
}

core::Result<std::shared_ptr<const DelayLaw>> MakeDelayLaw(const DelayLawConfig& c) {
  auto positive = [](core::TimeNs v, const char* field) -> core::Status {
    if (v <= 0)
      return BadInput(fmt::format("must be > 0, got {}", FormatDuration(v)), AtKey(field));
    return core::Ok{};
  };
  auto non_negative = [](core::TimeNs v, const char* field) -> core::Status {
    if (v < 0)
      return BadInput(fmt::format("must be >= 0, got {}", FormatDuration(v)), AtKey(field));
    return core::Ok{};
  };
  // A histogram given to another law would be silently unused: the user meant the empirical law.
  if (c.kind != DelayLawKind::kEmpirical &&
      (!c.histogram_csv.empty() || c.format != HistogramFormat::kAuto ||
       c.unit != TimeUnit::kUnset)) {
    if (c.histogram_csv.empty()) {
      return BadInput("is read only by the empirical law: set the law to empirical, or drop it",
                      AtKey(c.format != HistogramFormat::kAuto ? "format" : "unit"));
    }
    return BadInput("is read only by the empirical law: set the law to empirical, or drop it",
                    AtKey("histogram"));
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
                        AtKey("hi"));
      }
      return std::shared_ptr<const DelayLaw>(std::make_shared<GaussianLaw>(c));
    case DelayLawKind::kExponential:
      QOCSIM_TRY(positive(c.mean_ns, "mean"));
      QOCSIM_TRY(non_negative(c.shift_ns, "shift"));
      return std::shared_ptr<const DelayLaw>(std::make_shared<ExponentialLaw>(c));
    case DelayLawKind::kShiftedGamma:
      if (!(c.shape > 0.0) || !std::isfinite(c.shape)) {
        return BadInput(fmt::format("must be > 0, got {}", c.shape), AtKey("shape"));
      }
      QOCSIM_TRY(positive(c.scale_ns, "scale"));
      QOCSIM_TRY(non_negative(c.shift_ns, "shift"));
      return std::shared_ptr<const DelayLaw>(std::make_shared<ShiftedGammaLaw>(c));
    case DelayLawKind::kEmpirical: {
      if (c.histogram_csv.empty())
        return BadInput("needs a file of measured delays", AtKey("histogram"));
      auto h = ReadDelayHistogram(c.histogram_csv, c.format, c.unit);
      if (!h.ok()) return h.error();
      return std::shared_ptr<const DelayLaw>(
          std::make_shared<EmpiricalLaw>(c.histogram_csv, std::move(*h)));
    }
  }
  return BadInput("unknown delay law", AtKey("law"));
}

core::Result<BoundMode> ParseBoundMode(const std::string& text) {
  return core::ParseName(kBoundNames, text, "bound mode");
}
const char* ToString(BoundMode mode) { return core::NameOf(kBoundNames, mode); }
const char* ToString(DelayLawKind kind) { return core::NameOf(kDelayLawNames, kind); }
core::Result<DelayLawKind> ParseDelayLawKind(const std::string& text) {
  return core::ParseName(kDelayLawNames, text, "delay law");
}
const char* ToString(HistogramFormat format) { return core::NameOf(kHistogramFormatNames, format); }
core::Result<HistogramFormat> ParseHistogramFormat(const std::string& text) {
  return core::ParseName(kHistogramFormatNames, text, "delay file format");
}
const char* ToString(TimeUnit unit) { return core::NameOf(kTimeUnitNames, unit); }
core::Result<TimeUnit> ParseTimeUnit(const std::string& text) {
  return core::ParseName(kTimeUnitNames, text, "time unit");
}

}  // namespace qocsim::network
