#!/usr/bin/env bash
# The cost of a shot's outputs beside its simulation (issue 17, item 5):
# runs a scene (default: the high wedge fountain, 10 s) for each thread
# count as
#   simulation only   (preview and spray_vdb off; stats.jsonl still written)
#   outputs in line   (--write-queue 0: each frame written before the next step)
#   outputs beside it (--write-queue 2: the writer thread)
# and prints each run's load average, the engine's three `time:` lines and
# /usr/bin/time's wall and CPU seconds. Rounds alternate the modes, so a
# change of the machine's load falls on all of them alike. At the end, a
# summary per mode and thread count: the minimum wall over the rounds, the
# CPU seconds of that run (process = simulation thread + writer thread +
# preview thread + the rest: TBB's workers, the renderer's threads) and
# its wall over the simulation alone's; with --threads 1, also the ratio an
# idle 2-core machine gives at least, from the CPU seconds: max(simulation
# thread, writer thread, preview thread + the rest, process / 2) over the
# simulation alone's CPU (the renderer's threads work while the preview
# thread waits for them; an engine without a preview thread: max(simulation
# thread, writer thread + the rest, process / 2)).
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

summary="$work/summary"  # mode threads wall process simulation writer
one() {  # mode threads args...
    local mode=$1 t=$2
    shift 2
    echo "== round $round: $mode, --threads $t, load average $(cut -d' ' -f1-3 /proc/loadavg)"
    /usr/bin/time -f "   wall %e s, user %U s, sys %S s, max RSS %M kB" "$engine" --threads "$t" "${frames[@]}" --out "$work/out" "$@" \
        "$scene" >"$work/log" 2>&1 || true
    grep -E "time:|wall .* user|error" "$work/log" || true
    # The CPU line: "time: CPU P s: simulation thread S, writer thread W, [preview thread V,] ..."
    # (an engine that renders the previews on the writer thread has no V: 0)
    sed -nE 's/.*time: CPU ([0-9.]+) s: simulation thread ([0-9.]+), writer thread ([0-9.]+),( preview thread ([0-9.]+),)?.*/\1 \2 \3 \5/p' "$work/log" |
        while read -r p sim w v; do
            echo "${mode// /_} $t $(sed -nE 's/^ +wall ([0-9.]+) s.*/\1/p' "$work/log") $p $sim $w ${v:-0}" >>"$summary"
        done
    rm -rf "$work/out"
}

for round in $(seq "$rounds"); do
    for t in $threads; do
        one "simulation only" "$t" --set output.preview=false --set output.spray_vdb=false
        one "outputs in line" "$t" --write-queue 0
        one "outputs beside" "$t" --write-queue 2
    done
done

echo "== summary: the fastest run of each (wall s; CPU s: process = simulation thread + writer thread + preview thread + rest)"
for t in $threads; do
    for mode in simulation_only outputs_in_line outputs_beside; do
        grep "^$mode $t " "$summary" | sort -t' ' -k3,3g | head -1
    done | awk '{
        mode = $1; gsub("_", " ", mode); t = $2; wall = $3; p = $4; sim = $5; w = $6; v = $7; rest = p - sim - w - v
        if (NR == 1) { base = wall; base_cpu = p }
        printf "--threads %s, %-16s wall %6.2f  CPU %6.2f = %5.2f + %5.2f + %5.2f + %5.2f  wall / simulation only %.2f", \
            t, mode ":", wall, p, sim, w, v, rest, wall / base
        if (t == 1 && $1 == "outputs_beside") {
            # The renderer threads work while the thread that renders waits
            # for them: one path with it (the writer thread, or the preview thread).
            path = v > 0 ? v + rest : w + rest
            idle = sim; if (w > idle) idle = w; if (path > idle) idle = path; if (p / 2 > idle) idle = p / 2
            printf ", idle 2-core bound %.2f", idle / base_cpu
        }
        printf "\n"
    }'
done
