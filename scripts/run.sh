#!/usr/bin/env bash
# Quick start, command 1: install dependencies, build, and run the main job on
# the bundled defaults. Outputs go to out/ (override with OUT=DIR).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT:-$root/out}
"$root/scripts/install-deps.sh"
BUILD_DIR=$build "$root/scripts/build.sh"
mkdir -p "$out"

echo "== invjac-paper: Section II of the paper ==" >&2
"$build/apps/invjac-paper" --json > "$out/paper.txt"
tail -n 1 "$out/paper.txt" > "$out/paper.json"
sed '$d' "$out/paper.txt"
echo "Outputs in $out" >&2
