#include "network/delay_sum.h"

#include <algorithm>
#include <limits>

namespace qocsim::network {
namespace {

constexpr double kBinomial[5][5] = {
    {1, 0, 0, 0, 0}, {1, 1, 0, 0, 0}, {1, 2, 1, 0, 0}, {1, 3, 3, 1, 0}, {1, 4, 6, 4, 1}};

// The moments of X + Y from those of independent X and Y.
PartialMoments Convolve(const PartialMoments& x, const PartialMoments& y) {
  PartialMoments out{};
  for (int m = 0; m < 4; ++m) {
    for (int r = 0; r <= m; ++r) out[m] += kBinomial[m][r] * x[r] * y[m - r];
  }
  return out;
}

// E[X^m] of a piece: uniform on [lower, upper], an atom where they meet.
PartialMoments PieceMoments(const UniformPiece& p) {
  const double w = p.upper - p.lower;
  return Shift(p.lower, {1.0, w / 2.0, w * w / 3.0, w * w * w / 4.0});
}

PartialMoments LawMoments(const std::vector<UniformPiece>& law) {
  PartialMoments out{};
  for (const UniformPiece& p : law) {
    const PartialMoments m = PieceMoments(p);
    for (int r = 0; r < 4; ++r) out[r] += p.weight * m[r];
  }
  return out;
}

// A change of A's law at a position: an atom, a step of the density, a step of its slope.
struct Event {
  double at, atom, step, ramp;
};

// The changes of the law of X + Y (their pieces), one event per pair of piece edges that any
// change falls on: adjacent bins share an edge, and their steps meet there.
std::vector<Event> SumEvents(const std::vector<UniformPiece>& x,
                             const std::vector<UniformPiece>& y) {
  auto edges_of = [](const std::vector<UniformPiece>& law) {
    std::vector<double> at;
    for (const UniformPiece& p : law) at.push_back(p.lower), at.push_back(p.upper);
    std::sort(at.begin(), at.end());
    at.erase(std::unique(at.begin(), at.end()), at.end());
    return at;
  };
  const std::vector<double> ex = edges_of(x), ey = edges_of(y);
  auto index = [](const std::vector<double>& at, double v) {
    return static_cast<std::size_t>(std::lower_bound(at.begin(), at.end(), v) - at.begin());
  };
  // X's pieces by the edges they touch: (piece, +1 at its lower edge or -1 at its upper).
  std::vector<std::vector<std::pair<std::size_t, double>>> touching(ex.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i].weight == 0.0) continue;
    touching[index(ex, x[i].lower)].push_back({i, 1.0});
    if (x[i].upper > x[i].lower) touching[index(ex, x[i].upper)].push_back({i, -1.0});
  }
  std::vector<std::pair<std::size_t, std::size_t>> y_edges;  // each of Y's pieces' edges
  for (const UniformPiece& q : y) y_edges.push_back({index(ey, q.lower), index(ey, q.upper)});
  std::vector<Event> out;
  std::vector<Event> row(ey.size());  // X's edge a with each of Y's edges
  for (std::size_t a = 0; a < ex.size(); ++a) {
    std::fill(row.begin(), row.end(), Event{});
    for (const auto& [i, sign] : touching[a]) {
      const UniformPiece& p = x[i];
      const double wp = p.upper - p.lower;
      for (std::size_t j = 0; j < y.size(); ++j) {
        const UniformPiece& q = y[j];
        const double w = p.weight * q.weight, wq = q.upper - q.lower;
        if (w == 0.0) continue;
        Event& lo = row[y_edges[j].first];
        if (wp == 0.0 && wq == 0.0) {
          lo.atom += w;
        } else if (wp == 0.0 || wq == 0.0) {  // a uniform: its density steps up, then down
          const double step = w / (wp + wq);
          if (wq == 0.0) {
            lo.step += sign * step;
          } else {
            lo.step += step;
            row[y_edges[j].second].step -= step;
          }
        } else {  // a trapezoid: its slope steps at the four corners
          const double ramp = sign * w / (wp * wq);
          lo.ramp += ramp;
          row[y_edges[j].second].ramp -= ramp;
        }
      }
    }
    for (std::size_t b = 0; b < ey.size(); ++b) {
      const Event& e = row[b];
      if (e.atom != 0.0 || e.step != 0.0 || e.ramp != 0.0) {
        out.push_back({ex[a] + ey[b], e.atom, e.step, e.ramp});
      }
    }
  }
  return out;
}

}  // namespace

