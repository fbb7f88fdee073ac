#include "control/moments.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

#include "control/command_slots.h"
#include "control/dense_moments.h"
#include "control/quotient_radius.h"
#include "network/delay_sum.h"

namespace qocsim::control {
namespace {

using namespace slots;  // a robot's state layout
template <int K>
using Mat = std::array<std::array<double, K>, K>;

// One robot's loop outcome in a period: its uplink lost (x_hat stale) and/or its command
// delivered, with its probability.
struct Outcome {
  double prob;
  double stale;      // 1: uplink lost
  double delivered;  // 1: the command arrives
  double before;     // when the new (or held, or no) command takes effect, from the sample [s]
};

// Linear forms over the random vector w of a conditioned expectation: the named robots' states
// (K entries each) and R, the sum of the other robots' x_hat after this period's uplinks.
template <std::size_t W>
using Form = std::array<double, W>;

template <std::size_t W>
Form<W> Unit(int k) {
  Form<W> f{};
  f[k] = 1.0;
  return f;
}

template <std::size_t W>
Form<W> Axpy(double a, const Form<W>& x, const Form<W>& y) {  // a x + y
  Form<W> out;
  for (std::size_t k = 0; k < W; ++k) out[k] = a * x[k] + y[k];
  return out;
}

template <std::size_t W>
Form<W> Scale(double a, const Form<W>& x) {
  Form<W> out;
  for (std::size_t k = 0; k < W; ++k) out[k] = a * x[k];
  return out;
}

template <std::size_t W>
using Gram = std::array<std::array<double, W>, W>;

struct Period {
  double kappa, n, hold, len;  // hold: the share of the last slot's command a miss keeps
};

// The period's results of the robot whose state sits at `a` in w, with outcome `oa`; the other
// named robot (if any) at `b` with outcome `ob`; R at `r`.
template <int K, std::size_t W>
struct RobotForms {
  Form<W> next[K];          // the state at the period's end
  Form<W> y, c_old, c_new;  // for the integrals of the period
};

template <int K, std::size_t W>
RobotForms<K, W> Advance(const Period& p, int a, const Outcome& oa, int b, const Outcome* ob,
                         int r) {
  constexpr int n_slots = kSlots<K>;
  auto received = [](int at, const Outcome& o) {  // x_hat after the uplink
    Form<W> f{};
    f[at + kH] = o.stale;
    f[at + kY] = 1.0 - o.stale;
    return f;
  };
  const Form<W> h_a = received(a, oa);
  Form<W> sum = h_a;  // sum over all robots of x_hat
  if (ob) sum = Axpy(1.0, received(b, *ob), sum);
  sum[r] += 1.0;
  const Form<W> u = Axpy(-p.n * p.kappa, h_a, Scale(p.kappa, sum));  // kappa (sum - n x_hat)
  RobotForms<K, W> f;
  f.y = Unit<W>(a + kY);
  f.c_old = Form<W>{};
  for (int m = 0; m < n_slots; ++m) f.c_old[a + kC + m] = 1.0;
  // The delivered command in the first slot; on a miss every command one slot on, the last one
  // kept (hold) or expired (zero, timeout).
  const double miss = 1.0 - oa.delivered;
  const int last = a + kC + n_slots - 1;
  Form<W> slot[n_slots];
  slot[0] = Scale(oa.delivered, u);
  for (int m = 1; m < n_slots; ++m) slot[m] = Scale(miss, Unit<W>(a + kC + m - 1));
  slot[n_slots - 1] =
      Axpy(miss * KeptOnMiss(n_slots - 1, n_slots, p.hold), Unit<W>(last), slot[n_slots - 1]);
  f.c_new = slot[0];
  for (int m = 1; m < n_slots; ++m) f.c_new = Axpy(1.0, slot[m], f.c_new);
  const double before = oa.before, after = p.len - oa.before;
  f.next[kY] = Axpy(after, f.c_new, Axpy(before, f.c_old, f.y));
  f.next[kH] = h_a;
  for (int m = 0; m < n_slots; ++m) f.next[kC + m] = slot[m];
  f.next[kI<K>] = Axpy(
      after * after / 2.0, f.c_new,
      Axpy(before * before / 2.0 + before * after, f.c_old, Axpy(p.len, f.y, Unit<W>(a + kI<K>))));
  f.next[kY0<K>] = Unit<W>(a + kY0<K>);
  return f;
}

template <int K>
struct State {
  Mat<K> d{}, o{};
  double s2 = 0.0, energy = 0.0;  // per robot, per coordinate: E[integral y^2], E[integral u^2]
};

// The Gram matrix of w: named robots' moments, and R's (`others` robots besides the named ones).
template <int K, std::size_t W>
Gram<W> MakeGram(const State<K>& s, int named, double others, double q_ul) {
  Gram<W> g{};
  for (int i = 0; i < named; ++i) {
    for (int j = 0; j < named; ++j) {
      const Mat<K>& m = i == j ? s.d : s.o;
      for (int k = 0; k < K; ++k) {
        for (int l = 0; l < K; ++l) g[i * K + k][j * K + l] = m[k][l];
      }
    }
  }
  const int r = named * K;
  const double stale = 1.0 - q_ul;
  for (int i = 0; i < named; ++i) {
    for (int k = 0; k < K; ++k) {  // E[x_hat'_z v_i], z another robot
      const double e = others * (stale * s.o[kH][k] + q_ul * s.o[kY][k]);
      g[r][i * K + k] = g[i * K + k][r] = e;
    }
  }
  const double own = stale * s.d[kH][kH] + q_ul * s.d[kY][kY];
  const double pair =
      stale * stale * s.o[kH][kH] + 2.0 * stale * q_ul * s.o[kH][kY] + q_ul * q_ul * s.o[kY][kY];
  g[r][r] = others * own + others * (others - 1.0) * pair;
  return g;
}

// A period as contractions: every new moment is <C, g> = sum_ab C_ab g_ab over the Gram matrix
// g of the named robots (one for D and the integrals, two for O). E[(a.w)(b.w)] = <a b^T, g>,
// so C is the outcome-weighted sum of outer products of the period's forms, which do not depend
// on the moments: built once per period shape.
template <std::size_t W>
void AddOuter(double w, const Form<W>& a, const Form<W>& b, Gram<W>& c) {
  for (std::size_t i = 0; i < W; ++i) {
    if (a[i] == 0.0) continue;
    for (std::size_t j = 0; j < W; ++j) c[i][j] += w * a[i] * b[j];
  }
}

// The nonzero entries of a Gram matrix (few for the basis states the map is built from).
template <std::size_t W>
struct Sparse {
  std::array<std::pair<int, double>, W * W> entries;  // (flat index, value)
  std::size_t size = 0;
  explicit Sparse(const Gram<W>& g) {
    for (std::size_t i = 0; i < W; ++i) {
      for (std::size_t j = 0; j < W; ++j) {
        if (g[i][j] != 0.0) entries[size++] = {static_cast<int>(i * W + j), g[i][j]};
      }
    }
  }
};

template <std::size_t W>
double Contract(const Gram<W>& c, const Sparse<W>& g) {
  const double* flat = &c[0][0];
  double s = 0.0;
  for (std::size_t k = 0; k < g.size; ++k) s += flat[g.entries[k].first] * g.entries[k].second;
  return s;
}

template <int K>
constexpr std::size_t kOne = K + 1;  // one named robot and R
template <int K>
constexpr std::size_t kTwo = 2 * K + 1;

template <int K>
struct PeriodMap {
  double n, q_ul;
  Gram<kOne<K>> d[K][K]{};  // k <= l
  Gram<kOne<K>> s2{}, energy{};
  Gram<kTwo<K>> o[K][K]{};  // k <= l
};

template <int K>
std::unique_ptr<PeriodMap<K>> Prepare(const Period& p, const std::vector<Outcome>& outcomes,
                                      double q_ul) {
  constexpr std::size_t one = kOne<K>, two = kTwo<K>;
  auto map = std::make_unique<PeriodMap<K>>();
  map->n = p.n;
  map->q_ul = q_ul;
  for (const Outcome& oa : outcomes) {
    const double b = oa.before, e = p.len - oa.before;
    const RobotForms<K, one> f = Advance<K, one>(p, 0, oa, -1, nullptr, K);
    for (int k = 0; k < K; ++k) {
      for (int l = k; l < K; ++l) AddOuter(oa.prob, f.next[k], f.next[l], map->d[k][l]);
    }
    // Exact integrals of the two straight segments of the period.
    const Form<one> y_mid = Axpy(b, f.c_old, f.y);  // the position when the command switches
    AddOuter(oa.prob * b, f.y, f.y, map->s2);
    AddOuter(oa.prob * b * b, f.y, f.c_old, map->s2);
    AddOuter(oa.prob * b * b * b / 3.0, f.c_old, f.c_old, map->s2);
    AddOuter(oa.prob * e, y_mid, y_mid, map->s2);
    AddOuter(oa.prob * e * e, y_mid, f.c_new, map->s2);
    AddOuter(oa.prob * e * e * e / 3.0, f.c_new, f.c_new, map->s2);
    AddOuter(oa.prob * b, f.c_old, f.c_old, map->energy);
    AddOuter(oa.prob * e, f.c_new, f.c_new, map->energy);
    for (const Outcome& ob : outcomes) {
      const RobotForms<K, two> fa = Advance<K, two>(p, 0, oa, K, &ob, 2 * K);
      const RobotForms<K, two> fb = Advance<K, two>(p, K, ob, 0, &oa, 2 * K);
      const double w = oa.prob * ob.prob * 0.5;
      for (int k = 0; k < K; ++k) {
        for (int l = k; l < K; ++l) {
          // Symmetrised: E[v_i^k v_j^l] = E[v_i^l v_j^k] by exchangeability.
          AddOuter(w, fa.next[k], fb.next[l], map->o[k][l]);
          AddOuter(w, fa.next[l], fb.next[k], map->o[k][l]);
        }
      }
    }
  }
  return map;
}

template <int K>
State<K> Step(const State<K>& s, const PeriodMap<K>& map) {
  State<K> next = s;
  const Sparse<kOne<K>> g1(MakeGram<K, kOne<K>>(s, 1, map.n - 1.0, map.q_ul));
  const Sparse<kTwo<K>> g2(MakeGram<K, kTwo<K>>(s, 2, map.n - 2.0, map.q_ul));
  for (int k = 0; k < K; ++k) {
    for (int l = k; l < K; ++l) {
      next.d[k][l] = next.d[l][k] = Contract(map.d[k][l], g1);
      next.o[k][l] = next.o[l][k] = Contract(map.o[k][l], g2);
    }
  }
  next.s2 += Contract(map.s2, g1);
  next.energy += Contract(map.energy, g1);
  return next;
}

// One robot's outcomes in a period of length `len`: uplink lost, uplink only (the command lost or
// late), and the command taking effect at each instant of the law's rule.
std::vector<Outcome> Outcomes(const LoopLaw& law, double len) {
  std::vector<Outcome> outcomes;
  const double miss_at = std::min(law.miss_at, len);
  const std::vector<SwitchNode> nodes = law.instants(len);
  double delivered = 0.0;
  for (const SwitchNode& node : nodes) delivered += node.prob;
  for (const Outcome o : {Outcome{1.0 - law.q_ul, 1.0, 0.0, miss_at},
                          Outcome{law.q_ul - delivered, 0.0, 0.0, miss_at}}) {
    if (o.prob > 0.0) outcomes.push_back(o);
  }
  for (const SwitchNode& node : nodes) {
    if (node.prob > 0.0) outcomes.push_back({node.prob, 0.0, 1.0, node.at});
  }
  return outcomes;
}

// The moments as a vector: the upper triangles of D and O. A period's map is linear in them.
struct Coordinate {
  bool off;
  int k, l;
};
template <int K>
const std::vector<Coordinate>& Coordinates() {
  static const std::vector<Coordinate> coords = [] {
    std::vector<Coordinate> c;
    for (bool off : {false, true}) {
      for (int k = 0; k < K; ++k) {
        for (int l = k; l < K; ++l) c.push_back({off, k, l});
      }
    }
    return c;
  }();
  return coords;
}

template <int K>
Eigen::VectorXd ToVector(const State<K>& s) {
  const auto& coords = Coordinates<K>();
  Eigen::VectorXd x(coords.size());
  for (std::size_t i = 0; i < coords.size(); ++i) {
    x(i) = (coords[i].off ? s.o : s.d)[coords[i].k][coords[i].l];
  }
  return x;
}

template <int K>
State<K> FromVector(const Eigen::VectorXd& x, double s2, double energy) {
  State<K> s;
  const auto& coords = Coordinates<K>();
  for (std::size_t i = 0; i < coords.size(); ++i) {
    Mat<K>& m = coords[i].off ? s.o : s.d;
    m[coords[i].k][coords[i].l] = m[coords[i].l][coords[i].k] = x(i);
  }
  s.s2 = s2;
  s.energy = energy;
  return s;
}

// The period's map: rows 0..n-1 the next moments, row n and n+1 the period's integrals of y^2
// and u^2. Built once from n basis states, then every full period is one matrix-vector product.
template <int K>
Eigen::MatrixXd Linearise(const Period& p, const std::vector<Outcome>& outcomes, double q_ul) {
  const int n = static_cast<int>(Coordinates<K>().size());
  const std::unique_ptr<PeriodMap<K>> forms = Prepare<K>(p, outcomes, q_ul);
  Eigen::MatrixXd t(n + 2, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
    unit(j) = 1.0;
    const State<K> next = Step(FromVector<K>(unit, 0.0, 0.0), *forms);
    t.col(j).head(n) = ToVector(next);
    t(n, j) = next.s2;
    t(n + 1, j) = next.energy;
  }
  return t;
}

Period MakePeriod(const ConsensusModel& model, double len) {
  const ConsensusConfig& c = model.config();
  return {c.kappa, static_cast<double>(c.robots),
          c.on_loss.mode == OnLossConfig::Mode::kHold ? 1.0 : 0.0, len};
}

// The spectral radius of one whole period's map `t` on the second moments of (y, x_hat, the
// command slots), which evolve by themselves, quotiented by the common position (D = O in y and
// x_hat), the eigenvalue-1 mode that any fleet has: a common offset of every robot never changes.
template <int K>
double SpectralRadius(const Eigen::MatrixXd& t) {
  const auto& coords = Coordinates<K>();
  std::vector<int> dynamic;  // coordinates within (y, x_hat, command slots)
  for (int i = 0; i < static_cast<int>(coords.size()); ++i) {
    if (coords[i].l < kI<K>) dynamic.push_back(i);
  }
  const int n = static_cast<int>(dynamic.size());
  // The common-position mode: 1 in D and O over (y, y), (y, x_hat), (x_hat, x_hat).
  std::vector<double> common(n, 0.0);
  int pivot = -1;
  for (int i = 0; i < n; ++i) {
    const Coordinate& x = coords[dynamic[i]];
    if (x.k <= kH && x.l <= kH) common[i] = 1.0;
    if (x.off && x.k == kY && x.l == kY) pivot = i;
  }
  return QuotientRadius(t, dynamic, common, pivot);
}

// The exact point of `law` with K components: the recursion over the horizon, then the AUC.
template <int K>
ExactPoint Recurse(const ConsensusModel& model, const LoopLaw& law, double square_side) {
  const ConsensusConfig& c = model.config();
  const double n = c.robots;
  // Uniform in the square, per coordinate: variance side^2 / 12, independent robots.
  const double var = square_side * square_side / 12.0;
  State<K> s;
  for (int k : {kY, kH, kY0<K>}) {
    for (int l : {kY, kH, kY0<K>}) s.d[k][l] = var;
  }
  // Robots at rest before the first sample.
  const double rest = std::min(core::ToSeconds(c.sample_offset_ns), model.horizon_s());
  s.s2 += rest * s.d[kY][kY];
  s.d[kI<K>][kY] = s.d[kY][kI<K>] = rest * var;
  s.d[kI<K>][kI<K>] = rest * rest * var;
  s.d[kI<K>][kY0<K>] = s.d[kY0<K>][kI<K>] = rest * var;
  s.d[kI<K>][kH] = s.d[kH][kI<K>] = rest * var;
  ExactPoint out;
  const double tau = core::ToSeconds(c.period_ns);
  const Eigen::MatrixXd t = Linearise<K>(MakePeriod(model, tau), Outcomes(law, tau), law.q_ul);
  out.ms_radius = SpectralRadius<K>(t);
  constexpr int dim = K * (K + 1);                              // the upper triangles of D and O
  constexpr int kSpreadOwn = 0, kSpreadPair = K * (K + 1) / 2;  // D[y][y], O[y][y]
  // Fixed sizes for the short timeouts, on the heap beyond.
  constexpr int fixed = dim <= 42 ? dim : Eigen::Dynamic;
  constexpr int fixed_rows = dim <= 42 ? dim + 2 : Eigen::Dynamic;
  using Map = Eigen::Matrix<double, fixed_rows, fixed>;
  const Map map = t;
  // Four periods at once: the moments by A^4, the integrals by r (I + A + A^2 + A^3), both by
  // squaring.
  Map map4(dim + 2, dim);
  {
    using Square = Eigen::Matrix<double, fixed, fixed>;
    const Square a = map.topRows(dim);
    const Square a2 = a * a;
    const Eigen::Matrix<double, 2, fixed> r = map.bottomRows(2);
    const Eigen::Matrix<double, 2, fixed> r2 = r + r * a;
    map4.topRows(dim).noalias() = a2 * a2;
    map4.bottomRows(2) = r2 + r2 * a2;
  }
  Eigen::Matrix<double, fixed, 1> x = ToVector(s);
  Eigen::Matrix<double, fixed_rows, 1> next(dim + 2);
  double s2 = s.s2, energy = s.energy;
  // The moments of a mean-square unstable loop grow, but over a finite horizon their expected
  // AUC is finite (ms_radius says whether the loop is stable): only an overflow of double ends
  // the recursion.
  auto diverged = [&] {
    const double spread = x(kSpreadOwn) - x(kSpreadPair);  // D_yy - O_yy
    return !std::isfinite(s2) || !std::isfinite(spread);
  };
  // Whole periods [sample_offset + k tau, + tau) inside the horizon, then a short last one.
  const std::int64_t whole = (c.horizon_ns - c.sample_offset_ns) / c.period_ns;
  const core::TimeNs last_ns = (c.horizon_ns - c.sample_offset_ns) - whole * c.period_ns;
  for (std::int64_t k = 0; k < whole && !diverged();) {
    const bool four = whole - k >= 4;
    next.noalias() = (four ? map4 : map) * x;
    x = next.head(dim);
    s2 += next(dim);
    energy += next(dim + 1);
    k += four ? 4 : 1;
  }
  if (last_ns > 0 && !diverged()) {
    const double len = core::ToSeconds(last_ns);
    const State<K> last = Step(FromVector<K>(x, s2, energy),
                               *Prepare<K>(MakePeriod(model, len), Outcomes(law, len), law.q_ul));
    x = ToVector(last);
    s2 = last.s2, energy = last.energy;
  }
  if (diverged()) {
    out.diverged = true;
    out.fleet_auc = std::numeric_limits<double>::infinity();
    out.energy_mean = std::numeric_limits<double>::infinity();
    return out;
  }
  s = FromVector<K>(x, s2, energy);
  // sum_i J_i = sum_i integral y_i^2 - 2 m . sum_i I_i + N T m^2, with m the consensus point.
  const double horizon = model.horizon_s();
  const int m_at = c.initial_centroid ? kY0<K> : kY;
  out.fleet_auc = FleetAucOf(n, horizon, s.s2, s.d[kY0<K>][kY0<K>],
                             {s.d[m_at][kI<K>], s.d[m_at][kY0<K>], s.d[m_at][m_at]},
                             {s.o[m_at][kI<K>], s.o[m_at][kY0<K>], s.o[m_at][m_at]});
  out.energy_mean = 2.0 * s.energy;  // both coordinates
  return out;
}

}  // namespace

core::Status CheckCompleteGraph(const ConsensusConfig& c, const char* what) {
  if (c.topology.kind == TopologyKind::kComplete) return core::Ok{};
  return core::BadInput(fmt::format("{} is computed on the complete graph only, not {}", what,
                                    ToString(c.topology.kind)),
                        core::AtKey("topology"));
}

// Two instants and their probabilities whose moments up to the third are m (E[t^r 1{...}],
// r = 0..3, of a measure on [0, len]): the two-point Gauss rule of that measure, exact for the
// cubic polynomials in the switch instant that a period's moments and integrals are. (Only
// E[I I^T] is quartic in it; it feeds nothing.) One point where the measure is an atom.
std::vector<SwitchNode> TwoPointRule(const network::PartialMoments& m, double len) {
  if (!(m[0] > 0.0)) return {};
  // In units of len, about the mean: central moments c2 (the variance) and c3.
  const double mean = m[1] / m[0] / len;
  const double r2 = m[2] / m[0] / (len * len), r3 = m[3] / m[0] / (len * len * len);
  const double c2 = r2 - mean * mean;
  const double c3 = r3 - 3.0 * mean * r2 + 2.0 * mean * mean * mean;
  if (!(c2 > 1e-13)) return {{m[0], mean * len}};
  // The nodes are the roots of x^2 - (c3 / c2) x - c2, the weights fix the mean at 0.
  const double half = c3 / (2.0 * c2);
  const double root = std::sqrt(half * half + c2);
  const double lo = half - root, hi = half + root;
  return {{m[0] * hi / (hi - lo), std::clamp(mean + lo, 0.0, 1.0) * len},
          {-m[0] * lo / (hi - lo), std::clamp(mean + hi, 0.0, 1.0) * len}};
}

double FleetAucOf(double n, double horizon, double s2, double y0y0, const FinalMoments& own,
                  const FinalMoments& pair) {
  const double m_sum_i = own.with_i + (n - 1.0) * pair.with_i;     // E[m sum_i I_i]
  const double m_sum_y0 = own.with_y0 + (n - 1.0) * pair.with_y0;  // E[m sum_i y_i(0)]
  const double m2 = (own.with_m + (n - 1.0) * pair.with_m) / n;    // E[m^2]
  const double numerator = n * s2 - 2.0 * m_sum_i + n * horizon * m2;
  const double denominator = n * y0y0 - 2.0 * m_sum_y0 + n * m2;
  return std::max(numerator, 0.0) / denominator;
}

LoopLaw FixedLoopLaw(const LoopParams& loop) {
  LoopLaw law;
  law.q_ul = loop.q_ul;
  law.miss_at = core::ToSeconds(loop.delay_ns);
  law.instants = [p = loop.p, d = law.miss_at](double len) {
    return std::vector<SwitchNode>{{p, std::min(d, len)}};
  };
  return law;
}

core::Result<std::vector<std::vector<network::UniformPiece>>> LoopPieces(const MeasuredLink& link) {
  std::vector<std::vector<network::UniformPiece>> pieces;
  for (auto [law, name] : {std::pair{link.uplink.get(), "uplink.law"},
                           {link.backhaul.get(), "backhaul.law"},
                           {link.downlink.get(), "downlink.law"}}) {
    pieces.push_back(law->Pieces());
    if (pieces.back().empty()) {
      return core::BadInput(
          fmt::format("the exact method takes measured (empirical) or constant delays, not {} "
                      "(use the Monte-Carlo method)",
                      law->Describe()),
          core::AtKey(name));
    }
  }
  return pieces;
}

int ExactStateEntries(const ConsensusConfig& c) { return slots::Components(c); }

double CommandDeadline(const ConsensusConfig& c, double longest_loop) {
  double deadline = c.command_deadline_ns > 0 ? core::ToSeconds(c.command_deadline_ns)
                                              : std::numeric_limits<double>::infinity();
  if (c.late_command == LateCommand::kDrop)
    deadline = std::min(deadline, core::ToSeconds(c.period_ns));
  return std::min(deadline, longest_loop);
}

namespace {
// CommandDeadline, or the refusal where it is past the period.
core::Result<double> DeadlineWithinPeriod(const ConsensusConfig& c, double longest_loop) {
  const double deadline = CommandDeadline(c, longest_loop);
  if (deadline > core::ToSeconds(c.period_ns)) {
    return core::BadInput(
        fmt::format("the exact method covers commands that take effect within their period; with "
                    "apply_if_newer a loop of up to {:.3g} ms crosses periods (set late_command: "
                    "drop, a command_deadline of at most the period, or use the Monte-Carlo "
                    "method)",
                    longest_loop * 1e3),
        core::AtKey("late_command"));
  }
  return deadline;
}
}  // namespace

core::Status MeasuredLoopCovers(const ConsensusConfig& c, const MeasuredLink& link) {
  auto pieces = LoopPieces(link);
  if (!pieces.ok()) return pieces.error();
  return core::StatusOf(DeadlineWithinPeriod(c, network::DelaySum::MaxOf(*pieces)));
}

core::Result<LoopLaw> MeasuredLoopLaw(const ConsensusConfig& c, const MeasuredLink& link) {
  auto pieces = LoopPieces(link);
  if (!pieces.ok()) return pieces.error();
  auto within_period = DeadlineWithinPeriod(c, network::DelaySum::MaxOf(*pieces));
  if (!within_period.ok()) return within_period.error();
  const double deadline = *within_period;
  auto sum = std::make_shared<const network::DelaySum>(std::move(*pieces));
  const network::PartialMoments within = sum->Below(deadline);
  const double arrive = link.q_ul * link.q_dl;
  LoopLaw law;
  law.q_ul = link.q_ul;
  law.late = arrive * (1.0 - within[0]);
  law.miss_at = std::numeric_limits<double>::infinity();  // a miss ends with its period
  law.instants = [sum, within, arrive, deadline](double len) {
    // The instant min(L, len) over {L <= deadline}: L below len, or len for the rest.
    network::PartialMoments m = len < deadline ? sum->Below(len) : within;
    const double rest = within[0] - m[0];
    for (int r = 0; r < 4; ++r) m[r] = arrive * (m[r] + rest * std::pow(len, r));
    return TwoPointRule(m, len);
  };
  return law;
}

core::Result<double> MeanSquareRadius(const ConsensusModel& model, const LoopLaw& law) {
  QOCSIM_TRY(CheckExactCovers(model.config()));
  QOCSIM_TRY(CheckCompleteGraph(model.config(), "the mean-square radius"));
  const double tau = core::ToSeconds(model.config().period_ns);
  return slots::WithComponents(slots::Components(model.config()), [&](auto k) {
    constexpr int K = decltype(k)::value;
    return SpectralRadius<K>(Linearise<K>(MakePeriod(model, tau), Outcomes(law, tau), law.q_ul));
  });
}

core::Result<double> MeanSquareRadius(const ConsensusModel& model, const LoopParams& loop) {
  return MeanSquareRadius(model, FixedLoopLaw(loop));
}

core::Status CheckExactCovers(const ConsensusConfig& c) {
  if (c.topology.kind == TopologyKind::kRandomGeometric) {
    return core::BadInput(
        "the exact method averages over layouts only for fixed graphs, not random_geometric "
        "(use the Monte-Carlo method)",
        core::AtKey("topology"));
  }
  return CheckTimeoutAtMost(c, kMaxExactTimeoutPeriods,
                            "a command slot per held period; use the Monte-Carlo method beyond");
}

core::Status CheckTimeoutAtMost(const ConsensusConfig& c, int periods, const char* beyond) {
  if (c.on_loss.mode != OnLossConfig::Mode::kTimeout || c.on_loss.timeout_periods <= periods) {
    return core::Ok{};
  }
  return core::BadInput(fmt::format("this exact form covers on_loss timeout with timeout_periods "
                                    "of at most {}, got {} ({})",
                                    periods, c.on_loss.timeout_periods, beyond),
                        core::AtKey("timeout_periods"));
}

core::Result<ExactPoint> ExactFleetAuc(const ConsensusModel& model, const LoopParams& loop,
                                       double square_side) {
  const ConsensusConfig& c = model.config();
  QOCSIM_TRY(CheckExactCovers(c));
  if (!(square_side > 0.0)) return core::BadInput("must be > 0", core::AtKey("square"));
  if (c.topology.kind == TopologyKind::kComplete) {
    return ExactFleetAuc(model, FixedLoopLaw(loop), square_side);
  }
  auto dense = ExactForUniformSquare(model, {loop}, square_side);
  if (!dense.ok()) return dense.error();
  ExactPoint out;
  out.fleet_auc = dense->fleet_auc;
  out.diverged = dense->diverged;
  double energy = 0.0;
  for (double e : dense->energy) energy += e / c.robots;
  out.energy_mean = energy;
  out.ms_radius = std::numeric_limits<double>::quiet_NaN();
  return out;
}

core::Result<ExactPoint> ExactFleetAuc(const ConsensusModel& model, const LoopLaw& law,
                                       double square_side) {
  const ConsensusConfig& c = model.config();
  QOCSIM_TRY(CheckExactCovers(c));
  QOCSIM_TRY(CheckCompleteGraph(c, "the exact AUC of this loop"));
  if (!(square_side > 0.0)) return core::BadInput("must be > 0", core::AtKey("square"));
  return slots::WithComponents(slots::Components(c), [&](auto k) {
    return Recurse<decltype(k)::value>(model, law, square_side);
  });
}

}  // namespace qocsim::control
