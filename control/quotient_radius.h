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

}  // namespace qocsim::control
