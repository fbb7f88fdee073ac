#!/usr/bin/env python3
"""A sweep over the consensus gain kappa with qocsim.run(): the fleet AUC of the closed loop
on the paper's d1 scene (80 robots over the 5G slot plan), 5 seeds a gain, with 95% CIs.

Checks what the loop's stability says: the AUC falls as the gain rises while kappa N tau < 1
and the loop diverges well past it (kappa N tau = 2.5).  Usage: gain_sweep.py [--out DIR]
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

scene_path = assets / "scenes" / "paper_d1.yaml"
gains = [0.25, 0.5, 0.75, 1.0, 1.25, 3.125]  # kappa N tau = 0.2 ... 1, then 2.5
seeds = range(1, 6)
rows = []
for kappa in gains:
    scene = qocsim.load_scene(scene_path, {"controller.kappa": kappa,
                                           "scheduler.table_runs": 50})
    aucs, diverged = [], 0
    for seed in seeds:
        r = qocsim.run(scene, seed=seed, reference=False)
        fleet = r.metrics["fleet"]
        diverged += fleet["diverged"]
        aucs.append(np.nan if fleet["fleet_auc"] is None else fleet["fleet_auc"])
    aucs = np.array(aucs)
    ci = 1.96 * aucs.std(ddof=1) / np.sqrt(len(aucs))  # NaN when a seed diverged
    rows.append((kappa, aucs.mean(), ci, diverged))
    print(f"kappa {kappa:5.3f}  kappa N tau {kappa * 80 * 0.01:4.2f}  fleet AUC "
          f"{aucs.mean():.4g} +- {ci:.2g} s  diverged {diverged}/{len(aucs)}")

k, auc, ci, div = map(np.array, zip(*rows))
ok = div == 0
fig, ax = plt.subplots(figsize=(5.5, 3.6), constrained_layout=True)
ax.errorbar(k[ok] * 80 * 0.01, auc[ok], yerr=ci[ok], fmt="o-", capsize=3)
ax.set(xlabel="kappa N tau", ylabel="fleet AUC [s]", yscale="log",
       title=f"Paper d1 closed loop, {len(seeds)} seeds a gain (95% CIs)")
for kk, d in zip(k[~ok], div[~ok]):
    ax.annotate(f"kappa N tau = {kk * 80 * 0.01:g}: {d}/{len(seeds)} runs diverged",
                xy=(0.98, 0.95), xycoords="axes fraction", ha="right", va="top")
fig.savefig(out / "gain_sweep.png", dpi=120)
print(f"wrote {out / 'gain_sweep.png'}")

assert np.all(np.diff(auc[:5]) < 0), "AUC must fall with the gain below kappa N tau = 1"
assert div[-1] == len(seeds), "kappa N tau = 2.5 must diverge"
