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

// The largest modulus of q's eigenvalues (Eigen's QR iteration). From kRangeFrom coordinates
// on, on q's range, which holds them all but the zeros: a moment map's range is a few dozen
// coordinates (rank 29 to 41 of the late form's 131 on the shipped scene), so the QR
// iteration runs on a few dozen, after a pivoted QR of q (0.7-0.85 ms in all, where all 131
// take 1.4-1.9 ms). Not Arnoldi: Debian's Spectra (1.0.1) read a rank-one matrix's 0.66 as
// 8.39 and called it converged.
inline constexpr int kRangeFrom = 48;
double LargestModulus(const Eigen::MatrixXd& q);

}  // namespace qocsim::control
