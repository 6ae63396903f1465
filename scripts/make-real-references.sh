#!/usr/bin/env bash
# Regenerates the references of ViSP's real footage for the robustness
# sweep, datasets/real/visp/<name>/reference.csv, for every entry of
# datasets/real/sweep.json that plays ViSP's images (visp-images-data). That
# footage has no annotation: invjac-track runs ECC and LK-Ceres from the
# entry's initial corners, and the reference is ECC's track (track-file
# format) with a row `ok` where both methods track the frame and agree
# within the manifest's agree_px (RMS corner distance), `lost` elsewhere: the
# sweep scores the ok rows only. The first row holds the initial corners.
# Also ECC's track on the bundled POT excerpt from its first annotation
# (the manifest's precision_check.ecc_track): the bar the default tracker's
# mean error is held to.
#
#   scripts/make-real-references.sh           # uses $BUILD_DIR/apps/invjac-track (default build/)
#   scripts/make-real-references.sh --check   # regenerate into a temporary folder and compare
#   VISP_IMAGES=/path/to/ViSP-images scripts/make-real-references.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
track=${TRACK:-$build/apps/invjac-track}
images=${VISP_IMAGES:-/usr/share/visp-images-data/ViSP-images}
manifest=$root/datasets/real/sweep.json
check=0
if [[ "${1:-}" == "--check" ]]; then check=1; fi
if [[ ! -x "$track" ]]; then
  echo "make-real-references.sh: $track not found; build it first (cmake --build $build --target invjac-track)" >&2
  exit 1
fi
if [[ ! -d "$images/mire-2" ]]; then
  echo "make-real-references.sh: ViSP's images are not under $images (install visp-images-data or set VISP_IMAGES)" >&2
  exit 1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# name, image pattern or video below ViSP-images, initial corners; then agree_px.
mapfile -t entries < <(/usr/bin/python3 -c '
import json, sys
m = json.load(open(sys.argv[1]))
for e in m["entries"]:
    if "visp" in e:
        print(e["name"], e["visp"], ",".join("%g" % v for v in e["init"]))
' "$manifest")
agree=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["agree_px"])' "$manifest")
# The POT excerpt (frames/%08d.jpg) and its first annotation row; ECC's track file.
read -r pot pot_init ecc_track < <(/usr/bin/python3 -c '
import json, os, sys
c = json.load(open(sys.argv[1]))["precision_check"]
row = open(os.path.join(sys.argv[2], c["pot"], "gt_points.txt")).readline().split()
print(c["pot"], ",".join(row), c["ecc_track"])
' "$manifest" "$root")

# ECC's rows, `ok` where LK-Ceres's row of the same frame is ok too and
# within $agree px (RMS over the 4 corners), `lost` elsewhere.
agreed() {
  awk -F, -v tol="$agree" '
    FNR == 1 { if (NR != 1) print; next }
    NR == FNR { lk[$1] = $0; next }
    {
      ok = 0
      if ($10 == "ok" && ($1 in lk)) {
        split(lk[$1], l, ",")
        if (l[10] == "ok") {
          s = 0
          for (k = 2; k <= 9; k += 2) s += ($k - l[k]) ^ 2 + ($(k + 1) - l[k + 1]) ^ 2
          ok = sqrt(s / 4) <= tol
        }
      }
      sub(/,[a-z]+$/, ok ? ",ok" : ",lost"); print
    }' "$2" "$1"
}

for entry in "${entries[@]}"; do
  read -r name spec init <<<"$entry"
  for method in ecc lk-ceres; do
    echo "make-real-references.sh: $name: $method" >&2
    "$track" --input "$images/$spec" --init "$init" --method "$method" --output "$work/$name-$method.csv" --quiet >/dev/null
  done
  mkdir -p "$work/$name"
  agreed "$work/$name-ecc.csv" "$work/$name-lk-ceres.csv" >"$work/$name/reference.csv"
  echo "make-real-references.sh: $name: $(grep -c ',ok$' "$work/$name/reference.csv") of $(($(wc -l <"$work/$name/reference.csv") - 1)) frames agree" >&2
done

echo "make-real-references.sh: $pot: ecc" >&2
"$track" --input "$root/$pot/frames/%08d.jpg" --init "$pot_init" --method ecc --output "$work/pot-ecc.csv" --quiet >/dev/null

# (committed file, generated file) pairs
outputs=("$root/$ecc_track" "$work/pot-ecc.csv")
for entry in "${entries[@]}"; do
  read -r name _ <<<"$entry"
  outputs+=("$root/datasets/real/visp/$name/reference.csv" "$work/$name/reference.csv")
done
status=0
for ((i = 0; i < ${#outputs[@]}; i += 2)); do
  committed=${outputs[i]} generated=${outputs[i + 1]}
  if [[ $check == 1 ]]; then
    cmp -s "$generated" "$committed" || { echo "differs: $committed" >&2; status=1; }
  else
    mkdir -p "$(dirname "$committed")"
    cp "$generated" "$committed.tmp" && mv "$committed.tmp" "$committed"
  fi
done
if [[ $check == 1 && $status == 0 ]]; then echo "make-real-references.sh: the references match the committed ones" >&2; fi
exit $status
