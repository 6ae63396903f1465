#!/usr/bin/env bash
# Quick start, command 2: install dependencies, build, run the whole test suite,
# and prove that an installed invjac is usable through find_package(invjac).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
# Each phase reports its wall time on stderr (CI time is a budget).
phase() { local t=$SECONDS; "$@"; echo "test.sh: $(basename "$1") took $((SECONDS - t)) s" >&2; }
phase "$root/scripts/install-deps.sh"
BUILD_DIR=$build phase "$root/scripts/build.sh" -DINVJAC_WERROR=ON
t=$SECONDS
(cd "$build" && ctest --output-on-failure -j "$(nproc)")
echo "test.sh: ctest took $((SECONDS - t)) s" >&2
phase "$root/scripts/check-consumer.sh" "$build"
# `import invjac` from the system Python from now on, as `pip install -e`
# would: a .pth file in its site directory names the build tree's package
# (where it cannot be written, PYTHONPATH=$build/python does the same).
if [ -f "$build/python/invjac/__init__.py" ]; then
  site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])' 2>/dev/null || true)
  if [ -n "$site" ] && mkdir -p "$site" 2>/dev/null && echo "$build/python" >"$site/invjac-build.pth" 2>/dev/null; then
    echo "test.sh: the system Python imports invjac from $build/python ($site/invjac-build.pth)" >&2
  else
    echo "test.sh: to import invjac, set PYTHONPATH=$build/python" >&2
  fi
fi
echo "test.sh: all tests passed" >&2
