#include "control/late_moments.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "control/quotient_radius.h"

namespace qocsim::control {
namespace {

// Per coordinate, one robot's state: position, received position, command in effect, integral
// of position, position at t = 0, and the command computed in the period before (in flight or
// not: the mode says).
enum Component { kY, kH, kC, kI, kY0, kP, kK };
constexpr int kNamed = 4;            // robots a period's step names at most
constexpr int kW = kNamed * kK + 1;  // their states and R, the others' received sum
constexpr int kR = kNamed * kK;
using Form = Eigen::Matrix<double, kW, 1>;   // a linear form over them
using Gram = Eigen::Matrix<double, kW, kW>;  // their second moments, or a contraction
// A robot's kK next forms stacked, entry p * kK + k the coefficient of coordinate p in form k,
// one column per outcome: E F^T holds every contraction E[next_e[k] next_f[l]^T] at once,
// block (p, q) entry (k, l), in one matrix product. A robot's forms read its own state, the
// other named robots' received positions (x or x_hat) and R only: its support, packed.
constexpr int kStack = kW * kK;
using Stack = Eigen::Matrix<double, kStack, Eigen::Dynamic>;
struct Support {
  std::array<int, kW> at;  // a coordinate's place in the packed forms, -1 outside
  int size = 0;
  int Rows() const { return size * kK; }
};
Support SupportOf(int robot, int named) {
  Support s;
  s.at.fill(-1);
  for (int r = 0; r < named; ++r) {
    for (int c = 0; c < kK; ++c) {
      if (r == robot || c == kY || c == kH) s.at[r * kK + c] = s.size++;
    }
  }
  s.at[kR] = s.size++;
  return s;
}

// A stored moment: E[v_e v_f^T 1{theta_c = m for the conditioned (c, m)}], robots by label.
// Canonical: e = 0, f = 0 or 1, the other robots numbered by their modes (they are
// exchangeable), the conditions sorted.
struct Key {
  int e = 0, f = 0, conditions = 0;
  std::array<int, 2> robot{}, mode{};
  auto Tie() const { return std::tie(e, f, conditions, robot, mode); }
  bool operator<(const Key& o) const { return Tie() < o.Tie(); }
  int Robots() const {
    int top = f;
    for (int i = 0; i < conditions; ++i) top = std::max(top, robot[i]);
    return top + 1;
  }
};
using Conditions = std::vector<std::pair<int, int>>;  // (robot, mode)

Key Canon(int e, int f, Conditions c) {
  std::map<int, int> label{{e, 0}};
  if (!label.count(f)) label[f] = 1;
  std::vector<std::pair<int, int>> outside;  // (mode, robot)
  for (auto [r, m] : c) {
    if (!label.count(r)) outside.push_back({m, r});
  }
  std::sort(outside.begin(), outside.end());
  for (auto [m, r] : outside) {
    const int next = static_cast<int>(label.size());
    label[r] = next;
  }
  Key k;
  k.f = label[f];
  k.conditions = static_cast<int>(c.size());
  for (auto& [r, m] : c) r = label[r];
  std::sort(c.begin(), c.end());
  for (int i = 0; i < k.conditions; ++i) k.robot[i] = c[i].first, k.mode[i] = c[i].second;
  return k;
}

// The key of the transposed moment, E[v_f v_e^T 1{...}]: the stepped robots swap labels.
Key Transposed(const Key& k) {
  if (k.f == 0) return k;
  Conditions c;
  for (int i = 0; i < k.conditions; ++i) c.push_back({k.robot[i], k.mode[i]});
  return Canon(1, 0, std::move(c));
}

// Every stored moment of a fleet of n robots, in order.
std::vector<Key> AllKeys(int n) {
  std::set<Key> keys;
  auto add = [&](const Key& k) {
    if (k.Robots() <= n) keys.insert(k);
  };
  for (int f : {0, 1}) {
    add(Canon(0, f, {}));
    for (int r = 0; r < kNamed; ++r) {
      for (int m : {0, 1}) {
        add(Canon(0, f, {{r, m}}));
        for (int r2 = r + 1; r2 < kNamed; ++r2) {
          for (int m2 : {0, 1}) add(Canon(0, f, {{r, m}, {r2, m2}}));
        }
      }
    }
  }
  return {keys.begin(), keys.end()};
}

Form Unit(int i) {
  Form f = Form::Zero();
  f(i) = 1.0;
  return f;
}

struct Forms {
  Form next[kK];
  // The command on each of the three pieces and the position at their starts, for the integrals.
  Form y, c, p, after, ya, yb;
  double a, b, len;
};

// The period of the robot at `at` with loop `o`; `stale[r]` says whose uplinks were lost.
Forms Advance(double kappa, double n, double hold, double len, int at, const ModalNode& o,
              const std::array<bool, kNamed>& stale, int named) {
  Form sum = Form::Zero();
  for (int r = 0; r < named; ++r) sum(r * kK + (stale[r] ? kH : kY)) += 1.0;
  sum(kR) += 1.0;
  const Form received = Unit(at * kK + (stale[at] ? kH : kY));
  const Form u = kappa * (sum - n * received);
  Forms f;
  f.y = Unit(at * kK + kY), f.c = Unit(at * kK + kC), f.p = Unit(at * kK + kP);
  const Form end = o.own ? u : o.late ? f.p : Form(hold * f.c);
  f.after = o.own ? u : end;  // on [b, len), empty unless the own command applies
  f.a = o.a, f.b = o.b, f.len = len;
  f.ya = f.y + o.a * f.c;
  f.yb = f.ya + (o.b - o.a) * f.p;
  const double d1 = o.a, d2 = o.b - o.a, d3 = len - o.b;
  f.next[kY] = f.yb + d3 * f.after;
  f.next[kH] = received;
  f.next[kC] = end;
  f.next[kI] = Unit(at * kK + kI) + d1 * f.y + d1 * d1 / 2.0 * f.c + d2 * f.ya +
               d2 * d2 / 2.0 * f.p + d3 * f.yb + d3 * d3 / 2.0 * f.after;
  f.next[kY0] = Unit(at * kK + kY0);
  f.next[kP] = u;
  return f;
}

// integral y^2 and integral u^2 over the period, as contractions with the Gram matrix.
void AddIntegrals(double w, const Forms& f, Gram& s2, Gram& energy) {
  const double d1 = f.a, d2 = f.b - f.a, d3 = f.len - f.b;
  auto piece = [&](double d, const Form& start, const Form& cmd) {
    if (d == 0.0) return;
    s2.noalias() += w * d * start * start.transpose();
    s2.noalias() += w * d * d * start * cmd.transpose();
    s2.noalias() += w * d * d * d / 3.0 * cmd * cmd.transpose();
    energy.noalias() += w * d * cmd * cmd.transpose();
  };
  piece(d1, f.y, f.c);
  piece(d2, f.ya, f.p);
  piece(d3, f.yb, f.after);
}

// A moment of a key, entry (k, l), among all of them (before the symmetry below).
int Coordinate(int key, int k, int l) { return key * kK * kK + k * kK + l; }

// A period's map: 3% of it is nonzero, stored by rows (the order it is read in).
using Sparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using DenseRows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The nonzeros of `rows` as the next rows of `out` (Eigen's sparseView tests every entry
// through an evaluator); of those `selected`, if given, and only in the (ascending) `columns`
// written, if given.
void AppendRows(const DenseRows& rows, Eigen::Index& next_row, Sparse& out,
                const std::vector<int>* selected = nullptr,
                const std::vector<int>* columns = nullptr) {
  const Eigen::Index count = selected ? static_cast<Eigen::Index>(selected->size()) : rows.rows();
  const Eigen::Index width = columns ? static_cast<Eigen::Index>(columns->size()) : rows.cols();
  for (Eigen::Index i = 0; i < count; ++i, ++next_row) {
    const Eigen::Index r = selected ? (*selected)[i] : i;
    out.startVec(next_row);
    const double* row = rows.row(r).data();
    for (Eigen::Index j = 0; j < width; ++j) {
      const Eigen::Index c = columns ? (*columns)[j] : j;
      if (row[c] != 0.0) out.insertBack(next_row, c) = row[c];
    }
  }
}

// The columns a key's rows were written in (the others stay zero).
class Written {
 public:
  explicit Written(int dim) : seen_(dim, 0) {}
  void Add(int c) {
    if (!seen_[c]) seen_[c] = 1, list_.push_back(c);
  }
  const std::vector<int>& Sorted() {
    std::sort(list_.begin(), list_.end());
    return list_;
  }
  void Clear() {
    for (const int c : list_) seen_[c] = 0;
    list_.clear();
  }

 private:
  std::vector<char> seen_;
  std::vector<int> list_;
};

// m's rows `rows` and columns `cols`, in their order.
Sparse Restricted(const Sparse& m, const std::vector<int>& rows, const std::vector<int>& cols) {
  std::vector<int> at(m.cols(), -1);
  for (int j = 0; j < static_cast<int>(cols.size()); ++j) at[cols[j]] = j;
  std::vector<Eigen::Triplet<double>> entries;
  for (int r = 0; r < static_cast<int>(rows.size()); ++r) {
    for (Sparse::InnerIterator it(m, rows[r]); it; ++it) {
      if (at[it.col()] >= 0) entries.emplace_back(r, at[it.col()], it.value());
    }
  }
  Sparse out(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols.size()));
  out.setFromTriplets(entries.begin(), entries.end());
  return out;
}

class Recursion {
 public:
  Recursion(const ConsensusModel& model, const ModalLoopLaw& law)
      : c_(model.config()),
        law_(law),
        n_(c_.robots),
        tau_(core::ToSeconds(c_.period_ns)),
        period_nodes_(law.For(tau_)),
        keys_(AllKeys(c_.robots)) {
    for (int i = 0; i < static_cast<int>(keys_.size()); ++i) index_[keys_[i]] = i;
    // The moments of a real state are symmetric, E[v_e v_f^T]^T = E[v_f v_e^T]: an entry and
    // its transpose are one stored moment (the first of the two), its rows computed once and
    // the map's columns of the two summed. The map keeps that subspace, and only it holds a
    // fleet's moments, so the radius is taken on it too.
    stored_.assign(keys_.size() * kK * kK, -1);
    rows_of_.resize(keys_.size());
    int next = 0;
    for (int key = 0; key < static_cast<int>(keys_.size()); ++key) {
      const int transposed = IndexOf(Transposed(keys_[key]));
      for (int k = 0; k < kK; ++k) {
        for (int l = 0; l < kK; ++l) {
          const int mine = Coordinate(key, k, l), its = Coordinate(transposed, l, k);
          if (its < mine) {
            stored_[mine] = stored_[its];
          } else {
            stored_[mine] = next++;
            rows_of_[key].push_back(k * kK + l);
          }
        }
      }
    }
    dim_ = next;
    // A robot's uplink and the mode it leaves are drawn in the period, whatever its mode and
    // the period's length: their law from mode 0's nodes.
    for (const ModalNode& o : period_nodes_.mode[0]) uplinks_[o.next_mode][o.stale] += o.prob;
    q_ = uplinks_[0][0] + uplinks_[1][0];
    // A miss keeps the command under hold; zero and timeout 0 (the form takes no longer one)
    // stop the robot.
    hold_ = c_.on_loss.mode == OnLossConfig::Mode::kHold ? 1.0 : 0.0;
  }
  // P(mode 1) in every period after the first.
  double ModeOne() const { return uplinks_[1][0] + uplinks_[1][1]; }
  // The stored moments: the symmetric subspace's coordinates.
  int Dim() const { return dim_; }
  // Where entry (k, l) of a key is stored.
  int At(int key, int k, int l) const { return stored_[Coordinate(key, k, l)]; }
  // Whether it is the stored one of the two (the other is its transpose).
  bool Stores(int key, int k, int l) const {
    const auto& rows = rows_of_[key];
    return std::find(rows.begin(), rows.end(), k * kK + l) != rows.end();
  }
  const std::vector<Key>& keys() const { return keys_; }
  int IndexOf(const Key& k) const { return index_.at(k); }

