"""The extension module invjac._invjac, built by the project's CMake.

pyproject.toml holds the package's metadata; this file only says how the
compiled module is made: `cmake --build` of the `_invjac` target
(python/CMakeLists.txt), in INVJAC_CMAKE_BUILD_DIR when it names a
configured build folder (nothing to recompile when it is up to date: what
CI does), else in build/pip, configured here for this interpreter with the
library and the module only (a first build compiles the library: minutes).
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


def version():
    cmake = (ROOT / "CMakeLists.txt").read_text()
    return re.search(r"project\(invjac VERSION ([0-9.]+)", cmake).group(1)


def build_folder():
    given = os.environ.get("INVJAC_CMAKE_BUILD_DIR")
    if given:
        folder = Path(given).resolve()
        if not (folder / "CMakeCache.txt").is_file():
            sys.exit(f"invjac setup: INVJAC_CMAKE_BUILD_DIR={given} is not a configured CMake build folder")
        return folder
    folder = ROOT / "build" / "pip"
    if not (folder / "CMakeCache.txt").is_file():
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        subprocess.check_call(["cmake", "-S", str(ROOT), "-B", str(folder), *generator,
                               "-DCMAKE_BUILD_TYPE=Release", "-DINVJAC_BUILD_TESTS=OFF", "-DINVJAC_BUILD_APPS=OFF",
                               "-DINVJAC_BUILD_BENCH=OFF", "-DINVJAC_WITH_VISP=OFF",
                               f"-DPython3_EXECUTABLE={sys.executable}"])
    return folder


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        folder = build_folder()
        jobs = os.environ.get("JOBS", str(os.cpu_count() or 1))
        subprocess.check_call(["cmake", "--build", str(folder), "--target", "_invjac", "-j", jobs])
        # The module must be for this interpreter (a build folder configured for another Python is not).
        name = "_invjac" + sysconfig.get_config_var("EXT_SUFFIX")
        built = folder / "python" / "invjac" / name
        if not built.is_file():
            found = sorted(p.name for p in (folder / "python" / "invjac").glob("_invjac*"))
            sys.exit(f"invjac setup: {folder} holds no {name} for {sys.executable} (found: {found or 'none'}); "
                     "its CMake found no pybind11, NumPy or Python headers, or another Python")
        target = Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


# setuptools' own build files stay out of the CMake build folders and the sources.
build_base = str(Path(os.environ.get("INVJAC_CMAKE_BUILD_DIR", ROOT / "build")).resolve() / "setuptools")
os.makedirs(build_base, exist_ok=True)
setup(version=version(), ext_modules=[Extension("invjac._invjac", sources=[])], cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": build_base}, "egg_info": {"egg_base": build_base}})