PartialMoments Shift(double c, const PartialMoments& x) {
  return Convolve({1.0, c, c * c, c * c * c}, x);
}

DelaySum::DelaySum(std::vector<std::vector<UniformPiece>> laws) {
  laws.resize(std::min<std::size_t>(laws.size(), 3));
  if (laws.empty()) laws.push_back({{0.0, 0.0, 1.0}});  // no delay: an atom at 0
  // V, the law of most pieces, is summed piece by piece at each query; the others are A.
  std::stable_sort(laws.begin(), laws.end(),
                   [](const auto& a, const auto& b) { return a.size() < b.size(); });
  last_ = laws.back();
  moments_ = {1.0, 0.0, 0.0, 0.0};
  rest_moments_ = moments_;
  max_ = MaxOf(laws);
  for (std::size_t k = 0; k < laws.size(); ++k) {
    double lo = std::numeric_limits<double>::infinity();
    for (const UniformPiece& p : laws[k]) lo = std::min(lo, p.lower);
    min_ += lo;
    moments_ = Convolve(moments_, LawMoments(laws[k]));
    if (k + 1 < laws.size()) rest_moments_ = moments_;
  }

  // A as the sum of two laws (an atom at 0 where there are fewer).
  std::vector<std::vector<UniformPiece>> rest(laws.begin(), laws.end() - 1);
  rest.resize(2, {{0.0, 0.0, 1.0}});
  std::vector<Event> events = SumEvents(rest[0], rest[1]);
  if (events.empty()) events.push_back({0.0, 0.0, 0.0, 0.0});  // a law without pieces: no mass
  std::sort(events.begin(), events.end(),
            [](const Event& a, const Event& b) { return a.at < b.at; });
  knots_.reserve(events.size());
  // Sweep: at each position the partial moments so far (the previous knot's, integrated over
  // its piece of the density), then its atom, and the density's steps.
  for (std::size_t e = 0; e < events.size();) {
    const double at = events[e].at;
    Knot k{at, 0.0, 0.0, 0.0, {}};
    if (!knots_.empty()) {
      const Knot& prev = knots_.back();
      const double z = at - prev.at;
      k.density = prev.density + prev.slope * z;
      k.slope = prev.slope;
      k.below = Integrated(prev, z);
    }
    double power = 1.0;
    for (; e < events.size() && events[e].at == at; ++e) {
      k.atom += events[e].atom, k.density += events[e].step, k.slope += events[e].ramp;
    }
    for (double& b : k.below) b += k.atom * power, power *= at;
    knots_.push_back(k);
  }
  // Past A's largest value the density is 0 (not the rounding left of the steps that cancel).
  knots_.back().density = knots_.back().slope = 0.0;
  knot_at_.reserve(knots_.size());
  for (const Knot& k : knots_) knot_at_.push_back(k.at);
  rest_min_ = knots_.front().at, rest_max_ = knots_.back().at;
}

double DelaySum::MaxOf(const std::vector<std::vector<UniformPiece>>& laws) {
  double max = 0.0;
  for (std::size_t k = 0; k < std::min<std::size_t>(laws.size(), 3); ++k) {
    double hi = 0.0;
    for (const UniformPiece& p : laws[k]) hi = std::max(hi, p.upper);
    max += hi;
  }
  return max;
}

std::ptrdiff_t DelaySum::KnotAfter(double y) const {
  return std::upper_bound(knot_at_.begin(), knot_at_.end(), y) - knot_at_.begin();
}

DelaySum::RestMoments DelaySum::RestBelow(double y, std::ptrdiff_t next) const {
  if (next == 0) return {};
  const Knot& k = knots_[next - 1];
  return Integrated(k, y - k.at);
}