  // The period's map: rows 0..Dim-1 the next moments, Dim and Dim+1 the period's integrals of
  // y^2 and u^2 (per robot, per coordinate).
  Sparse Map(double len) const {
    const ModalLoopLaw::Nodes nodes = len == tau_ ? period_nodes_ : law_.For(len);
    // A key's rows are written while it is stepped only: one block at a time, in cache.
    Sparse out(Dim() + 2, Dim());
    out.reserve(Dim() * 64);
    DenseRows rows = DenseRows::Zero(kK * kK, Dim());
    DenseRows integrals = DenseRows::Zero(2, Dim());
    Written written(Dim());
    std::array<Stack, 2> e, f;
    Eigen::MatrixXd contraction(kStack, kStack);
    Eigen::Index next_row = 0;
    for (int key = 0; key < static_cast<int>(keys_.size()); ++key) {
      if (rows_of_[key].empty()) continue;  // the transpose of a key before it
      const Key& target = keys_[key];
      const int named = target.Robots();
      const bool pair = target.f != 0;
      const std::array<Support, 2> support{SupportOf(0, named), SupportOf(target.f, named)};
      // A pair's outcome columns serve its four stepped modes at once; a robot's, one mode.
      const bool integrals_too = !pair && target.conditions == 0;
      int columns = 0;
      for (int me = 0; me < 2; ++me) {
        Gram s2 = Gram::Zero(), energy = Gram::Zero();
        if (!pair || me == 0) {
          columns = Accumulate(target, nodes, me, len, support, e, f, s2, energy, integrals_too);
        }
        for (int mf = 0; mf < (pair ? 2 : 1); ++mf) {
          Conditions given{{0, me}};
          if (pair) given.push_back({1, mf});
          const int em = pair ? me : 0, fm = pair ? mf : 0;
          contraction.topLeftCorner(support[0].Rows(), support[1].Rows()).noalias() =
              e[em].topLeftCorner(support[0].Rows(), columns) *
              f[fm].topLeftCorner(support[1].Rows(), columns).transpose();
          AddRows(rows, integrals, named, given, support, contraction, s2, energy, integrals_too,
                  written);
        }
      }
      const std::vector<int>& touched = written.Sorted();
      AppendRows(rows, next_row, out, &rows_of_[key], &touched);
      for (const int c : touched) rows.col(c).setZero();
      written.Clear();
    }
    AppendRows(integrals, next_row, out);
    out.finalize();
    return out;
  }

