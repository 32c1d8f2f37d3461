"""identify() against the command line: the same numbers, the same files, the same errors; a
fragment that starts a run; nothing written without out."""

import json
import math
import os
import shutil
import threading

import numpy as np
import pytest

import cadapt
from conftest import ctrl_c_inside, files, run_cli, same

DURATION = 4.0  # s: a short run of the twin, enough to determine its 8 unknowns


def read(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two short runs of the command line (log.csv and config.yaml each): the log and a second
    one, another trajectory, to validate on."""
    base = tmp_path_factory.mktemp("ident")
    for name, extra in (("run", []), ("other", ["--set", "trajectory.omega=[1.1, 0.7]"])):
        run_cli("simulate", "--out", str(base / name), "--no-plots", "--quiet", "--set",
                f"simulation.duration={DURATION}", *extra)
    return base


def test_identify_equals_the_command_line(runs, tmp_path):
    log, other = str(runs / "run" / "log.csv"), str(runs / "other" / "log.csv")
    cli = tmp_path / "cli"
    run_cli("identify", log, "--out", str(cli), "--no-plots", "--quiet", "--validate", other)
    with open(cli / "identified.json") as f:
        expected = json.load(f)
    r = cadapt.identify(log, validate=other)
    assert same(json.loads(r.json), expected)
    assert r.config == str(runs / "run" / "config.yaml")  # the config.yaml next to the log
    for key in ("theta", "theta_std", "fc", "fc_std", "fv", "fv_std", "residual_rms",
                "validation_rms"):
        mine = getattr(r, key)
        assert mine.dtype == np.float64, key
        assert np.array_equal(mine, np.array(expected[key], dtype=float)), key
    assert r.names == expected["names"] and len(r.names) == 8
    assert r.theta.shape == (4,) and r.fc.shape == (2,) and r.fv.shape == (2,)
    assert r.condition_number == expected["condition_number"]
    assert r.rank == expected["rank"] == 8 and r.samples == expected["samples"]
    assert r.covariance.shape == (8, 8)
    assert np.allclose(np.sqrt(np.diag(r.covariance))[:4], r.theta_std, rtol=1e-12)
    assert r.fit["y"].shape == r.fit["y_hat"].shape == (2, r.samples)
    assert r.validation["rms"].tolist() == expected["validation_rms"]
    assert r.warnings == expected["warnings"] and r.feasible is None and r.folder is None
    # The same folder as the command line's, file for file.
    r2 = cadapt.identify(log, validate=other, out=tmp_path / "py")
    assert r2.folder == str(tmp_path / "py")
    assert files(tmp_path / "py") == files(cli)
    for name in files(cli):
        assert read(tmp_path / "py" / name) == read(cli / name), name


def test_options_equal_the_command_line(runs, tmp_path):
    log = str(runs / "run" / "log.csv")
    args = ["--asymmetric", "--signals", "true", "--velocity", "log", "--settle", "0.1"]
    run_cli("identify", log, "--out", str(tmp_path / "cli"), "--no-plots", "--quiet", *args)
    with open(tmp_path / "cli" / "identified.json") as f:
        expected = json.load(f)
    r = cadapt.identify(log, asymmetric=True, signals="true", velocity="log", settle=0.1)
    assert same(json.loads(r.json), expected)
    assert r.fc_pos.shape == r.fc_neg.shape == (2,) and len(r.names) == 10
    assert r.signals == "q, dq, tau"


def test_feasible_equals_the_command_line(runs, tmp_path):
    if not cadapt.feasible_available():
        with pytest.raises(RuntimeError, match="Ipopt"):
            cadapt.identify(str(runs / "run" / "log.csv"), feasible=True)
        return
    log = str(runs / "run" / "log.csv")
    run_cli("identify", log, "--out", str(tmp_path / "cli"), "--no-plots", "--quiet",
            "--feasible")
    with open(tmp_path / "cli" / "identified.json") as f:
        expected = json.load(f)
    r = cadapt.identify(log, feasible=True)
    assert same(json.loads(r.json), expected)
    assert np.all(r.feasible["min_eigenvalue"] > 0)
    assert r.fragment["controller"]["initial"]["theta"] == r.feasible["theta"].tolist()


def test_a_simulation_result_is_identified_in_memory(runs, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run = cadapt.simulate(overrides={"simulation.duration": DURATION})
    r = cadapt.identify(run)
    from_file = cadapt.identify(str(runs / "run" / "log.csv"))
    # The same run; log.csv holds 10 significant digits, the memory all 17: the estimates agree
    # to that rounding, amplified by the regression (2.6e-8 relative, std 4e-7, when written).
    assert r.log == "log (a SimulationResult)" and r.samples == from_file.samples
    assert r.rank == from_file.rank and r.warnings == from_file.warnings
    for key in ("theta", "fc", "fv"):
        assert np.allclose(getattr(r, key), getattr(from_file, key), rtol=1e-6, atol=0), key
    assert np.allclose(r.theta_std, from_file.theta_std, rtol=1e-5)
    assert os.listdir(tmp_path) == []  # nothing written without out


def test_the_fragment_starts_a_run(runs):
    r = cadapt.identify(str(runs / "run" / "log.csv"))
    initial = r.fragment["controller"]["initial"]
    assert initial == {"theta": r.theta.tolist(), "fc": r.fc.tolist(), "fv": r.fv.tolist()}
    run = cadapt.simulate(str(runs / "run" / "config.yaml"),
                          overrides={**r.fragment, "simulation.duration": 0.5})
    assert run.status == "completed"
    assert run.config["controller"]["initial"]["theta"] == r.theta.tolist()
    assert np.array_equal(run.log["theta1"][:1], r.theta[:1])


@pytest.fixture(scope="module")
def bad_logs(runs):
    """Logs with one problem each, and the text the command line names it by."""
    with open(runs / "run" / "log.csv") as f:
        text = f.read()
    header, rest = text.split("\n", 1)
    rows = rest.splitlines()
    names = header.split(",")
    folder = runs / "bad"
    folder.mkdir()

    def write(name, head, body):
        (folder / name).write_text(head + "\n" + "\n".join(body) + "\n")
        return str(folder / name)

    nan_rows = list(rows)
    fields = nan_rows[100].split(",")
    fields[names.index("tau1")] = "nan"
    nan_rows[100] = ",".join(fields)
    uneven = list(rows)  # two rows swapped: out of order (a jittered or gappy log is read)
    uneven[50], uneven[51] = uneven[51], uneven[50]
    three = header + ",q3,dq3,tau3,qm3,dqm3"
    return [
        (write("missing.csv", header.replace(",tau2,", ",tauX,"), rows), "'tau2' is missing"),
        (write("header_only.csv", header, []), "at least 3"),
        (write("short.csv", header, rows[:20]), "the swapping filter settles"),
        (write("nan.csv", header, nan_rows), "data row 101 (line 102), column 'tau1'"),
        (write("uneven.csv", header, uneven), "data row 52 (line 53)"),
        (write("three.csv", three, [r + ",0,0,0,0,0" for r in rows]), "3-joint arm"),
        (str(folder / "nope.csv"), "cannot open"),
        (str(folder), "is a folder"),
    ]


def test_bad_logs_raise_the_command_lines_message(runs, bad_logs, tmp_path, monkeypatch):
    config = str(runs / "run" / "config.yaml")
    monkeypatch.chdir(tmp_path)
    for path, what in bad_logs:
        cli = run_cli("identify", path, config, "--out", "cli", "--no-plots", check=False)
        assert cli.returncode == 2, path
        with pytest.raises(ValueError) as e:
            cadapt.identify(path, config, out="py")
        message = str(e.value)
        assert what in message, (path, message)
        assert cli.stderr.strip() == f"cadapt: error: {message}", path
        with pytest.raises(ValueError) as e:
            cadapt.identify(str(runs / "run" / "log.csv"), validate=path, out="py")
        assert what in str(e.value) or "settles" in str(e.value), (path, str(e.value))
    assert os.listdir(tmp_path) == []  # neither wrote anything


def test_bad_arguments_raise_value_error(runs, tmp_path, monkeypatch):
    log = str(runs / "run" / "log.csv")
    monkeypatch.chdir(tmp_path)
    cases = [
        (dict(log=42), "log: expected a path to a log.csv or a cadapt.SimulationResult"),
        (dict(log=""), "log: expected a file name"),
        (dict(log=log, signals="maybe"), "signals 'maybe': expected measured or true"),
        (dict(log=log, velocity="fast"), "velocity 'fast': expected central or log"),
        (dict(log=log, velocity_cutoff=-1), "velocity_cutoff -1: expected a finite number >= 0"),
        (dict(log=log, settle=math.nan), "settle nan: expected a finite number"),
        (dict(log=log, overrides={"controller.gains.lambda_f": "x"}), "controller.gains.lambda_f"),
        # Once NaN estimates with a file of zeros, and a MemoryError: now the configuration's
        # bound on the filter's bandwidth, and the log's duration on the settling.
        (dict(log=log, overrides={"controller.gains.lambda_f": 1e300}),
         "controller.gains.lambda_f: expected a bandwidth in"),
        (dict(log=log, overrides={"controller.gains.lambda_f": 1e-300}),
         "controller.gains.lambda_f: expected a bandwidth in"),
        (dict(log=log, settle=1e300), "settles"),
        (dict(log=log, out=""), "out: expected a folder name"),
    ]
    for kwargs, what in cases:
        with pytest.raises(ValueError, match=None) as e:
            cadapt.identify(**kwargs)
        assert what in str(e.value), (kwargs, str(e.value))
    assert os.listdir(tmp_path) == []


def test_the_gil_is_released_during_identify(runs):
    done = threading.Event()
    result = {}

    def work():
        result["r"] = cadapt.identify(str(runs / "run" / "log.csv"), feasible=False)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1  # Python code running while C++ identifies
        done.wait(0.001)
    worker.join()
    assert result["r"].rank == 8
    assert ticks > 1


def test_ctrl_c_stops_identify_and_nothing_is_written(tmp_path):
    # Ctrl-C once identify() runs: its stop request ends the identification, KeyboardInterrupt,
    # no folder (as `cadapt identify` on SIGINT). A log long enough that the identification still
    # runs when the signal comes; if the machine beat it even so, once more with a log ten times
    # as long (a bounded retry of the timing, not a threshold). Without the stop request the
    # call finishes, writes out and only then raises: that fails below.
    for seconds in (20.0, 200.0):
        run = cadapt.simulate(overrides={"simulation.duration": seconds})
        out = tmp_path / f"I{seconds:g}"
        try:
            with ctrl_c_inside("_identify"):
                cadapt.identify(run, out=out)
        except KeyboardInterrupt:
            if not out.exists():
                break  # stopped in the computation
        shutil.rmtree(out, ignore_errors=True)  # it had finished before the signal
    else:
        pytest.fail("identify() finished before Ctrl-C, even with a log of 200 s")
    assert os.listdir(tmp_path) == []
