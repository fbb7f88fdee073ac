#include "control/quotient_radius.h"

#include <Spectra/GenEigsSolver.h>
#include <Spectra/MatOp/DenseGenMatProd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>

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
  const int n = static_cast<int>(q.rows());
  if (n >= kKrylovFrom) {
    // Three eigenvalues, not one: the largest may have a complex pair of about its modulus
    // (1.087 against 1.112 on the shipped scene's late point). Spectra's start vector has a
    // fixed seed: the same bits in every run.
    Spectra::DenseGenMatProd<double> op(q);
    Spectra::GenEigsSolver<Spectra::DenseGenMatProd<double>> solver(op, 3, kKrylovSpace);
    solver.init();
    solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-12);
    if (solver.info() == Spectra::CompInfo::Successful) {
      return solver.eigenvalues().cwiseAbs().maxCoeff();
    }
  }
  if (n == 0) return 0.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(q, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace qocsim::control
