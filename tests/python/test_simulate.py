"""Whole runs from Python against the command line: same metrics, same log."""

import json
import os
import shutil
import threading

import numpy as np
import pytest

import cadapt
from conftest import ctrl_c_inside, run_cli, same


def read_log(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    run_cli("simulate", "--no-plots", "--quiet", "--out", str(out))
    return out


@pytest.fixture(scope="module")
def py_run():
    return cadapt.simulate()


def test_defaults_equal_the_command_line(cli_run, py_run):
    with open(cli_run / "metrics.json") as f:
        assert same(json.load(f), py_run.metrics)
    assert py_run.status == "completed"
    log = read_log(cli_run / "log.csv")
    assert list(log) == list(py_run.log)
    for name, column in log.items():
        mine = py_run.log[name]
        assert mine.dtype == np.float64 and mine.shape == column.shape, name
        # log.csv holds 10 significant digits (%.10g): the same numbers printed the same way.
        printed = np.array([float(f"{x:.10g}") for x in mine])
        assert np.array_equal(printed, column, equal_nan=True), name


def test_out_writes_the_command_lines_folder(cli_run, tmp_path):
    r = cadapt.simulate(out=tmp_path / "py")
    assert r.folder == str(tmp_path / "py")
    for name in ("log.csv", "metrics.json", "config.yaml"):
        with open(cli_run / name, "rb") as a, open(tmp_path / "py" / name, "rb") as b:
            assert a.read() == b.read(), name


def test_nothing_written_without_out(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = cadapt.simulate(overrides={"simulation.duration": 0.5})
    assert r.folder is None
    assert os.listdir(tmp_path) == []


def test_overrides_and_dict_config(py_run):
    a = cadapt.simulate(overrides={"simulation.duration": 2.0, "controller.update": "euler"})
    b = cadapt.simulate({"simulation": {"duration": 2.0}, "controller": {"update": "euler"}})
    assert a.config["controller"]["update"] == "euler"
    assert a.config["simulation"]["duration"] == 2.0
    assert np.array_equal(a.log["tau1"], b.log["tau1"])
    # The implicit update (the default) differs from forward Euler.
    n = len(a.log["t"])
    assert not np.array_equal(a.log["theta1"], py_run.log["theta1"][:n])
    # NumPy values in overrides.
    c = cadapt.simulate(overrides={"simulation.duration": np.float64(2.0),
                                   "plant.initial_q": np.array([0.1, 0.0])})
    assert c.log["q1"][0] == 0.1


def test_config_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("simulation:\n  duration: 1.0\n")
    r = cadapt.simulate(path)
    assert r.log["t"][-1] == pytest.approx(1.0)


def test_default_config_and_keys():
    c = cadapt.default_config()
    assert c["controller"]["type"] == "composite_friction"
    assert len(c["controller"]["gains"]["Lambda"]) == 2  # resolved for the twin
    keys = cadapt.config_keys()
    paths = [k["path"] for k in keys]
    assert "controller.gains.K_D" in paths and "simulation.duration" in paths
    table = run_cli("config", "--keys").stdout
    for k in keys:
        assert f"`{k['path']}`" in table, k["path"]


class PaperTrajectory(cadapt.Trajectory):
    """The paper's trajectory (51) written in NumPy."""

    def __init__(self):
        super().__init__(2)
        self.b = np.array([np.pi / 3, np.pi / 3])
        self.c = np.array([np.pi / 12, np.pi / 16])
        self.d = np.array([0.3, 0.4])
        self.w = np.array([1.5, 1.0])
        self.calls = 0

    def evaluate(self, t):
        self.calls += 1
        b, c, d, w = self.b, self.c, self.d, self.w
        e = np.exp(-d * t**3)
        s = 1.0 - e
        ds = 3.0 * d * t**2 * e
        dds = (6.0 * d * t - 9.0 * d**2 * t**4) * e
        p = b + c * (np.sin(w * t) + np.cos(3 * w * t) + np.sin(5 * w * t))
        dp = c * w * (np.cos(w * t) - 3 * np.sin(3 * w * t) + 5 * np.cos(5 * w * t))
        ddp = -c * w**2 * (np.sin(w * t) + 9 * np.cos(3 * w * t) + 25 * np.sin(5 * w * t))
        return s * p, ds * p + s * dp, dds * p + 2 * ds * dp + s * ddp


def test_python_trajectory_drives_a_run(py_run):
    traj = PaperTrajectory()
    r = cadapt.simulate(overrides={"simulation.duration": 5.0}, trajectory=traj)
    assert r.status == "completed"
    n = len(r.log["t"])
    assert traj.calls == n
    for t, qd1, dqd2 in zip(r.log["t"][::250], r.log["qd1"][::250], r.log["dqd2"][::250]):
        q, dq, _ = traj.evaluate(t)
        assert (qd1, dqd2) == (q[0], dq[1])
    # The same trajectory as the built-in one up to rounding: the same run, nearly.
    np.testing.assert_allclose(r.log["qd1"], py_run.log["qd1"][:n], atol=1e-12)
    np.testing.assert_allclose(r.log["q1"], py_run.log["q1"][:n], atol=1e-6)
    # The built-in trajectory object evaluates as the log says.
    builtin = cadapt.SmoothMultisineTrajectory()
    q, dq, ddq = builtin.evaluate(py_run.log["t"][1234])
    assert q[0] == py_run.log["qd1"][1234] and dq[1] == py_run.log["dqd2"][1234]


def test_python_trajectory_errors_propagate():
    class Broken(cadapt.Trajectory):
        def __init__(self):
            super().__init__(2)

        def evaluate(self, t):
            if t > 0.1:
                raise RuntimeError("boom at t > 0.1")
            return np.zeros(2), np.zeros(2), np.zeros(2)

    with pytest.raises(RuntimeError, match="boom"):
        cadapt.simulate(overrides={"simulation.duration": 1.0}, trajectory=Broken())

    class WrongShape(cadapt.Trajectory):
        def __init__(self):
            super().__init__(2)

        def evaluate(self, t):
            return np.zeros(3), np.zeros(2), np.zeros(2)

    with pytest.raises(ValueError, match=r"evaluate\(t\)\[0\] \(qd\): expected an array of shape \(2,\)"):
        cadapt.simulate(overrides={"simulation.duration": 1.0}, trajectory=WrongShape())

    class ThreeJoints(cadapt.Trajectory):
        def __init__(self):
            super().__init__(3)

    with pytest.raises(ValueError, match="trajectory: expected a trajectory of 2 joints"):
        cadapt.simulate(trajectory=ThreeJoints())


def test_ctrl_c_stops_the_run_and_keeps_the_results(tmp_path):
    # The signal comes once the run has begun (not after a fixed sleep, which on a busy machine
    # came before the call); 3000 s of simulated time cannot end before it.
    with pytest.raises(KeyboardInterrupt):
        with ctrl_c_inside("_simulate"):
            cadapt.simulate(overrides={"simulation.duration": 3000.0}, out=tmp_path / "run")
    with open(tmp_path / "run" / "metrics.json") as f:
        m = json.load(f)
    assert m["status"] == "stopped" and m["stop_reason"] == "interrupted"
    # On a busy machine the signal may come before the first period: a stop at t = 0 is still
    # the interrupted run this test is about (the verdict must not depend on the machine's speed).
    assert 0.0 <= m["stop_time"] < 3000.0


def test_the_gil_is_released_during_a_run():
    done = threading.Event()
    result = {}

    def run():
        result["r"] = cadapt.simulate(overrides={"simulation.duration": 30.0})
        done.set()

    worker = threading.Thread(target=run)
    worker.start()
    ticks = 0
    while not done.is_set():
        ticks += 1  # Python code running while the C++ run goes on
        done.wait(0.001)
    worker.join()
    assert result["r"].status == "completed"
    assert ticks > 10


def test_compare():
    c = cadapt.compare(overrides={"simulation.duration": 2.0},
                       controllers=["composite_friction", "pd_gravity"], jobs=2)
    assert c.controllers == ["composite_friction", "pd_gravity"]
    assert [r["outcome"] for r in c.runs] == ["completed", "completed"]
    assert c.folder is None
    assert "pd_gravity" in c.summary_markdown
    alone = cadapt.simulate(overrides={"simulation.duration": 2.0, "controller.type": "pd_gravity"})
    assert same(c.runs[1]["metrics"], alone.metrics)
    # The table: summary.csv's columns as arrays, one row per run, numbers as float64.
    assert isinstance(c.table, cadapt.Table) and c.table.rows == 2
    assert list(c["controller"]) == ["composite_friction", "pd_gravity"]
    assert list(c["status"]) == ["completed", "completed"]
    for j in (1, 2):
        rms = c[f"tail_rms_err{j}_mrad"]
        assert rms.dtype == np.float64
        assert np.allclose(rms, [1e3 * r["metrics"]["rms_error_tail"][j - 1] for r in c.runs],
                           rtol=0, atol=5e-4)  # summary.csv's 3 decimals
    assert np.isnan(c["fc1_rel_err_pct"][1])  # pd_gravity estimates no friction
    assert c["theta_rel_err_pct"].dtype == np.float64
    md = c.to_markdown()
    assert md.splitlines()[0].startswith("| friction | controller | status | tail_rms_err1_mrad")
    assert len(md.splitlines()) == 4


def test_table_from_csv():
    t = cadapt.Table.from_csv("a,b,c\n1,x,\n2.5,y,3\n", text_columns=("b",))
    assert list(t.keys()) == ["a", "b", "c"] and t.rows == 2
    assert t["a"].dtype == np.float64 and list(t["a"]) == [1.0, 2.5]
    assert list(t["b"]) == ["x", "y"]
    assert np.isnan(t["c"][0]) and t["c"][1] == 3.0
    assert t.row(1)["b"] == "y"
    assert t.to_markdown() == "| a | b | c |\n|---:|---|---:|\n| 1 | x |  |\n| 2.5 | y | 3 |\n"
    with pytest.raises(ValueError, match="line 3"):
        cadapt.Table.from_csv("a,b\n1,2\n3\n")


@pytest.mark.skipif(shutil.which("gnuplot") is None, reason="gnuplot not installed")
def test_python_writes_the_folder_the_cli_writes(tmp_path):
    """One pipeline: simulate(out=..., plots=True) on a URDF arm writes the files `cadapt
    simulate` writes, figures in the layout for any arm (not the twin's Figures 4-15), and the
    same log."""
    from conftest import SOURCE_DIR
    path = os.path.join(SOURCE_DIR, "configs", "panda.yaml")
    py_out, cli_out = tmp_path / "py", tmp_path / "cli"
    r = cadapt.simulate(path, overrides={"simulation.duration": 0.3}, out=str(py_out), plots=True)
    assert r.status == "completed"
    run_cli("simulate", path, "--set", "simulation.duration=0.3", "--out", str(cli_out), "-q")

    def files(root):
        return sorted(str(p.relative_to(root)) for p in root.rglob("*") if p.is_file())

    assert files(py_out) == files(cli_out)
    figures = {p.name for p in (py_out / "figures").iterdir()}
    assert "errors.png" in figures and "theta_rel_error.png" in figures
    assert not any(name.startswith("fig04") for name in figures)
    assert (py_out / "log.csv").read_bytes() == (cli_out / "log.csv").read_bytes()
    assert (py_out / "metrics.json").read_bytes() == (cli_out / "metrics.json").read_bytes()


def test_urdf_robot_from_a_configuration():
    from conftest import SOURCE_DIR
    path = os.path.join(SOURCE_DIR, "configs", "panda.yaml")
    r = cadapt.simulate(path, overrides={"simulation.duration": 0.2})
    assert r.status == "completed"
    assert "q7" in r.log and "theta48" in r.log
    sc = cadapt.build_scenario(path)
    assert isinstance(sc.model, cadapt.UrdfArm)
    assert (sc.model.num_joints, sc.model.num_parameters) == (7, 48)
    assert sc.controller.num_joints == 7
    # A dict configuration names the URDF relative to the working folder.
    d = cadapt.load_config({"robot": {"model": "urdf",
                                      "urdf": os.path.join(SOURCE_DIR, "models", "panda.urdf"),
                                      "tip_link": "panda_link7"}})
    assert len(d["robot"]["torque_limits"]) == 7
