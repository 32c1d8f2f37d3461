"""The supervisor and fault injection from Python, the friction truth models and the plants
built in Python: against their closed forms, against the configured run, and against the
command line for the same configuration."""

import json
import math
import subprocess
import sys
import types

import numpy as np
import pytest

import cadapt
from conftest import run_cli
from test_control import own_loop
from test_simulate import read_log, same

DURATION = 2.0
LIMITS = [200.0, 30.0]


def cli_folder(tmp_path, *sets):
    out = tmp_path / "cli"
    args = ["simulate", "--no-plots", "--quiet", "--out", str(out)]
    for s in sets:
        args += ["--set", s]
    run_cli(*args, check=False)  # a stopped run exits 3 (docs/cli.md)
    return out


def assert_printed_equal(mine, csv_column, name):
    printed = np.array([float(f"{x:.10g}") for x in mine])
    assert np.array_equal(printed, csv_column, equal_nan=True), name


# --- The supervisor and fault injection: configured as on the command line ---------------------

@pytest.mark.parametrize("sets, overrides, reason, joint", [
    (["faults=[{type: nan, joint: 1, at: 2.0}]"],
     {"faults": [{"type": "nan", "joint": 1, "at": 2.0}]}, "non_finite_measurement", 1),
    (["safety.max_tracking_error=[0.001, 0.001]"],
     {"safety": {"max_tracking_error": np.array([1e-3, 1e-3])}}, "tracking_error", 2),
])
def test_supervisor_trip_equals_the_command_line(tmp_path, sets, overrides, reason, joint):
    cli = cli_folder(tmp_path, "simulation.duration=5", *sets)
    r = cadapt.simulate(overrides={"simulation.duration": 5, **overrides}, out=tmp_path / "py")
    for name in ("log.csv", "metrics.json", "config.yaml"):
        assert (cli / name).read_bytes() == (tmp_path / "py" / name).read_bytes(), name
    with open(cli / "metrics.json") as f:
        metrics = json.load(f)
    assert same(metrics, r.metrics)
    assert r.status == "stopped" and r.stop_reason == reason == metrics["stop_reason"]
    event = metrics["safety_event"]
    assert r.safety["reason"] == event["reason"] == reason
    assert r.safety["joint"] == event["joint"] == joint
    assert r.safety["time"] == event["time"] and r.safety["time"] < 5
    value = r.safety["value"]
    assert (event["value"] is None and math.isnan(value)) or value == event["value"]


def test_a_completed_run_has_no_trip():
    r = cadapt.simulate(overrides={"simulation.duration": 0.5})
    assert r.status == "completed" and r.stop_reason is None and r.safety is None
    assert r.metrics["status"] == "completed" and "safety_event" not in r.metrics


# --- Friction truth models against their closed forms (docs/theory.md §7) ----------------------

def test_stribeck_is_its_formula(rng):
    kw = dict(coulomb_pos=[7.0, 1.7, 0.4], coulomb_neg=[6.0, 1.4, 0.5], static_level=[9.0, 2.2, 1.0],
              stribeck_velocity=[0.05, 0.1, 0.02], viscous=[2.3, 0.18, 0.05])
    f = cadapt.StribeckFriction(**kw, exponent=1.5, tanh_slope=80.0)
    assert f.name == "stribeck" and f.num_joints == 3
    k = {key: np.array(v) for key, v in kw.items()}
    for dq in rng.uniform(-0.5, 0.5, size=(20, 3)):
        fc = np.where(dq > 0, k["coulomb_pos"], k["coulomb_neg"])
        level = fc + (k["static_level"] - fc) * np.exp(-np.abs(dq / k["stribeck_velocity"]) ** 1.5)
        expected = level * np.tanh(80.0 * dq) + k["viscous"] * dq
        np.testing.assert_allclose(f.torque(0.0, dq), expected, rtol=1e-14, atol=1e-14)


