"""Test settings: most tests run the generated code uncompiled (DRIVETRAIN_JIT=0), so that a CI
machine with an empty numba cache stays fast; tests marked ``jit`` compile it with numba.
Generated code goes to a cache folder of the test session."""

import os
import pathlib
import tempfile

os.environ.setdefault("DRIVETRAIN_JIT", "0")
os.environ.setdefault("DRIVETRAIN_CACHE", str(pathlib.Path(tempfile.gettempdir()) / "drivetrain-test-cache"))

import pytest  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"


@pytest.fixture
def jit(monkeypatch):
    """Compile generated code with numba in this test."""
    monkeypatch.setenv("DRIVETRAIN_JIT", "1")


def reference_dir():
    path = SHARED / "reference"
    if not path.is_dir():
        pytest.skip("../shared/reference is not present")
    return path
