#!/usr/bin/env bash
# Quick start, command 1: install dependencies, build, and run the main job on
# the bundled defaults. Outputs go to out/ (override with OUT=DIR):
#   out/paper.txt, paper.json           Section II of the paper (invjac-paper)
#   out/track/{track.csv,overlay.mp4,summary.json}
#                                       the hyperplane tracker on datasets/very-fast
#   out/servo/<method>/..., summary.json  all servo laws on paper-rot180
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT:-$root/out}
"$root/scripts/install-deps.sh"
BUILD_DIR=$build "$root/scripts/build.sh"
mkdir -p "$out/track" "$out/servo"

# Each app prints its JSON summary last on stdout; keep it beside the text.
json_tail() { sed -n '/^{/,$p' "$1" > "$2"; }

echo "== invjac-paper: Section II of the paper ==" >&2
"$build/apps/invjac-paper" --json > "$out/paper.txt"
tail -n 1 "$out/paper.txt" > "$out/paper.json"
sed '$d' "$out/paper.txt"

echo "== invjac-track: datasets/very-fast (20-35 px per frame, rolls up to 60 deg) ==" >&2
"$build/apps/invjac-track" --input "$root/datasets/very-fast" --output "$out/track/track.csv" \
  --overlay "$out/track/overlay.mp4" --json > "$out/track/summary.txt"
json_tail "$out/track/summary.txt" "$out/track/summary.json"
sed '/^{/,$d' "$out/track/summary.txt"

echo "== invjac-servo: paper-rot180, every control law ==" >&2
"$build/apps/invjac-servo" --scenario paper-rot180 --method all --out "$out/servo" --json > "$out/servo/summary.txt"
sed '/^{/,$d' "$out/servo/summary.txt"
rm -f "$out/track/summary.txt" "$out/servo/summary.txt"
echo "Outputs in $out (overlay video: $out/track/overlay.mp4, servo figures: $out/servo/*/image_trajectories.png)" >&2
