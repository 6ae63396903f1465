#!/usr/bin/env bash
# A shared-library build (BUILD_SHARED_LIBS=ON) of the library and the
# Python package, installed and checked as check-consumer.sh checks the
# default static one: find_package(invjac), pkg-config and `import invjac`
# from the install prefix. BUILD_DIR defaults to build-shared.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build-shared}
BUILD_DIR=$build "$root/scripts/build.sh" -DBUILD_SHARED_LIBS=ON -DINVJAC_BUILD_TESTS=OFF -DINVJAC_BUILD_APPS=OFF \
  -DINVJAC_BUILD_BENCH=OFF -DINVJAC_WITH_VISP=OFF "$@"
lib=$(find "$build" -maxdepth 1 -name 'libinvjac.so*' -print -quit)
[ -n "$lib" ] || { echo "check-shared: no libinvjac.so in $build" >&2; exit 1; }
"$root/scripts/check-consumer.sh" "$build"
echo "check-shared: the shared library passes the consumer check ($lib)" >&2
