"""Shared helpers of the Python tests: the command line (the oracle) and seeded states."""

import contextlib
import json
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

SOURCE_DIR = os.environ.get("CADAPT_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))


def cli_path():
    path = os.environ.get("CADAPT_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("CADAPT_CLI (the cadapt binary) not set: run through ctest")
    return path


def run_cli(*args, check=True):
    """Runs the cadapt binary (no shell); returns the CompletedProcess."""
    r = subprocess.run([cli_path(), *args], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"cadapt {' '.join(args)} exited {r.returncode}: {r.stderr}")
    return r


def cli_json(*args):
    return json.loads(run_cli(*args).stdout)


def same(a, b):
    """Equality of JSON values with NaN (None in JSON) equal to NaN."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


def files(folder):
    """The files below `folder`, as sorted relative paths."""
    return sorted(os.path.relpath(os.path.join(d, f), folder)
                  for d, _, names in os.walk(folder) for f in names)


def csv_list(x):
    return ",".join(repr(float(v)) for v in x)


@pytest.fixture
def rng():
    return np.random.default_rng(20250237)


def model_file(name):
    return os.path.join(SOURCE_DIR, "models", name)


@contextlib.contextmanager
def ctrl_c_inside(name):
    """SIGINT to this process once the main thread is inside the extension's function `name`
    (e.g. "_identify"), as a Ctrl-C during that call: a profile hook sees the call begin, a
    thread sends the signal once the hook has returned (the main thread then goes straight into
    the call, with no point where Python would handle the signal before it). Not a sleep of a
    guessed length: on a busy machine that came before the call or after its end."""
    called = threading.Event()
    finished = threading.Event()
    main = threading.get_ident()

    def hook(frame, event, arg):
        if event == "c_call" and getattr(arg, "__name__", None) == name:
            called.set()

    def send():
        while not finished.is_set():
            if called.is_set() and sys._current_frames()[main].f_code is not hook.__code__:
                os.kill(os.getpid(), signal.SIGINT)
                return
            time.sleep(0.001)  # a poll, not a threshold

    sender = threading.Thread(target=send)
    sender.start()
    sys.setprofile(hook)
    try:
        yield
    finally:
        sys.setprofile(None)
        finished.set()
        sender.join()
