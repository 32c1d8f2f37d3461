#!/usr/bin/env python3
"""Benchmark of `cadapt sweep` (docs/performance.md, "Sweeps"); not a test: it prints medians.

    PYTHONPATH=build/python /usr/bin/python3 bench/sweep_bench.py build/cadapt [--reps 5]

16 twin runs of 10 s (plant.payload.mass 4 values x seeds 1-4, theta from a perturbed nominal):
  - the sweep on 1 and on 2 local worker threads (wall time; the speed-up);
  - the same 16 runs made one by one with `cadapt simulate --no-plots` (processes), and the sum
    of the sweep's own per-point wall_time column (the runs inside the sweep): the overhead of
    the sweep per point;
  - the same study through a Dask cluster on 127.0.0.1 (a scheduler and 2 workers, 1 thread
    each), if python3-distributed is installed.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

GRID = ["--grid", "plant.payload.mass=0,0.5,1,1.5", "--seeds", "4", "--set",
        "simulation.duration=10", "--set", "controller.initial.theta_from=nominal", "--no-plots",
        "--quiet"]


def timed(cmd, **kw):
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, **kw)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cli")
    ap.add_argument("--reps", type=int, default=5)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="cadapt-sweep-bench-")
    res = {k: [] for k in ("sweep_j1", "sweep_j2", "alone", "rows", "dask")}
    points = [(m, s) for m in ("0", "0.5", "1", "1.5") for s in range(1, 5)]
    try:
        for r in range(a.reps):
            for j in (1, 2):
                out = os.path.join(tmp, f"s{r}{j}")
                res[f"sweep_j{j}"].append(timed([a.cli, "sweep", *GRID, "-j", str(j), "--out", out]))
            with open(os.path.join(tmp, f"s{r}1", "sweep.csv")) as f:
                lines = f.read().splitlines()
            w = lines[0].split(",").index("wall_time")
            res["rows"].append(sum(float(l.split(",")[w]) for l in lines[1:]))
            t = 0.0
            for m, s in points:
                t += timed([a.cli, "simulate", "--no-plots", "--quiet", "--out",
                            os.path.join(tmp, f"one{r}-{m}-{s}"), "--set",
                            "simulation.duration=10", "--set",
                            "controller.initial.theta_from=nominal", "--set",
                            f"plant.payload.mass={m}", "--set",
                            f"controller.initial.nominal_seed={s}"])
            res["alone"].append(t)
        dask = shutil.which("dask")
        if dask:
            info = os.path.join(tmp, "scheduler.json")
            procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                       "--no-dashboard", "--scheduler-file", info],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
            while not os.path.exists(info) or not open(info).read().strip():
                time.sleep(0.05)
            address = json.load(open(info))["address"]
            for k in range(2):
                procs.append(subprocess.Popen(
                    [dask, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                     "--host", "127.0.0.1"], stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL))
            try:
                import distributed

                with distributed.Client(address) as c:
                    c.wait_for_workers(2, timeout=60)
                for r in range(a.reps):
                    res["dask"].append(timed(
                        [sys.executable, "-m", "cadapt", "sweep", *GRID, "--scheduler", address,
                         "--out", os.path.join(tmp, f"d{r}")]))
            finally:
                for p in procs:
                    p.terminate()
                for p in procs:
                    p.wait()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    med = {k: statistics.median(v) for k, v in res.items() if v}
    print(json.dumps({"medians_s": med, "reps": a.reps,
                      "speedup_2_over_1": med["sweep_j1"] / med["sweep_j2"],
                      "sweep_j1_over_alone": med["sweep_j1"] / med["alone"],
                      "sweep_j1_over_its_rows": med["sweep_j1"] / med["rows"],
                      "dask_over_sweep_j2": med["dask"] / med["sweep_j2"] if "dask" in med else None},
                     indent=2))


if __name__ == "__main__":
    main()
