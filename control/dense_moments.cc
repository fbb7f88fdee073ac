#include "control/dense_moments.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>

#include "control/moments.h"
#include "control/topology.h"

namespace qocsim::control {
namespace {

// Per robot and coordinate: position, the edge's last received position, the command in effect,
// the running integral of position, the position at t = 0. Robot i's entries are 5 i + component.
enum Component { kY, kH, kC, kI, kY0, kK };
using M5 = Eigen::Matrix<double, kK, kK>;
using V5 = Eigen::Matrix<double, kK, 1>;
using Mat = Eigen::MatrixXd;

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
struct RobotPeriod {
  double prob[3];
  M5 p[3], p_mean;
  V5 q;
  double stale, delivered, before, after, hold;
};

RobotPeriod MakeRobotPeriod(const LoopParams& loop, double len, double hold) {
  RobotPeriod r;
  r.prob[0] = 1.0 - loop.q_ul;
  r.prob[1] = loop.q_ul - loop.p;
  r.prob[2] = loop.p;
  r.stale = r.prob[0];
  r.delivered = loop.p;
  r.hold = hold;
  const double b = std::min(core::ToSeconds(loop.delay_ns), len), e = len - b;
  r.before = b;
  r.after = e;
  r.p_mean.setZero();
  for (int o = 0; o < 3; ++o) {
    const double s = o == 0 ? 1.0 : 0.0;
    const double keep = o == 2 ? 0.0 : hold;  // the old command after the switch
    M5& m = r.p[o];
    m.setZero();
    m(kY, kY) = 1.0;
    m(kY, kC) = b + e * keep;
    m(kH, kH) = s;
    m(kH, kY) = 1.0 - s;
    m(kC, kC) = keep;
    m(kI, kI) = 1.0;
    m(kI, kY) = len;
    m(kI, kC) = b * b / 2.0 + b * e + e * e / 2.0 * keep;
    m(kY0, kY0) = 1.0;
    r.p_mean += r.prob[o] * m;
  }
  r.q << e, 0.0, 1.0, e * e / 2.0, 0.0;
  return r;
}

// Disagreement of the positions: sum_i E[(y_i - mean y)^2].
double Spread(const Mat& s, int n) {
  double own = 0.0, all = 0.0;
  for (int i = 0; i < n; ++i) {
    own += s(kK * i + kY, kK * i + kY);
    for (int j = 0; j < n; ++j) all += s(kK * i + kY, kK * j + kY);
  }
  return own - all / n;
}

// The matrices of a period, allocated once per run.
struct Workspace {
  Mat g, gk, rho, a, w, krk, pd, pd_t, next, b;
};

// Rows 5i..5i+4 of m replaced by P_i times them, for every robot. Robot-major storage makes the
// rows of one component stride 5, so a 5 x (5 N^2) view holds every robot's rows side by side.
void MapRows(const std::vector<RobotPeriod>& rp, bool same, const Mat& m, Mat& out) {
  const int n = static_cast<int>(rp.size());
  const Eigen::Index cols = m.cols() * n;
  if (same) {
    Eigen::Map<Eigen::Matrix<double, kK, Eigen::Dynamic>>(out.data(), kK, cols).noalias() =
        rp[0].p_mean *
        Eigen::Map<const Eigen::Matrix<double, kK, Eigen::Dynamic>>(m.data(), kK, cols);
    return;
  }
  for (int i = 0; i < n; ++i)
    out.middleRows<kK>(kK * i).noalias() = rp[i].p_mean * m.middleRows<kK>(kK * i);
}

// One period: Sigma <- E[A Sigma A^T], with each robot's integral of y^2 and u^2 over it.
// `same`: every robot has the same loop (one product for the mean maps).
void Step(Mat& s, const std::vector<RobotPeriod>& rp, bool same, const Gain& k, Workspace& ws,
          Eigen::VectorXd& s2, Eigen::VectorXd& energy) {
  const int n = static_cast<int>(rp.size());
  auto blk = [](int i) { return kK * i; };
  // G(:, j) = E[v r_j] with robot j's receipt r_j = x_hat_j' at its mean.
  Mat& g = ws.g;
  g.resize(kK * n, n);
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
  pd.resize(kK * n, kK * n);
  next.resize(kK * n, kK * n);
  MapRows(rp, same, s, pd);
  ws.pd_t = pd.transpose();
  MapRows(rp, same, ws.pd_t, next);
  // b(:, k) = E[P_i v_i delta_k u_k], robot i's rows; vc_i = E[v_i c'_i].
  Mat& b = ws.b;
  b.resize(kK * n, n);
  std::vector<V5> vc(n);
  for (int i = 0; i < n; ++i) {
    const RobotPeriod& r = rp[i];
    const M5 sii = s.block<kK, kK>(blk(i), blk(i));
    M5 own = M5::Zero();
    V5 own_receipt = V5::Zero();  // E[P_i Sigma_ii R_i^T]
    for (int o = 0; o < 3; ++o) {
      own += r.prob[o] * r.p[o] * sii * r.p[o].transpose();
      own_receipt += r.prob[o] * r.p[o] * sii.col(o == 0 ? kH : kY);
    }
    next.block<kK, kK>(blk(i), blk(i)) = own;
    const V5 receipt_cov = own_receipt - r.p_mean * g.block<kK, 1>(blk(i), i);
    const V5 own_u = gk.block<kK, 1>(blk(i), i) +
                     k(i, i) * r.stale * (sii.col(kY) - sii.col(kH));  // E[v_i u_i | delivered]
    vc[i] = (1.0 - r.delivered) * r.hold * sii.col(kC) + r.delivered * own_u;
    for (int j = 0; j < n; ++j) {
      if (j == i) {
        b.block<kK, 1>(blk(i), i) = r.delivered * r.p[2] * own_u;
        continue;
      }
      const RobotPeriod& rj = rp[j];
      b.block<kK, 1>(blk(i), j) =
          rj.delivered *
          (r.p_mean * gk.block<kK, 1>(blk(i), j) + k(j, i) * receipt_cov +
           k(j, j) * rj.stale *
               (pd.block<kK, 1>(blk(i), blk(j) + kY) - pd.block<kK, 1>(blk(i), blk(j) + kH)));
    }
  }
  // E[delta_i delta_k u_i u_k]: K rho K^T with the rows and columns of i and k fresh.
  auto fresh = [&](int i, int j) { return s(blk(i) + kY, blk(j) + kY) - rho(i, j); };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double kii = k(i, i), kij = k(i, j), kji = k(j, i), kjj = k(j, j);
      double uu;
      if (i == j) {
        uu = rp[i].delivered * (krk(i, i) + 2.0 * kii * w(i, i) + kii * kii * fresh(i, i));
      } else {
        uu = krk(i, j) + kii * (w(i, j) - kjj * a(i, j)) + kij * (w(j, j) - kji * a(j, i)) +
             kji * (w(i, i) - kij * a(i, j)) + kjj * (w(j, i) - kii * a(j, i)) +
             kii * kji * fresh(i, i) + kij * kjj * fresh(j, j) +
             (kii * kjj + kij * kji) * fresh(i, j);
        uu *= rp[i].delivered * rp[j].delivered;
      }
      next.block<kK, kK>(blk(i), blk(j)) += b.block<kK, 1>(blk(i), j) * rp[j].q.transpose() +
                                            rp[i].q * b.block<kK, 1>(blk(j), i).transpose() +
                                            uu * rp[i].q * rp[j].q.transpose();
    }
  }
  // The exact integrals of the period's two straight segments.
  for (int i = 0; i < n; ++i) {
    const RobotPeriod& r = rp[i];
    const double bb = r.before, e = r.after;
    const double yy = s(blk(i) + kY, blk(i) + kY), yc = s(blk(i) + kY, blk(i) + kC),
                 cc = s(blk(i) + kC, blk(i) + kC), nn = next(blk(i) + kC, blk(i) + kC);
    const double mid2 = yy + 2.0 * bb * yc + bb * bb * cc;  // E[(y + b c)^2]
    const double mid_n = vc[i](kY) + bb * vc[i](kC);        // E[(y + b c) c']
    s2(i) += bb * yy + bb * bb * yc + bb * bb * bb / 3.0 * cc + e * mid2 + e * e * mid_n +
             e * e * e / 3.0 * nn;
    energy(i) += bb * cc + e * nn;
  }
  s = next;
  s += next.transpose();
  s *= 0.5;
}

