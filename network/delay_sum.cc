#include "network/delay_sum.h"

#include <algorithm>

namespace qocsim::network {
namespace {

constexpr double kBinomial[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};

// The moments of X + Y from those of independent X and Y.
PartialMoments Convolve(const PartialMoments& x, const PartialMoments& y) {
  PartialMoments out{};
  for (int m = 0; m < 4; ++m) {
    for (int r = 0; r <= m; ++r) out[m] += kBinomial[m][r] * x[r] * y[m - r];
  }
  return out;
}

PartialMoments UniformMoments(double width) {
  return {1.0, width / 2.0, width * width / 3.0, width * width * width / 4.0};
}

// E[X^r 1{X <= s}], r = 0..3, for X the sum of `dims` independent uniforms on [0, w_k] and
// 0 <= s < sum w: the density of X is (1 / prod w) sum over corners v of (-1)^|v|
// (x - sigma_v)_+^(d-1) / (d-1)!, so each moment is a sum of polynomial integrals from the
// corners below s.
PartialMoments TruncatedBox(const std::array<double, 3>& w, int dims, double s) {
  PartialMoments out{};
  const double factorial = dims == 3 ? 2.0 : 1.0;  // (d-1)!
  double volume = factorial;
  for (int k = 0; k < dims; ++k) volume *= w[k];
  for (int v = 0; v < (1 << dims); ++v) {
    double sigma = 0.0;
    int size = 0;
    for (int k = 0; k < dims; ++k) {
      if (v & (1 << k)) sigma += w[k], ++size;
    }
    const double h = s - sigma;
    if (h <= 0.0) continue;
    const double sign = size % 2 ? -1.0 : 1.0;
    // integral_0^h (y + sigma)^r y^(d-1) dy = sum_q C(r, q) sigma^(r-q) h^(q+d) / (q + d)
    std::array<double, 4> h_pow{}, sigma_pow{1.0, sigma, sigma * sigma, sigma * sigma * sigma};
    double p = 1.0;
    for (int k = 0; k < dims; ++k) p *= h;
    for (int q = 0; q < 4; ++q) h_pow[q] = p, p *= h;  // h^(q+d)
    for (int r = 0; r < 4; ++r) {
      double term = 0.0;
      for (int q = 0; q <= r; ++q) {
        term += kBinomial[r][q] * sigma_pow[r - q] * h_pow[q] / (q + dims);
      }
      out[r] += sign * term / volume;
    }
  }
  return out;
}

}  // namespace

PartialMoments Shift(double c, const PartialMoments& x) {
  return Convolve({1.0, c, c * c, c * c * c}, x);
}

DelaySum::DelaySum(std::vector<std::vector<UniformPiece>> laws) : laws_(std::move(laws)) {
  const std::size_t n = std::min<std::size_t>(laws_.size(), 3);  // a box has three widths
  laws_.resize(n);
  // The law with the most pieces last: its pieces are summed by prefix, not one by one.
  std::stable_sort(laws_.begin(), laws_.end(),
                   [](const auto& a, const auto& b) { return a.size() < b.size(); });
  if (n > 0) {
    const std::vector<UniformPiece>& last = laws_.back();
    last_sorted_ = true;
    last_prefix_.assign(1, PartialMoments{});
    for (std::size_t k = 0; k < last.size(); ++k) {
      if (k > 0 && last[k].lower < last[k - 1].upper) last_sorted_ = false;
      last_lower_.push_back(last[k].lower);
      last_upper_.push_back(last[k].upper);
      PartialMoments m = Shift(last[k].lower, UniformMoments(last[k].upper - last[k].lower));
      for (int r = 0; r < 4; ++r) m[r] = last_prefix_.back()[r] + last[k].weight * m[r];
      last_prefix_.push_back(m);
    }
  }
  max_from_.assign(n + 1, 0.0);
  moments_from_.assign(n + 1, PartialMoments{1.0, 0.0, 0.0, 0.0});
  for (std::size_t k = n; k-- > 0;) {
    double top = 0.0;
    PartialMoments own{};
    for (const UniformPiece& p : laws_[k]) {
      top = std::max(top, p.upper);
      const PartialMoments m = Shift(p.lower, UniformMoments(p.upper - p.lower));
      for (int r = 0; r < 4; ++r) own[r] += p.weight * m[r];
    }
    max_from_[k] = top + max_from_[k + 1];
    moments_from_[k] = Convolve(own, moments_from_[k + 1]);
  }
  max_ = max_from_[0];
}

PartialMoments DelaySum::Below(double t) const {
  PartialMoments out{};
  Add(0, {1.0, 0.0, {}, 0}, t, out);
  return out;
}

void DelaySum::Add(std::size_t law, Box box, double t, PartialMoments& out) const {
  if (box.corner > t || box.weight == 0.0) return;
  double width = 0.0;
  for (int k = 0; k < box.dims; ++k) width += box.widths[k];
  PartialMoments x;
  if (box.corner + width + max_from_[law] <= t) {  // the box and every later law below t
    x = UniformMoments(0.0);
    for (int k = 0; k < box.dims; ++k) x = Convolve(x, UniformMoments(box.widths[k]));
    x = Shift(box.corner, Convolve(x, moments_from_[law]));
  } else if (law == laws_.size()) {  // the box straddles S = t
    x = Shift(box.corner, TruncatedBox(box.widths, box.dims, t - box.corner));
  } else if (law + 1 == laws_.size() && last_sorted_) {
    AddLast(box, t, out);
    return;
  } else {
    for (const UniformPiece& p : laws_[law]) {
      Box next = box;
      next.weight *= p.weight;
      next.corner += p.lower;
      if (p.upper > p.lower) next.widths[next.dims++] = p.upper - p.lower;
      Add(law + 1, next, t, out);
    }
    return;
  }
  for (int r = 0; r < 4; ++r) out[r] += box.weight * x[r];
}

void DelaySum::AddLast(const Box& box, double t, PartialMoments& out) const {
  double width = 0.0;
  for (int k = 0; k < box.dims; ++k) width += box.widths[k];
  // Pieces [0, below) lie wholly under t with the box; [below, reach) straddle it; the rest
  // lie above.
  const auto below = static_cast<std::size_t>(
      std::upper_bound(last_upper_.begin(), last_upper_.end(), t - box.corner - width) -
      last_upper_.begin());
  const auto reach = static_cast<std::size_t>(
      std::upper_bound(last_lower_.begin(), last_lower_.end(), t - box.corner) -
      last_lower_.begin());
  if (below > 0) {
    PartialMoments x = UniformMoments(0.0);
    for (int k = 0; k < box.dims; ++k) x = Convolve(x, UniformMoments(box.widths[k]));
    x = Convolve(Shift(box.corner, x), last_prefix_[below]);
    for (int r = 0; r < 4; ++r) out[r] += box.weight * x[r];
  }
  const std::vector<UniformPiece>& last = laws_.back();
  for (std::size_t k = below; k < std::max(below, reach); ++k) {
    Box next = box;
    next.weight *= last[k].weight;
    next.corner += last[k].lower;
    if (last[k].upper > last[k].lower) next.widths[next.dims++] = last[k].upper - last[k].lower;
    Add(laws_.size(), next, t, out);
  }
}

}  // namespace qocsim::network
