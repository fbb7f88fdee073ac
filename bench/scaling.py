#!/usr/bin/env python3
"""Scaling curves: the closed loop's real-time factor and cost per robot and period against the
fleet size N for each robot model, and the Monte-Carlo QoC table's cost against N and runs.

Every point is one run of the measured 5G scene (per-packet delays: no slot plan whose cell
would cap N), kappa N tau = 0.5, one thread. The closed loop's time is metrics.json's timing
block (the loop alone, not the table behind it). Writes bench/results/scaling.csv,
bench/results/scaling_table.csv and docs/figures/scaling.svg.
  PYTHONPATH=build/python /usr/bin/python3 bench/scaling.py
"""
import argparse
import csv
import pathlib
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import qocsim

root = pathlib.Path(__file__).resolve().parents[1]
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--sizes", default="8,80,1000,10000")
parser.add_argument("--out", default=str(root / "bench" / "results"))
parser.add_argument("--figure", default=str(root / "docs" / "figures" / "scaling.svg"))
args = parser.parse_args()
sizes = [int(n) for n in args.sizes.split(",")]
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# Bullet models stop at 1000 AGVs (the suite's largest physical fleet); horizons keep a point
# under a minute.
models = {"ideal": (max(sizes), "2s"), "limited": (max(sizes), "2s"), "tyre": (1000, "0.5s"),
          "rigid": (1000, "0.5s"), "wheeled": (1000, "0.2s")}
scene_path = root / "assets" / "scenes" / "measured_5g_midband.yaml"
rows = []
for model, (largest, horizon) in models.items():
    for n in sizes:
        if n > largest:
            continue
        scene = qocsim.load_scene(scene_path, {
            "robots.count": n, "robots.model": model, "robots.square": 20 * (n / 80) ** 0.5,
            "robots.layout": "uniform", "controller.kappa": 0.5 / (n * 0.01),
            "controller.late_command": "apply_if_newer", "scheduler.table_runs": 2,
            "simulation.horizon": horizon})
        r = qocsim.run(scene, seed=1, reference=False)
        wall = r.metrics["timing"]["wall_s"]
        periods = round(scene.horizon / 0.01)
        rows.append({"model": model, "robots": n, "horizon_s": scene.horizon, "wall_s": wall,
                     "real_time_factor": r.metrics["timing"]["real_time_factor"],
                     "us_per_robot_period": wall * 1e6 / (n * periods)})
        print(f"{model:8s} N={n:6d}  real-time x{rows[-1]['real_time_factor']:8.3g}  "
              f"{rows[-1]['us_per_robot_period']:8.3g} us per robot-period", flush=True)
with open(out / "scaling.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)

table_rows = []
for n in [8, 80, 1000]:
    for runs in [100, 1000]:
        t0 = time.perf_counter()
        t = qocsim.table(robots=n, runs=runs, kappa=0.5 / (n * 0.01), curve="stochastic",
                         method="montecarlo", threads=1)  # kappa N tau = 0.5: no early exits
        wall = time.perf_counter() - t0
        table_rows.append({"robots": n, "runs": runs, "points": len(t), "wall_s": wall,
                           # the default horizon, 2 s: 200 periods
                           "us_per_robot_run_period": wall * 1e6 / (n * runs * len(t) * 200)})
        print(f"table N={n:5d} runs={runs:5d}: {wall:7.3f} s, "
              f"{table_rows[-1]['us_per_robot_run_period']:.3g} us per robot-run-period",
              flush=True)
with open(out / "scaling_table.csv", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(table_rows[0]))
    w.writeheader()
    w.writerows(table_rows)

fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
for model in models:
    pts = [r for r in rows if r["model"] == model]
    a.plot([p["robots"] for p in pts], [p["real_time_factor"] for p in pts], "o-", label=model)
    b.plot([p["robots"] for p in pts], [p["us_per_robot_period"] for p in pts], "o-", label=model)
a.axhline(1, color="grey", linestyle=":")
a.set(xscale="log", yscale="log", xlabel="robots N", ylabel="real-time factor",
      title="Closed loop, one thread")
b.set(xscale="log", yscale="log", xlabel="robots N", ylabel="µs per robot and 10 ms period",
      title="Cost per robot-period")
a.legend()
fig.savefig(args.figure)
print(f"wrote {out / 'scaling.csv'}, {out / 'scaling_table.csv'}, {args.figure}")
