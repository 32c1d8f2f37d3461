"""controller.adaptation (docs/theory.md 6.8) from Python: the key through simulate() equals the
command line, the options of CompositeOptions build the same controller, bad values are
ConfigError naming the key."""

import json

import numpy as np
import pytest

import cadapt
from conftest import run_cli, same

DURATION = 2.0


@pytest.mark.parametrize("law", ["least_squares", "memory"])
def test_the_key_through_simulate_equals_the_command_line(tmp_path, law):
    overrides = {"simulation.duration": DURATION, "controller.adaptation": law}
    py = cadapt.simulate(overrides=overrides)
    out = tmp_path / "run"
    run_cli("simulate", "--no-plots", "--quiet", "--out", str(out),
            "--set", f"simulation.duration={DURATION}", "--set", f"controller.adaptation={law}")
    with open(out / "metrics.json") as f:
        assert same(json.load(f), py.metrics)
    assert py.status == "completed"
    # The law changes the estimates (not the gradient law's run).
    gradient = cadapt.simulate(overrides={"simulation.duration": DURATION})
    assert not np.array_equal(py.log["theta1"], gradient.log["theta1"])
    assert "theta_learn_time_10pct" in py.metrics and "theta_learn_time_5pct" in py.metrics


def test_options_build_the_configured_least_squares_controller():
    overrides = {"simulation.duration": DURATION, "controller.adaptation": "least_squares",
                 "controller.least_squares.forgetting": 0.5}
    sc = cadapt.build_scenario(overrides=overrides)
    cfg = sc.config["controller"]
    options = cadapt.CompositeOptions()
    options.adaptation = "least_squares"
    assert options.adaptation == "least_squares"
    options.ls_forgetting = 0.5
    options.ls_gain_bound = cfg["least_squares"]["gain_bound"]
    options.ls_initial_gain = cfg["least_squares"]["initial_gain"]
    options.ls_prediction_weight = cfg["least_squares"]["prediction_weight"]
    options.torque_limits = sc.settings["torque_limits"]
    options.theta0 = cfg["initial"]["theta"]
    options.fc0 = cfg["initial"]["fc"]
    options.fv0 = cfg["initial"]["fv"]
    gains = cadapt.paper_gains()
    mine = cadapt.CompositeAdaptiveController(cadapt.TwoLinkArm().kinematics_only(), gains,
                                              options)
    # Both controllers stepped on the same inputs give the same torques and estimates.
    ref = sc.controller
    for c in (mine, ref):
        c.reset(0.0, [0.0, 0.0], [0.0, 0.0])
    rng = np.random.default_rng(7)
    for k in range(500):
        q, dq, qd, dqd, ddqd = (rng.uniform(-1, 1, 2) for _ in range(5))
        a = mine.update(k * 1e-3, q, dq, qd, dqd, ddqd)
        b = ref.update(k * 1e-3, q, dq, qd, dqd, ddqd)
        assert np.array_equal(a, b)
    assert np.array_equal(mine.theta, ref.theta)
    # P(0) = initial_gain * Gamma1, then symmetric positive definite.
    P = mine.gain
    assert P.shape == (4, 4)
    assert np.array_equal(P, P.T)
    assert np.all(np.linalg.eigvalsh(P) > 0)
    with pytest.raises(ValueError, match="adaptation"):
        options.adaptation = "kalman"


@pytest.mark.parametrize("key,value", [("controller.least_squares.forgetting", -1.0),
                                       ("controller.least_squares.gain_bound", 0.0),
                                       ("controller.least_squares.initial_gain", float("inf")),
                                       ("controller.least_squares.prediction_weight", 0.0),
                                       ("controller.memory.forgetting", 0.0),
                                       ("controller.memory.weight", -2.0),
                                       ("controller.adaptation", "rls")])
def test_bad_values_name_the_key(key, value):
    with pytest.raises(cadapt.ConfigError, match=key.replace(".", r"\.")):
        cadapt.simulate(overrides={"simulation.duration": 0.1, key: value})


def test_compare_rows_of_the_laws_equal_plain_runs():
    c = cadapt.compare(overrides={"simulation.duration": DURATION},
                       controllers=["composite_friction", "composite_friction+least_squares",
                                    "composite_friction+memory"], jobs=2)
    assert [r["outcome"] for r in c.runs] == ["completed"] * 3
    for run, law in zip(c.runs, ["gradient", "least_squares", "memory"]):
        alone = cadapt.simulate(overrides={"simulation.duration": DURATION,
                                           "controller.adaptation": law})
        assert same(run["metrics"], alone.metrics), law
    assert "composite_friction+memory" in c.summary_markdown
    with pytest.raises(cadapt.ConfigError, match="controller.adaptation"):
        cadapt.compare(overrides={"simulation.duration": 0.1},
                       controllers=["composite_friction+kalman"])
