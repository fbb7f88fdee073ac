#!/usr/bin/python3
"""The tyre model against the hinged-wheel model on every shipped wheeled scene, seeds 1-5: fleet
AUC, settling time and Q_net within 5%. The hinged model is run with the solver converged
(simulation.solver_iterations=100): at Bullet's default 10 iterations its chassis-hinge-wheel-
floor chain is compliant, and that, not the tyre model, is what differed (docs/model.md §9).

  tyre_matrix.py QOCSIM ASSETS [--seeds 5] [--table FILE]   (exit 1 when a cell is off by > 5%)
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

SCENES = ["formation_keeping_80_wheeled", "formation_80_wheeled", "rendezvous_80_wheeled_slow"]
METRICS = ["fleet_auc", "settling_time_mean_s", "q_net"]
TOLERANCE = 0.05


def run(qocsim, scene, model, seed, iterations, out):
    subprocess.run([qocsim, "run", str(scene), "--seed", str(seed), "--set", f"robots.model={model}",
                    "--set", f"simulation.solver_iterations={iterations}", "--out", str(out)],
                   check=True, capture_output=True)
    return json.loads((out / "metrics.json").read_text())["fleet"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("qocsim")
    p.add_argument("assets", type=pathlib.Path)
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--table", type=pathlib.Path)
    a = p.parse_args()
    jobs = []
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(2) as pool:
        for scene in SCENES:
            for seed in range(1, a.seeds + 1):
                for model, iterations in [("wheeled", 100), ("tyre", 10), ("wheeled", 10)]:
                    out = pathlib.Path(tmp) / f"{scene}_{model}{iterations}_{seed}"
                    jobs.append(((scene, model, iterations, seed), pool.submit(
                        run, a.qocsim, a.assets / "scenes" / f"{scene}.yaml", model, seed,
                        iterations, out)))
        results = {key: job.result() for key, job in jobs}
    rows, bad = [], 0
    for scene in SCENES:
        for metric in METRICS:
            for seed in range(1, a.seeds + 1):
                hinged = results[(scene, "wheeled", 100, seed)][metric]
                tyre = results[(scene, "tyre", 10, seed)][metric]
                default = results[(scene, "wheeled", 10, seed)][metric]
                off = abs(tyre - hinged) / abs(hinged)
                bad += off > TOLERANCE
                rows.append(f"| {scene} | {seed} | {metric} | {hinged:.5g} | {tyre:.5g} | "
                            f"{100 * (tyre / hinged - 1):+.1f}% | {default:.5g} "
                            f"({100 * (default / hinged - 1):+.1f}%) |")
    table = ("| scene | seed | metric | hinged, 100 iterations | tyre | tyre vs hinged | "
             "hinged, 10 iterations |\n|---|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n")
    print(table)
    if a.table:
        a.table.write_text(table)
    print(f"{bad} of {len(rows)} cells off by more than {TOLERANCE:.0%}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
