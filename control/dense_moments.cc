#include "control/dense_moments.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "control/command_slots.h"
#include "control/moments.h"
#include "control/topology.h"

namespace qocsim::control {
namespace {

// Per robot and coordinate the state of control/command_slots.h (K components: position, x_hat,
// the command's slots, the running integral of position, the position at t = 0). Robot i's
// entries are K i + component.
using namespace slots;
// A robot's blocks: fixed-size for hold and zero, sized at run time for the timeouts (fixed
// sizes of up to 13 took minutes to compile, and a ring table at 8 ran no faster).
template <int K>
inline constexpr int kFixed = K <= 5 ? K : Eigen::Dynamic;
template <int K>
using MK = Eigen::Matrix<double, kFixed<K>, kFixed<K>>;
template <int K>
using VK = Eigen::Matrix<double, kFixed<K>, 1>;
using Mat = Eigen::MatrixXd;

// Robot blocks of the fleet's matrices: rows r.. of K, a K x K block, a K-vector of column c.
template <int K>
auto Rows(Mat& m, Eigen::Index r) {
  return m.middleRows<kFixed<K>>(r, K);
}
template <int K>
auto Rows(const Mat& m, Eigen::Index r) {
  return m.middleRows<kFixed<K>>(r, K);
}
template <int K>
auto Block(Mat& m, Eigen::Index r, Eigen::Index c) {
  return m.block<kFixed<K>, kFixed<K>>(r, c, K, K);
}
template <int K>
auto Block(const Mat& m, Eigen::Index r, Eigen::Index c) {
  return m.block<kFixed<K>, kFixed<K>>(r, c, K, K);
}
template <int K>
auto Column(Mat& m, Eigen::Index r, Eigen::Index c) {
  return m.block<kFixed<K>, 1>(r, c, K, 1);
}
template <int K>
auto Column(const Mat& m, Eigen::Index r, Eigen::Index c) {
  return m.block<kFixed<K>, 1>(r, c, K, 1);
}

// The command's gain matrix: u = K x_hat, u_i = kappa sum_{z in N(i)} (x_hat_z - x_hat_i).
class Gain {
 public:
  Gain(const Graph& graph, int n, double kappa) : complete_(graph.complete), n_(n), kappa_(kappa) {
    if (complete_) return;
    dense_ = Mat::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      for (int k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
        dense_(i, graph.neighbours[k]) += kappa;
        dense_(i, i) -= kappa;
      }
    }
    sparse_ = dense_.sparseView();
  }
  double operator()(int i, int k) const {
    if (!complete_) return dense_(i, k);
    return i == k ? kappa_ * (1.0 - n_) : kappa_;
  }
  // X K^T: O(rows * N) on the complete graph (K = kappa (1 1^T - N I)), O(rows * nnz) otherwise.
  Mat TimesTransposed(const Mat& x) const {
    if (!complete_) return x * sparse_.transpose();
    const Eigen::VectorXd sums = x.rowwise().sum();
    return kappa_ * (sums.replicate(1, n_) - n_ * x);
  }

