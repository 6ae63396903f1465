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
echo "test.sh: all tests passed" >&2