def test_sigmoid_is_its_formula(rng):
    f = cadapt.SigmoidFriction.panda()
    assert f.num_joints == 7 and np.array_equal(f.torque(0.0, np.zeros(7)), np.zeros(7))
    c = cadapt.default_config()["plant"]["friction"]
    two = cadapt.SigmoidFriction()
    p1, p2, p3 = (np.array(c[k]) for k in ("sigmoid_phi1", "sigmoid_phi2", "sigmoid_phi3"))
    sig = lambda x: 1.0 / (1.0 + np.exp(-x))
    for dq in rng.uniform(-1.0, 1.0, size=(20, 2)):
        expected = p1 * sig(p2 * (dq + p3)) - p1 * sig(p2 * p3)
        np.testing.assert_allclose(two.torque(0.0, dq), expected, rtol=1e-12, atol=1e-14)


def test_lugre_settles_on_its_steady_state_curve():
    f = cadapt.LuGreFriction()
    c = cadapt.default_config()["plant"]["friction"]
    fs, vs, s2 = (np.array(c[k]) for k in ("static_level", "stribeck_velocity", "viscous"))
    for dq in (np.array([0.03, -0.2]), np.array([-0.01, 0.5])):
        f.reset()
        assert np.array_equal(f.bristle_state, np.zeros(2))
        for k in range(2000):  # 2 s at constant velocity: z reaches g(v)/sigma0 sgn v
            f.advance(k * 1e-3, dq, 1e-3)
        fc = np.where(dq > 0, c["coulomb_pos"], c["coulomb_neg"])
        g = fc + (fs - fc) * np.exp(-(dq / vs) ** 2)
        np.testing.assert_allclose(f.torque(2.0, dq), g * np.sign(dq) + s2 * dq, rtol=1e-9)


@pytest.mark.parametrize("name, cls", [("stribeck", cadapt.StribeckFriction),
                                       ("lugre", cadapt.LuGreFriction),
                                       ("sigmoid", cadapt.SigmoidFriction),
                                       ("paper", cadapt.PaperFriction)])
def test_defaults_are_the_configurations_model(rng, name, cls):
    mine, configured = cls(), cadapt.make_friction(name)
    assert mine.name == configured.name == name
    for dq in rng.uniform(-0.3, 0.3, size=(10, 2)):
        assert np.array_equal(mine.torque(1.0, dq), configured.torque(1.0, dq))
    for a, b in zip(mine.equivalent_coefficients(0.0), configured.equivalent_coefficients(0.0)):
        assert np.array_equal(a, b)


# --- Plants built in Python drive the configured run: the command line's numbers -------------

def loop_with_plant(overrides, plant):
    sc = cadapt.build_scenario(overrides=overrides)
    w = types.SimpleNamespace(settings=sc.settings, controller=sc.controller, sensors=sc.sensors,
                              trajectory=sc.trajectory, plant=plant)
    return own_loop(w)


@pytest.mark.parametrize("name, friction", [
    ("stribeck", lambda: cadapt.StribeckFriction()),
    ("lugre", lambda: cadapt.LuGreFriction()),
    ("sigmoid", lambda: "sigmoid"),  # by name
])
def test_simulated_plant_from_python_equals_the_command_line(tmp_path, name, friction):
    overrides = {"simulation.duration": DURATION, "plant.friction.model": name}
    plant = cadapt.SimulatedPlant(cadapt.TwoLinkArm(), friction(), LIMITS)
    mine = loop_with_plant(overrides, plant)
    ref = cadapt.simulate(overrides=overrides).log
    cli = read_log(cli_folder(tmp_path, f"simulation.duration={DURATION}",
                              f"plant.friction.model={name}") / "log.csv")
    for i in range(2):
        for key in ("q", "dq", "tau"):
            assert np.array_equal(mine[key][:, i], ref[f"{key}{i + 1}"]), f"{key}{i + 1}"
            assert_printed_equal(mine[key][:, i], cli[f"{key}{i + 1}"], f"{key}{i + 1}")


@pytest.mark.skipif(not cadapt.mujoco_available(), reason="this build has no MuJoCo")
def test_mujoco_plant_from_python_equals_the_command_line(tmp_path):
    overrides = {"simulation.duration": DURATION, "plant.backend": "mujoco",
                 "plant.friction.model": "stribeck"}
    plant = cadapt.MujocoPlant(friction=cadapt.StribeckFriction())
    assert plant.name == "mujoco" and plant.num_joints == 2
    assert isinstance(cadapt.make_plant(backend="mujoco"), cadapt.MujocoPlant)
    mine = loop_with_plant(overrides, plant)
    cli = read_log(cli_folder(tmp_path, f"simulation.duration={DURATION}", "plant.backend=mujoco",
                              "plant.friction.model=stribeck") / "log.csv")
    for i in range(2):
        for key in ("q", "dq", "tau"):
            assert_printed_equal(mine[key][:, i], cli[f"{key}{i + 1}"], f"{key}{i + 1}")


