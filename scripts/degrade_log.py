#!/usr/bin/env python3
"""Makes a "real" log of a cadapt run: what a logger beside a real arm would record.

Reads a log.csv of `cadapt simulate` (the plant's true state q, dq and the applied torque tau,
one row per 1 kHz control period) and writes t, q1..qn, dq1..dqn, tau1..taun as a logger reading
the robot's state over its own clock would (docs/identification.md, "A synthetic real log"):

- the samples stay on the robot's grid, but each stamp is the logger's: the sample's time plus a
  uniform jitter of +-JITTER;
- single samples are missed with probability SKIP, and about every GAP_EVERY seconds a gap of 5 to
  9 periods is missed in a row;
- after a row, with probability STALE, the logger re-reads the same sample (a row repeating the
  previous one in every value, stamped between the two reads), and with probability STALE_GROUP
  one group (q, dq or tau) of a row is the previous row's;
- the velocity gets white noise of VELOCITY_NOISE rad/s, the torque a per-joint offset drawn
  uniformly from +-OFFSET N m and white noise of TORQUE_NOISE N m;
- values are written with 9 significant digits.

Every draw comes from one numpy Generator seeded by --seed: the same arguments give the same file.
"""

import argparse
import csv
import json

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("log")
    ap.add_argument("out")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jitter", type=float, default=0.3e-3)
    ap.add_argument("--skip", type=float, default=0.02)
    ap.add_argument("--gap-every", type=float, default=2.0)
    ap.add_argument("--stale", type=float, default=0.05)
    ap.add_argument("--stale-group", type=float, default=0.006)
    ap.add_argument("--velocity-noise", type=float, default=0.007)
    ap.add_argument("--offset", type=float, default=0.5)
    ap.add_argument("--torque-noise", type=float, default=0.05)
    ap.add_argument("--truth", help="also write the truth here (JSON: each row's sample index on "
                    "the robot's clock, the torque offsets)")
    ap.add_argument("--columns", default="q,dq,tau",
                    help="the log's position, velocity and torque column prefixes")
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    with open(a.log) as f:
        reader = csv.reader(f)
        header = next(reader)
        data = np.array([[float(x) for x in row] for row in reader if row])
    col = {name: i for i, name in enumerate(header)}
    pq, pdq, ptau = a.columns.split(",")
    n = 1
    while f"{ptau}{n + 1}" in col:
        n += 1
    t = data[:, col["t"]]
    q = data[:, [col[f"{pq}{i}"] for i in range(1, n + 1)]]
    dq = data[:, [col[f"{pdq}{i}"] for i in range(1, n + 1)]]
    tau = data[:, [col[f"{ptau}{i}"] for i in range(1, n + 1)]]
    K = len(t)
    T = (t[-1] - t[0]) / (K - 1)
    dq = dq + a.velocity_noise * rng.standard_normal(dq.shape)
    offsets = rng.uniform(-a.offset, a.offset, n)
    tau = tau + offsets + a.torque_noise * rng.standard_normal(tau.shape)
    keep = rng.random(K) >= a.skip
    keep[0] = True
    k = 0
    while True:  # gaps of 5 to 9 periods
        k += int(rng.exponential(a.gap_every / T)) + 1
        if k >= K - 10:
            break
        keep[k:k + int(rng.integers(4, 9))] = False
    rows = []
    stamps = t + rng.uniform(-a.jitter, a.jitter, K)
    prev = None
    for k in np.flatnonzero(keep):
        values = [q[k].copy(), dq[k].copy(), tau[k].copy()]
        if prev is not None and rng.random() < a.stale_group:
            g = int(rng.integers(0, 3))
            values[g] = prev[1][g].copy()
        stamp = stamps[k]
        if prev is not None and rng.random() < a.stale:
            rows.append((0.5 * (prev[0] + stamp), prev[1], prev[2]))  # a re-read of it
        prev = (stamp, values, k)
        rows.append(prev)
    with open(a.out, "w") as f:
        f.write(",".join(["t"] + [f"{g}{i}" for g in ("q", "dq", "tau")
                                  for i in range(1, n + 1)]) + "\n")
        for stamp, values, _ in rows:
            f.write(",".join([f"{stamp:.9g}"] + [f"{x:.9g}" for v in values for x in v]) + "\n")


    if a.truth:
        with open(a.truth, "w") as f:
            json.dump({"sample": [int(k) for _, _, k in rows], "offsets": offsets.tolist()}, f)


if __name__ == "__main__":
    main()
