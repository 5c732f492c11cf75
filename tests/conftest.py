"""Test settings: tests run the models' machine code, as users do (DRIVETRAIN_JIT=1); the
``without_machine_code`` fixture runs a test on the fallback path, CasADi's evaluation and
scikit-sundae (DRIVETRAIN_JIT=0).  Compiled models go to a cache folder of the test session."""

import os
import pathlib
import tempfile

os.environ.setdefault("DRIVETRAIN_JIT", "1")
# two test workers on two cores: numerical libraries with threads of their own only spin
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("DRIVETRAIN_CACHE", str(pathlib.Path(tempfile.gettempdir()) / "drivetrain-test-cache"))

import pytest  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"


@pytest.fixture(params=["machine code", "CasADi"])
def both_paths(request, monkeypatch):
    """Run the test on both evaluation paths: machine code, and the CasADi fallback."""
    monkeypatch.setenv("DRIVETRAIN_JIT", "1" if request.param == "machine code" else "0")
    return request.param


def reference_dir():
    path = SHARED / "reference"
    if not path.is_dir():
        pytest.skip("../shared/reference is not present")
    return path
