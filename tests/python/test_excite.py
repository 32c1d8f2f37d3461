"""excite() against the command line: the same trajectory, the same files, a fragment that
starts a run; bad arguments; nothing written without out."""

import os

import numpy as np
import pytest

import cadapt
from conftest import ctrl_c_inside, files, run_cli


def read(path):
    with open(path, "rb") as f:
        return f.read()


def test_excite_equals_the_command_line(tmp_path, monkeypatch):
    if not cadapt.excite_available():
        with pytest.raises(RuntimeError, match="NLopt"):
            cadapt.excite()
        return
    sets = {"simulation.duration": 5.0}
    cli = tmp_path / "cli"
    run_cli("excite", "--out", str(cli), "--no-plots", "--quiet", "--evaluations", "300",
            "--set", "simulation.duration=5")
    monkeypatch.chdir(tmp_path)
    e = cadapt.excite(overrides=sets, max_evaluations=300)
    assert sorted(os.listdir(tmp_path)) == ["cli"]  # nothing written without out
    assert e.yaml.encode() == read(cli / "excitation.yaml")
    assert e.report.encode() == read(cli / "report.md")
    assert e.amplitudes.shape == e.phases.shape == (2, 3)
    t = e.fragment["trajectory"]
    assert t["type"] == "multisine"
    assert t["c"] == e.amplitudes[:, 0].tolist() and t["phase5"] == e.phases[:, 2].tolist()
    # The optimizer moved (3.30 -> 2.53 when written) and stayed within every limit.
    assert e.condition_optimized < e.condition_initial and e.limits_hold
    assert not np.array_equal(e.amplitudes, e.amplitudes_initial)
    assert 0 < e.evaluations <= 300
    for k in ("q_min", "q_max", "dq_max", "ddq_max"):
        assert e.limits[k].shape == e.extremes[k].shape == (2,), k
    assert np.all(e.extremes["dq_max"] <= e.limits["dq_max"] * (1 + 1e-9))
    e2 = cadapt.excite(overrides=sets, max_evaluations=300, out=tmp_path / "py")
    assert files(tmp_path / "py") == files(cli)
    for name in files(cli):
        assert read(tmp_path / "py" / name) == read(cli / name), name
    run = cadapt.simulate(overrides={**e2.fragment, "simulation.duration": 0.5})
    assert run.status == "completed"


def test_criterion_torque_limit_and_check(tmp_path, monkeypatch):
    if not cadapt.excite_available():
        return
    monkeypatch.chdir(tmp_path)
    sets = {"simulation.duration": 5.0}
    cli = tmp_path / "cli"
    run_cli("excite", "--out", str(cli), "--no-plots", "--quiet", "--evaluations", "40",
            "--criterion", "logdet", "--torque-fraction", "0.5", "--set", "simulation.duration=5")
    e = cadapt.excite(overrides=sets, max_evaluations=40, criterion="logdet", torque_fraction=0.5,
                      out=tmp_path / "py")
    for name in files(cli):
        assert read(tmp_path / "py" / name) == read(cli / name), name
    assert e.criterion == "logdet" and e.torque_fraction == 0.5
    assert e.logdet_optimized > e.logdet_initial
    assert np.isfinite(e.condition_optimized)
    tau_max = 0.5 * np.array(cadapt.load_config(overrides=sets)["robot"]["torque_limits"])
    assert np.allclose(e.limits["tau_max"], tau_max)
    assert e.torque_peaks.shape == (2,) and np.all(e.torque_peaks <= tau_max * (1 + 1e-9))
    # The check: the configured controller on the result, as simulate() runs the fragment.
    assert e.check["trackable"] and e.check["status"] == "completed", e.check
    run = cadapt.simulate(overrides={**e.fragment, **sets})
    assert np.allclose(e.check["rms_error_tail"], run.metrics["rms_error_tail"], rtol=0, atol=0)
    # The damping limit: a share of the configured trajectory's slowest rate, kept.
    assert e.damping_fraction == 0.5
    assert e.min_damping_rate == pytest.approx(0.5 * e.damping_rate_initial, rel=1e-12)
    assert e.damping_rate >= e.min_damping_rate * (1 - 1e-9)
    skipped = cadapt.excite(overrides=sets, max_evaluations=5, check=False, torque_fraction=0,
                            damping_fraction=0)
    assert skipped.check is None and skipped.torque_peaks.shape == (0,)
    assert np.isnan(skipped.damping_rate) and np.isnan(skipped.min_damping_rate)
    for kwargs, what in [(dict(criterion="d-opt"), "criterion 'd-opt': expected 'cond' or"),
                         (dict(torque_fraction=2.0), "torque_fraction 2.0: expected a number in"),
                         (dict(damping_fraction=-1), "damping_fraction -1: expected a finite")]:
        with pytest.raises(ValueError, match=what):
            cadapt.excite(overrides=sets, **kwargs)


def test_bad_arguments_raise_value_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for kwargs, what in [(dict(max_acceleration=[1.0, 2.0, 3.0]),
                          "max_acceleration: 3 values for 2 joints"),
                         (dict(max_evaluations=0), "max_evaluations 0: expected an integer >= 1"),
                         (dict(sample_time=0.0), "sample_time 0.0: expected a finite number > 0"),
                         # one sample in 60 s: once a condition number of inf, written as a result
                         (dict(sample_time=100.0), "sample time 100 s: expected at most 0.2094 s"),
                         (dict(margin=-1.0), "margin -1.0: expected a finite number >= 0"),
                         (dict(overrides={"trajectory.omega": [1.0]}), "trajectory.omega")]:
        with pytest.raises(ValueError) as e:
            cadapt.excite(**kwargs)
        assert what in str(e.value), (kwargs, str(e.value))
    assert os.listdir(tmp_path) == []


def test_ctrl_c_stops_excite_and_nothing_is_written(tmp_path):
    if not cadapt.excite_available():
        pytest.skip("no NLopt: excite() raises RuntimeError (test_excite_equals_the_command_line)")
    # Ctrl-C once excite() runs: its stop request ends the optimization, KeyboardInterrupt, no
    # folder (as `cadapt excite` on SIGINT). A budget and a trajectory long enough that only the
    # signal ends it.
    out = tmp_path / "E"
    with pytest.raises(KeyboardInterrupt):
        with ctrl_c_inside("_excite"):
            cadapt.excite(overrides={"simulation.duration": 600.0}, max_evaluations=1000000,
                          out=out)
    assert not out.exists()
    assert os.listdir(tmp_path) == []
