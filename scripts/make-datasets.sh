#!/usr/bin/env bash
# Regenerates the committed synthetic sequences under datasets/ (or OUT_DIR)
# with invjac-make-dataset. The output is a function of the arguments below
# only (not of the thread count), so a rerun reproduces the committed frames
# pixel for pixel and the CSV/JSON files byte for byte.
#
#   scripts/make-datasets.sh            # uses $BUILD_DIR/apps/invjac-make-dataset (default build/)
#   MAKE_DATASET=/path/to/invjac-make-dataset OUT_DIR=/tmp/ds scripts/make-datasets.sh
#   scripts/make-datasets.sh --check    # regenerate into a temporary folder and compare
#
# Choices (see datasets/README.md): 100 frames each, built-in texture,
# uniform gray background; only the photometric sequence has noise (sigma 1),
# because noise dominates PNG size. Total about 35 MB.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=dataset-check.sh
. "$root/scripts/dataset-check.sh"
build=${BUILD_DIR:-$root/build}
app=${MAKE_DATASET:-$build/apps/invjac-make-dataset}
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; fi
out=${OUT_DIR:-$root/datasets}
if [[ $check == 1 ]]; then out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; fi
if [[ ! -x "$app" ]]; then
  echo "make-datasets.sh: $app not found; build it first (cmake --build $build --target invjac-make-dataset)" >&2
  exit 1
fi

# name | arguments
specs=(
  "slow|--motion slow --frames 100 --seed 1"
  "fast|--motion fast --frames 100 --seed 2"
  "very-fast|--motion very-fast --frames 100 --seed 3"
  "photometric|--motion medium --frames 100 --seed 4 --photometric --noise 1"
  "blur-occlusion|--motion medium --frames 100 --seed 5 --blur --occluder"
)
for spec in "${specs[@]}"; do
  name=${spec%%|*}
  args=${spec#*|}
  rm -rf "${out:?}/$name"
  # shellcheck disable=SC2086
  "$app" --out "$out/$name" $args
done

if [[ $check == 1 ]]; then
  status=0
  for spec in "${specs[@]}"; do
    name=${spec%%|*}
    same_sequence "$out/$name" "$root/datasets/$name" "$name" || status=1
  done
  [[ $status == 0 ]] && echo "make-datasets.sh: regenerated datasets match the committed ones" >&2
  exit $status
fi
du -sh "$out"
