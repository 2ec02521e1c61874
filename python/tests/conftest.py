"""Shared helpers of the sph_tube tests."""

import os
import pathlib
import shutil

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture
def out(tmp_path):
    """A fresh output folder path (not yet created)."""
    return tmp_path / "out"


def sph_binary():
    """The `sph` command: $SPH_BIN, else the workspace's release build, else
    one on PATH; None when there is none (then the CLI comparisons fail
    only where SPH_BIN was set, as CI sets it)."""
    given = os.environ.get("SPH_BIN")
    if given:
        return given
    built = REPO / "target" / "release" / "sph"
    if built.is_file():
        return str(built)
    return shutil.which("sph")