core::Result<DenseExact> Run(const ConsensusModel& model, const std::vector<LoopParams>& loops,
                             const Graph& graph, Mat s) {
  const ConsensusConfig& c = model.config();
  QOCSIM_TRY(CheckExactCovers(c));
  // timeout 0 is zero; a held command's missed periods are the reduced form's (identical loops).
  QOCSIM_TRY(CheckTimeoutAtMost(c, 0,
                                "the dense form of per-robot loops holds one command slot; use "
                                "the Monte-Carlo method"));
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
  const Gain gain(graph, n, c.kappa);
  const bool same = loops.size() == 1;
  Workspace ws;
  const double hold = c.on_loss.mode == OnLossConfig::Mode::kHold ? 1.0 : 0.0;
  auto periods = [&](double len) {
    std::vector<RobotPeriod> rp;
    rp.reserve(n);
    for (int i = 0; i < n; ++i)
      rp.push_back(MakeRobotPeriod(loops[loops.size() == 1 ? 0 : i], len, hold));
    return rp;
  };
  Eigen::VectorXd s2 = Eigen::VectorXd::Zero(n), energy = Eigen::VectorXd::Zero(n);
  // Robots at rest before the first sample.
  const double rest = std::min(core::ToSeconds(c.sample_offset_ns), model.horizon_s());
  if (rest > 0.0) {
    M5 m = M5::Identity();
    m(kI, kY) = rest;
    for (int i = 0; i < n; ++i) {
      s2(i) += rest * s(kK * i + kY, kK * i + kY);
      s.middleRows<kK>(kK * i) = m * s.middleRows<kK>(kK * i);
    }
    for (int i = 0; i < n; ++i) s.middleCols<kK>(kK * i) = s.middleCols<kK>(kK * i) * m.transpose();
  }
  DenseExact out;
  const std::vector<RobotPeriod> full = periods(core::ToSeconds(c.period_ns));
  for (std::int64_t k = 0;; ++k) {
    const core::TimeNs tk_ns = c.sample_offset_ns + k * c.period_ns;
    if (tk_ns >= c.horizon_ns) break;
    const core::TimeNs len_ns = std::min(c.period_ns, c.horizon_ns - tk_ns);
    if (len_ns == c.period_ns) {
      Step(s, full, same, gain, ws, s2, energy);
    } else {
      Step(s, periods(core::ToSeconds(len_ns)), same, gain, ws, s2, energy);
    }
    const double spread = Spread(s, n);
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
  const int m_at = c.initial_centroid ? kY0 : kY;
  Eigen::RowVectorXd m_times = Eigen::RowVectorXd::Zero(kK * n);  // E[m v]
  for (int j = 0; j < n; ++j) m_times += s.row(kK * j + m_at) / n;
  double m2 = 0.0;
  for (int j = 0; j < n; ++j) m2 += m_times(kK * j + m_at) / n;
  double cost = 0.0, spread = 0.0;
  for (int i = 0; i < n; ++i) {
    out.cost[i] = s2(i) - 2.0 * m_times(kK * i + kI) + model.horizon_s() * m2;
    out.delta0_sq[i] = s(kK * i + kY0, kK * i + kY0) - 2.0 * m_times(kK * i + kY0) + m2;
    cost += out.cost[i];
    spread += out.delta0_sq[i];
  }
  out.fleet_auc = std::max(cost, 0.0) / spread;
  return out;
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
  Mat s = Mat::Zero(kK * n, kK * n);
  for (int axis = 0; axis < 2; ++axis) {
    V5 unit;
    Eigen::VectorXd v = Eigen::VectorXd::Zero(kK * n);
    for (int i = 0; i < n; ++i) {
      const Point2 r = formation ? (*offsets)[i] : Point2{};
      const double y = axis == 0 ? initial[i].x - r.x : initial[i].y - r.y;
      v(kK * i + kY) = v(kK * i + kH) = v(kK * i + kY0) = y;
    }
    s.noalias() += v * v.transpose();
  }
  return Run(model, loops, MakeGraph(model.config().topology, initial), std::move(s));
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
  Mat s = Mat::Zero(kK * n, kK * n);
  for (int i = 0; i < n; ++i) {
    for (int a : {kY, kH, kY0}) {
      for (int b : {kY, kH, kY0}) s(kK * i + a, kK * i + b) = var;
    }
  }
  return Run(model, loops, MakeGraph(c.topology, std::vector<Point2>(n)), std::move(s));
}

}  // namespace qocsim::control