  Eigen::VectorXd Initial(double var, double rest) const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(Dim());
    for (int key = 0; key < static_cast<int>(keys_.size()); ++key) {
      const Key& k = keys_[key];
      bool zero_modes = true;
      for (int i = 0; i < k.conditions; ++i) zero_modes = zero_modes && k.mode[i] == 0;
      if (!zero_modes || k.f != 0) continue;  // no command in flight at t = 0; robots independent
      for (int a : {kY, kH, kY0}) {
        for (int b : {kY, kH, kY0}) x(At(key, a, b)) = var;
      }
      for (int a : {kY, kH, kY0}) x(At(key, kI, a)) = x(At(key, a, kI)) = rest * var;
      x(At(key, kI, kI)) = rest * rest * var;
    }
    return x;
  }

 private:
  // The outcomes of the stepped robots (0, and 1 for a pair) and of the conditioned others,
  // with the target's modes, as columns of stacked forms (their number returned): E F^T is the
  // sum over outcomes of next_0[k] next_f[l]^T, to be contracted with the Gram matrix given the
  // stepped modes. One robot in mode `me`: e[0] f[0]^T; a pair: e[m] f[m']^T for its modes
  // (m, m'), every one of them at once.
  int Accumulate(const Key& target, const ModalLoopLaw::Nodes& nodes, int me, double len,
                 const std::array<Support, 2>& support, std::array<Stack, 2>& e,
                 std::array<Stack, 2>& f, Gram& s2, Gram& energy, bool integrals) const {
    const double kappa = c_.kappa, n = n_, hold = hold_;
    const int named = target.Robots();
    const bool pair = target.f != 0;
    int want[kNamed] = {-1, -1, -1, -1};  // the target's mode of each robot, -1: any
    for (int i = 0; i < target.conditions; ++i) want[target.robot[i]] = target.mode[i];
    auto keeps = [&](int r, const ModalNode& o) { return want[r] < 0 || want[r] == o.next_mode; };
    // The conditioned robots that are not stepped: their uplink, with the mode it leaves.
    struct Other {
      double prob;
      bool stale;
    };
    std::vector<std::vector<Other>> others;
    std::vector<int> other_robot;
    for (int r = pair ? 2 : 1; r < named; ++r) {
      other_robot.push_back(r);
      others.emplace_back();
      for (const bool stale : {true, false}) {
        const double p = uplinks_[want[r]][stale];
        if (p != 0.0) others.back().push_back({p, stale});
      }
    }
    // Every combination of the others' uplinks.
    std::size_t combos = 1;
    for (const auto& o : others) combos *= o.size();
    const Eigen::Index most =
        static_cast<Eigen::Index>(combos * (pair ? 4 : nodes.mode[me].size()));
    for (int m = 0; m < 2; ++m) {
      if (e[m].cols() < most) e[m].resize(kStack, most), f[m].resize(kStack, most);
    }
    int columns = 0;
    // Column `at` of s: the forms on their support, scaled by w.
    auto put = [](Stack& s, const Support& on, int at, const Form(&next)[kK], double w) {
      double* col = s.col(at).data();
      for (int p = 0; p < kW; ++p) {
        if (on.at[p] < 0) continue;
        for (int k = 0; k < kK; ++k) col[on.at[p] * kK + k] = w * next[k](p);
      }
    };
    for (std::size_t combo = 0; combo < combos; ++combo) {
      std::array<bool, kNamed> stale{};
      double p_others = 1.0;
      std::size_t rest = combo;
      for (std::size_t i = 0; i < others.size(); ++i) {
        const Other& o = others[i][rest % others[i].size()];
        rest /= others[i].size();
        stale[other_robot[i]] = o.stale;
        p_others *= o.prob;
      }
      if (!pair) {
        for (const ModalNode& o : nodes.mode[me]) {
          if (!keeps(0, o) || o.prob == 0.0) continue;
          stale[0] = o.stale;
          const Forms forms = Advance(kappa, n, hold, len, 0, o, stale, named);
          const double w = o.prob * p_others;
          put(e[0], support[0], columns, forms.next, w);
          put(f[0], support[1], columns++, forms.next, 1.0);
          if (integrals) AddIntegrals(w, forms, s2, energy);
        }
        continue;
      }
      // A pair: the two robots' outcomes are independent given the uplinks, so the sum over
      // them factors into an outer product of the two averaged forms, per pair of uplinks:
      // column by column, e[m] f[m']^T is the sum for the stepped modes (m, m').
      for (bool se : {true, false}) {
        for (bool sf : {true, false}) {
          stale[0] = se, stale[1] = sf;
          for (int m = 0; m < 2; ++m) {
            Form e_avg[kK], f_avg[kK];
            for (int k = 0; k < kK; ++k) e_avg[k].setZero(), f_avg[k].setZero();
            for (const ModalNode& o : nodes.mode[m]) {
              if (o.prob == 0.0) continue;
              if (o.stale == se && keeps(0, o)) {
                const Forms forms = Advance(kappa, n, hold, len, 0, o, stale, named);
                for (int k = 0; k < kK; ++k) e_avg[k] += o.prob * forms.next[k];
              }
              if (o.stale == sf && keeps(1, o)) {
                const Forms forms = Advance(kappa, n, hold, len, 1, o, stale, named);
                for (int k = 0; k < kK; ++k) f_avg[k] += o.prob * forms.next[k];
              }
            }
            put(e[m], support[0], columns, e_avg, p_others);
            put(f[m], support[1], columns, f_avg, 1.0);
          }
          ++columns;
        }
      }
    }
    return columns;
  }