DelaySum::RestMoments DelaySum::RestWithin(double lo, double hi, std::ptrdiff_t first,
                                           std::ptrdiff_t last, const RestMoments& below_lo) const {
  constexpr std::ptrdiff_t kDirectKnots = 4;
  RestMoments out{};
  if (last - first > kDirectKnots) {
    const RestMoments b = RestBelow(hi, last);
    for (int i = 0; i < 5; ++i) out[i] = b[i] - below_lo[i];
    return out;
  }
  // The density on [from, to) within knot k's piece, as a knot at `from` with nothing below.
  auto piece = [&](std::ptrdiff_t k, double from, double to) {
    if (k < 0 || !(to > from)) return;
    const Knot& at = knots_[k];
    const Knot start{from, 0.0, at.density + at.slope * (from - at.at), at.slope, {}};
    const RestMoments m = Integrated(start, to - from);
    for (int i = 0; i < 5; ++i) out[i] += m[i];
  };
  double from = lo;
  for (std::ptrdiff_t k = first; k < last; ++k) {  // the knots in (lo, hi]
    piece(k - 1, from, knots_[k].at);
    double power = 1.0;
    for (double& o : out) o += knots_[k].atom * power, power *= knots_[k].at;
    from = knots_[k].at;
  }
  piece(last - 1, from, hi);
  return out;
}

DelaySum::RestMoments DelaySum::Integrated(const Knot& k, double z) {
  RestMoments out = k.below;
  if (z == 0.0 || (k.density == 0.0 && k.slope == 0.0)) return out;
  // integral_0^z (at + s)^i (density + slope s) ds = sum_j C(i, j) at^(i-j) integral s^j (...)
  std::array<double, 5> piece{}, at_power{1.0};  // integral_0^z s^j (density + slope s) ds
  double zp = z;
  for (int j = 0; j < 5; ++j) {
    piece[j] = k.density * zp / (j + 1) + k.slope * zp * z / (j + 2);
    zp *= z;
    if (j > 0) at_power[j] = at_power[j - 1] * k.at;
  }
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j <= i; ++j) out[i] += kBinomial[i][j] * at_power[i - j] * piece[j];
  }
  return out;
}

PartialMoments DelaySum::Below(double t) const {
  if (t < min_) return {};
  if (t >= max_) return moments_;
  PartialMoments out{};
  // Adjacent bins share an edge: a piece's t - lower is often the t - upper of the piece
  // before, whose knot was just found.
  double previous_lo = std::numeric_limits<double>::quiet_NaN();
  std::ptrdiff_t previous_first = 0;
  for (const UniformPiece& p : last_) {
    const double hi = t - p.lower;  // the piece counts where A <= hi
    if (p.weight == 0.0 || hi < rest_min_) continue;
    const double l = p.lower, u = p.upper, h = u - l;
    const double l_pow[5] = {1.0, l, l * l, l * l * l, l * l * l * l};
    if (h == 0.0) {  // an atom: E[(A + l)^m 1{A <= t - l}]
      const RestMoments a = RestBelow(hi, KnotAfter(hi));
      for (int m = 0; m < 4; ++m) {
        for (int r = 0; r <= m; ++r) out[m] += p.weight * kBinomial[m][r] * l_pow[m - r] * a[r];
      }
      continue;
    }
    const double lo = t - u;
    if (lo >= rest_max_) {  // wholly below t
      const PartialMoments x = Convolve(rest_moments_, PieceMoments(p));
      for (int m = 0; m < 4; ++m) out[m] += p.weight * x[m];
      continue;
    }
    // integral over v in [l, u] of E[(A + v)^m 1{A + v <= t}] / h: for A <= t - u it is
    // ((A + u)^(m+1) - (A + l)^(m+1)) / ((m + 1) h); for t - u < A <= t - l,
    // (t^(m+1) - (A + l)^(m+1)) / ((m + 1) h).
    const std::ptrdiff_t last = hi == previous_lo ? previous_first : KnotAfter(hi);
    const std::ptrdiff_t first = KnotAfter(lo);
    previous_lo = lo, previous_first = first;
    const RestMoments below_lo = RestBelow(lo, first),
                      within = RestWithin(lo, hi, first, last, below_lo);
    const double u_pow[5] = {1.0, u, u * u, u * u * u, u * u * u * u};
    double t_pow = t;
    for (int m = 0; m < 4; ++m, t_pow *= t) {
      const int n = m + 1;
      double whole = 0.0, window = t_pow * within[0];
      for (int i = 0; i <= n; ++i) {
        double spread = 0.0;  // (u^(n-i) - l^(n-i)) / h, without the cancellation
        for (int a = 0; a < n - i; ++a) spread += u_pow[a] * l_pow[n - i - 1 - a];
        whole += kBinomial[n][i] * spread * below_lo[i];
        window -= kBinomial[n][i] * l_pow[n - i] * within[i];
      }
      out[m] += p.weight * (whole + window / h) / n;
    }
  }
  return out;
}

}  // namespace qocsim::network