 private:
  bool complete_;
  int n_;
  double kappa_;
  Mat dense_;
  Eigen::SparseMatrix<double> sparse_;
};

// One robot's period. Outcomes: 0 uplink lost (x_hat stale, no command), 1 uplink only, 2 command
// delivered. v' = P[o] v + [o = 2] q u.
template <int K>
struct RobotPeriod {
  double prob[3];
  MK<K> p[3], p_mean;
  VK<K> q;
  double stale, delivered, before, after;
  double kept[kSlots<K>];  // what a miss keeps of each slot's command after the switch
};

template <int K>
RobotPeriod<K> MakeRobotPeriod(const LoopParams& loop, double len, double hold) {
  constexpr int n_slots = kSlots<K>;
  RobotPeriod<K> r;
  r.prob[0] = 1.0 - loop.q_ul;
  r.prob[1] = loop.q_ul - loop.p;
  r.prob[2] = loop.p;
  r.stale = r.prob[0];
  r.delivered = loop.p;
  for (int m = 0; m < n_slots; ++m) r.kept[m] = KeptOnMiss(m, n_slots, hold);
  const double b = std::min(core::ToSeconds(loop.delay_ns), len), e = len - b;
  r.before = b;
  r.after = e;
  r.p_mean.setZero(K, K);
  for (int o = 0; o < 3; ++o) {
    const double s = o == 0 ? 1.0 : 0.0;
    MK<K>& m = r.p[o];
    m.setZero(K, K);
    m(kY, kY) = 1.0;
    m(kH, kH) = s;
    m(kH, kY) = 1.0 - s;
    for (int a = 0; a < n_slots; ++a) {
      const double keep = o == 2 ? 0.0 : r.kept[a];  // the slot's command after the switch
      m(kY, kC + a) = b + e * keep;
      m(kI<K>, kC + a) = b * b / 2.0 + b * e + e * e / 2.0 * keep;
      // On a miss the command moves on a slot (the last one stays, or expires).
      if (o != 2) m(a + 1 < n_slots ? kC + a + 1 : kC + a, kC + a) = keep;
    }
    m(kI<K>, kI<K>) = 1.0;
    m(kI<K>, kY) = len;
    m(kY0<K>, kY0<K>) = 1.0;
    r.p_mean += r.prob[o] * m;
  }
  r.q.setZero(K);
  r.q(kY) = e;
  r.q(kC) = 1.0;
  r.q(kI<K>) = e * e / 2.0;
  return r;
}

// Disagreement of the positions: sum_i E[(y_i - mean y)^2], from the stored block rows of
// Sigma (all of them, or the first of a block-circulant one, which every row repeats).
template <int K>
double Spread(const Mat& s, int n) {
  const int rows = static_cast<int>(s.rows()) / K;
  double own = 0.0, all = 0.0;
  for (int i = 0; i < rows; ++i) {
    own += s(K * i + kY, K * i + kY);
    for (int j = 0; j < n; ++j) all += s(K * i + kY, K * j + kY);
  }
  return static_cast<double>(n) / rows * (own - all / n);
}

// Robot i's own terms of a period, from its block of Sigma, its receipt's column of G and its
// command's column of G K^T (the dense and the circulant period share them).
template <int K>
struct OwnTerms {
  MK<K> own;          // E[P_i v_i v_i^T P_i^T] over its own outcome
  VK<K> receipt_cov;  // E[P_i v_i r_i] less its mean part
  VK<K> own_u;        // E[v_i u_i | delivered]
  VK<K> vc;           // E[v_i c'_i], c' the command after the switch
};

template <int K>
OwnTerms<K> Own(const RobotPeriod<K>& r, const MK<K>& sii, const VK<K>& g_ii, const VK<K>& gk_ii,
                double kii) {
  constexpr int n_slots = kSlots<K>;
  OwnTerms<K> t;
  t.own = MK<K>::Zero(K, K);
  VK<K> own_receipt = VK<K>::Zero(K);  // E[P_i Sigma_ii R_i^T]
  for (int o = 0; o < 3; ++o) {
    t.own += r.prob[o] * r.p[o] * sii * r.p[o].transpose();
    own_receipt += r.prob[o] * r.p[o] * sii.col(o == 0 ? kH : kY);
  }
  t.receipt_cov = own_receipt - r.p_mean * g_ii;
  t.own_u = gk_ii + kii * r.stale * (sii.col(kY) - sii.col(kH));
  // The slots a miss keeps, or the new command.
  VK<K> kept = (1.0 - r.delivered) * r.kept[0] * sii.col(kC);
  for (int m = 1; m < n_slots; ++m) kept += (1.0 - r.delivered) * r.kept[m] * sii.col(kC + m);
  t.vc = kept + r.delivered * t.own_u;
  return t;
}

// E[delta_i delta_j u_i u_j] / (p_i p_j) for i != j: K rho K^T with the rows and columns of i
// and j fresh. k: the gains (i, i), (i, j), (j, i), (j, j); w = a K^T and a at (i, j), (j, j),
// (i, i), (j, i) and (i, j), (j, i); f the fresh parts at (i, i), (j, j), (i, j).
inline double CrossCommands(const std::array<double, 4>& k, double krk,
                            const std::array<double, 4>& w, double a_ij, double a_ji,
                            const std::array<double, 3>& f) {
  const auto [kii, kij, kji, kjj] = k;
  return krk + kii * (w[0] - kjj * a_ij) + kij * (w[1] - kji * a_ji) + kji * (w[2] - kij * a_ij) +
         kjj * (w[3] - kii * a_ji) + kii * kji * f[0] + kij * kjj * f[1] +
         (kii * kjj + kij * kji) * f[2];
}

// The exact integrals of the period's two straight segments for robot i, from its block of
// Sigma before the period and after.
template <int K>
void AddIntegrals(const RobotPeriod<K>& r, const MK<K>& sii, const VK<K>& vc, const MK<K>& next_ii,
                  double& s2, double& energy) {
  constexpr int n_slots = kSlots<K>;
  const double bb = r.before, e = r.after;
  // The command before the switch is the sum of the slots, the one after the sum of the next
  // ones.
  const double yy = sii(kY, kY);
  const double yc = sii.template block<1, n_slots>(kY, kC).sum();
  const double cc = sii.template block<n_slots, n_slots>(kC, kC).sum();
  const double nn = next_ii.template block<n_slots, n_slots>(kC, kC).sum();
  const double mid2 = yy + 2.0 * bb * yc + bb * bb * cc;                      // E[(y + b c)^2]
  const double mid_n = vc(kY) + bb * vc.template segment<n_slots>(kC).sum();  // E[(y + b c) c']
  s2 += bb * yy + bb * bb * yc + bb * bb * bb / 3.0 * cc + e * mid2 + e * e * mid_n +
        e * e * e / 3.0 * nn;
  energy += bb * cc + e * nn;
}

// The matrices of a period, allocated once per run.
struct Workspace {
  Mat g, gk, rho, a, w, krk, pd, pd_t, next, b;
};

// Rows Ki..Ki+K-1 of m replaced by P_i times them, for every robot. Robot-major storage makes the
// rows of one component stride K, so a K x (K N^2) view holds every robot's rows side by side.
template <int K>
void MapRows(const std::vector<RobotPeriod<K>>& rp, bool same, const Mat& m, Mat& out) {
  const int n = static_cast<int>(rp.size());
  const Eigen::Index cols = m.cols() * n;
  if (same) {
    Eigen::Map<Eigen::Matrix<double, kFixed<K>, Eigen::Dynamic>>(out.data(), K, cols).noalias() =
        rp[0].p_mean *
        Eigen::Map<const Eigen::Matrix<double, kFixed<K>, Eigen::Dynamic>>(m.data(), K, cols);
    return;
  }
  for (int i = 0; i < n; ++i) Rows<K>(out, K * i).noalias() = rp[i].p_mean * Rows<K>(m, K * i);
}

// One period: Sigma <- E[A Sigma A^T], with each robot's integral of y^2 and u^2 over it.
// `same`: every robot has the same loop (one product for the mean maps).
template <int K>
void Step(Mat& s, const std::vector<RobotPeriod<K>>& rp, bool same, const Gain& k, Workspace& ws,
          Eigen::VectorXd& s2, Eigen::VectorXd& energy) {
  using M = MK<K>;
  using V = VK<K>;
  const int n = static_cast<int>(rp.size());
  auto blk = [](int i) { return K * i; };
  // G(:, j) = E[v r_j] with robot j's receipt r_j = x_hat_j' at its mean.
  Mat& g = ws.g;
  g.resize(K * n, n);
  for (int j = 0; j < n; ++j) {
    g.col(j) = (1.0 - rp[j].stale) * s.col(blk(j) + kY) + rp[j].stale * s.col(blk(j) + kH);
  }
  Mat& gk = ws.gk;
  gk = k.TimesTransposed(g);  // E[v u_k] with every receipt at its mean
  // rho = E[r r^T] (own receipts with their own moment on the diagonal); a(j, l) = what robot j's
  // row of rho becomes when robot j's command is delivered (its receipt is then fresh).
  Mat &rho = ws.rho, &a = ws.a;
  rho.resize(n, n);
  a.resize(n, n);
  for (int l = 0; l < n; ++l) {
    for (int j = 0; j < n; ++j) {
      rho(j, l) = (1.0 - rp[j].stale) * g(blk(j) + kY, l) + rp[j].stale * g(blk(j) + kH, l);
      a(j, l) = g(blk(j) + kY, l) - rho(j, l);
    }
  }
  for (int j = 0; j < n; ++j) {
    rho(j, j) = (1.0 - rp[j].stale) * s(blk(j) + kY, blk(j) + kY) +
                rp[j].stale * s(blk(j) + kH, blk(j) + kH);
    a(j, j) = 0.0;
  }
  Mat &w = ws.w, &krk = ws.krk;
  w = k.TimesTransposed(a);
  krk = k.TimesTransposed(k.TimesTransposed(rho).transpose());  // K rho K^T
  // Mean maps on both sides where robots differ (P S P^T = P (P S)^T, S symmetric); each
  // robot's own outcome on its own block.
  Mat &pd = ws.pd, &next = ws.next;
  pd.resize(K * n, K * n);
  next.resize(K * n, K * n);
  MapRows(rp, same, s, pd);
  ws.pd_t = pd.transpose();
  MapRows(rp, same, ws.pd_t, next);
  // b(:, k) = E[P_i v_i delta_k u_k], robot i's rows; vc_i = E[v_i c'_i].
  Mat& b = ws.b;
  b.resize(K * n, n);
  std::vector<V> vc(n);
  for (int i = 0; i < n; ++i) {
    const RobotPeriod<K>& r = rp[i];
    const M sii = Block<K>(s, blk(i), blk(i));
    const OwnTerms<K> t =
        Own<K>(r, sii, Column<K>(g, blk(i), i), Column<K>(gk, blk(i), i), k(i, i));
    Block<K>(next, blk(i), blk(i)) = t.own;
    vc[i] = t.vc;
    for (int j = 0; j < n; ++j) {
      if (j == i) {
        Column<K>(b, blk(i), i) = r.delivered * r.p[2] * t.own_u;
        continue;
      }
      const RobotPeriod<K>& rj = rp[j];
      Column<K>(b, blk(i), j) =
          rj.delivered *
          (r.p_mean * Column<K>(gk, blk(i), j) + k(j, i) * t.receipt_cov +
           k(j, j) * rj.stale *
               (Column<K>(pd, blk(i), blk(j) + kY) - Column<K>(pd, blk(i), blk(j) + kH)));
    }
  }
  // E[delta_i delta_k u_i u_k]: K rho K^T with the rows and columns of i and k fresh.
  auto fresh = [&](int i, int j) { return s(blk(i) + kY, blk(j) + kY) - rho(i, j); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double kii = k(i, i);
      double uu;
      if (i == j) {
        uu = rp[i].delivered * (krk(i, i) + 2.0 * kii * w(i, i) + kii * kii * fresh(i, i));
      } else {
        uu = rp[i].delivered * rp[j].delivered *
             CrossCommands({kii, k(i, j), k(j, i), k(j, j)}, krk(i, j),
                           {w(i, j), w(j, j), w(i, i), w(j, i)}, a(i, j), a(j, i),
                           {fresh(i, i), fresh(j, j), fresh(i, j)});
      }
      Block<K>(next, blk(i), blk(j)) += Column<K>(b, blk(i), j) * rp[j].q.transpose() +
                                        rp[i].q * Column<K>(b, blk(j), i).transpose() +
                                        uu * rp[i].q * rp[j].q.transpose();
    }
  }
  for (int i = 0; i < n; ++i) {
    AddIntegrals<K>(rp[i], Block<K>(s, blk(i), blk(i)), vc[i], Block<K>(next, blk(i), blk(i)),
                    s2(i), energy(i));
  }
  s = next;
  s += next.transpose();
  s *= 0.5;
}