  // The Gram matrix given the stepped robots' modes, as linear combinations of the moments:
  // each entry (p, q) is sum over (coordinate, coefficient). The rows of the map follow by
  // contracting every entry with the outcome sums.
  // Into `rows` the key's rows (entry (k, l) at k * kK + l), into `integrals` its share of the
  // period's integrals if `integrals_too`.
  void AddRows(DenseRows& rows, DenseRows& integrals, int named, const Conditions& given,
               const std::array<Support, 2>& support, const Eigen::MatrixXd& contraction,
               const Gram& s2, const Gram& energy, bool integrals_too, Written& written) const {
    const double q = q_;
    const double others = n_ - named;
    auto add = [&](int p, int qq, int full, double coef) {
      const int pe = support[0].at[p], pf = support[1].at[qq];
      if (coef == 0.0 || pe < 0 || pf < 0) return;  // outside the forms' supports: 0
      const int coordinate = stored_[full];
      written.Add(coordinate);
      for (int l = 0; l < kK; ++l) {
        const double* column = contraction.col(pf * kK + l).data() + pe * kK;
        for (int k = 0; k < kK; ++k) rows(k * kK + l, coordinate) += coef * column[k];
      }
      if (integrals_too) {
        integrals(0, coordinate) += coef * s2(p, qq);
        integrals(1, coordinate) += coef * energy(p, qq);
      }
    };
    auto block = [&](int a, int b) { return IndexOf(Canon(a, b, given)); };
    constexpr int y1 = 10, y2 = 11;  // labels of robots outside the named ones
    for (int a = 0; a < named; ++a) {
      for (int b = 0; b < named; ++b) {
        const int m = block(a, b);
        for (int k = 0; k < kK; ++k) {
          for (int l = 0; l < kK; ++l) add(a * kK + k, b * kK + l, Coordinate(m, k, l), 1.0);
        }
      }
      if (others <= 0) continue;
      // E[v_a R^T] and E[R v_a^T]: R's robots received their own position with probability q.
      const int ay = block(a, y1), ya = block(y1, a);
      for (int k = 0; k < kK; ++k) {
        add(a * kK + k, kR, Coordinate(ay, k, kY), others * q);
        add(a * kK + k, kR, Coordinate(ay, k, kH), others * (1.0 - q));
        add(kR, a * kK + k, Coordinate(ya, kY, k), others * q);
        add(kR, a * kK + k, Coordinate(ya, kH, k), others * (1.0 - q));
      }
    }
    if (others <= 0) return;
    const int own = block(y1, y1);
    add(kR, kR, Coordinate(own, kY, kY), others * q);
    add(kR, kR, Coordinate(own, kH, kH), others * (1.0 - q));
    if (others >= 2) {
      const int two = block(y1, y2);
      const double pairs = others * (others - 1.0);
      add(kR, kR, Coordinate(two, kY, kY), pairs * q * q);
      add(kR, kR, Coordinate(two, kY, kH), pairs * q * (1.0 - q));
      add(kR, kR, Coordinate(two, kH, kY), pairs * q * (1.0 - q));
      add(kR, kR, Coordinate(two, kH, kH), pairs * (1.0 - q) * (1.0 - q));
    }
  }

