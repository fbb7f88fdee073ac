#!/usr/bin/env python3
"""The QoC-table Monte-Carlo of docs/model.md §7 written plainly in numpy: the baseline that
`bench/compare_table.sh` times against `qocsim table` on the same work.

Same model as control/consensus.cc: complete graph, period tau, command computed from the last
received positions takes effect `delay` after the sample, hold on loss, one uniform per
robot-period deciding uplink (u < q_ul) and delivery (u < p), exact integrals of piecewise-linear
motion, x_C = final centroid. Vectorised over runs and robots (arrays of shape (runs, robots));
the loop is over periods. Random numbers come from numpy, so values agree with qocsim
statistically, not bit for bit.
"""
import argparse
import json
import math
import sys
import time

import numpy as np


def truncated_normal_cdf(d, mean, sigma, lo, hi):
    def phi(z):
        return 0.5 * math.erfc(-z / math.sqrt(2.0))
    if d < lo:
        return 0.0
    if d >= hi:
        return 1.0
    a, b = phi((lo - mean) / sigma), phi((hi - mean) / sigma)
    return (phi((d - mean) / sigma) - a) / (b - a)


def simulate_point(rng, runs, n, kappa, tau, horizon, delay, q_ul, p, square):
    """Mean AUC and mean energy over robots and runs for one table point."""
    y = rng.uniform(-square / 2, square / 2, size=(runs, n, 2))
    y -= y.mean(axis=1, keepdims=True)
    y0 = y.copy()
    h = y.copy()                       # x_hat at the edge
    c = np.zeros_like(y)               # command in effect
    s2 = np.zeros((runs, n))
    s1 = np.zeros((runs, n, 2))
    energy = np.zeros((runs, n))
    periods = int(round(horizon / tau))
    a = min(delay, tau)
    b = tau - a

    def advance(y, v, length):
        v2 = (v * v).sum(axis=2)
        s2[:] += (y * y).sum(axis=2) * length + (y * v).sum(axis=2) * length ** 2 + v2 * length ** 3 / 3
        s1[:] += y * length + v * (length ** 2 / 2)
        energy[:] += v2 * length
        return y + v * length

    lossless = q_ul >= 1.0 and p >= 1.0
    for _ in range(periods):
        if lossless:
            ul = delivered = None
            h = y.copy()
        else:
            u = rng.random((runs, n))
            ul = (u < q_ul)[:, :, None]
            delivered = (u < p)[:, :, None]
            h = np.where(ul, y, h)
        cmd = kappa * (h.sum(axis=1, keepdims=True) - n * h)
        y = advance(y, c, a)
        c = cmd if lossless else np.where(delivered, cmd, c)
        y = advance(y, c, b)
    m = y.mean(axis=1, keepdims=True)
    num = s2 - 2 * (m * s1).sum(axis=2) + (m * m).sum(axis=2) * horizon
    d0 = ((y0 - m) ** 2).sum(axis=2)
    with np.errstate(all="ignore"):
        auc = np.maximum(num, 0) / d0
    return float(auc.mean()), float(energy.mean())


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--robots", type=int, default=80)
    ap.add_argument("--kappa", type=float, default=1.25)
    ap.add_argument("--tau-ms", type=float, default=10.0)
    ap.add_argument("--horizon-s", type=float, default=2.0)
    ap.add_argument("--sigma-ms", type=float, default=1.0)
    ap.add_argument("--mean-ms", type=float, default=0.5)
    ap.add_argument("--delays", type=int, default=21, help="delay points 0..tau")
    ap.add_argument("--q", type=float, default=0.99, help="q_ul = q_dl")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    rng = np.random.default_rng(args.seed)
    tau = args.tau_ms * 1e-3
    rows = []
    start = time.perf_counter()
    for curve in ("deterministic", "stochastic"):
        for j in range(args.delays):
            d = tau * j / (args.delays - 1)
            if curve == "deterministic":
                q_ul, p = 1.0, 1.0
            else:
                f = truncated_normal_cdf(d, args.mean_ms * 1e-3, args.sigma_ms * 1e-3, 0.0, tau)
                q_ul, p = args.q, args.q * f * args.q
            with np.errstate(all="ignore"):
                auc, energy = simulate_point(rng, args.runs, args.robots, args.kappa, tau,
                                             args.horizon_s, d, q_ul, p, 20.0)
            rows.append({"curve": curve, "d_e2e_ms": d * 1e3, "p": p, "auc_mean": auc,
                         "energy_mean": energy})
    elapsed = time.perf_counter() - start
    if args.json:
        json.dump({"seconds": elapsed, "rows": rows}, sys.stdout, indent=1)
        print()
    else:
        for r in rows:
            print(f"{r['curve']:13s} d={r['d_e2e_ms']:5.2f} ms p={r['p']:.4f} auc={r['auc_mean']:.6g}")
        print(f"seconds {elapsed:.3f}")


if __name__ == "__main__":
    main()
