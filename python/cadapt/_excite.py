"""Exciting trajectories from Python: excite()."""

from . import _cadapt
from ._ident import _number, _out
from ._runs import _source


class ExcitationResult:
    """What excite() returns. n = joints; the multisine has the harmonics h = 1, 3, 5.

    Attributes:
        condition_initial, condition_optimized: the condition number of the column-scaled
            stacked regressor [Y | tanh(k dq_d) | dq_d] of the configured and the optimized
            trajectory.
        logdet_initial, logdet_optimized: (1/P) log det of the information matrix per sample of
            the same stack (unscaled columns, P of them); criterion: "cond" or "logdet", the one
            optimized.
        torque_peaks, torque_peaks_initial (n,): the nominal inverse dynamics' peak |tau| at the
            samples [N m] (empty with torque_fraction=0); torque_scale: the common factor the
            torque and damping limits put on the amplitudes (1: not active); torque_fraction:
            the one used.
        damping_rate, damping_rate_initial: the slowest lambda_min(M(q_d)^-1 K_D) at the
            samples [1/s] (NaN without a damping limit); min_damping_rate: the limit;
            damping_fraction: the one used (0: none).
        check: the trackability check (None with check=False): dict trackable (bool), verdict
            (str), status ("completed" or "stopped"), stop_reason, stop_time [s] (NaN when
            completed), rms_error_tail, saturation_time, max_abs_tau (lists per joint; rad, s,
            N m).
        amplitudes, phases (n, 3): the optimized amplitudes A_ih [rad] and phases [rad]
            (columns h = 1, 3, 5: trajectory.c, c3, c5 and phase1, phase3, phase5);
            amplitudes_initial, phases_initial (n, 3): the configured trajectory's.
        limits: dict q_min, q_max (n,) [rad], dq_max (n,) [rad/s], ddq_max (n,) [rad/s^2],
            tau_max (n,) [N m] (empty without a torque limit).
        extremes, extremes_initial: the same keys, what each trajectory reaches at the samples.
        bounds, bounds_initial: the same keys, each trajectory's bounds over all t (what the
            limits are kept by, and what a configuration is validated with).
        limits_hold: whether the optimized trajectory's bounds stay within the limits.
        initial_within_limits: whether the configured trajectory's did (in the multisine form);
            if not, the search started from it scaled into them.
        evaluations, stop_reason: the optimizer's (NLopt subplex).
        fragment: excitation.yaml as a dict ({"trajectory": {"type": "multisine", "c": ...}}),
            for simulate(config, overrides=result.fragment); yaml: its text.
        report: report.md (text). folder: the results folder, None unless given out.
    """

    def __init__(self, raw):
        self.condition_initial = raw["condition_initial"]
        self.condition_optimized = raw["condition_optimized"]
        self.logdet_initial = raw["logdet_initial"]
        self.logdet_optimized = raw["logdet_optimized"]
        self.criterion = raw["criterion"]
        self.torque_fraction = raw["torque_fraction"]
        self.torque_scale = raw["torque_scale"]
        self.damping_fraction = raw["damping_fraction"]
        self.damping_rate = raw["damping_rate"]
        self.damping_rate_initial = raw["damping_rate_initial"]
        self.min_damping_rate = raw["min_damping_rate"]
        self.torque_peaks = raw["torque_peaks"]
        self.torque_peaks_initial = raw["torque_peaks_initial"]
        self.check = raw["check"]
        self.amplitudes = raw["amplitudes"]
        self.phases = raw["phases"]
        self.amplitudes_initial = raw["amplitudes_initial"]
        self.phases_initial = raw["phases_initial"]
        self.limits = raw["limits"]
        self.extremes = raw["extremes"]
        self.extremes_initial = raw["extremes_initial"]
        self.bounds = raw["bounds"]
        self.bounds_initial = raw["bounds_initial"]
        self.initial_within_limits = raw["initial_within_limits"]
        self.limits_hold = raw["limits_hold"]
        self.evaluations = raw["evaluations"]
        self.stop_reason = raw["stop_reason"]
        self.fragment = raw["fragment"]
        self.yaml = raw["yaml"]
        self.report = raw["markdown"]
        self.folder = raw["folder"]
        self.figures_message = raw["figures_message"]

    def __repr__(self):
        limits = "hold" if self.limits_hold else "BROKEN"
        return (f"<cadapt.ExcitationResult condition number {self.condition_initial:.4g} -> "
                f"{self.condition_optimized:.4g}, limits {limits}>")