  const ConsensusConfig& c_;
  const ModalLoopLaw& law_;
  double n_, tau_;
  ModalLoopLaw::Nodes period_nodes_;  // a whole period's, built once
  double uplinks_[2][2] = {};         // P(the mode it leaves, its uplink lost)
  double q_ = 0.0;                    // P(uplink through)
  double hold_ = 1.0;                 // the command a plain miss keeps, as a factor
  std::vector<Key> keys_;
  std::map<Key, int> index_;
  std::vector<int> stored_;  // a moment's stored coordinate, shared with its transpose
  std::vector<std::vector<int>> rows_of_;  // the entries k * kK + l a key stores
  int dim_ = 0;
};

// The mean-square radius of a period's map on (y, x_hat, command, last command), quotiented by
// the common position: a common offset of every robot, weighted by the probability of each
// key's conditions, is an eigenvector of eigenvalue 1 that every fleet has.
double SpectralRadius(const Recursion& rec, const Sparse& t) {
  const double carried = rec.ModeOne();
  std::vector<int> dynamic;
  std::vector<double> common;
  int pivot = -1;
  const Key pair = Canon(0, 1, {});
  const auto dynamic_component = [](int k) { return k == kY || k == kH || k == kC || k == kP; };
  for (int key = 0; key < static_cast<int>(rec.keys().size()); ++key) {
    const Key& k = rec.keys()[key];
    double p = 1.0;
    for (int i = 0; i < k.conditions; ++i) p *= k.mode[i] == 1 ? carried : 1.0 - carried;
    for (int a = 0; a < kK; ++a) {
      for (int b = 0; b < kK; ++b) {
        if (!dynamic_component(a) || !dynamic_component(b) || !rec.Stores(key, a, b)) continue;
        if (key == rec.IndexOf(pair) && a == kY && b == kY)
          pivot = static_cast<int>(dynamic.size());
        dynamic.push_back(rec.At(key, a, b));
        common.push_back((a == kY || a == kH) && (b == kY || b == kH) ? p : 0.0);
      }
    }
  }
  // A coordinate that no kept coordinate reads only adds eigenvalues 0: drop it, until none is
  // left (most of the 6 x 6 blocks of two robots conditioned on others are read by few).
  for (bool dropped = true; dropped;) {
    dropped = false;
    std::vector<char> read_by_kept(t.cols(), 0);
    std::vector<char> is_kept(t.cols(), 0);
    for (const int i : dynamic) is_kept[i] = 1;
    for (const int i : dynamic) {
      for (Sparse::InnerIterator it(t, i); it; ++it) {
        if (it.value() != 0.0 && is_kept[it.col()]) read_by_kept[it.col()] = 1;
      }
    }
    std::vector<int> kept;
    std::vector<double> kept_common;
    int kept_pivot = -1;
    for (std::size_t j = 0; j < dynamic.size(); ++j) {
      const bool read = static_cast<int>(j) == pivot || read_by_kept[dynamic[j]];
      if (!read) {
        dropped = true;
        continue;
      }
      if (static_cast<int>(j) == pivot) kept_pivot = static_cast<int>(kept.size());
      kept.push_back(dynamic[j]);
      kept_common.push_back(common[j]);
    }
    dynamic = std::move(kept), common = std::move(kept_common), pivot = kept_pivot;
  }
  // The kept block, dense, for the eigenvalues.
  const Eigen::MatrixXd block(Restricted(t, dynamic, dynamic));
  std::vector<int> all(dynamic.size());
  std::iota(all.begin(), all.end(), 0);
  return QuotientRadius(block, all, common, pivot);
}

network::PartialMoments Minus(const network::PartialMoments& a, const network::PartialMoments& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]};
}