// A fleet that the rotation i -> i + 1 maps onto itself: a ring (or the complete graph), the
// same loop for every robot and i.i.d. starts. Its Sigma is then block-circulant, Sigma_ij =
// S_{(j - i) mod N}, and is stored as its first block row (K x K N): a period costs O(N K^3)
// instead of O(N^2 K^3), with the terms of Step at offsets instead of pairs.
struct Circulant {
  std::vector<double> kc;                    // the gains k(0, d)
  std::vector<std::pair<int, double>> taps;  // the nonzero ones, (d, k(0, d))
  int Mod(int d) const {
    const int n = static_cast<int>(kc.size());
    return ((d % n) + n) % n;
  }
};

// The circulant form of this run, if it has one (every gain and start moment invariant under the
// rotation, one loop for all).
std::optional<Circulant> CirculantOf(const Gain& k, int n, bool same, const Mat& y) {
  if (!same) return std::nullopt;
  Circulant c;
  c.kc.resize(n);
  for (int d = 0; d < n; ++d) {
    c.kc[d] = k(0, d);
    if (c.kc[d] != 0.0) c.taps.push_back({d, c.kc[d]});
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const int d = c.Mod(j - i);
      if (k(i, j) != c.kc[d] || y(i, j) != y(0, d)) return std::nullopt;
    }
  }
  return c;
}

