"""Offline identification from Python: identify()."""

import math
import os

from . import _cadapt
from ._runs import SimulationResult, _path, _source

# The arrays of identified.json that become NumPy arrays (null: NaN, not identifiable).
_ARRAYS = ("estimates", "rel_std", "theta", "theta_std", "fc", "fc_std", "fc_pos", "fc_pos_std",
           "fc_neg", "fc_neg_std", "fv", "fv_std", "singular_values", "joint_sigma",
           "residual_rms", "validation_rms", "validation_torque_rms", "torque_rms", "tau_offset",
           "tau_offset_std")
_FEASIBLE_ARRAYS = ("estimates", "theta", "fc", "fc_pos", "fc_neg", "fv", "residual_rms",
                    "ls_residual_rms", "min_eigenvalue", "ls_min_eigenvalue", "standard",
                    "margin", "tau_offset")


def _numbers(values):
    import numpy as np

    return np.array([math.nan if v is None else v for v in values], dtype=np.float64)


def _log_argument(log, name):
    """A log as _cadapt takes it: a path (str), or (name, columns, buffer) of a run in memory."""
    if isinstance(log, SimulationResult):
        return (f"{name} (a SimulationResult)", list(log._columns), log._buffer)
    if isinstance(log, (str, bytes, os.PathLike)):
        return _path(log, name)
    raise ValueError(f"{name}: expected a path to a log.csv or a cadapt.SimulationResult, got "
                     f"{type(log).__name__}")


def _choice(value, name, choices):
    if value not in choices:
        raise ValueError(f"{name} {value!r}: expected " + " or ".join(choices))
    return value


