#!/usr/bin/env bash
# Side-by-side comparison with ViSP (not part of CI): installs ViSP when
# missing (libvisp-dev, visp-images-data), builds invjac with the comparison
# tool and runs it on the bundled datasets, ViSP's mire-2 sequence, the
# paper's servo scenarios and ViSP's photometric example scene.
#   OUT=DIR (default out/compare-visp)  BUILD_DIR=DIR (default build)
# Extra arguments go to invjac-compare-visp (see its --help), e.g.
#   scripts/compare-visp.sh --sections track --frames 30
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT:-$root/out/compare-visp}
jobs=${JOBS:-2}

"$root/scripts/install-deps.sh" libvisp-dev visp-images-data
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=${BUILD_TYPE:-Release} >/dev/null
if ! cmake --build "$build" --target help | grep -q invjac-compare-visp; then
  echo "compare-visp: error: CMake did not find ViSP (find_package(VISP)); see $build/CMakeCache.txt" >&2
  exit 1
fi
cmake --build "$build" --target invjac-compare-visp -j "$jobs"
mkdir -p "$out"
cd "$root"
"$build/compare/invjac-compare-visp" --out "$out" --datasets "$root/datasets" "$@"
echo "compare-visp: results in $out (compare.json, *.csv, img/)" >&2
