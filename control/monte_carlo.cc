#include "control/monte_carlo.h"

#include <algorithm>
#include <cmath>

namespace qocsim::control {

Estimate EstimateMean(const std::vector<double>& samples) {
  Estimate e;
  e.samples = samples.size();
  if (samples.empty()) return e;
  double sum = 0.0, sum_sq = 0.0;
  for (double x : samples) sum += x, sum_sq += x * x;
  const double r = static_cast<double>(samples.size());
  e.mean = sum / r;
  if (samples.size() < 2) return e;
  const double variance = std::max(0.0, (sum_sq - r * e.mean * e.mean) / (r - 1.0));
  e.ci95 = 1.96 * std::sqrt(variance / r);
  return e;
}

Estimate EstimateRatio(const std::vector<double>& a, const std::vector<double>& b) {
  double sa = 0.0, sb = 0.0;
  for (std::size_t r = 0; r < a.size(); ++r) sa += a[r], sb += b[r];
  const double ratio = sa / sb;
  std::vector<double> residual(a.size());
  for (std::size_t r = 0; r < a.size(); ++r) {
    residual[r] = (a[r] - ratio * b[r]) / (sb / static_cast<double>(a.size()));
  }
  Estimate e = EstimateMean(residual);
  e.mean = ratio;
  return e;
}

}  // namespace qocsim::control
