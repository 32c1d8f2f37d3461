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
    s.add_argument("--random-seed", type=int, default=1)
    s.add_argument("--seeds", type=int, default=0)
    s.add_argument("--seed-key", default="controller.initial.nominal_seed")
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

    def tell(done, total):
        now = time.monotonic() - start
        if done == total or now - last[0] >= 5.0:
            left = now * (total - done) / done
            print(f"sweep: points: {100.0 * done / total:3.0f}% ({left:.0f} s left, "
                  f"{now:.0f} s so far)", file=sys.stderr, flush=True)
            last[0] = now

    return tell


def _default_out(a):
    import cadapt

    name = cadapt.load_config(a.config[0] if a.config else None)["scenario"]["name"]
    return os.path.join("out", f"{name}-sweep", time.strftime("%Y%m%d-%H%M%S"))


def main(argv=None):
    a = _parser().parse_args(argv)
    import cadapt
    from . import _sweep

    try:
        if a.resume and (a.config or a.grid or a.random or a.set or a.controllers or a.seeds):
            raise ValueError(f"--resume: the study is the one in {a.out}/sweep.json; give only "
                             "--out, --workers and --quiet")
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
              f"--out {a.out}", file=sys.stderr)
        return 3
    except (ValueError, cadapt.ConfigError) as e:
        print(f"cadapt: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"cadapt: error: {e}", file=sys.stderr)
        return 4


if __name__ == "__main__":
    sys.exit(main())
