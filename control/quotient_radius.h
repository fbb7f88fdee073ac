#pragma once
// Internal to control/: the spectral radius of a moment map quotiented by the common-position
// mode, shared by the within-period and the late moment recursions.
#include <Eigen/Dense>
#include <vector>

namespace qocsim::control {

// The spectral radius of t restricted to the coordinates `dynamic`, quotiented by the
// eigenvector `common` of eigenvalue 1 (a common offset of every robot), with common[pivot] = 1:
// coordinates w_k = v_k - v_pivot common_k for k != pivot.
double QuotientRadius(const Eigen::MatrixXd& t, const std::vector<int>& dynamic,
                      const std::vector<double>& common, int pivot);

// The largest modulus of q's eigenvalues. From kKrylovFrom coordinates on, by Spectra's
// implicitly restarted Arnoldi method (the few eigenvalues of largest modulus), not all of them:
// a moment map has a range of a few dozen coordinates (rank 26 to 40 of the late form's 131 on
// the shipped scene), and a start vector's Krylov space closes within 14 to 24 of them, so
// kKrylovSpace vectors converge at once (0.15 ms, where the dense QR iteration takes 2.5 ms).
// The dense QR iteration below kKrylovFrom, and where Arnoldi does not converge.
inline constexpr int kKrylovFrom = 48;
inline constexpr int kKrylovSpace = 20;
double LargestModulus(const Eigen::MatrixXd& q);

}  // namespace qocsim::control
