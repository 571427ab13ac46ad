#!/usr/bin/env bash
# The cost of a shot's outputs beside its simulation (issue 17, item 5):
# runs a scene (default: the high wedge fountain, 10 s) for each thread
# count as
#   simulation only   (preview and spray_vdb off; stats.jsonl still written)
#   outputs in line   (--write-queue 0: each frame written before the next step)
#   outputs beside it (--write-queue 2: the writer thread)
# and prints each run's load average, the engine's three `time:` lines and
# /usr/bin/time's wall and CPU seconds. Rounds alternate the modes, so a
# change of the machine's load falls on all of them alike.
#
#   bench/output/shot_outputs.sh [--engine BIN] [--scene FILE] [--rounds N] [--threads "2 1"] [--frames N]
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
engine="$root/build/bin/fountain-engine"
scene="$root/scenes/wedge_fountain_high.yaml"
rounds=1
threads="2 1"
frames=()  # the scene's own length
while [ $# -gt 0 ]; do
    case "$1" in
        --engine) engine=$2; shift 2 ;;
        --scene) scene=$2; shift 2 ;;
        --rounds) rounds=$2; shift 2 ;;
        --threads) threads=$2; shift 2 ;;
        --frames) frames=(--frames "$2"); shift 2 ;;
        *) echo "shot_outputs.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
[ -x "$engine" ] || { echo "shot_outputs.sh: no engine at $engine (build first)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "shot_outputs.sh: needs /usr/bin/time (apt-get install time)" >&2; exit 2; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

one() {  # label threads args...
    local label=$1 t=$2
    shift 2
    echo "== $label, --threads $t, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    /usr/bin/time -f "   wall %e s, user %U s, sys %S s, max RSS %M kB" "$engine" --threads "$t" "${frames[@]}" --out "$work/out" "$@" \
        "$scene" 2>&1 | grep -E "time:|wall .* user|error" || true
    rm -rf "$work/out"
}

for round in $(seq "$rounds"); do
    for t in $threads; do
        one "round $round: simulation only" "$t" --set output.preview=false --set output.spray_vdb=false
        one "round $round: outputs in line" "$t" --write-queue 0
        one "round $round: outputs beside the simulation" "$t" --write-queue 2
    done
done
