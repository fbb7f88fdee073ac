#include "control/topology.h"

#include <fmt/format.h>

#include <cmath>
#include <queue>

#include "core/enum_names.h"

namespace qocsim::control {
namespace {

Graph FromLists(const std::vector<std::vector<int>>& lists) {
  Graph g;
  g.offsets.push_back(0);
  for (const auto& l : lists) {
    g.neighbours.insert(g.neighbours.end(), l.begin(), l.end());
    g.offsets.push_back(static_cast<int>(g.neighbours.size()));
  }
  return g;
}

}  // namespace

Graph MakeGraph(const TopologyConfig& config, const std::vector<Point2>& initial) {
  const int n = static_cast<int>(initial.size());
  std::vector<std::vector<int>> lists(n);
  switch (config.kind) {
    case TopologyKind::kComplete: {
      Graph g;
      g.complete = true;
      return g;
    }
    case TopologyKind::kRing:
      for (int i = 0; i < n && n > 1; ++i) {
        lists[i].push_back((i + n - 1) % n);
        if (n > 2) lists[i].push_back((i + 1) % n);
      }
      break;
    case TopologyKind::kGrid: {
      const int width = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
      for (int i = 0; i < n; ++i) {
        const int row = i / width, col = i % width;
        if (col > 0) lists[i].push_back(i - 1);
        if (col + 1 < width && i + 1 < n) lists[i].push_back(i + 1);
        if (row > 0) lists[i].push_back(i - width);
        if (i + width < n) lists[i].push_back(i + width);
      }
      break;
    }
    case TopologyKind::kRandomGeometric: {
      const double r2 = config.radius * config.radius;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          const double dx = initial[i].x - initial[j].x, dy = initial[i].y - initial[j].y;
          if (i != j && dx * dx + dy * dy < r2) lists[i].push_back(j);
        }
      }
      break;
    }
  }
  return FromLists(lists);
}

bool IsConnected(const Graph& graph, int robots) {
  if (graph.complete || robots <= 1) return true;
  std::vector<char> seen(robots, 0);
  std::queue<int> frontier;
  frontier.push(0);
  seen[0] = 1;
  int reached = 1;
  while (!frontier.empty()) {
    const int i = frontier.front();
    frontier.pop();
    for (int k = graph.offsets[i]; k < graph.offsets[i + 1]; ++k) {
      const int j = graph.neighbours[k];
      if (!seen[j]) {
        seen[j] = 1;
        ++reached;
        frontier.push(j);
      }
    }
  }
  return reached == robots;
}

core::Result<TopologyKind> ParseTopology(const std::string& text) {
  return core::ParseName(kTopologyNames, text, "topology");
}
const char* ToString(TopologyKind kind) { return core::NameOf(kTopologyNames, kind); }

}  // namespace qocsim::control