// The sum's partial moments, each instant computed once (the pair region's rule asks for the
// same cell edges and the same shifted instants many times).
class MemoBelow {
 public:
  explicit MemoBelow(const network::DelaySum& sum) : sum_(sum) {}
  const network::PartialMoments& operator()(double t) {
    auto [at, fresh] = memo_.try_emplace(t);
    if (fresh) at->second = sum_.Below(t);
    return at->second;
  }

 private:
  const network::DelaySum& sum_;
  std::map<double, network::PartialMoments> memo_;
};

// E[min(L - shift, len)^r 1{lo < L <= hi}], r = 0..3.
network::PartialMoments Clamped(MemoBelow& below, double lo, double hi, double shift, double len) {
  network::PartialMoments out{};
  if (!(hi > lo)) return out;
  const double mid = std::min(hi, shift + len);
  if (mid > lo) out = network::Shift(-shift, Minus(below(mid), below(lo)));
  const double beyond = below(hi)[0] - below(std::max(lo, mid))[0];
  if (beyond > 0.0) {
    for (int r = 0; r < 4; ++r) out[r] += beyond * std::pow(len, r);
  }
  return out;
}

}  // namespace

std::array<double, 16> LateLoopLaw::Pair(double len) const {
  std::array<double, 16> j{};
  if (!(in_window_ > 0.0)) return j;
  if (len == tau_ && pair_tau_) return *pair_tau_;
  MemoBelow below(*sum_);
  // Given the own instant l: E[min(s, len)^a 1{s <= l}] over the late instant's law.
  auto inner = [&](double l) {
    network::PartialMoments m = Clamped(below, tau_, std::min(tau_ + l, deadline_), tau_, len);
    for (double& v : m) v /= in_window_;
    return m;
  };
  auto add = [&](double l, double w) {
    const network::PartialMoments s = inner(l);
    const double lc = std::min(l, len);
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; a + b < 4; ++b) j[a * 4 + b] += w * s[a] * std::pow(lc, b);
    }
  };
  if (!atoms_.empty()) {
    for (auto [l, w] : atoms_) {
      if (l <= tau_) add(l, both_ * w);
    }
    return j;
  }
  double lo = -1.0;  // the first cell takes an atom at 0
  for (int cell = 1; cell <= cells_; ++cell) {
    const double hi = tau_ * cell / cells_;
    const network::PartialMoments m = Minus(below(hi), below(lo));
    for (const SwitchNode& node : TwoPointRule(m, hi)) add(node.at, both_ * node.prob);
    lo = hi;
  }
  return j;
}

LateLoopLaw::Nodes LateLoopLaw::For(double len) const {
  Nodes out;
  MemoBelow below(*sum_);
  // The own command within the period: P(L in ., L <= tau), both packets through.
  network::PartialMoments own = Clamped(below, -1.0, tau_, 0.0, len);
  for (double& v : own) v *= both_;
  const double missed = q_ul_ - own[0] - carried_;  // uplink through, no command this period
  auto none = [&](double prob, bool late, double a, std::vector<ModalNode>& into) {
    into.push_back({(1.0 - q_ul_) * prob, true, false, false, late, a, len});
    into.push_back({missed * prob, false, false, false, late, a, len});
    into.push_back({carried_ * prob, false, true, false, late, a, len});
  };
  none(1.0, false, len, out.mode[0]);
  for (const SwitchNode& node : TwoPointRule(own, len)) {
    out.mode[0].push_back({node.prob, false, false, true, false, node.at, node.at});
  }
  if (!(in_window_ > 0.0)) return out;
  // The late command's instant s, given that it arrives in this period.
  network::PartialMoments s = Clamped(below, tau_, deadline_, tau_, len);
  for (double& v : s) v /= in_window_;
  for (const SwitchNode& node : TwoPointRule(s, len)) none(node.prob, true, node.at, out.mode[1]);
  // The own command first (L < s): the late one is discarded.
  const std::array<double, 16> pair = Pair(len);
  network::PartialMoments first{};
  for (int b = 0; b < 4; ++b) first[b] = own[b] - pair[b];
  for (const SwitchNode& node : TwoPointRule(first, len)) {
    out.mode[1].push_back({node.prob, false, false, true, false, node.at, node.at});
  }
  // Both (s <= L): ten nodes on the triangle s <= L that match the moments up to degree 3.
  Eigen::Matrix<double, 10, 10> v;
  Eigen::Matrix<double, 10, 1> rhs;
  std::array<std::pair<double, double>, 10> at;
  int node = 0;
  for (int i = 0; i <= 3; ++i) {
    for (int jj = 0; i + jj <= 3; ++jj) at[node++] = {jj / 3.0, (i + jj) / 3.0};
  }
  int row = 0;
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; a + b < 4; ++b, ++row) {
      rhs(row) = pair[a * 4 + b] / std::pow(len, a + b);
      for (int k = 0; k < 10; ++k) v(row, k) = std::pow(at[k].first, a) * std::pow(at[k].second, b);
    }
  }
  const Eigen::Matrix<double, 10, 1> w = v.fullPivLu().solve(rhs);
  for (int k = 0; k < 10; ++k) {
    out.mode[1].push_back({w(k), false, false, true, true, at[k].first * len, at[k].second * len});
  }
  return out;
}