def _number(value, name, minimum=None, positive=False):
    """A finite float (>= minimum, > 0 if positive); ValueError naming `name` otherwise."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(x) or (minimum is not None and x < minimum) or (positive and x <= 0):
        bound = " > 0" if positive else f" >= {minimum:g}" if minimum is not None else ""
        raise ValueError(f"{name} {value!r}: expected a finite number{bound}")
    return x


def _out(out):
    if out is None:
        return ""
    return _path(out, "out", "a folder name")


class IdentificationResult:
    """What identify() returns: identified.json as attributes.

    Shapes: p = the model's base parameters, n = joints, u = the unknowns (p + 2 n, or p + 3 n
    with asymmetric=True); arrays are float64, NaN where a value is not identifiable.

    Attributes:
        log, validation_log: the logs as given (a path, or "log (a SimulationResult)");
            signals: the columns read ("qm, d(qm), tau"); model: the model's name; lambda_f
            [rad/s], tanh_slope [s/rad], asymmetric_coulomb, unknowns (u): the settings.
        names: the u unknowns' names (the model's base parameters, then "fc1", ..., "fv1", ...;
            "fc_pos1", ..., "fc_neg1", ... with asymmetric=True).
        estimates (u,), rel_std (u,), excited (list of u bool): every unknown in that order.
        theta, theta_std (p,): base parameters and their standard deviations [SI].
        fc, fc_std (n,): Coulomb levels [N m] (the means of fc_pos and fc_neg when asymmetric).
        fc_pos, fc_pos_std, fc_neg, fc_neg_std (n,): asymmetric=True only, else None.
        fv, fv_std (n,): viscous coefficients [N m s/rad].
        covariance (u, u): the estimates' covariance (NaN rows/columns: not identifiable).
        condition_number: of the weighted stacked regressor, columns scaled to unit norm.
        rank: its numerical rank (of u); singular_values (u,).
        residual_rms (n,): RMS of y - y_hat per joint of the fit [N m]; joint_sigma (n,).
        samples: samples stacked (after the settling time); sample_time [s].
        validation_rms (n,): with validate, the RMS error of the second log's prediction
            [N m], else None.
        unexcited: the combinations of parameters the data do not determine (text).
        warnings: everything to know before trusting the numbers (rank deficiency, parameters
            poorly excited, a decimated log), one string each.
        feasible: with feasible=True, the physically consistent fit: a dict as identified.json's
            "feasible" (estimates, theta, fc, fv, residual_rms, min_eigenvalue per body, ...,
            arrays as NumPy), else None.
        fit: dict t (K,) [s], y and y_hat (n, K) [N m] (the filtered torque and its prediction),
            rms (n,); validation: the same for the validation log, or None.
        fragment: identified.yaml as a dict ({"controller": {"initial": {"theta", "fc", "fv"}}}),
            for simulate(config, overrides=result.fragment).
        json: identified.json (text); report: report.md (text); table: the command line's table.
        config: the configuration file used ("" for the built-in defaults or a dict).
        folder: the results folder, None unless identify() was given out.
        urdf: with urdf_out, the URDF written (text), else None.
    """

    def __init__(self, raw):
        import json

        data = json.loads(raw["json"])
        self.json = raw["json"]
        for key, value in data.items():
            if key in _ARRAYS:
                value = _numbers(value)
            setattr(self, key, value)
        for key in ("fc_pos", "fc_pos_std", "fc_neg", "fc_neg_std", "validation_rms",
                    "validation_torque_rms", "validation_log", "feasible", "tau_offset",
                    "tau_offset_std"):
            if not hasattr(self, key):
                setattr(self, key, None)
        if self.feasible is not None:
            self.feasible = {k: _numbers(v) if k in _FEASIBLE_ARRAYS else v
                             for k, v in self.feasible.items()}
        self.covariance = raw["covariance"]
        self.fit = raw["fit"]
        self.validation = raw["validation"]
        self.fragment = raw["fragment"]
        self.report = raw["markdown"]
        self.table = raw["table"]
        self.config = raw["config"]
        self.folder = raw["folder"]
        self.figures_message = raw["figures_message"]
        self.urdf = raw["urdf"]

    def __repr__(self):
        return (f"<cadapt.IdentificationResult {len(self.names)} unknowns, rank {self.rank}, "
                f"condition number {self.condition_number:.4g}, {len(self.warnings)} warnings>")


def _columns(columns):
    """--columns text of a str or a dict (None: "")."""
    if columns is None:
        return ""
    if isinstance(columns, dict):
        return ",".join(f"{k}={v}" for k, v in columns.items())
    if isinstance(columns, str):
        return columns
    raise ValueError(f"columns: expected a str or a dict, got {columns!r}")


def identify(log, config=None, overrides=None, validate=None, feasible=False, asymmetric=False,
             signals="measured", velocity="central", velocity_cutoff=100.0, settle=None,
             lowpass="auto", lowpass_torque=False, holdout=None, max_fill=4,
             torque_offsets=False, columns=None,
             out=None, plots=False, force=False, urdf_out=None):
    """Identifies the base parameters and the friction of a log, as ``cadapt identify`` does.

    The log's positions, velocities and torques go through the controller's swapping filter
    (docs/theory.md §4); the stacked regression is solved by least squares, weighted per joint
    (docs/identification.md).

    Args:
        log: a log.csv (path) of ``cadapt simulate`` or ``cadapt run`` or any CSV with the
            columns t, q1.., dq1.., tau1..; or a SimulationResult of simulate() (its log in
            memory, full precision; nothing is written).
        config: the robot and the filter: a path, a dict or None. None: for a path, the
            config.yaml next to the log if there is one, else the built-in defaults; for a
            SimulationResult, its configuration.
        overrides: dict {"key": value} applied after config (the command line's --set).
        validate: a second log (path or SimulationResult) whose filtered torque is predicted
            with the identified values (validation_rms).
        feasible: also fit physically consistent values (realizable bodies, friction >= 0;
            Ipopt); the fragment then carries them.
        asymmetric: separate Coulomb levels for positive and negative velocity.
        signals: "measured" (qm/dqm when the log has them, else q/dq) or "true" (q/dq: a
            simulation's true state).
        velocity: "central" (the positions' zero-phase derivative) or "log" (the log's velocity
            columns); velocity_cutoff: its low-pass cut-off [Hz] (0: none).
        settle: seconds at the start that run the filter but are not fitted (None: 5/lambda_f).
        lowpass: the zero-phase low-pass of the velocity (measured or differentiated): "auto"
            (the cutoff from the log's spectrum), "none" or a cutoff [Hz] (the command line's
            --lowpass); lowpass_torque: the torques too.
        holdout: a fraction in (0, 1): fit the log's first (1 - holdout) in time and predict the
            rest (validation_rms; instead of validate).
        torque_offsets: fit a constant torque offset per joint (tau_offset) as n more unknowns.
        columns: the log's column names and units, as the command line's --columns: a str
            ("t=time,q=pos{i},q_scale=deg") or a dict {"t": "time", "q": "pos{i}", "q_scale":
            "deg", ...}; None: cadapt's own names.
        max_fill: irregular logs: gaps of up to this many missing samples are interpolated,
            longer ones split the log.
        out: results folder (identified.json, identified.yaml, report.md, fit.csv, ...,
            figures/ with plots=True), written as the command line writes it; None: nothing is
            written.
        plots: render figures/ (only with out); force: replace a non-empty out.
        urdf_out: a file: write the configured URDF with the feasible fit's inertials and
            friction there (the command line's --urdf-out; implies feasible; a URDF arm only,
            not the input URDF: ValueError otherwise). The text is also result.urdf.

    Returns:
        IdentificationResult.

    Raises:
        ValueError: a bad log with the command line's message (a missing column, a log of
            another robot, NaN rows, too few rows or a log shorter than the filter's settling,
            uneven times, a file that cannot be read), a bad argument; cadapt.ConfigError
            (a ValueError): a bad configuration. RuntimeError: feasible=True without Ipopt
            (cadapt.feasible_available()).
        OSError: a results folder that cannot be written.
        KeyboardInterrupt: Ctrl-C; the identification stops as on SIGINT, nothing written (once
            out is being written: the folder is committed, then KeyboardInterrupt).

    The GIL is released while C++ runs.
    """
    log_arg = _log_argument(log, "log")
    validate_arg = None if validate is None else _log_argument(validate, "validate")
    if config is None and isinstance(log, SimulationResult):
        config = log.config
    log_config = config is None and isinstance(log_arg, str)
    path, sets = _source(config, overrides)
    _choice(signals, "signals", ("measured", "true"))
    _choice(velocity, "velocity", ("central", "log"))
    cutoff = _number(velocity_cutoff, "velocity_cutoff", 0.0)
    settle = -1.0 if settle is None else _number(settle, "settle", 0.0)
    if lowpass == "auto":
        lowpass_hz = -1.0
    elif lowpass == "none":
        lowpass_hz = 0.0
    else:
        lowpass_hz = _number(lowpass, "lowpass", 0.0)
        if not lowpass_hz > 0.0:
            raise ValueError(f"lowpass {lowpass!r}: expected 'auto', 'none' or a cutoff > 0 [Hz]")
    hold = 0.0 if holdout is None else _number(holdout, "holdout", 0.0)
    if not 0.0 <= hold < 1.0:
        raise ValueError(f"holdout {holdout!r}: expected a fraction in [0, 1)")
    if hold > 0.0 and validate is not None:
        raise ValueError("holdout and validate: give one of them")
    if isinstance(max_fill, bool) or not isinstance(max_fill, int) or not 0 <= max_fill <= 1000:
        raise ValueError(f"max_fill {max_fill!r}: expected an integer from 0 to 1000")
    raw = _cadapt._identify(log_arg, validate_arg, path, sets, log_config, signals, velocity,
                            cutoff, bool(asymmetric), bool(feasible), settle, lowpass_hz,
                            bool(lowpass_torque), hold, max_fill, bool(torque_offsets),
                            _columns(columns),
                            _out(out), bool(force),
                            bool(plots), "" if urdf_out is None else os.fspath(urdf_out))
    return IdentificationResult(raw)
