#!/usr/bin/env python3
"""The outside reference of bench/verify_bench.sh: the same forward-Euler period as ftc's
batched engine (core/src/batch.cc), written with numpy over a batch of B independent runs of
the paper's example (N = 5, edges 1-3 1-4 1-5 2-5, b_1 = b_2 = 1, the autonomous laws of
Theorems 3 and 4 with p = 1.5, q = 3, k = 1/2, gains of `ftc design`), settling meters
in-stream. Prints agent-steps per second for each B given.

Usage: numpy_batch.py GAINS_JSON B [B ...]   (GAINS_JSON: a summary.json of ftc simulate)
"""
import json
import sys
import time

import numpy as np

H = 1e-5
EDGES = [(1, 3), (1, 4), (1, 5), (2, 5)]
B_LINK = np.array([1.0, 1.0, 0.0, 0.0, 0.0])[:, None]


def psi(a, alpha, beta):
    # (alpha a^1.5 + beta a^3)^(1/2)
    return np.sqrt(alpha * a * np.sqrt(a) + beta * a * a * a)


def run(gains, lanes, periods):
    n = 5
    A = np.zeros((n, n))
    for i, j in EDGES:
        A[i - 1, j - 1] = A[j - 1, i - 1] = 1.0
    D = (A.sum(axis=1)[:, None] + B_LINK)
    kx, kv, zv = gains["kappa_x"], gains["kappa_v"], gains["zeta_v"]
    c1, g2, zeta = gains["c1"], gains["G2"], 5.0
    rng = np.random.default_rng(3)
    x, xh, vh = (rng.uniform(-20, 20, (n, lanes)) for _ in range(3))
    v = np.zeros((n, lanes))
    x0 = np.full(lanes, -1.0)
    v0 = np.zeros(lanes)
    phase = rng.uniform(0, 2 * np.pi, (n, lanes))
    amp, quad = np.cos(phase), np.sin(phase)
    last = np.full((3, lanes), -1)
    t0 = time.perf_counter()
    for k in range(periods):
        t = k * H
        u0 = 4.0 * np.cos(2.0 * t)
        sx = A @ xh + B_LINK * x0
        sv = A @ vh + B_LINK * v0
        e1 = sx - D * xh
        e2 = sv - D * vh
        xn = xh + H * (vh + kx * psi(np.abs(e1), 1.0, 2.0) * np.sign(e1))
        vn = vh + H * (kv * (psi(np.abs(e2), 1.0, 2.0) + zv) * np.sign(e2))
        ex, ev = x - xh, v - vh
        y = ev * np.abs(ev) + c1 * (0.25 * ex + 4.0 * ex ** 3)
        sg = ev + np.sign(y) * np.sqrt(np.abs(y))
        u = -(g2 * psi(np.abs(sg), 0.25, 4.0) + 0.5 * c1 * (0.25 + 12.0 * ex * ex) + zeta) * np.sign(sg)
        errs = (np.abs(vh - v0).max(axis=0), np.abs(xh - x0).max(axis=0),
                np.maximum(np.abs(x - x0), np.abs(v - v0)).max(axis=0))
        for m in range(3):
            last[m] = np.where(errs[m] > 1e-3, k, last[m])
        th = 40.0 * t + 0.1 * np.arange(1, n + 1)[:, None]
        delta = amp * np.sin(th) + quad * np.cos(th)
        x0, v0 = x0 + H * v0, v0 + H * u0
        x, v = x + H * v, v + H * (u + delta)
        xh, vh = xn, vn
    secs = time.perf_counter() - t0
    return lanes * n * periods / secs


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        gains = json.load(f)["gains"]
    for b in map(int, sys.argv[2:]):
        periods = max(50, int(2e7 / (5 * b)))
        print("numpy     %-7d %-8d %16.3e" % (b, 1, run(gains, b, periods)))


if __name__ == "__main__":
    main()
