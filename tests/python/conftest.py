"""Shared fixtures of the Python module's tests: the module under test (from PYTHONPATH, as the
README documents), the vrf executable and the test data folder (both set by ctest)."""
import os
import pathlib
import subprocess

import pytest

import vrf  # noqa: F401  (imported here so that a missing module fails every test at collection)

TESTS = pathlib.Path(os.environ.get("VRF_TEST_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[1]))


@pytest.fixture
def tests_dir():
    return TESTS


@pytest.fixture
def vrf_cli():
    """Runs the vrf executable; returns the CompletedProcess (text output)."""
    executable = os.environ.get("VRF_EXECUTABLE")
    if not executable:
        pytest.skip("VRF_EXECUTABLE is not set (ctest sets it)")

    def run(*args, cwd=None):
        return subprocess.run([executable, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=240)

    return run
