#pragma once
// The linear assignment problem: n workers to n jobs, each job once, at the least total cost.
#include <vector>

namespace qocsim::core {

// cost[i][j]: of giving job j to worker i (a square matrix of finite numbers). Returns the job
// of each worker in an optimal assignment (the Hungarian method with potentials, O(n^3)).
std::vector<int> MinCostAssignment(const std::vector<std::vector<double>>& cost);

}  // namespace qocsim::core
