#!/usr/bin/env bash
# A build without the optional outputs (no OSMesa preview, no OpenVDB, no
# Python) and with only the portable kernels (what non-x86 CPUs get): it
# must build, refuse what it cannot write with a located scene error, run
# the reference scene without them, and give the same particles, pool,
# wet maps and stats as the full build's engine (the x86 kernels).
#   bash tests/minimal_build/run.sh BUILD_DIR [JOBS [FULL_ENGINE]]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
build=$1
jobs=${2:-2}
full=${3:-}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFOUNTAIN_WITH_PREVIEW=OFF \
  -DFOUNTAIN_WITH_OPENVDB=OFF -DFOUNTAIN_WITH_PYTHON=OFF -DFOUNTAIN_BUILD_TESTS=OFF \
  -DFOUNTAIN_BUILD_BENCH=OFF -DFOUNTAIN_PORTABLE_KERNELS=ON > /dev/null
cmake --build "$build" -j "$jobs" > /dev/null
engine="$build/bin/fountain-engine"
scene=scenes/wedge_fountain_low.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The scene names a preview and spray_vdb: refused at load, exit 2, at the key.
set +e
"$engine" --check "$scene" 2> "$tmp/err"
rc=$?
set -e
if [ "$rc" != 2 ] || ! grep -Eq "^$scene:[0-9]+:[0-9]+: error: output.preview: this build of Fountain has no preview renderer" "$tmp/err"; then
  echo "minimal build: expected exit 2 and a located preview error, got $rc:" >&2
  cat "$tmp/err" >&2
  exit 1
fi
set +e
"$engine" --out "$tmp/refused" "$scene" 2> /dev/null
rc=$?
set -e
if [ "$rc" != 2 ] || [ -e "$tmp/refused" ]; then
  echo "minimal build: a refused scene must exit 2 before writing anything (exit $rc)" >&2
  exit 1
fi
# Without them it runs and writes the rest; the same bits as the full build.
outputs=(--set output.preview=false --set output.spray_vdb=false --set simulation.duration=3
         --set output.particles=true --set output.pool_mesh=true --set output.wetmap=true)
busy=scenes/wedge_fountain_high.yaml  # film->spray, spray->film and spray->pool within 3 s
"$engine" --quiet --out "$tmp/out" "${outputs[@]}" "$busy"
test -s "$tmp/out/stats.jsonl"
if [ -n "$full" ]; then
  "$full" --quiet --out "$tmp/full" "${outputs[@]}" "$busy"
  if ! diff -r "$tmp/out" "$tmp/full" > "$tmp/diff"; then
    echo "minimal build: the portable kernels' outputs differ from the full build's:" >&2
    head -20 "$tmp/diff" >&2
    exit 1
  fi
fi
echo "minimal build: ok (refuses preview and spray_vdb at the key, runs without them${full:+, same outputs as the full build})"
