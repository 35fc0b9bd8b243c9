"""Shared fixtures of the footstep_mpc pytest suite (run by ctest: `python_pytest`).

The environment comes from tests/CMakeLists.txt: PYTHONPATH (the build tree's python/),
FMPC_BINARY (the fmpc command, the reference the module is compared against),
FMPC_SOURCE_DIR and FMPC_SHARED_DIR.
"""

import json
import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def source_dir():
    return os.environ.get("FMPC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture(scope="session")
def fmpc():
    binary = os.environ.get("FMPC_BINARY")
    if not binary or not os.path.exists(binary):
        pytest.skip("FMPC_BINARY (the fmpc command) not set: run through ctest")
    return binary


@pytest.fixture(scope="session")
def shared_dir():
    return os.environ.get("FMPC_SHARED_DIR", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared"))


def run_fmpc(binary, *args):
    """Runs the fmpc command; returns its stdout (fails the test on a nonzero exit code)."""
    r = subprocess.run([binary, *args], capture_output=True, text=True)
    assert r.returncode == 0, "fmpc %s failed (%d): %s%s" % (" ".join(args), r.returncode, r.stdout, r.stderr)
    return r.stdout


def read_json(path):
    with open(path) as f:
        return json.load(f)
