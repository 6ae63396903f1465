#!/usr/bin/env bash
# Installs a built invjac into a temporary prefix and builds a tiny consumer
# project against it with find_package(invjac), then with pkg-config.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
cmake -S "$root/tests/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/build" -j "$(nproc)" >/dev/null
"$tmp/build/consumer"
# The same consumer built with pkg-config alone (invjac.pc), no CMake.
pc_dir=$(dirname "$(find "$tmp/prefix" -name invjac.pc -print -quit)")
read -r -a pc_flags <<<"$(PKG_CONFIG_PATH="$pc_dir" pkg-config --cflags --libs invjac)"
# (The RPATH finds a shared libinvjac at run time; a static one needs none.)
c++ -O1 "$root/tests/consumer/main.cpp" "${pc_flags[@]}" \
  -Wl,-rpath,"$(PKG_CONFIG_PATH="$pc_dir" pkg-config --variable=libdir invjac)" -o "$tmp/consumer-pc"
"$tmp/consumer-pc" | sed 's/^consumer:/consumer (pkg-config):/'
# The Python package, when built, imports from the install prefix alone.
if [ -n "$(find "$tmp/prefix" -path '*/invjac/__init__.py' -print -quit)" ]; then
  pkg=$(dirname "$(dirname "$(find "$tmp/prefix" -path '*/invjac/__init__.py' -print -quit)")")
  (cd "$tmp" && PYTHONPATH="$pkg" /usr/bin/python3 -c "import invjac; print('python: invjac', invjac.__version__, 'from', invjac.__file__)")
fi
