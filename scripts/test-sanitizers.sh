#!/usr/bin/env bash
# Builds the library and tests with ASan + UBSan (Debug-ish, -O1) and runs the suite.
# Any sanitizer report fails the run.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build-asan}
"$root/scripts/install-deps.sh"
generator=()
[ ! -f "$build/CMakeCache.txt" ] && command -v ninja >/dev/null && generator=(-G Ninja)
# -g1 (line tables) is all the sanitizers' reports need, and much cheaper
# to compile and link than full debug information. A unity build (a few
# sources per compiler run) halves the time of this stage; the Release
# build of scripts/test.sh stays file by file, so both ways are checked.
# The ViSP comparison tools (compare/) are built and tested in the Release
# stage only: under the sanitizers they would mostly instrument ViSP's
# calls, for a sixth of this stage's compile time. So are the Python
# package and its tests (an instrumented module cannot load into the
# uninstrumented /usr/bin/python3 without preloading the ASan runtime) and
# the Xvfb tests of --select/--show (LeakSanitizer flags the X and Qt
# libraries' own allocations); CMake leaves them out with INVJAC_SANITIZE.
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DINVJAC_SANITIZE=ON \
  -DINVJAC_BUILD_APPS=ON -DINVJAC_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_UNITY_BUILD=ON -DINVJAC_WITH_VISP=OFF >/dev/null
t=$SECONDS
cmake --build "$build" -j "$(nproc)"
echo "test-sanitizers.sh: build took $((SECONDS - t)) s" >&2
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# INVJAC_SANITIZED lets heavy tests shrink their problem sizes (same assertions).
export INVJAC_SANITIZED=1
t=$SECONDS
(cd "$build" && ctest --output-on-failure -j "$(nproc)")
echo "test-sanitizers.sh: ctest took $((SECONDS - t)) s" >&2
echo "test-sanitizers.sh: clean" >&2
