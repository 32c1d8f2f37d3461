"""Whole runs from Python: configurations as dicts, simulate(), compare()."""

import math
import os
import sys

from . import _cadapt
from ._table import Table

# NumPy, json and tempfile are imported when first needed (a run's log or metrics, compare()):
# `import cadapt` then costs the extension alone (NumPy's import is ~120 ms here, docs/python.md
# "Speed"), which a short script that runs and writes a folder would otherwise pay.


def _quoted(text):
    import json

    return json.dumps(text)  # a JSON string is a YAML double-quoted scalar


def _yaml_value(value, key):
    """A Python value (numbers, strings, lists, NumPy arrays, dicts) as YAML flow text."""
    np = sys.modules.get("numpy")  # not imported: value is no NumPy object
    if np is not None and isinstance(value, np.ndarray):
        value = value.tolist()
    elif np is not None and isinstance(value, np.generic):
        value = value.item()
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
        return repr(value)  # shortest round trip
    if isinstance(value, str):
        return _quoted(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_value(v, key) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_quoted(str(k))}: {_yaml_value(v, key)}"
                               for k, v in value.items()) + "}"
    raise ValueError(f"{key}: cannot be written as a configuration value: {value!r}")


def _path(value, name, expected="a file name"):
    """``value`` (str, bytes or os.PathLike) as a str path; ValueError naming ``name`` if it is
    empty or has a NUL character (which the system would take as the end of the name, opening
    another file)."""
    path = os.fspath(value)
    if isinstance(path, bytes):
        path = os.fsdecode(path)
    if not path:
        raise ValueError(f"{name}: expected {expected}, got ''")
    if "\0" in path:
        raise ValueError(f"{name}: {path!r} has a NUL character; expected {expected} without one")
    return path


def _flatten(d, prefix, out):
    for k, v in d.items():
        if not isinstance(k, str):
            raise ValueError(f"config: keys must be strings, got {k!r}")
        key = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            _flatten(v, key, out)
        else:
            out.append(f"{key}={_yaml_value(v, key)}")


def _source(config, overrides):
    """(path, overrides as key=value) of a configuration and its overrides.

    A dict configuration becomes overrides of the defaults (so its errors read as the command
    line's --set errors do, key named)."""
    path = ""
    sets = []
    if config is None:
        pass
    elif isinstance(config, (str, bytes, os.PathLike)):
        path = _path(config, "config")
    elif isinstance(config, dict):
        _flatten(config, "", sets)
    else:
        raise ValueError(f"config: expected a path, a dict or None, got {type(config).__name__}")
    if overrides is not None:
        if not isinstance(overrides, dict):
            raise ValueError(f"overrides: expected a dict {{'key': value}}, got {type(overrides).__name__}")
        _flatten(overrides, "", sets)
    return path, sets


class SimulationResult:
    """What simulate() returns.

    Attributes:
        status: "completed", or "stopped" if the run ended early.
        stop_reason: why it stopped (metrics.json's stop_reason: a supervisor reason such as
            "tracking_error", "diverged", "interrupted"), None if completed.
        safety: the supervisor's trip, None if it did not trip: a dict with reason (as
            stop_reason), time [s], joint (1-based; None if not joint-specific) and value (the
            offending value [SI]), metrics.json's safety_* keys.
        metrics: the dict of metrics.json.
        log: dict of NumPy arrays keyed by log.csv's column names ("t", "q1", "tau2", ...), one
            value per logged control period (full precision; log.csv has 10 digits).
        config: the resolved configuration as a dict.
        folder: the results folder (None unless simulate() was given out).
    """

    def __init__(self, raw):
        self.status = raw["status"]
        self.stop_reason = raw["stop_reason"]
        self.safety = raw["safety"]
        self._metrics_json = raw["metrics_json"]
        self._metrics = None
        self._columns, self._buffer = raw["log"]
        self._log = None
        self.config = raw["config"]
        self.folder = raw["folder"]
        self.figures_message = raw["figures_message"]

    @property
    def metrics(self):
        """The dict of metrics.json (parsed on first access)."""
        if self._metrics is None:
            import json

            self._metrics = json.loads(self._metrics_json)
        return self._metrics

    @property
    def log(self):
        """dict of NumPy arrays keyed by log.csv's column names (views of the run's buffer,
        made on first access)."""
        if self._log is None:
            import numpy as np

            data = np.asarray(self._buffer)  # (columns, rows), no copy
            self._log = {name: data[i] for i, name in enumerate(self._columns)}
        return self._log

    def __repr__(self):
        n = len(self.log.get("t", ()))
        return f"<cadapt.SimulationResult {self.status}, {n} log rows>"


def simulate(config=None, overrides=None, out=None, plots=False, trajectory=None, force=False):
    """Runs the closed loop of a configuration, as ``cadapt simulate`` does.

    Args:
        config: path to a YAML file, a dict (nested as the file, or dotted keys) or None (the
            built-in paper experiment).
        overrides: dict {"key": value} applied after config, e.g. {"simulation.duration": 10}.
        out: results folder (config.yaml, log.csv, metrics.json, figures/ with plots=True);
            None: nothing is written.
        plots: render figures/ with gnuplot (only with out).
        trajectory: a cadapt.Trajectory (e.g. a Python subclass) instead of the configured one.
        force: replace the contents of a non-empty out.

    Returns:
        SimulationResult (status, metrics, log, config, folder).

    Raises:
        cadapt.ConfigError (a ValueError): bad configuration, with the command line's message.
        ValueError: a results folder that cannot be used, a trajectory of the wrong size.
        KeyboardInterrupt: Ctrl-C; the run stops at its next period as on SIGINT (a folder
            given by out is written, status "stopped").

    The GIL is released while the run goes on (other Python threads run meanwhile).
    """
    path, sets = _source(config, overrides)
    if out is not None:
        out = _path(out, "out", "a folder name")
    if trajectory is not None and not isinstance(trajectory, _cadapt.Trajectory):
        raise ValueError(f"trajectory: expected a cadapt.Trajectory, got {type(trajectory).__name__}")
    raw = _cadapt._simulate(path, sets, out or "", bool(force), bool(plots), trajectory)
    return SimulationResult(raw)