// Step on the first block row s of a block-circulant Sigma; s2 and energy are every robot's.
template <int K>
void StepCirculant(Mat& s, const RobotPeriod<K>& r, const Circulant& c, Workspace& ws, double& s2,
                   double& energy) {
  const int n = static_cast<int>(c.kc.size());
  const double k0 = c.kc[0];
  // G[d] = E[v_0 r_d] and G K^T, as in Step: column d the offset d.
  Mat &g = ws.g, &gk = ws.gk;
  g.resize(K, n);
  for (int d = 0; d < n; ++d) {
    g.col(d) = (1.0 - r.stale) * s.col(K * d + kY) + r.stale * s.col(K * d + kH);
  }
  gk.setZero(K, n);
  for (int d = 0; d < n; ++d) {
    for (auto [t, kt] : c.taps) gk.col(d) += kt * g.col(c.Mod(d + t));
  }
  // rho, a, w = a K^T and K rho K^T at offsets (rho's own receipts at offset 0).
  Mat &rho = ws.rho, &a = ws.a, &w = ws.w, &krk = ws.krk, &x = ws.pd_t;
  rho.resize(1, n), a.resize(1, n), w.setZero(1, n), krk.setZero(1, n), x.setZero(1, n);
  for (int d = 0; d < n; ++d) {
    rho(d) = (1.0 - r.stale) * g(kY, d) + r.stale * g(kH, d);
    a(d) = g(kY, d) - rho(d);
  }
  rho(0) = (1.0 - r.stale) * s(kY, kY) + r.stale * s(kH, kH);
  a(0) = 0.0;
  for (int d = 0; d < n; ++d) {
    for (auto [t, kt] : c.taps) w(d) += kt * a(c.Mod(d + t)), x(d) += kt * rho(c.Mod(d + t));
  }
  for (int d = 0; d < n; ++d) {
    for (auto [t, kt] : c.taps) krk(d) += kt * x(c.Mod(d - t));
  }
  // The mean maps on both sides, then robot 0's own outcome on its own block.
  Mat &pd = ws.pd, &next = ws.next, &b = ws.b;
  pd.noalias() = r.p_mean * s;
  next.resize(K, K * n);
  for (int d = 0; d < n; ++d) {
    Block<K>(next, 0, K * d).noalias() = Block<K>(pd, 0, K * d) * r.p_mean.transpose();
  }
  const MK<K> s00 = Block<K>(s, 0, 0);
  const OwnTerms<K> t = Own<K>(r, s00, g.col(0), gk.col(0), k0);
  Block<K>(next, 0, 0) = t.own;
  b.resize(K, n);
  b.col(0) = r.delivered * r.p[2] * t.own_u;
  for (int d = 1; d < n; ++d) {
    b.col(d) = r.delivered * (r.p_mean * gk.col(d) + c.kc[c.Mod(-d)] * t.receipt_cov +
                              k0 * r.stale * (pd.col(K * d + kY) - pd.col(K * d + kH)));
  }
  auto fresh = [&](int d) { return s(kY, K * d + kY) - rho(d); };
  for (int d = 0; d < n; ++d) {
    const int back = c.Mod(-d);
    const double uu = d == 0 ? r.delivered * (krk(0) + 2.0 * k0 * w(0) + k0 * k0 * fresh(0))
                             : r.delivered * r.delivered *
                                   CrossCommands({k0, c.kc[d], c.kc[back], k0}, krk(d),
                                                 {w(d), w(0), w(0), w(back)}, a(d), a(back),
                                                 {fresh(0), fresh(0), fresh(d)});
    Block<K>(next, 0, K * d) +=
        b.col(d) * r.q.transpose() + r.q * b.col(back).transpose() + uu * r.q * r.q.transpose();
  }
  AddIntegrals<K>(r, s00, t.vc, Block<K>(next, 0, 0), s2, energy);
  for (int d = 0; d < n; ++d) {
    Block<K>(s, 0, K * d) =
        0.5 * (Block<K>(next, 0, K * d) + Block<K>(next, 0, K * c.Mod(-d)).transpose());
  }
}

