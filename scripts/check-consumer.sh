#!/usr/bin/env bash
# Installs a built invjac into a temporary prefix and builds a tiny consumer
# project against it with find_package(invjac).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$root/tests/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" -j "$(nproc)" >/dev/null
"$tmp/build/consumer"
# The Python package, when built, imports from the install prefix alone.
if [ -n "$(find "$tmp/prefix" -path '*/invjac/__init__.py' -print -quit)" ]; then
  pkg=$(dirname "$(dirname "$(find "$tmp/prefix" -path '*/invjac/__init__.py' -print -quit)")")
  (cd "$tmp" && PYTHONPATH="$pkg" /usr/bin/python3 -c "import invjac; print('python: invjac', invjac.__version__, 'from', invjac.__file__)")
fi
