// Physics cost per AGV-step and real-time factor at 1 kHz, for rigid, hinged-wheel and tyre
// fleets of 80, 500 and 1000 AGVs. Robots start on a 2 m grid facing its centre and drive
// toward it, so contacts build up as in a rendezvous. Baselines, on the same workload in the
// same run: for rigid, the Bullet world stepping the same bodies with constant inputs toward the
// centre (no tracking controller, no look-ahead map); for wheeled, the same with Bullet's default
// per-island solve, which physics::World replaces by one group; for tyre, the hinged-wheel fleet
// it replaces.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "agv/fleet.h"
#include "bench/bench_csv.h"
#include "physics/world.h"

using namespace qocsim;
using Clock = std::chrono::steady_clock;

namespace {

// Headings toward the grid's centre.
std::vector<double> Inward(const std::vector<core::Point2>& pts) {
  std::vector<double> yaw;
  for (const auto& p : pts) yaw.push_back(std::atan2(-p.y, -p.x));
  return yaw;
}

std::vector<core::Point2> Grid(int n) {
  const int w = static_cast<int>(std::ceil(std::sqrt(n)));
  std::vector<core::Point2> p;
  for (int i = 0; i < n; ++i) p.push_back({(i % w - w / 2.0) * 2.0, (i / w - w / 2.0) * 2.0});
  return p;
}

double TimeFleet(agv::FleetKind kind, int n, int steps) {
  const auto pts = Grid(n);
  auto made = agv::MakeFleet(kind, {}, pts, Inward(pts));
  std::unique_ptr<agv::Fleet> fleet = std::move(made.value());
  const auto start = Clock::now();
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) fleet->SetCommand(i, {-0.3 * pts[i].x, -0.3 * pts[i].y});
    fleet->Step(0.001);
  }
  return std::chrono::duration<double>(Clock::now() - start).count() / steps;
}

double TimeBaseline(agv::FleetKind kind, int n, int steps) {
  const auto pts = Grid(n);
  const auto yaw = Inward(pts);
  const bool wheeled = kind == agv::FleetKind::kWheeled;
  physics::World world(
      true, wheeled ? physics::World::Islands::kPerIsland : physics::World::Islands::kOneGroup);
  std::vector<int> bodies;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (kind == agv::FleetKind::kRigid) {
      physics::BoxSpec b;
      b.x = pts[i].x, b.y = pts[i].y, b.yaw = yaw[i];
      bodies.push_back(world.AddBox(b));
    } else {
      physics::WheeledSpec w;
      w.chassis.x = pts[i].x, w.chassis.y = pts[i].y, w.chassis.yaw = yaw[i];
      w.track = 0.36;
      bodies.push_back(world.AddWheeled(w));
    }
  }
  const auto start = Clock::now();
  for (int k = 0; k < steps; ++k) {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (kind == agv::FleetKind::kRigid) {
        // m a_max toward the centre, damped to v_max: the fleet's speeds and pile-up.
        const physics::PlanarState st = world.State(bodies[i]);
        const double r = std::max(1e-9, std::hypot(pts[i].x, pts[i].y));
        world.Push(bodies[i], -67.0 * pts[i].x / r - 44.7 * st.vx,
                   -67.0 * pts[i].y / r - 44.7 * st.vy, 0.0);
      } else {
        world.SetWheelSpeeds(bodies[i], 5.0, 5.0);
      }
    }
    world.Step(0.001);
  }
  return std::chrono::duration<double>(Clock::now() - start).count() / steps;
}

const char* BaselineName(agv::FleetKind kind) {
  switch (kind) {
    case agv::FleetKind::kTyre:
      return "wheeled fleet";
    case agv::FleetKind::kWheeled:
      return "plain Bullet per island";
    default:
      return "plain Bullet";
  }
}

struct Row {
  const char* model;
  int agvs;
  double fleet_s, base_s;  // one step of the fleet and of its baseline
  const char* baseline;
};

const core::Columns<Row>& Columns() {
  using bench::Rounded, core::Cell, core::CellKind;
  static const core::Columns<Row> columns = {
      {"model", "", CellKind::kText, "", [](const Row& r) { return Cell(std::string(r.model)); }},
      {"agvs", "", CellKind::kInteger, "", [](const Row& r) { return core::Integer(r.agvs); }},
      {"step_ms", "ms", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.fleet_s * 1e3, 4); }},
      {"us_per_agv_step", "us", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.fleet_s * 1e6 / r.agvs, 3); }},
      {"real_time_factor_1khz", "", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(0.001 / r.fleet_s, 2); }},
      {"baseline", "", CellKind::kText, "",
       [](const Row& r) { return Cell(std::string(r.baseline)); }},
      {"baseline_step_ms", "ms", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.base_s * 1e3, 4); }},
      {"speedup_over_baseline", "", CellKind::kNumber, "",
       [](const Row& r) { return Rounded(r.base_s / r.fleet_s, 3); }},
  };
  return columns;
}

}  // namespace

int main() {
  bench::PrintHeader(Columns());
  const struct {
    const char* name;
    agv::FleetKind kind;
  } models[] = {{"rigid", agv::FleetKind::kRigid},
                {"wheeled", agv::FleetKind::kWheeled},
                {"tyre", agv::FleetKind::kTyre}};
  for (const auto& m : models) {
    for (int n : {80, 500, 1000}) {
      const int steps = n <= 80 ? 2000 : 500;
      const double fleet = TimeFleet(m.kind, n, steps);
      const bool tyre = m.kind == agv::FleetKind::kTyre;
      const double base =
          tyre ? TimeFleet(agv::FleetKind::kWheeled, n, steps) : TimeBaseline(m.kind, n, steps);
      bench::PrintRow(Columns(), Row{m.name, n, fleet, base, BaselineName(m.kind)});
    }
  }
  return 0;
}