@pytest.mark.skipif(not cadapt.mujoco_available(), reason="this build has no MuJoCo")
def test_mujoco_dynamics_is_the_twins(rng):
    arm, plant = cadapt.TwoLinkArm(), cadapt.MujocoPlant()
    for _ in range(5):
        q, dq = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        M, bias = plant.dynamics(q, dq)
        np.testing.assert_allclose(M, arm.mass_matrix(q), rtol=1e-9, atol=1e-12)
        expected = arm.coriolis_matrix(q, dq) @ dq + arm.gravity(q)
        np.testing.assert_allclose(bias, expected, rtol=1e-9, atol=1e-9)


def test_bad_friction_and_plant_arguments():
    arm = cadapt.TwoLinkArm()
    with pytest.raises(ValueError, match=r"friction: expected one of none \| paper .* got 'lugr'"):
        cadapt.SimulatedPlant(arm, "lugr", LIMITS)
    with pytest.raises(ValueError, match="friction: expected a model of 2 joints, got 7"):
        cadapt.SimulatedPlant(arm, cadapt.SigmoidFriction.panda(), LIMITS)
    with pytest.raises(ValueError, match=r"coulomb_pos: required for 3 joints"):
        cadapt.StribeckFriction(viscous=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"coulomb_neg: expected an array of shape \(2,\)"):
        cadapt.LuGreFriction(coulomb_pos=[1.0, 2.0], coulomb_neg=[1.0])
    with pytest.raises(ValueError, match="stribeck_velocity"):
        cadapt.StribeckFriction(stribeck_velocity=[0.0, 0.1])
    with pytest.raises(cadapt.ConfigError) as e:
        cadapt.make_friction("coulomb")
    assert e.value.key == "plant.friction.model"
    if cadapt.mujoco_available():
        with pytest.raises(ValueError, match="integrator: expected one of rk4"):
            cadapt.MujocoPlant(integrator="rk5")
        with pytest.raises(ValueError, match="mjcf, file: expected one of them"):
            cadapt.MujocoPlant("<mujoco/>", file="x.xml")



@pytest.mark.parametrize("limits, found", [([-1.0, -1.0], "-1"), ([200.0, 0.0], "0"),
                                           ([math.nan, math.nan], "nan"),
                                           ([200.0, math.inf], "inf")])
def test_torque_limits_are_finite_and_positive(limits, found):
    # A clamp to [-limit, limit] with a limit <= 0 turns +100 N m into -1 N m; a NaN clips
    # nothing: both plants refuse such limits in their C++ constructors.
    arm = cadapt.TwoLinkArm()
    message = rf"torque_limits\[\d\]: expected a finite number > 0 .* found {found}"
    with pytest.raises(ValueError, match=message):
        cadapt.SimulatedPlant(arm, "none", limits)
    if cadapt.mujoco_available():
        with pytest.raises(ValueError, match=message):
            cadapt.MujocoPlant(torque_limits=limits)

# --- The result's log: no NumPy until it is read, then views of one buffer --------------------

def test_a_run_whose_log_is_not_read_does_not_import_numpy():
    code = ("import sys, cadapt; r = cadapt.simulate(overrides={'simulation.duration': 0.1}); "
            "print('numpy' in sys.modules, r.status); r.log; print('numpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "completed", "True"]


def test_log_columns_are_views_of_one_buffer():
    log = cadapt.simulate(overrides={"simulation.duration": 0.5}).log
    base = log["t"].base
    assert base is not None and all(col.base is base for col in log.values())
    assert all(col.flags["C_CONTIGUOUS"] and col.dtype == np.float64 for col in log.values())
    assert len(log["t"]) == 501 and log["t"][-1] == pytest.approx(0.5)
