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

}  // namespace qocsim::control
