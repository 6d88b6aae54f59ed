"""Shared fixtures.  Tests name the independent reference they check against."""

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# The firmware's build and SITL tools (fwbuild, sitl, gcs_link) are scripts in
# firmware/tools, not part of the package: the firmware tests import them from there.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "firmware" / "tools"))


@pytest.fixture(scope="session")
def f450():
    from quadlab.params import load_airframe

    return load_airframe("f450")


@pytest.fixture(scope="session")
def thesis():
    from quadlab.params import load_airframe

    return load_airframe("thesis")
