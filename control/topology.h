#pragma once
// Communication graphs of the consensus law: who counts as whose neighbour.
#include <string>
#include <vector>

#include "control/types.h"
#include "core/enum_names.h"
#include "core/result.h"

namespace qocsim::control {

enum class TopologyKind { kComplete, kRing, kGrid, kRandomGeometric };
inline constexpr core::EnumName<TopologyKind> kTopologyNames[] = {
    {TopologyKind::kComplete, "complete"},
    {TopologyKind::kRing, "ring"},
    {TopologyKind::kGrid, "grid"},
    {TopologyKind::kRandomGeometric, "random_geometric"}};

struct TopologyConfig {
  TopologyKind kind = TopologyKind::kComplete;
  double radius = 5.0;  // random geometric: link robots closer than this at t = 0 [m], > 0
};

// Neighbour lists in compressed form: robot i's neighbours are
// neighbours[offsets[i] .. offsets[i+1]). The complete graph is implicit (no lists).
struct Graph {
  bool complete = false;
  std::vector<int> offsets;
  std::vector<int> neighbours;
  int degree(int i) const { return complete ? -1 : offsets[i + 1] - offsets[i]; }
};

// Ring: i links i-1 and i+1 (mod N). Grid: robots row-major on a ceil(sqrt N)-wide grid,
// 4-connected. Random geometric: |x_i(0) - x_j(0)| < radius.
Graph MakeGraph(const TopologyConfig& config, const std::vector<Point2>& initial);

// Whether every robot can reach every other (consensus is then reachable).
bool IsConnected(const Graph& graph, int robots);

core::Result<TopologyKind> ParseTopology(const std::string& text);
const char* ToString(TopologyKind kind);

}  // namespace qocsim::control
