"""Shared fixtures of the Python tests: where the sources, the build and the apps are.

ctest sets INVJAC_SOURCE_DIR, INVJAC_BINARY_DIR and PYTHONPATH=BUILD/python;
run by hand: PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("INVJAC_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY_DIR = pathlib.Path(os.environ.get("INVJAC_BINARY_DIR", SOURCE_DIR / "build"))
DATASETS = SOURCE_DIR / "datasets"


def app(name):
    path = BINARY_DIR / "apps" / name
    if not path.exists():
        pytest.skip(f"{path} not built")
    return str(path)


def run_app(name, *args):
    """Runs an app; returns the CompletedProcess (stdout and stderr as text)."""
    return subprocess.run([app(name), *map(str, args)], capture_output=True, text=True, timeout=300)


@pytest.fixture
def datasets():
    return DATASETS
