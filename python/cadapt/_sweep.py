"""Sweeps: cadapt.sweep() on local threads or a Dask cluster (docs/sweep.md)."""

import os

from . import _cadapt
from ._runs import _path, _source, _yaml_value
from ._table import Table

_TEXT_COLUMNS = ("controller", "status", "stop_reason", "safety_reason")


def _grid_options(grid):
    if grid is None:
        return []
    if not isinstance(grid, dict):
        raise ValueError(f"grid: expected a dict {{'key': [values]}}, got {type(grid).__name__}")
    out = []
    for key, values in grid.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise ValueError(f"grid: {key}: expected a list of values, got {values!r}")
        out.append(f"{key}=" + ",".join(_yaml_value(v, key) for v in values))
    return out


def _random_options(random):
    if random is None:
        return []
    if not isinstance(random, dict):
        raise ValueError("random: expected a dict {'key': ('uniform', a, b)}, got "
                         f"{type(random).__name__}")
    out = []
    for key, dist in random.items():
        if isinstance(dist, str):
            out.append(f"{key}={dist}")
            continue
        if not isinstance(dist, (tuple, list)) or len(dist) != 3:
            raise ValueError(f"random: {key}: expected (distribution, a, b), got {dist!r}")
        name, a, b = dist
        out.append(f"{key}={name}({float(a)!r},{float(b)!r})")
    return out


def plan(config=None, grid=None, random=None, samples=None, seeds=0, controllers=None,
         overrides=None, random_seed=1, seed_key="controller.initial.nominal_seed",
         keep_runs=False, force=False, grid_options=(), random_options=(), set_options=()):
    """(sweep.json text, sweep.csv header, points) of a study; raises cadapt.ConfigError (a
    ValueError naming the key) for bad input, before anything runs."""
    paths = []
    if isinstance(config, (list, tuple)):
        paths = [os.path.abspath(_path(p, "config")) for p in config]
        path, sets = _source(None, overrides)
    else:
        path, sets = _source(config, overrides)
        if path:
            paths = [os.path.abspath(path)]
    sets = sets + list(set_options)
    grids = _grid_options(grid) + list(grid_options)
    randoms = _random_options(random) + list(random_options)
    if samples is None:
        samples = 0 if not randoms else 10
    if isinstance(controllers, str):
        controllers = controllers.split(",")
    return _cadapt._sweep_plan(paths, sets, grids, randoms, int(samples), int(random_seed),
                               int(seeds), str(seed_key), list(controllers or []),
                               bool(keep_runs), bool(force))


def _run_point(definition, index):
    """One point on a Dask worker: (index, its row of sweep.csv)."""
    return index, _cadapt._sweep_point(definition, index)


def _read(path):
    with open(path, encoding="utf-8", newline="") as f:
        return f.read()


def _distributed(definition, header, points, folder, resume, client, progress):
    """Runs the points without a row on `client`'s workers, each row appended to sweep.csv as
    it comes back; sweep.csv sorted by point at the end. Returns whether it finished."""
    from distributed import as_completed

    csv = os.path.join(folder, "sweep.csv")
    if not resume:
        os.makedirs(folder, exist_ok=True)
        if os.listdir(folder):
            raise ValueError(f"out: {folder}: not empty (continue a stopped study with "
                             "resume=True, or choose another folder)")
    with _FolderLock(folder):
        return _distributed_locked(definition, header, points, folder, resume, client, progress,
                                   csv, as_completed)