// The fleet's moments from y, the second moments of the robots' initial positions (N x N, both
// coordinates summed): the edge knows them, and the robots are at rest.
template <int K>
DenseExact Run(const ConsensusModel& model, const std::vector<LoopParams>& loops,
               const Graph& graph, const Mat& y) {
  const ConsensusConfig& c = model.config();
  const int n = c.robots;
  const Gain gain(graph, n, c.kappa);
  const bool same = loops.size() == 1;
  // Sigma, or its first block row where it is block-circulant (never N^2 blocks then).
  const std::optional<Circulant> circulant = CirculantOf(gain, n, same, y);
  const int block_rows = circulant ? 1 : n;
  Mat s = Mat::Zero(K * block_rows, K * n);
  for (int i = 0; i < block_rows; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int a : {kY, kH, kY0<K>}) {
        for (int b : {kY, kH, kY0<K>}) s(K * i + a, K * j + b) = y(i, j);
      }
    }
  }
  // Entry (a, b) of robot i's own block.
  auto own = [&](int i, int a, int b) {
    const int at = circulant ? 0 : K * i;
    return s(at + a, at + b);
  };
  Workspace ws;
  const double hold = c.on_loss.mode == OnLossConfig::Mode::kHold ? 1.0 : 0.0;
  auto periods = [&](double len) {
    std::vector<RobotPeriod<K>> rp;
    rp.reserve(n);
    for (int i = 0; i < n; ++i)
      rp.push_back(MakeRobotPeriod<K>(loops[loops.size() == 1 ? 0 : i], len, hold));
    return rp;
  };
  Eigen::VectorXd s2 = Eigen::VectorXd::Zero(n), energy = Eigen::VectorXd::Zero(n);
  // Robots at rest before the first sample.
  const double rest = std::min(core::ToSeconds(c.sample_offset_ns), model.horizon_s());
  if (rest > 0.0) {
    MK<K> m = MK<K>::Identity(K, K);
    m(kI<K>, kY) = rest;
    for (int i = 0; i < n; ++i) s2(i) += rest * own(i, kY, kY);
    for (int i = 0; i < block_rows; ++i) Rows<K>(s, K * i) = m * Rows<K>(s, K * i);
    for (int i = 0; i < n; ++i)
      s.middleCols<kFixed<K>>(K * i, K) = s.middleCols<kFixed<K>>(K * i, K) * m.transpose();
  }
  DenseExact out;
  const std::vector<RobotPeriod<K>> full = periods(core::ToSeconds(c.period_ns));
  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const core::TimeNs len_ns = std::min(c.period_ns, c.horizon_ns - tk_ns);
    const std::vector<RobotPeriod<K>> last =
        len_ns == c.period_ns ? std::vector<RobotPeriod<K>>{} : periods(core::ToSeconds(len_ns));
    const std::vector<RobotPeriod<K>>& rp = last.empty() ? full : last;
    if (circulant) {  // every robot's integrals are robot 0's
      StepCirculant<K>(s, rp[0], *circulant, ws, s2(0), energy(0));
      s2.setConstant(double{s2(0)}), energy.setConstant(double{energy(0)});
    } else {
      Step(s, rp, same, gain, ws, s2, energy);
    }
    const double spread = Spread<K>(s, n);
    // Finite-horizon moments of an unstable loop are finite: only an overflow ends the run.
    if (!std::isfinite(spread) || !std::isfinite(s2.sum())) {
      out.diverged = true;
      break;
    }
  }
  out.cost.resize(n);
  out.delta0_sq.resize(n);
  out.energy.assign(energy.data(), energy.data() + n);
  if (out.diverged) {
    const double inf = std::numeric_limits<double>::infinity();
    std::fill(out.cost.begin(), out.cost.end(), inf);
    std::fill(out.energy.begin(), out.energy.end(), inf);
    out.fleet_auc = inf;
    return out;
  }
  // J_i = integral y_i^2 - 2 m I_i(T) + T m^2, with m the consensus point.
  const int m_at = c.initial_centroid ? kY0<K> : kY;
  Eigen::RowVectorXd m_times = Eigen::RowVectorXd::Zero(K * n);  // E[m v]
  if (circulant) {  // the sum of robot j's column over the robots is that of the first row
    Eigen::RowVectorXd each = Eigen::RowVectorXd::Zero(K);
    for (int d = 0; d < n; ++d) each += s.block(m_at, K * d, 1, K) / n;
    for (int j = 0; j < n; ++j) m_times.segment(K * j, K) = each;
  } else {
    for (int j = 0; j < n; ++j) m_times += s.row(K * j + m_at) / n;
  }
  double m2 = 0.0;
  for (int j = 0; j < n; ++j) m2 += m_times(K * j + m_at) / n;
  double cost = 0.0, spread = 0.0;
  for (int i = 0; i < n; ++i) {
    out.cost[i] = s2(i) - 2.0 * m_times(K * i + kI<K>) + model.horizon_s() * m2;
    out.delta0_sq[i] = own(i, kY0<K>, kY0<K>) - 2.0 * m_times(K * i + kY0<K>) + m2;
    cost += out.cost[i];
    spread += out.delta0_sq[i];
  }
  out.fleet_auc = std::max(cost, 0.0) / spread;
  return out;
}