double LateLoopLaw::applied_late_share() const {
  // The next period's own command does not come first.
  return carried_ * (1.0 - own_tau_ + (*pair_tau_)[0]);
}

double LateLoopLaw::out_of_order_share() const {
  // At least 0: where no own command can come first the difference is of two equal numbers.
  return std::max(0.0, carried_ * (own_tau_ - (*pair_tau_)[0]));
}

namespace {
// Every command takes effect within two periods, or the error that says what would make it.
core::Status WithinTwoPeriods(const ConsensusConfig& c, double longest_loop) {
  const double tau = core::ToSeconds(c.period_ns);
  if (CommandDeadline(c, longest_loop) <= 2.0 * tau) return core::Ok{};
  return core::BadInput(
      fmt::format("the exact method covers commands that take effect within two periods; with "
                  "apply_if_newer a loop of up to {:.3g} ms crosses more (set a "
                  "command_deadline of at most {:.3g} ms, or use the Monte-Carlo method)",
                  longest_loop * 1e3, 2e3 * tau),
      core::AtKey("late_command"));
}

// A held command's missed periods (timeout slots) and a late command in flight would be two
// memories: the form takes hold and zero (and timeout 0, which is zero).
core::Status WithoutHeldTimeout(const ConsensusConfig& c) {
  if (c.on_loss.mode == OnLossConfig::Mode::kTimeout && c.on_loss.timeout_periods > 0) {
    return core::BadInput(
        "the exact method covers apply_if_newer past the period with on_loss hold or zero, not "
        "timeout (two memories: the missed periods and the late command; use the Monte-Carlo "
        "method)",
        core::AtKey("on_loss"));
  }
  return core::Ok{};
}

core::Status ApplyIfNewer(const ConsensusConfig& c) {
  if (c.late_command != LateCommand::kApplyIfNewer) {
    return core::BadInput("the late form is for late_command apply_if_newer",
                          core::AtKey("late_command"));
  }
  return WithoutHeldTimeout(c);
}
}  // namespace

core::Status LateFormCovers(const ConsensusConfig& c, const MeasuredLink& link) {
  auto pieces = LoopPieces(link);
  if (!pieces.ok()) return pieces.error();
  QOCSIM_TRY(ApplyIfNewer(c));
  return WithinTwoPeriods(c, network::DelaySum::MaxOf(*pieces));
}

core::Result<LateLoopLaw> MeasuredLateLoopLaw(const ConsensusConfig& c, const MeasuredLink& link,
                                              int cells) {
  auto checked = LoopPieces(link);
  if (!checked.ok()) return checked.error();
  QOCSIM_TRY(ApplyIfNewer(c));
  const double longest = network::DelaySum::MaxOf(*checked);
  QOCSIM_TRY(WithinTwoPeriods(c, longest));
  std::vector<std::vector<network::UniformPiece>> pieces = std::move(*checked);
  LateLoopLaw law;
  bool atoms = true;
  std::size_t count = 1;
  for (const auto& p : pieces) {
    count *= p.size();
    for (const auto& piece : p) atoms = atoms && piece.lower == piece.upper;
  }
  if (atoms && count <= 100000) {
    std::map<double, double> sums{{0.0, 1.0}};
    for (const auto& p : pieces) {
      std::map<double, double> next;
      for (auto [v, w] : sums) {
        for (const auto& piece : p) next[v + piece.lower] += w * piece.weight;
      }
      sums = std::move(next);
    }
    law.atoms_.assign(sums.begin(), sums.end());
  }
  law.sum_ = std::make_shared<const network::DelaySum>(std::move(pieces));
  law.tau_ = core::ToSeconds(c.period_ns);
  law.deadline_ = CommandDeadline(c, longest);
  law.q_ul_ = link.q_ul;
  law.both_ = link.q_ul * link.q_dl;
  const auto below = [&](double t) { return law.sum_->Below(t)[0]; };
  law.in_window_ = std::max(0.0, below(law.deadline_) - below(law.tau_));
  law.carried_ = law.both_ * law.in_window_;
  law.late_ = law.both_ * (1.0 - below(std::max(law.deadline_, law.tau_)));
  law.own_tau_ = law.both_ * below(law.tau_);
  law.cells_ = cells;
  law.pair_tau_ = law.Pair(law.tau_);
  return law;
}

core::Status CheckModalCovers(const ConsensusConfig& c) {
  QOCSIM_TRY(WithoutHeldTimeout(c));
  return CheckCompleteGraph(c, "the exact AUC of a loop that carries a mode");
}

