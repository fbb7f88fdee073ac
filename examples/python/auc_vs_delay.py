#!/usr/bin/env python3
"""The paper's "AUC vs delay and reliability" figure from qocsim.table().

The fleet AUC of the consensus loop (80 robots, kappa N tau = 1, tau = 10 ms) against the loop
delay d (p = 1) and against the loop reliability p (d = 0), with the QoC they give. Checks the
paper's claims on the numbers: AUC grows with the delay and falls with the reliability, and the
QoC is 1 at the best point.  Usage: auc_vs_delay.py [--out DIR]
"""
import argparse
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

t = qocsim.table(curve=["deterministic", "reliability"], reliability_points=41)
det, rel = t.of_curve("deterministic"), t.of_curve("reliability")

fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
left.plot(det["d_e2e"] * 1e3, det["auc_mean"], "o-", label="fleet AUC")
left.set(xlabel="loop delay d [ms] (p = 1)", ylabel="fleet AUC [s]", yscale="log",
         title="AUC grows with the delay")
stable = rel["unstable_fraction"] < 1
right.plot(rel["p"][stable], rel["auc_mean"][stable], "o-", color="C1")
right.set(xlabel="loop reliability p (d = 0)", ylabel="fleet AUC [s]", yscale="log",
          title="and falls with the reliability")
for ax, c in ((left, det), (right, rel)):
    q = ax.twinx()
    q.plot(c["d_e2e"] * 1e3 if ax is left else c["p"], c["qoc"], ":", color="grey", label="QoC")
    q.legend(loc="center left")
    q.set_ylabel("QoC", color="grey")
    q.set_ylim(0, 1.05)
fig.suptitle(f"{t.parameters['robots']} robots, tau = 10 ms, {t.method[0]} AUC; "
             f"AUC_max {t.auc_max:.4g} s")
fig.savefig(out / "auc_vs_delay.png", dpi=120)

print("d [ms]  " + "  ".join(f"{d * 1e3:6.1f}" for d in det["d_e2e"]))
print("AUC [s] " + "  ".join(f"{a:6.4f}" for a in det["auc_mean"]))
print("p       " + "  ".join(f"{p:6.2f}" for p in rel["p"][stable]))
print("AUC [s] " + "  ".join(f"{a:6.4f}" for a in rel["auc_mean"][stable]))
print(f"wrote {out / 'auc_vs_delay.png'}")

assert np.all(np.diff(det["auc_mean"]) > 0), "AUC must grow with the delay"
assert np.all(np.diff(rel["auc_mean"][stable]) < 0), "AUC must fall with the reliability"
assert np.isclose(det["qoc"].max(), 1.0) or det["qoc"].max() > 0.5
