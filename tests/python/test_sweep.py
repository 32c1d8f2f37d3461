"""cadapt.sweep(): the table as the command line writes it, and on a real Dask cluster on
127.0.0.1 (a scheduler and two workers started as a user starts them, one killed mid-sweep):
every point exactly once, equal to the local result."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import cadapt
from conftest import run_cli

SHORT = {"simulation.duration": 0.3}


def _without_wall_time(text):
    lines = text.splitlines()
    w = lines[0].split(",").index("wall_time")
    return ["".join(",".join(c[:w] + c[w + 1:]) for c in [line.split(",")]) for line in lines]


def _same_table(a, b):
    assert list(a.keys()) == list(b.keys())
    for k in a:
        if k == "wall_time":
            continue
        if a[k].dtype.kind == "f":
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)  # NaN == NaN here; bit for bit
        else:
            assert list(a[k]) == list(b[k]), k


def test_sweep_returns_the_command_lines_table(tmp_path):
    t = cadapt.sweep(grid={"plant.payload.mass": [0, 1.5], "controller.gains.lambda_f": [20, 40]},
                     controllers=["composite_friction", "pd_gravity"], overrides=SHORT,
                     out=tmp_path / "py")
    assert t.rows == 8
    assert t["rms_error_tail_1"].dtype == np.float64
    assert list(t["controller"][:2]) == ["composite_friction", "pd_gravity"]
    assert list(t["point"]) == list(range(8))
    run_cli("sweep", "--grid", "plant.payload.mass=0,1.5", "--grid",
            "controller.gains.lambda_f=20,40", "--controllers", "composite_friction,pd_gravity",
            "--set", "simulation.duration=0.3", "--out", str(tmp_path / "cli"), "--quiet",
            "--no-plots")
    py = (tmp_path / "py" / "sweep.csv").read_text()
    cli = (tmp_path / "cli" / "sweep.csv").read_text()
    assert _without_wall_time(py) == _without_wall_time(cli)
    assert (tmp_path / "py" / "sweep.json").read_text() != ""


def test_sweep_bad_input_names_the_key(tmp_path):
    with pytest.raises(cadapt.ConfigError) as e:
        cadapt.sweep(grid={"plant.payload.nope": [0, 1]}, out=tmp_path / "x")
    assert e.value.key == "plant.payload.nope"
    with pytest.raises(cadapt.ConfigError, match="a < b"):
        cadapt.sweep(random={"plant.payload.mass": ("uniform", 2, 1)}, samples=2)
    with pytest.raises(ValueError, match="grid"):
        cadapt.sweep(grid={"plant.payload.mass": 1})
    assert not (tmp_path / "x").exists()


class Cluster:
    """A scheduler and two workers on 127.0.0.1, as processes (`dask scheduler`, `dask
    worker`); every process this test starts is ended by its pid."""

    def __init__(self, tmp):
        dask = shutil.which("dask") or pytest.skip("dask (python3-distributed) not installed")
        self.procs = []
        info = tmp / "scheduler.json"
        env = dict(os.environ)
        self.procs.append(subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
             "--scheduler-file", str(info)], stdout=subprocess.DEVNULL,
            stderr=open(tmp / "scheduler.log", "w"), env=env))
        deadline = time.monotonic() + 60
        while not info.exists() or not info.read_text().strip():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.05)
        self.address = json.loads(info.read_text())["address"]
        self.workers = []
        for k in range(2):
            p = subprocess.Popen(
                [dask, "worker", self.address, "--nthreads", "1", "--no-nanny",
                 "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{k}"],
                stdout=subprocess.DEVNULL, stderr=open(tmp / f"worker{k}.log", "w"), env=env)
            self.procs.append(p)
            self.workers.append(p)

    def close(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_dask_cluster_with_a_worker_lost(tmp_path):
    distributed = pytest.importorskip("distributed")
    study = dict(grid={"plant.payload.mass": [0, 0.5, 1, 1.5]}, seeds=6,
                 overrides={"simulation.duration": 10, "controller.initial.theta_from": "nominal"})
    local = cadapt.sweep(**study, out=tmp_path / "local", workers=1)
    cluster = Cluster(tmp_path)
    try:
        client = distributed.Client(cluster.address, timeout=60)
        client.wait_for_workers(2, timeout=60)
        killed = []

        def progress(done, total):
            if done == 1 and not killed:  # one worker dies in the middle, its points rescheduled
                cluster.workers[0].send_signal(signal.SIGKILL)
                killed.append(True)

        remote = cadapt.sweep(**study, client=client, out=tmp_path / "dask", progress=progress)
        assert killed and cluster.workers[0].wait(timeout=20) == -signal.SIGKILL
        client.close()
    finally:
        cluster.close()
    rows = (tmp_path / "dask" / "sweep.csv").read_text().splitlines()[1:]
    points = [int(r.split(",")[0]) for r in rows]
    assert points == list(range(24))  # every point exactly once, in order
    _same_table(remote, local)
    assert _without_wall_time((tmp_path / "dask" / "sweep.csv").read_text()) == \
        _without_wall_time((tmp_path / "local" / "sweep.csv").read_text())


def test_python_m_cadapt_sweep_with_a_scheduler(tmp_path):
    pytest.importorskip("distributed")
    cluster = Cluster(tmp_path)
    try:
        r = subprocess.run([sys.executable, "-m", "cadapt", "sweep", "--grid",
                            "plant.payload.mass=0,1", "--controllers", "slotine_li,pd_gravity",
                            "--set", "simulation.duration=0.3", "--scheduler", cluster.address,
                            "--out", str(tmp_path / "m"), "--no-plots"],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        assert "4 point(s) on Dask scheduler" in r.stdout
        # The command line's --scheduler is the same front end.
        c = run_cli("sweep", "--grid", "plant.payload.mass=0,1", "--controllers",
                    "slotine_li,pd_gravity", "--set", "simulation.duration=0.3", "--scheduler",
                    cluster.address, "--out", str(tmp_path / "c"), "--no-plots")
        assert "4 point(s) on Dask scheduler" in c.stdout
        # A study folder another process holds is refused on the Dask path too.
        import fcntl
        from distributed import Client

        with open(tmp_path / "m" / ".sweep.lock", "a") as held:
            fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
            client = Client(cluster.address)
            with pytest.raises(ValueError, match="another cadapt sweep"):
                cadapt.sweep(client=client, out=tmp_path / "m", resume=True)
            client.close()
    finally:
        cluster.close()
    assert _without_wall_time((tmp_path / "m" / "sweep.csv").read_text()) == \
        _without_wall_time((tmp_path / "c" / "sweep.csv").read_text())
    bad = subprocess.run([sys.executable, "-m", "cadapt", "sweep", "--grid", "plant.payload.x=1",
                          "--out", str(tmp_path / "bad")], capture_output=True, text=True)
    assert bad.returncode == 2 and "plant.payload.x" in bad.stderr
    # The default folder follows the command line's rule: every --set counts.
    d = subprocess.run([sys.executable, "-m", "cadapt", "sweep", "--set", "scenario.name=zz",
                        "--set", "simulation.duration=0.05", "--no-plots", "--quiet"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert d.returncode == 0, d.stderr
    made = list((tmp_path / "out" / "zz-sweep").iterdir())
    assert len(made) == 1 and (made[0] / "sweep.csv").exists()
    # --resume refuses another study's options, even given at their defaults.
    for extra in (["--random-seed", "1"], ["--seed-key", "x"], ["--force"]):
        r = subprocess.run([sys.executable, "-m", "cadapt", "sweep", "--resume", "--out",
                            str(made[0]), *extra], capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and "--resume" in r.stderr, (extra, r.stderr)
    # The local path: a folder another process holds is refused.
    import fcntl

    with open(made[0] / ".sweep.lock", "a") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(ValueError, match="another cadapt sweep"):
            cadapt.sweep(out=made[0], resume=True)
