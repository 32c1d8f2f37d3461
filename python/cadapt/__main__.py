"""python3 -m cadapt sweep ...: `cadapt sweep`'s options, the points run on local threads or,
with --scheduler tcp://HOST:PORT, as tasks of a Dask cluster (docs/sweep.md)."""

import argparse
import os
import sys
import time


def _parser():
    p = argparse.ArgumentParser(prog="python3 -m cadapt")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("sweep", help="run a study (docs/sweep.md)")
    s.add_argument("config", nargs="*")
    s.add_argument("--grid", "-g", action="append", default=[])
    s.add_argument("--random", "-r", action="append", default=[])
    s.add_argument("--samples", "-n", type=int, default=0)
    s.add_argument("--random-seed", type=int)  # None: not given (1)
    s.add_argument("--seeds", type=int, default=0)
    s.add_argument("--seed-key")  # None: not given (controller.initial.nominal_seed)
    s.add_argument("--controllers", "-c", default="")
    s.add_argument("--set", "-s", action="append", default=[])
    s.add_argument("--workers", "-j", type=int, default=0)
    s.add_argument("--out", "-o")
    s.add_argument("--resume", action="store_true")
    s.add_argument("--keep-runs", action="store_true")
    s.add_argument("--force", action="store_true")
    s.add_argument("--no-plots", action="store_true")
    s.add_argument("--quiet", "-q", action="store_true")
    s.add_argument("--scheduler", help="tcp://HOST:PORT of a Dask scheduler")
    return p


def _progress(quiet):
    if quiet:
        return None
    start = time.monotonic()
    last = [0.0]
    base = []  # the points done before this run (a resume's): not in the rate

    def tell(done, total):
        if not base:
            base.append(done - 1)
        now = time.monotonic() - start
        if done == total or now - last[0] >= 5.0:
            left = now * (total - done) / (done - base[0])
            print(f"sweep: points: {100.0 * done / total:3.0f}% ({left:.0f} s left, "
                  f"{now:.0f} s so far)", file=sys.stderr, flush=True)
            last[0] = now

    return tell


def _default_out(a):
    """`cadapt sweep`'s default folder: out/<scenario.name>-sweep/<date-time>[-2, -3, …] of
    every configuration file and --set (the library's rule, default_sweep_folder)."""
    from . import _cadapt

    paths = [os.path.abspath(p) for p in a.config]
    definition = _cadapt._sweep_plan(paths, list(a.set), [], [], 0, 1, 0, a.seed_key, [], False,
                                     False)[0]
    return _cadapt._sweep_default_out(definition)


def main(argv=None):
    a = _parser().parse_args(argv)
    import cadapt
    from . import _sweep

    out = a.out
    try:
        if a.resume and (a.config or a.grid or a.random or a.set or a.controllers or a.seeds
                         or a.samples or a.keep_runs or a.force or a.random_seed is not None
                         or a.seed_key is not None):
            raise ValueError(f"--resume: the study is the one in {a.out}/sweep.json (its "
                             "--random-seed, --seed-key and --force too); give only --out, "
                             "--workers, --no-plots and --quiet")
        if a.random_seed is None:
            a.random_seed = 1
        if a.seed_key is None:
            a.seed_key = "controller.initial.nominal_seed"
        out = a.out or (None if a.resume else _default_out(a))
        client = None
        if a.scheduler:
            from distributed import Client

            client = Client(a.scheduler)
        plan = {} if a.resume else dict(
            grid_options=a.grid, random_options=a.random, set_options=a.set,
            samples=a.samples, seeds=a.seeds,
            controllers=[c for c in a.controllers.split(",") if c], random_seed=a.random_seed,
            seed_key=a.seed_key, keep_runs=a.keep_runs, force=a.force)
        config = list(a.config) if a.config else None
        table = _sweep.sweep(config, client=client, out=out, workers=a.workers, resume=a.resume,
                             plots=not a.no_plots, progress=_progress(a.quiet),
                             **plan)
        if not a.quiet:
            statuses = list(table["status"]) if table else []
            stopped = sum(1 for s in statuses if s != "completed")
            where = f"Dask scheduler {a.scheduler}" if a.scheduler else "local threads"
            print(f"cadapt sweep: {table.rows} point(s) on {where}; {stopped} stopped early")
            print(f"results: {out} (sweep.csv, sweep.json)")
        if client is not None:
            client.close()
        return 0
    except KeyboardInterrupt:
        print(f"cadapt sweep: interrupted; continue with: python3 -m cadapt sweep --resume "
              f"--out {out}", file=sys.stderr)
        return 3
    except (ValueError, cadapt.ConfigError) as e:
        print(f"cadapt: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"cadapt: error: {e}", file=sys.stderr)
        return 4


if __name__ == "__main__":
    sys.exit(main())