def excite(config=None, overrides=None, max_evaluations=2000, max_acceleration=None, margin=0.1,
           speed_fraction=0.8, sample_time=0.01, out=None, plots=False, force=False,
           torque_fraction=0.8, criterion="cond", check=True, damping_fraction=0.5):
    """Optimizes the trajectory's multisine for identification, as ``cadapt excite`` does.

    The amplitudes and phases of the configured trajectory (trajectory.*, frequencies kept) that
    minimize the condition number of the identification regressor over simulation.duration,
    with the trajectory's bounds over all t within safety.position_min/max (less margin),
    speed_fraction * safety.velocity_max and the acceleration limit (docs/identification.md,
    "Exciting trajectories").

    Args:
        config, overrides: as simulate().
        max_evaluations: the optimizer's budget (the command line's --evaluations).
        max_acceleration: |ddq| limit per joint (n,) [rad/s^2]; None: the configured
            trajectory's bound.
        margin: distance kept from safety.position_min/max [rad].
        speed_fraction: the speed bound's limit as a fraction of safety.velocity_max, in (0, 1].
        sample_time: spacing of the samples the condition number stacks [s]; at most a quarter
            period of the fastest harmonic, pi / (10 max omega) (ValueError otherwise).
        torque_fraction: the share of robot.torque_limits the nominal inverse dynamics may need
            at every sample, in [0, 1]; 0: no torque limit (--torque-fraction).
        criterion: "cond" (minimize the condition number) or "logdet" (maximize the log det
            of the information matrix, D-optimal) (--criterion).
        check: simulate the configured controller on the result (False: --no-check).
        damping_fraction: the slowest damping rate lambda_min(M(q_d)^-1 K_D) the motion may
            reach, as a fraction of the configured trajectory's, >= 0; 0: no damping limit
            (--damping-fraction).
        out: results folder (excitation.yaml, excitation.json, report.md, motion.csv, figures/
            with plots=True);
            None: nothing is written. plots, force: as identify().

    Returns:
        ExcitationResult.

    Raises:
        ValueError (cadapt.ConfigError for the configuration) for bad input; RuntimeError
        without NLopt (cadapt.excite_available()). KeyboardInterrupt: Ctrl-C; the
        optimization stops as on SIGINT, nothing written (once out is being written: the folder
        is committed, then KeyboardInterrupt). The GIL is released while C++ runs.
    """
    path, sets = _source(config, overrides)
    if isinstance(max_evaluations, bool) or not isinstance(max_evaluations, int) \
            or max_evaluations < 1:
        raise ValueError(f"max_evaluations {max_evaluations!r}: expected an integer >= 1")
    accel = []
    if max_acceleration is not None:
        import numpy as np

        a = np.asarray(max_acceleration, dtype=np.float64)
        if a.ndim != 1 or not np.all(np.isfinite(a)):
            raise ValueError(f"max_acceleration: expected a finite array of shape (n,), got "
                             f"{max_acceleration!r}")
        accel = a.tolist()
    if criterion not in ("cond", "logdet"):
        raise ValueError(f"criterion {criterion!r}: expected 'cond' or 'logdet'")
    tf = _number(torque_fraction, "torque_fraction", 0.0)
    if tf > 1.0:
        raise ValueError(f"torque_fraction {torque_fraction!r}: expected a number in [0, 1]")
    raw = _cadapt._excite(path, sets, accel, _number(margin, "margin", 0.0),
                          _number(speed_fraction, "speed_fraction", positive=True),
                          _number(sample_time, "sample_time", positive=True),
                          int(max_evaluations), _out(out), bool(force), bool(plots), tf,
                          criterion, bool(check),
                          _number(damping_fraction, "damping_fraction", 0.0))
    return ExcitationResult(raw)
