#!/usr/bin/python3
"""The tyre model against the hinged-wheel model on every shipped wheeled scene, seeds 1-5: fleet
AUC, settling time and Q_net within 5%. The hinged model is the reference with Bullet's solver
converged: its chassis-hinge-wheel-floor chain converges slowly, and its lag, not the tyre model,
is what differed. Its heading trails the shaped profile by 10 ms at the default 10 iterations,
0.8 ms at 100 and 0.06 ms at 400 (tests/agv/fleet_test.cc). Where corrections are fast and small
(formation_keeping, the crossing's stops) 0.8 ms is a period's settling, so those rows take 400
iterations; the slow scenes take 100 (formation_80_wheeled seed 1: fleet AUC 400 vs 100 +0.008%,
Q_net -0.02%), a quarter of the cost (docs/model.md §9).

  tyre_matrix.py QOCSIM ASSETS [--seeds 5] [--table FILE]   (exit 1 when a cell is off by > 5%)
"""
import argparse
import json
import pathlib
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

# (name, scene, overrides, asserted, the reference's iterations): the drive models compared on the fleet's own dynamics, so
# the safety layer is off (its stops are the same decision in every model but land on different
# bodies) and the matrix is the one measured before it (horizon 20 s). Collisions on
# formation_80_wheeled jam some seeds' fleets in pile-ups whose outcome differs between any two
# contact models (docs/performance.md), so that row is reported and the collision-free one
# asserted. The crossing is head-on by design: without its safety layer the fleet piles up in
# the middle, so it runs as shipped (barrier on) and is reported: the layer's stops and
# deadlock resolutions are the same rule in both models but land at different instants.
NO_SAFETY = ["robots.safety.mode=off"]
SCENES = [("formation_keeping_80_wheeled", "formation_keeping_80_wheeled", NO_SAFETY, True, 400),
          ("formation_80_wheeled, no collisions", "formation_80_wheeled",
           NO_SAFETY + ["robots.collisions=false", "simulation.horizon=20s",
                        "formation.assignment=bearing"], True, 100),
          ("formation_80_wheeled", "formation_80_wheeled",
           NO_SAFETY + ["simulation.horizon=20s", "formation.assignment=bearing"], False, 100),
          ("rendezvous_80_wheeled_slow", "rendezvous_80_wheeled_slow", NO_SAFETY, True, 100),
          ("crossing_16_wheeled, safety on", "crossing_16_wheeled", [], False, 400)]
METRICS = ["fleet_auc", "settling_time_mean_s", "q_net"]
TOLERANCE = 0.05
PERIOD_S = 0.01  # settling is found at the period samples: it is known to one period


def run(qocsim, scene, sets, model, seed, iterations, out):
    if (out / "metrics.json").exists():  # --keep: a finished run is not run again
        return json.loads((out / "metrics.json").read_text())["fleet"]
    extra = [a for s in sets for a in ("--set", s)]
    subprocess.run([qocsim, "run", str(scene), "--seed", str(seed), "--set", f"robots.model={model}",
                    "--set", f"simulation.solver_iterations={iterations}", *extra,
                    "--out", str(out)], check=True, capture_output=True)
    return json.loads((out / "metrics.json").read_text())["fleet"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("qocsim")
    p.add_argument("assets", type=pathlib.Path)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--table", type=pathlib.Path)
    p.add_argument("--keep", type=pathlib.Path, help="keep (and reuse) the runs in this directory")
    a = p.parse_args()
    jobs = []
    with tempfile.TemporaryDirectory() as scratch, ThreadPoolExecutor(2) as pool:
        tmp = a.keep or scratch
        for name, scene, sets, _, converged in SCENES:
            for seed in range(1, a.seeds + 1):
                for model, iterations in [("wheeled", converged), ("tyre", 10), ("wheeled", 10)]:
                    tag = re.sub(r"[^a-z0-9]+", "_", name.lower())  # one directory per row
                    out = pathlib.Path(tmp) / f"{tag}_{model}{iterations}_{seed}"
                    out.parent.mkdir(parents=True, exist_ok=True)
                    jobs.append(((name, model, iterations, seed), pool.submit(
                        run, a.qocsim, a.assets / "scenes" / f"{scene}.yaml", sets, model, seed,
                        iterations, out)))
        results = {key: job.result() for key, job in jobs}
    rows, bad = [], 0
    for scene, _, _, asserted, converged in SCENES:
        for metric in METRICS:
            for seed in range(1, a.seeds + 1):
                hinged = results[(scene, "wheeled", converged, seed)][metric]
                tyre = results[(scene, "tyre", 10, seed)][metric]
                default = results[(scene, "wheeled", 10, seed)][metric]
                if hinged is None or tyre is None or default is None:  # e.g. no robot settled
                    off = 0.0 if hinged is None and tyre is None else 1.0
                    bad += asserted and off > TOLERANCE
                    rows.append(f"| {scene} | {seed} | {metric} | {converged} | {hinged} | {tyre} | - | "
                                f"{default} |")
                    continue
                off = abs(tyre - hinged) / abs(hinged)
                if metric == "settling_time_mean_s" and abs(tyre - hinged) <= 2 * PERIOD_S:
                    off = 0.0  # within the resolution of the period samples
                bad += asserted and off > TOLERANCE
                rows.append(f"| {scene} | {seed} | {metric} | {converged} | {hinged:.5g} | {tyre:.5g} | "
                            f"{100 * (tyre / hinged - 1):+.1f}% | {default:.5g} "
                            f"({100 * (default / hinged - 1):+.1f}%) |")
    table = ("| scene | seed | metric | iterations | hinged, converged | tyre | tyre vs hinged | "
             "hinged, 10 iterations |\n|---|---|---|---|---|---|---|---|\n" + "\n".join(rows)
             + "\n")
    print(table)
    if a.table:
        a.table.write_text(table)
    print(f"{bad} asserted cells off by more than {TOLERANCE:.0%} (settling: or 2 periods)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
