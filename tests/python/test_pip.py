"""The package as Python users install it: pip into a fresh venv, and a wheel.

Both build the extension module through setup.py with INVJAC_CMAKE_BUILD_DIR
set to this build folder (already built: nothing is compiled again), with
the system's setuptools and no download (--no-build-isolation --no-index).
"""
import os
import subprocess
import sys
import zipfile

import pytest

from conftest import BINARY_DIR, SOURCE_DIR

PYTHON = "/usr/bin/python3"


def environment():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "PIP_INDEX_URL")}
    env["INVJAC_CMAKE_BUILD_DIR"] = str(BINARY_DIR)
    env["PIP_NO_INDEX"] = "1"  # PyPI is never asked
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def run(args, cwd, env):
    p = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{args}\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return p


@pytest.fixture(scope="module")
def venv(tmp_path_factory):
    if not os.path.exists(PYTHON):
        pytest.skip("no /usr/bin/python3")
    if subprocess.run([PYTHON, "-c", "import ensurepip, setuptools"], capture_output=True).returncode != 0:
        pytest.skip("python3-venv or python3-setuptools is not installed (scripts/install-deps.sh installs them)")
    root = tmp_path_factory.mktemp("venv")
    run([PYTHON, "-m", "venv", "--system-site-packages", root / "venv"], root, environment())
    return root / "venv"


def test_pip_install_into_a_venv(venv, tmp_path):
    env = environment()
    run([venv / "bin" / "pip", "install", "--no-build-isolation", "--no-index", SOURCE_DIR], tmp_path, env)
    # From another folder, the installed package (not the build tree's).
    script = ("import invjac, numpy as np; print(invjac.__file__); print(invjac.__version__); "
              "img = invjac.render(invjac.Camera(), invjac.PlanarTarget.builtin(), invjac.pose([0, 0, 3], [0, 0, 0.3])); "
              "print(img.shape, img.dtype)")
    out = run([venv / "bin" / "python", "-c", script], tmp_path, env).stdout.splitlines()
    assert out[0].startswith(str(venv)), out
    assert out[1] == (SOURCE_DIR / "CMakeLists.txt").read_text().split("project(invjac VERSION ")[1].split()[0]
    assert out[2] == "(480, 640) uint8"
    site = os.path.dirname(out[0])
    for stub in ("__init__.pyi", "_invjac.pyi", "py.typed"):
        assert os.path.exists(os.path.join(site, stub)), stub
    run([venv / "bin" / "pip", "uninstall", "--yes", "invjac"], tmp_path, env)
    assert not os.path.exists(site)


def test_build_gives_a_wheel(tmp_path):
    if subprocess.run([PYTHON, "-c", "import build, wheel, setuptools"], capture_output=True).returncode != 0:
        pytest.skip("python3-build, python3-wheel or python3-setuptools is not installed "
                    "(scripts/install-deps.sh installs them)")
    run([PYTHON, "-m", "build", "--no-isolation", "--wheel", "--outdir", tmp_path, SOURCE_DIR], tmp_path, environment())
    wheels = list(tmp_path.glob("invjac-*.whl"))
    assert len(wheels) == 1, wheels
    names = zipfile.ZipFile(wheels[0]).namelist()
    assert any(n.startswith("invjac/_invjac.") and n.endswith(".so") for n in names), names
    for n in ("invjac/__init__.py", "invjac/__init__.pyi", "invjac/_invjac.pyi", "invjac/py.typed"):
        assert n in names, n
    # Built for this interpreter's ABI (ctest runs the tests with /usr/bin/python3).
    tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
    assert f"-{tag}-{tag}-linux_" in wheels[0].name, wheels[0].name