class _FolderLock:
    """The study's folder held by one process, as `cadapt sweep` holds it (an exclusive flock
    on FOLDER/.sweep.lock): a second process on the same study is refused."""

    def __init__(self, folder):
        self.folder = folder
        self.f = None

    def __enter__(self):
        import fcntl

        self.f = open(os.path.join(self.folder, ".sweep.lock"), "a")
        try:
            fcntl.flock(self.f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.f.close()
            raise ValueError(f"out: {self.folder}: another cadapt sweep is running this study") \
                from None
        return self

    def __exit__(self, *exc):
        self.f.close()
        return False


def _distributed_locked(definition, header, points, folder, resume, client, progress, csv,
                        as_completed):
    if resume:
        rows = _cadapt._sweep_rows(_read(csv), header, points) if os.path.exists(csv) \
            else [""] * points
        _cadapt._sweep_write_sorted(folder, header, rows)
    else:
        with open(os.path.join(folder, "sweep.json"), "w", encoding="utf-8") as f:
            f.write(definition)
        with open(csv, "w", encoding="utf-8") as f:
            f.write(header + "\n")
        rows = [""] * points
    todo = [i for i in range(points) if not rows[i]]
    done = points - len(todo)
    # One task per point: the definition (a few kB of text) and the index travel in the task
    # itself, so the scheduler can rerun any task whatever workers were lost; the row comes back.
    futures = client.map(_run_point, [definition] * len(todo), todo, pure=False)
    try:
        with open(csv, "a", encoding="utf-8") as f:
            for future in as_completed(futures):
                i, row = future.result()
                if rows[i]:
                    continue  # a point once: a rerun of a lost worker's task is the same row
                rows[i] = row
                f.write(row + "\n")
                f.flush()
                done += 1
                if progress:
                    progress(done, points)
    except BaseException:
        client.cancel(futures)
        raise
    _cadapt._sweep_write_sorted(folder, header, rows)
    return True


def sweep(config=None, grid=None, random=None, samples=None, seeds=0, controllers=None,
          client=None, out=None, overrides=None, workers=0, resume=False, keep_runs=False,
          plots=False, random_seed=1, seed_key="controller.initial.nominal_seed", force=False,
          progress=None, **options):
    """A study, as ``cadapt sweep`` runs it: every point an ordinary run of the pipeline.

    Args:
        config: a configuration file, a list of them (read in order), a dict (overrides of the
            defaults) or None (the built-in configuration).
        grid: {key: [values]}: the Cartesian product of the grids is run.
        random: {key: (distribution, a, b)} with distribution "uniform" (a < b), "normal"
            (mean a, standard deviation b > 0) or "log_uniform" (0 < a < b), or the command
            line's text "uniform(0.5,2)"; drawn `samples` times (default 10), seeded by
            random_seed.
        seeds: run each point with seeds 1..seeds of seed_key.
        controllers: controller.type names (or "type+law"), one point each.
        client: a distributed.Client: each point is a task on its workers (docs/sweep.md);
            None: local threads (workers, default the number of cores).
        out: the study's folder (sweep.csv, sweep.json, figures/ with plots); None: a
            temporary folder, removed afterwards. resume: continue the study in `out`.
        progress: called (points done, points) after each point (with a client).
        options: the command line's text: grid_options, random_options, set_options (lists
            of "KEY=..." as --grid, --random, --set take them).

    Returns:
        cadapt.Table: sweep.csv's columns as NumPy arrays (text columns as str), one row per
        point in point order. Raises cadapt.ConfigError for bad input before anything runs,
        KeyboardInterrupt on Ctrl-C (the rows done are kept in `out`'s sweep.csv; resume=True
        continues).
    """
    if keep_runs and client is not None:
        raise ValueError("keep_runs: not with a client (the run folders would be on the workers)")
    if resume:
        if out is None:
            raise ValueError("resume: give out=, the folder of the study to continue")
        folder = _path(out, "out", "a folder name")
        definition = _read(os.path.join(folder, "sweep.json"))
        header, points = None, None
    else:
        definition, header, points = plan(config, grid, random, samples, seeds, controllers,
                                          overrides, random_seed, seed_key, keep_runs, force,
                                          **options)
    import tempfile

    tmp = None
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix="cadapt-sweep-")
        folder = os.path.join(tmp.name, "sweep")
    else:
        folder = _path(out, "out", "a folder name")
    try:
        if client is None:
            r = _cadapt._sweep_run(definition, folder, bool(resume), int(workers), bool(plots))
            if r["interrupted"]:
                raise KeyboardInterrupt
        else:
            if header is None:  # resume: the header and size of sweep.json's study
                header, points = _cadapt._sweep_header(definition, True)
            _distributed(definition, header, points, folder, resume, client, progress)
            if plots:
                _cadapt._sweep_figures(folder, definition)
        return Table.from_csv(_read(os.path.join(folder, "sweep.csv")), _TEXT_COLUMNS)
    finally:
        if tmp is not None:
            tmp.cleanup()
