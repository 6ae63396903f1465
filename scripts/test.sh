#!/usr/bin/env bash
# Quick start, command 2: install dependencies, build, run the whole test suite,
# and prove that an installed invjac is usable through find_package(invjac).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
"$root/scripts/install-deps.sh"
BUILD_DIR=$build "$root/scripts/build.sh" -DINVJAC_WERROR=ON
(cd "$build" && ctest --output-on-failure -j "$(nproc)")
"$root/scripts/check-consumer.sh" "$build"
echo "test.sh: all tests passed" >&2
