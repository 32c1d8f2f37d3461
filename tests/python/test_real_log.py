"""A synthetic "real" log (docs/identification.md, "A synthetic real log"): cadapt's own Panda
run degraded as a logger beside a real arm records it (scripts/degrade_log.py, seeded: stamps
jittered by +-0.3 ms, missed samples and 5-9 ms gaps, 5 % re-read rows and stale groups,
velocity noise, torque noise and offsets) is identified from the raw file with the defaults
(and --torque-offsets) as well as the clean log is, within the bands of its own spread."""

import json
import os
import subprocess
import sys

import cadapt
import numpy as np
import pytest

from conftest import SOURCE_DIR, run_cli

PANDA = os.path.join(SOURCE_DIR, "configs", "panda.yaml")
DEGRADE = os.path.join(SOURCE_DIR, "scripts", "degrade_log.py")


def numbers(values):
    return np.array([np.nan if v is None else v for v in values], dtype=float)


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A 20 s Panda run (the paper friction model as truth, so that the fit's model holds), its
    degraded copy and the truth of the degradation."""
    base = tmp_path_factory.mktemp("real")
    run_cli("simulate", PANDA, "--out", str(base / "run"), "--no-plots", "--quiet", "--set",
            "simulation.duration=20", "--set", "plant.friction.model=paper")
    subprocess.run([sys.executable, DEGRADE, str(base / "run" / "log.csv"), str(base / "real.csv"),
                    "--seed", "3", "--truth", str(base / "truth.json")], check=True)
    return base


def identify(log, out, *extra):
    run_cli("identify", str(log), PANDA, "--out", str(out), "--no-plots", "--quiet",
            "--asymmetric", *extra)
    with open(out / "identified.json") as f:
        return json.load(f)


def test_the_degraded_log_gives_the_clean_logs_parameters(logs, tmp_path):
    with open(logs / "run" / "metrics.json") as f:
        theta_true = np.array(json.load(f)["theta_true"])
    with open(logs / "truth.json") as f:
        truth = json.load(f)
    clean = identify(logs / "run" / "log.csv", tmp_path / "clean")
    real = identify(logs / "real.csv", tmp_path / "real", "--torque-offsets")
    tb = real["time_base"]
    # The grid: every row back on its sample (the stamps' scatter is the ±0.3 ms uniform
    # jitter's, 0.173 ms RMS), the re-read rows dropped, the long gaps split.
    assert not tb["regular"] and clean["time_base"]["regular"]
    samples = np.array(truth["sample"])
    assert tb["stale_rows"] == int(np.sum(np.diff(samples) == 0))
    assert abs(tb["period"] - 1e-3) < 1e-8
    assert abs(tb["jitter_rms"] - 0.3e-3 / np.sqrt(3)) < 0.01e-3
    assert tb["gaps"] == tb["segments"] - 1 >= 5
    assert tb["stale_q"] > 0 and tb["stale_dq"] > 0 and tb["stale_tau"] > 0
    p = len(theta_true)
    est_clean, est_real = numbers(clean["estimates"]), numbers(real["estimates"])
    std_real = numbers(real["rel_std"]) * np.abs(est_real)
    rel_clean = numbers(clean["rel_std"])
    # The parameters the clean log determines (relative std < 2 %): the degraded log's within
    # 4 of its own standard deviations of the truth (measured: 1.9 at most), the clean log's
    # within 4 of its (2.1).
    good = np.flatnonzero(rel_clean[:p] < 0.02)
    assert len(good) >= 20
    z_real = np.abs(est_real[good] - theta_true[good]) / std_real[good]
    z_clean = np.abs(est_clean[good] - theta_true[good]) / (rel_clean[good] * np.abs(est_clean[good]))
    assert np.max(z_real) < 4.0 and np.max(z_clean) < 4.0, (z_real, z_clean)
    # The whole vector within 1.5 % of the truth (clean: 0.18 %, degraded: 0.75 % measured).
    err = np.linalg.norm(est_real[:p] - theta_true) / np.linalg.norm(theta_true)
    assert err < 0.015
    # Friction within 1 % of the clean fit's (2 % on joint 2, whose offset is nearly a gravity term
    # over this motion, below; measured 1.4 % on fc_pos since the Panda's K_D is
    # omega_D M(q_home), docs/arms.md, 0.1-0.3 % on the others); the
    # offsets within 4 of their standard deviations of those added (on joint 2 a constant is nearly
    # a gravity term over this motion: its std is 0.25 N m, the others' 0.002-0.03).
    share = np.full(7, 0.01)
    share[1] = 0.02
    for key in ("fc_pos", "fc_neg", "fv"):
        a, b = numbers(real[key]), numbers(clean[key])
        assert np.all(np.abs(a - b) <= share * np.abs(b) + 0.002), (key, a, b)
    offset, offset_std = numbers(real["tau_offset"]), numbers(real["tau_offset_std"])
    z = np.abs(offset - np.array(truth["offsets"])) / offset_std
    assert np.all(z < 4.0), (offset, offset_std, truth["offsets"])


def test_holdout_and_columns_on_the_degraded_log(logs, tmp_path):
    """--holdout 0.4 on the degraded log predicts its last 40 % within twice the clean log's
    error (measured: 1.2-1.4 times on joints 1-4; the torque noise and the velocity from
    interpolated positions are the difference), and --columns reads the same file under other
    names, in degrees, to the same estimates."""
    clean = identify(logs / "run" / "log.csv", tmp_path / "clean", "--holdout", "0.4")
    real = identify(logs / "real.csv", tmp_path / "real", "--holdout", "0.4", "--torque-offsets")
    for r in (clean, real):
        assert "--holdout 0.4" in r["validation_log"]
        # The log's own segments (the holdout split is not one of them).
        assert r["time_base"]["segments"] == r["time_base"]["gaps"] + 1
        assert len(r["validation_rms"]) == len(r["validation_torque_rms"]) == 7
    vr, vc = numbers(real["validation_rms"]), numbers(clean["validation_rms"])
    assert np.all(vr < 2.0 * vc + 0.015), (vr, vc)
    # The raw file cut in two at 60 % of its rows, the second given as --validate (as a user
    # with two files would): read on its own grid, low-passed as the first, predicted as well as
    # the held-out part is.
    with open(logs / "real.csv") as f:
        lines = f.read().splitlines()
    cut = 1 + int(0.6 * (len(lines) - 1))
    (tmp_path / "a.csv").write_text("\n".join(lines[:cut]) + "\n")
    (tmp_path / "b.csv").write_text("\n".join(lines[:1] + lines[cut:]) + "\n")
    r = run_cli("identify", str(tmp_path / "a.csv"), PANDA, "--out", str(tmp_path / "ab"),
                "--no-plots", "--asymmetric", "--torque-offsets", "--validate",
                str(tmp_path / "b.csv"))
    assert "b.csv: velocity low-pass" in r.stderr and "the identified log's" in r.stderr
    with open(tmp_path / "ab" / "identified.json") as f:
        ab = json.load(f)
    assert np.allclose(numbers(ab["validation_rms"]), vr, rtol=0.1, atol=0.005), (
        ab["validation_rms"], vr)
    # The same file with ROS-like names and positions and velocities in degrees.
    with open(logs / "real.csv") as f:
        header, rest = f.read().split("\n", 1)
    names = header.split(",")
    rows = [r.split(",") for r in rest.splitlines()]
    renamed = ["time"] + [f"/joint_states/{g}.{i}" for g in ("position", "velocity", "effort")
                          for i in range(7)]
    with open(tmp_path / "ros.csv", "w") as f:
        f.write(",".join(renamed) + "\n")
        for r in rows:
            values = [float(x) for x in r]
            values[1:15] = [np.degrees(x) for x in values[1:15]]
            f.write(",".join(repr(x) for x in values) + "\n")
    mapped = identify(tmp_path / "ros.csv", tmp_path / "ros", "--holdout", "0.4",
                      "--torque-offsets", "--columns",
                      "t=time,q=/joint_states/position.{i0},dq=/joint_states/velocity.{i0},"
                      "tau=/joint_states/effort.{i0},q_scale=deg,dq_scale=deg")
    assert names[0] == "t"
    assert np.allclose(numbers(mapped["estimates"]), numbers(real["estimates"]), rtol=1e-6,
                       atol=1e-9)
    bad = run_cli("identify", str(tmp_path / "ros.csv"), PANDA, "--out", str(tmp_path / "bad"),
                  "--columns", "t=time,q=/joint_states/pos.{i0}", check=False)
    assert bad.returncode == 2 and "no column '/joint_states/pos.0'" in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_feasible_fit_and_urdf_out_on_the_degraded_log(logs, tmp_path):
    """identify(feasible=True, urdf_out=...) on the degraded Panda log: converged, strictly
    feasible, every joint's residual within 10 % of the least squares'; the URDF written is the
    result's text; the input URDF and the twin are refused (ValueError), nothing written."""
    if not cadapt.feasible_available():
        pytest.skip("built without Ipopt")
    out = tmp_path / "fit.urdf"
    r = cadapt.identify(str(logs / "real.csv"), PANDA, asymmetric=True, torque_offsets=True,
                        urdf_out=str(out))
    f = r.feasible
    assert f["converged"] and f["iterations"] > 0, f["stop_reason"]
    assert np.all(f["min_eigenvalue"] >= 0.999 * f["margin"])
    assert np.all(f["residual_rms"] <= 1.1 * f["ls_residual_rms"])
    assert out.read_text() == r.urdf and "<dynamics damping=" in r.urdf
    urdf = os.path.join(SOURCE_DIR, "models", "panda.urdf")
    with pytest.raises(ValueError, match="input URDF"):
        cadapt.identify(str(logs / "real.csv"), PANDA, urdf_out=urdf)
    run_cli("simulate", "--out", str(tmp_path / "twin"), "--no-plots", "--quiet", "--set",
            "simulation.duration=0.5")
    with pytest.raises(ValueError, match="URDF arm"):
        cadapt.identify(str(tmp_path / "twin" / "log.csv"), urdf_out=str(tmp_path / "twin.urdf"))
    assert not (tmp_path / "twin.urdf").exists()
