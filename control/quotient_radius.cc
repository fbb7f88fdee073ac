#include "control/quotient_radius.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

namespace qocsim::control {

double QuotientRadius(const Eigen::MatrixXd& t, const std::vector<int>& dynamic,
                      const std::vector<double>& common, int pivot) {
  const int n = static_cast<int>(dynamic.size());
  Eigen::MatrixXd q(n - 1, n - 1);
  for (int j = 0, jj = 0; j < n; ++j) {
    if (j == pivot) continue;
    for (int i = 0, ii = 0; i < n; ++i) {
      if (i == pivot) continue;
      q(ii, jj) = t(dynamic[i], dynamic[j]) - t(dynamic[pivot], dynamic[j]) * common[i];
      ++ii;
    }
    ++jj;
  }
  return LargestModulus(q);
}

double LargestModulus(const Eigen::MatrixXd& q) {
  const Eigen::Index n = q.rows();
  auto largest = [](const Eigen::MatrixXd& m) {
    return m.size() == 0
               ? 0.0
               : Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues().cwiseAbs().maxCoeff();
  };
  if (n < kRangeFrom) return largest(q);
  // q maps everything into its range, so the range is invariant and holds every nonzero
  // eigenvalue: those of Q^T q Q, Q an orthonormal basis of it. Pivoted QR finds it; directions
  // it drops lie at the rounding floor (|R_ii| below eps |R_00|), a perturbation the QR
  // iteration makes anyway. A basis wider than the range only adds eigenvalues near 0.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(n, n);
  qr.setThreshold(Eigen::NumTraits<double>::epsilon());
  qr.compute(q);
  const Eigen::MatrixXd basis = qr.householderQ() * Eigen::MatrixXd::Identity(n, qr.rank());
  return largest(basis.transpose() * q * basis);
}

}  // namespace qocsim::control
