"""Input files and paths from Python: every reader refuses a FIFO, a device, a folder or a name
with a NUL character by a ValueError naming it, without blocking; a configuration's string
values stay strings."""

import os
import subprocess
import sys
import textwrap

import pytest

import cadapt
from conftest import model_file

# Each reader of a file the module has, as Python code reading the file PATH.
READERS = {
    "UrdfArm": "cadapt.UrdfArm(PATH)",
    "simulate(config)": "cadapt.simulate(PATH)",
    "load_config(config)": "cadapt.load_config(PATH)",
    "robot.urdf": "cadapt.load_config({'robot': {'model': 'urdf', 'urdf': PATH}})",
    "identify(log)": "cadapt.identify(PATH, config={})",
}
if cadapt.mujoco_available():
    READERS["MujocoPlant(file)"] = "cadapt.MujocoPlant(file=PATH, torque_limits=[1.0, 1.0])"
    READERS["plant.model_file"] = ("cadapt.build_scenario(overrides={'plant.backend': 'mujoco', "
                                   "'plant.model_file': PATH})")


def outcome_in_child(code, path):
    """What `code` (reading `path`) raises, from a child interpreter killed after a minute: a
    reader that blocks fails the test instead of hanging it."""
    script = textwrap.dedent(f"""
        import cadapt
        PATH = {path!r}
        try:
            {code}
            print("read")
        except ValueError as e:
            print("ValueError: " + str(e))
        except Exception as e:
            print(type(e).__name__ + ": " + str(e))
    """)
    try:
        r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{code} blocked on {path} (killed after a minute)")
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


@pytest.fixture
def specials(tmp_path):
    fifo = tmp_path / "arm.fifo"
    os.mkfifo(fifo)
    big = tmp_path / "big"
    big.write_text("x")
    os.truncate(big, (2 << 30) + 1)  # sparse, over every reader's bound
    return [(str(fifo), "a FIFO, not a regular file"),
            ("/dev/zero", "a character device, not a regular file"),
            (str(tmp_path), "is a folder, not a regular file"),
            (str(big), "2147483649 bytes")]


@pytest.mark.parametrize("reader", sorted(READERS))
def test_every_reader_refuses_special_files_without_blocking(reader, specials):
    for path, found in specials:
        out = outcome_in_child(READERS[reader], path)
        assert out.startswith("ValueError: "), f"{reader} on {path}: {out}"
        assert path in out and found in out, f"{reader} on {path}: {out}"


def test_a_path_with_a_nul_is_refused_naming_the_argument(tmp_path):
    # The system would read tmp/arm (which exists) for tmp/arm\0.urdf.
    (tmp_path / "arm").write_text("not this one")
    name = str(tmp_path / "arm") + "\0.urdf"
    with pytest.raises(ValueError, match=r"^path: .*has a NUL character"):
        cadapt.UrdfArm(name)
    for call, argument in [(lambda: cadapt.simulate(name), "config"),
                           (lambda: cadapt.load_config(name), "config"),
                           (lambda: cadapt.build_scenario(name), "config"),
                           (lambda: cadapt.simulate(out=name), "out"),
                           (lambda: cadapt.compare(out=name), "out"),
                           (lambda: cadapt.identify(name), "log"),
                           (lambda: cadapt.identify(model_file("x"), validate=name), "validate"),
                           (lambda: cadapt.excite(out=name), "out")]:
        with pytest.raises(ValueError, match=f"^{argument}: .*has a NUL character"):
            call()
    assert not (tmp_path / "out").exists()
    # A NUL in a configuration's file name (a YAML "\0" or a Python string) is refused too.
    with pytest.raises(cadapt.ConfigError, match="has a NUL character"):
        cadapt.load_config({"robot": {"model": "urdf", "urdf": name}})
    if cadapt.mujoco_available():
        with pytest.raises(ValueError, match="has a NUL character"):
            cadapt.MujocoPlant(file=name, torque_limits=[1.0, 1.0])


@pytest.mark.parametrize("name", ["1e3", "0x10", "true", "null", "~", "1.5", ".nan", "yes"])
def test_string_values_stay_strings(name, tmp_path):
    config = cadapt.load_config({"scenario": {"name": name}})
    assert config["scenario"]["name"] == name
    run = cadapt.simulate({"scenario.name": name, "simulation.duration": 0.01}, out=tmp_path / "r")
    assert run.config["scenario"]["name"] == name
    # The dict a result gives back reads as the same configuration.
    assert cadapt.load_config(run.config)["scenario"]["name"] == name


def test_other_values_keep_their_types():
    config = cadapt.load_config({"faults": [{"type": "nan", "joint": 1, "at": 2.0}]})
    fault = config["faults"][0]
    assert fault["type"] == "nan" and fault["joint"] == 1 and fault["at"] == 2.0
    assert config["simulation"]["duration"] == 60.0
    assert config["simulation"]["substeps"] == 10
    assert config["sensors"]["quantize"] is True
    assert config["robot"]["urdf"] == ""
    assert config["hardware"]["udp"]["host"] == "127.0.0.1"
