// Physics cost per AGV-step and real-time factor at 1 kHz, for rigid and wheeled fleets of 80,
// 500 and 1000 AGVs, beside the Bullet world stepping the same bodies with constant inputs
// (no tracking controller, no look-ahead map: the baseline). Robots start on a 2 m grid and
// drive toward its centre, so contacts build up as in a rendezvous.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "agv/fleet.h"
#include "physics/world.h"

using namespace qocsim;
using Clock = std::chrono::steady_clock;

namespace {

std::vector<core::Point2> Grid(int n) {
  const int w = static_cast<int>(std::ceil(std::sqrt(n)));
  std::vector<core::Point2> p;
  for (int i = 0; i < n; ++i) p.push_back({(i % w - w / 2.0) * 2.0, (i / w - w / 2.0) * 2.0});
  return p;
}

double TimeFleet(agv::FleetKind kind, int n, int steps) {
  const auto pts = Grid(n);
  auto made = agv::MakeFleet(kind, {}, pts, std::vector<double>(n, 0.0));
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
  physics::World world(true);
  std::vector<int> bodies;
  for (const auto& p : pts) {
    if (kind == agv::FleetKind::kRigid) {
      physics::BoxSpec b;
      b.x = p.x, b.y = p.y;
      bodies.push_back(world.AddBox(b));
    } else {
      physics::WheeledSpec w;
      w.chassis.x = p.x, w.chassis.y = p.y;
      w.track = 0.36;
      bodies.push_back(world.AddWheeled(w));
    }
  }
  const auto start = Clock::now();
  for (int k = 0; k < steps; ++k) {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (kind == agv::FleetKind::kRigid) {
        world.Push(bodies[i], -20.0 * pts[i].x, -20.0 * pts[i].y, 0.0);
      } else {
        world.SetWheelSpeeds(bodies[i], 5.0, 5.0);
      }
    }
    world.Step(0.001);
  }
  return std::chrono::duration<double>(Clock::now() - start).count() / steps;
}

}  // namespace

int main() {
  std::printf(
      "model,agvs,step_ms,us_per_agv_step,real_time_factor_1khz,baseline_step_ms,ratio_to_"
      "baseline\n");
  for (auto kind : {agv::FleetKind::kRigid, agv::FleetKind::kWheeled}) {
    for (int n : {80, 500, 1000}) {
      const int steps = n <= 80 ? 2000 : 500;
      const double fleet = TimeFleet(kind, n, steps);
      const double base = TimeBaseline(kind, n, steps);
      std::printf("%s,%d,%.4f,%.3f,%.2f,%.4f,%.3f\n",
                  kind == agv::FleetKind::kRigid ? "rigid" : "wheeled", n, fleet * 1e3,
                  fleet * 1e6 / n, 0.001 / fleet, base * 1e3, fleet / base);
    }
  }
  return 0;
}