core::Result<DenseExact> Run(const ConsensusModel& model, const std::vector<LoopParams>& loops,
                             const Graph& graph, const Mat& y) {
  const ConsensusConfig& c = model.config();
  QOCSIM_TRY(CheckExactCovers(c));
  const int n = c.robots;
  if (loops.size() != 1 && loops.size() != static_cast<std::size_t>(n)) {
    return core::BadInput(fmt::format("{} loops for {} robots", loops.size(), n),
                          core::AtKey("loops"));
  }
  for (const LoopParams& l : loops) {
    if (!(l.p >= 0.0 && l.p <= l.q_ul && l.q_ul <= 1.0) || l.delay_ns < 0) {
      return core::BadInput("needs 0 <= p <= q_ul <= 1 and a delay >= 0", core::AtKey("loops"));
    }
  }
  return slots::WithComponents(slots::Components(c), [&](auto k) -> core::Result<DenseExact> {
    return Run<decltype(k)::value>(model, loops, graph, y);
  });
}

}  // namespace

core::Result<DenseExact> ExactForLayout(const ConsensusModel& model,
                                        const std::vector<LoopParams>& loops,
                                        const std::vector<Point2>& initial,
                                        const std::vector<Point2>* offsets) {
  const int n = model.config().robots;
  if (initial.size() != static_cast<std::size_t>(n)) {
    return core::BadInput(fmt::format("{} positions for {} robots", initial.size(), n),
                          core::AtKey("layout"));
  }
  const bool formation = offsets && !offsets->empty();
  if (formation && offsets->size() != initial.size()) {
    return core::BadInput("one offset per robot", core::AtKey("offsets"));
  }
  // Both coordinates at once: every output is linear in Sigma = sum over coordinates.
  Mat y = Mat::Zero(n, n);
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) {
      const Point2 r = formation ? (*offsets)[i] : Point2{};
      v(i) = axis == 0 ? initial[i].x - r.x : initial[i].y - r.y;
    }
    y.noalias() += v * v.transpose();
  }
  return Run(model, loops, MakeGraph(model.config().topology, initial), y);
}

core::Result<DenseExact> ExactForUniformSquare(const ConsensusModel& model,
                                               const std::vector<LoopParams>& loops, double side) {
  const ConsensusConfig& c = model.config();
  if (c.topology.kind == TopologyKind::kRandomGeometric) {
    return core::BadInput(
        "random_geometric links depend on the layout: the exact method averages over layouts "
        "only for fixed graphs (use montecarlo, or a given layout)",
        core::AtKey("topology"));
  }
  if (!(side > 0.0)) return core::BadInput("must be > 0", core::AtKey("square"));
  const int n = c.robots;
  // Per coordinate i.i.d. with variance side^2 / 12 (mean 0: the square is centred), two axes.
  const double var = 2.0 * side * side / 12.0;
  const Mat y = var * Mat::Identity(n, n);
  return Run(model, loops, MakeGraph(c.topology, std::vector<Point2>(n)), y);
}

}  // namespace qocsim::control
