#!/usr/bin/env bash
# Regenerates the held-out sequences under datasets/heldout/ (or OUT_DIR) with
# invjac-make-heldout: ray cast (scene/raycast.hpp), not rendered by the
# ViewRenderer the tracker was tuned on. Generated once; the tracker must not
# be tuned on them (datasets/README.md). The output is a function of the
# arguments below and of the texture images, which come from ViSP's data
# package (visp-images-data; scripts/install-deps.sh visp-images-data) and,
# for the text, from OpenCV's drawing; each folder also keeps its texture.png.
#
#   scripts/make-heldout.sh             # uses $BUILD_DIR/apps/invjac-make-heldout (default build/)
#   OUT_DIR=/tmp/ho scripts/make-heldout.sh
#   scripts/make-heldout.sh --check     # regenerate into a temporary folder and compare
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# shellcheck source=dataset-check.sh
. "$root/scripts/dataset-check.sh"
build=${BUILD_DIR:-$root/build}
app=${MAKE_HELDOUT:-$build/apps/invjac-make-heldout}
images=${VISP_IMAGES:-/usr/share/visp-images-data/ViSP-images}
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; fi
out=${OUT_DIR:-$root/datasets/heldout}
if [[ $check == 1 ]]; then out=$(mktemp -d); trap 'rm -rf "$out"' EXIT; fi
if [[ ! -x "$app" ]]; then
  echo "make-heldout.sh: $app not found; build it first (cmake --build $build --target invjac-make-heldout)" >&2
  exit 1
fi
if [[ ! -f "$images/Klimt/Klimt.pgm" ]]; then
  echo "make-heldout.sh: ViSP's images are not under $images (install visp-images-data or set VISP_IMAGES)" >&2
  exit 1
fi
klimt=$images/Klimt/Klimt.pgm
solvay=$images/Solvay/Solvay_conference_1927_Version2_1280x881.png
solvay_large=$images/Solvay/Solvay_conference_1927_Version2_2126x1463.png
mire=$images/mire/mire.pgm

# name | arguments (320x240, f = 250 px, 120 frames unless said)
specs=(
  "klimt-blur|--texture $klimt --exposure 0.8 --speed 1.6 --seed 11"
  "solvay-occluder|--texture $solvay --crop 180,280,900,440 --target-px 180 --exposure 0.5 --occluder-passes 2 --occluder-texture $klimt --seed 12"
  "face-light|--texture $solvay_large --crop 1100,700,170,170 --light-change --noise 1 --seed 13"
  "mire-jumps|--texture $mire --jumps 4 --jump-frames 10 --seed 14"
  "text-tilt|--texture text --tilt 30 --depth-ratio 0.3 --speed 0.6 --jumps 2 --jump-frames 6 --seed 15"
)
for spec in "${specs[@]}"; do
  name=${spec%%|*}
  args=${spec#*|}
  rm -rf "${out:?}/$name"
  # shellcheck disable=SC2086
  "$app" --out "$out/$name" --frames 120 $args --quiet
done

if [[ $check == 1 ]]; then
  status=0
  for spec in "${specs[@]}"; do
    name=${spec%%|*}
    same_sequence "$out/$name" "$root/datasets/heldout/$name" "$name" || status=1
  done
  [[ $status == 0 ]] && echo "make-heldout.sh: regenerated sequences match the committed ones" >&2
  exit $status
fi
du -sh "$out"/*