core::Result<double> ModalMeanSquareRadius(const ConsensusModel& model, const ModalLoopLaw& law) {
  QOCSIM_TRY(CheckModalCovers(model.config()));
  const Recursion rec(model, law);
  return SpectralRadius(rec, rec.Map(core::ToSeconds(model.config().period_ns)));
}

namespace {
// The coordinates that `seeds` and the period's integrals (the rows after the moments) read
// over the periods, directly or through others: the least set closed under "a row reads its
// columns" of `period`, from what the last period `last` (if any) reads.
std::vector<int> ReadClosure(const Sparse& period, const Sparse& last,
                             const std::vector<int>& seeds) {
  const int dim = static_cast<int>(period.cols());
  std::vector<char> in(dim, 0);
  std::vector<int> queue;
  const auto need = [&](int j) {
    if (!in[j]) in[j] = 1, queue.push_back(j);
  };
  const auto reads = [&](const Sparse& m, int row) {
    for (Sparse::InnerIterator it(m, row); it; ++it) need(static_cast<int>(it.col()));
  };
  std::vector<int> rows = seeds;
  rows.push_back(dim), rows.push_back(dim + 1);
  for (const int j : seeds) need(j);
  for (const int row : rows) {
    if (last.rows() > 0) reads(last, row);
    if (row >= dim) reads(period, row);
  }
  for (std::size_t i = 0; i < queue.size(); ++i) reads(period, queue[i]);
  std::sort(queue.begin(), queue.end());
  return queue;
}

// A map on the kept coordinates: their rows and the integrals', their columns.
Sparse RestrictedMap(const Sparse& m, const std::vector<int>& kept) {
  if (m.rows() == 0) return {};
  std::vector<int> rows = kept;
  rows.push_back(static_cast<int>(m.cols())), rows.push_back(static_cast<int>(m.cols()) + 1);
  return Restricted(m, rows, kept);
}
}  // namespace

core::Result<ExactPoint> ExactModalFleetAuc(const ConsensusModel& model, const ModalLoopLaw& law,
                                            double square_side) {
  const ConsensusConfig& c = model.config();
  QOCSIM_TRY(CheckModalCovers(c));
  if (!(square_side > 0.0)) return core::BadInput("must be > 0", core::AtKey("square"));
  const Recursion rec(model, law);
  const int dim = rec.Dim();
  const double var = square_side * square_side / 12.0;
  const double rest = std::min(core::ToSeconds(c.sample_offset_ns), model.horizon_s());
  double s2 = rest * var, energy = 0.0;
  const double tau = core::ToSeconds(c.period_ns);
  const Sparse full = rec.Map(tau);
  ExactPoint out;
  out.ms_radius = SpectralRadius(rec, full);
  const int own = rec.IndexOf(Canon(0, 0, {})), pair = rec.IndexOf(Canon(0, 1, {}));
  const int m_at = c.initial_centroid ? kY0 : kY;
  const std::int64_t whole = (c.horizon_ns - c.sample_offset_ns) / c.period_ns;
  const core::TimeNs last_ns = (c.horizon_ns - c.sample_offset_ns) - whole * c.period_ns;
  const Sparse full_last = last_ns > 0 ? rec.Map(core::ToSeconds(last_ns)) : Sparse();
  // Only the coordinates the results read, directly or through the periods before, are
  // stepped: the others never reach them (the same products in the same order: the same bits).
  std::vector<int> read;
  for (const int key : {own, pair}) {
    for (const int k : {int{kI}, int{kY0}, m_at}) read.push_back(rec.At(key, m_at, k));
    read.push_back(rec.At(key, kY, kY));  // the divergence check
  }
  read.push_back(rec.At(own, kY0, kY0));
  const std::vector<int> kept = ReadClosure(full, full_last, read);
  const Sparse period = RestrictedMap(full, kept), final_period = RestrictedMap(full_last, kept);
  const Eigen::VectorXd initial = rec.Initial(var, rest);
  const int size = static_cast<int>(kept.size());
  Eigen::VectorXd x(size), next(size + 2);
  std::vector<int> at(dim, -1);  // a coordinate's place among the kept ones
  for (int i = 0; i < size; ++i) x(i) = initial(kept[i]), at[kept[i]] = i;
  auto diverged = [&] {
    return !std::isfinite(s2) ||
           !std::isfinite(x(at[rec.At(own, kY, kY)]) - x(at[rec.At(pair, kY, kY)]));
  };
  auto step = [&](const Sparse& map) {
    next.noalias() = map * x;
    x = next.head(size);
    s2 += next(size);
    energy += next(size + 1);
  };
  for (std::int64_t k = 0; k < whole && !diverged(); ++k) step(period);
  if (last_ns > 0 && !diverged()) step(final_period);
  if (diverged()) {
    out.diverged = true;
    out.fleet_auc = out.energy_mean = std::numeric_limits<double>::infinity();
    return out;
  }
  auto moment = [&](int key, int k, int l) { return x(at[rec.At(key, k, l)]); };
  auto final = [&](int key) {
    return FinalMoments{moment(key, m_at, kI), moment(key, m_at, kY0), moment(key, m_at, m_at)};
  };
  out.fleet_auc =
      FleetAucOf(c.robots, model.horizon_s(), s2, moment(own, kY0, kY0), final(own), final(pair));
  out.energy_mean = 2.0 * energy;  // both coordinates
  return out;
}
}  // namespace qocsim::control
