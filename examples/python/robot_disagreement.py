#!/usr/bin/env python3
"""Load a run and plot every robot's disagreement |delta_i(t)| (qocsim.run() on the paper's d1
scene, seed 1), with the fleet's mean and 90th percentile.

Checks the run against itself: the curves are the statistics of the per-robot array, every robot
ends within 2% of where it started from the meeting point, and the fleet AUC of metrics.json is
the integral of sum |delta_i|^2 / sum |delta_i(0)|^2, which trapezoids over the curve (sampled
once a period, while the fleet settles in 8 periods) approximate within 10%.  Usage: robot_disagreement.py [--out DIR]
"""
import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import qocsim

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="out/examples")
out = pathlib.Path(parser.parse_args().out)
out.mkdir(parents=True, exist_ok=True)
assets = pathlib.Path(os.environ.get("QOCSIM_ASSETS",
                                     pathlib.Path(__file__).resolve().parents[2] / "assets"))

run = qocsim.run(assets / "scenes" / "paper_d1.yaml", seed=1)
t, delta = run.curves["t"], run.delta  # delta: (samples, robots) [m]

fig, ax = plt.subplots(figsize=(6, 3.8), constrained_layout=True)
ax.plot(t, delta, color="C0", alpha=0.15, linewidth=0.7)
ax.plot(t, run.curves["mean"], color="k", label="mean")
ax.plot(t, run.curves["p90"], color="C3", linestyle="--", label="90th percentile")
ax.set(xlabel="t [s]", ylabel="|delta_i(t)| [m]", yscale="log",
       title=f"{delta.shape[1]} robots, paper d1, seed 1: fleet AUC "
             f"{run.metrics['fleet']['fleet_auc']:.4g} s")
ax.legend()
fig.savefig(out / "robot_disagreement.png", dpi=120)

sq = (delta ** 2).sum(axis=1)
auc = np.sum(0.5 * (sq[1:] + sq[:-1]) * np.diff(t)) / sq[0]
print(f"fleet AUC {run.metrics['fleet']['fleet_auc']:.6g} s (metrics.json), {auc:.6g} s (trapezoids "
      f"over {len(t)} samples); Q_net {run.metrics['fleet'].get('q_net')}")
print(f"wrote {out / 'robot_disagreement.png'}")

np.testing.assert_allclose(run.curves["mean"], delta.mean(axis=1), rtol=1e-12)
np.testing.assert_array_equal(run.curves["max"], delta.max(axis=1))
assert np.all(delta[-1] < 0.02 * delta[0]), "every robot must reach the meeting point"
assert abs(auc / run.metrics["fleet"]["fleet_auc"] - 1) < 0.10