class ComparisonResult:
    """What compare() returns: scenario, controllers, frictions, runs (a list of dicts with
    friction, controller, outcome, metrics, error, folder), summary_csv, summary_markdown,
    folder (None if compare() was not given out), and the table: ``table`` (a cadapt.Table:
    summary.csv's columns as NumPy arrays, one row per run, NaN where a value does not apply),
    also reached as ``result["tail_rms_err1_mrad"]``, ``result.keys()``, ``result.to_markdown()``."""

    def __init__(self, raw, keep_folder):
        import json

        self.scenario = raw["scenario"]
        self.controllers = raw["controllers"]
        self.frictions = raw["frictions"]
        self.runs = []
        for r in raw["runs"]:
            r = dict(r)
            text = r.pop("metrics_json")
            r["metrics"] = json.loads(text) if text is not None else None
            if not keep_folder:
                r["folder"] = None
            self.runs.append(r)
        self.summary_csv = raw["summary_csv"]
        self.summary_markdown = raw["summary_markdown"]
        self.folder = raw["folder"] if keep_folder else None
        self.table = Table.from_csv(self.summary_csv, text_columns=("friction", "controller",
                                                                    "status"))

    def __getitem__(self, column):
        return self.table[column]

    def keys(self):
        return self.table.keys()

    def to_markdown(self):
        """The table of every column (summary_markdown is the grouped table people read)."""
        return self.table.to_markdown()

    def __repr__(self):
        return f"<cadapt.ComparisonResult '{self.scenario}': {len(self.runs)} runs>"


def compare(config=None, overrides=None, controllers=None, frictions=None, out=None,
            plots=False, run_plots=False, jobs=0, force=False):
    """Every controller on the same scenario, as ``cadapt compare`` does (in parallel).

    Args:
        config, overrides: as simulate().
        controllers: list of controller.type names (None: all, the paper's first).
        frictions: list of plant.friction.model names, one table each (None: the config's).
        out: results folder; None: a temporary folder, removed afterwards.
        plots: render the overlay figures; run_plots: also each run's figures.
        jobs: worker threads (0: the number of cores).

    Returns:
        ComparisonResult. Raises as simulate() does.
    """
    path, sets = _source(config, overrides)
    controllers = list(controllers or [])
    frictions = list(frictions or [])
    if out is not None:
        out = _path(out, "out", "a folder name")
        raw = _cadapt._compare(path, sets, controllers, frictions, out, bool(force), bool(plots),
                               bool(run_plots), int(jobs))
        return ComparisonResult(raw, True)
    import tempfile

    with tempfile.TemporaryDirectory(prefix="cadapt-compare-") as tmp:
        raw = _cadapt._compare(path, sets, controllers, frictions, os.path.join(tmp, "compare"),
                               False, bool(plots), bool(run_plots), int(jobs))
        return ComparisonResult(raw, False)


def load_config(config=None, overrides=None):
    """The resolved configuration (dict) of config and overrides (as simulate() takes them):
    every key, the per-joint ones derived from the robot. Raises cadapt.ConfigError."""
    return _cadapt._config(*_source(config, overrides))


def default_config():
    """The built-in configuration (the paper experiment) as a dict, resolved."""
    return _cadapt._config("", [])


def config_keys():
    """Every configuration key (the table of ``cadapt config --keys``): a list of dicts with
    path, type, choices, unit, size and doc."""
    return _cadapt._config_keys()


def build_scenario(config=None, overrides=None):
    """Every object of a run (model, friction, trajectory, controller, plant, sensors,
    settings, config), built as simulate() builds them, to step in a loop of your own."""
    return _cadapt._build_scenario(*_source(config, overrides))


def make_controller(config=None, overrides=None):
    """The controller of a configuration (controller.type and its gains, for its robot)."""
    return build_scenario(config, overrides).controller


def _with(overrides, extra):
    merged = dict(overrides or {})
    merged.update({k: v for k, v in extra.items() if v is not None})
    return merged


def make_friction(model=None, config=None, overrides=None):
    """The friction truth model of a configuration, as its plant gets it: ``model`` (a
    plant.friction.model name: none | paper | stribeck | lugre | sigmoid; None: the
    configuration's) with the configuration's coefficients (plant.friction.*, derived from the
    robot) and time variation. Raises cadapt.ConfigError for an unknown name."""
    if model is not None and not isinstance(model, str):
        raise ValueError(f"model: expected a plant.friction.model name, got {type(model).__name__}")
    sets = _with(overrides, {"plant.friction.model": model})
    return build_scenario(config, sets).friction


def make_plant(config=None, overrides=None, backend=None, friction=None):
    """The plant of a configuration (a SimulatedPlant, or a MujocoPlant for backend "mujoco"),
    with its robot, torque limits and friction truth model; ``backend`` (analytic | mujoco) and
    ``friction`` (a plant.friction.model name) override the configuration's."""
    for name, value in (("backend", backend), ("friction", friction)):
        if value is not None and not isinstance(value, str):
            raise ValueError(f"{name}: expected a name, got {type(value).__name__}")
    sets = _with(overrides, {"plant.backend": backend, "plant.friction.model": friction})
    return build_scenario(config, sets).plant
