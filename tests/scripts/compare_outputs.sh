#!/usr/bin/env bash
# Byte-for-byte comparison of the reference scenes' outputs, for
# restructurings that must not change behaviour.
#
#   compare_outputs.sh [--engine BIN] [--frames N] --record FILE
#       runs every scene with 1 and 2 threads and writes a manifest
#       (scene, threads, file, sha256) to FILE
#   compare_outputs.sh [--engine BIN] [--frames N] --compare FILE
#       runs them again and prints every file whose bytes differ from FILE
#       (or that is missing / new); exit 1 if any
#   compare_outputs.sh [--engine BIN] [--frames N] --threads-only
#       exit 1 unless 1 and 2 threads give the same bytes
#
# Every run writes stats.jsonl, the particles, the pool mesh, the wet maps,
# the film mesh and the spray level set (VDB); the preview is off (it is
# a picture of the same state, and needs OSMesa).
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
engine="$root/build/bin/fountain-engine"
frames=""  # empty: each scene's own count below
mode=""
manifest=""
while [ $# -gt 0 ]; do
    case "$1" in
        --engine) engine=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --record|--compare) mode=${1#--}; manifest=$2; shift 2 ;;
        --threads-only) mode=threads; shift ;;
        *) echo "compare_outputs.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
[ -n "$mode" ] || { echo "compare_outputs.sh: give --record FILE, --compare FILE or --threads-only" >&2; exit 2; }
[ -x "$engine" ] || { echo "compare_outputs.sh: no engine at $engine (build first)" >&2; exit 2; }

# The reference scenes, each for as many frames as bring water into most of
# its modules in seconds (the jets reach the pool; the film covers the
# wedge's top).
# wedge_report is the low wedge with the surface module on the report's
# laws (the scenes above run the film model).
scenes=(jet_show wedge_fountain wedge_fountain_low wedge_report)
declare -A scene_frames=([jet_show]=24 [wedge_fountain]=30 [wedge_fountain_low]=8 [wedge_report]=16)
declare -A scene_file=([wedge_report]=wedge_fountain_low)
declare -A scene_sets=([wedge_report]="--set modules.film.model=report --set modules.film.film_separation=false")
# OpenVDB writes a random UUID into every file's header (bytes 22-57, after
# the magic, the versions and the offsets flag): hash the rest.
file_hash() {
    case "$1" in
        *.vdb) { head -c 21 "$1"; tail -c +58 "$1"; } | sha256sum | cut -d' ' -f1 ;;
        *) sha256sum "$1" | cut -d' ' -f1 ;;
    esac
}

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for scene in "${scenes[@]}"; do
    for threads in 1 2; do
        out="$work/$scene/t$threads"
        # shellcheck disable=SC2086  # scene_sets holds whole arguments
        "$engine" "$root/scenes/${scene_file[$scene]:-$scene}.yaml" ${scene_sets[$scene]:-} --quiet --frames "${frames:-${scene_frames[$scene]}}" --threads "$threads" --out "$out" \
            --set output.preview=false --set output.particles=true --set output.pool_mesh=true \
            --set output.wetmap=true --set output.film_mesh=true --set output.spray_vdb=true
        (cd "$out" && find . -type f | LC_ALL=C sort | while read -r f; do
            echo "$scene $(file_hash "$f") ${f#./}"
        done) > "$work/$scene.t$threads.txt"
        sed "s/^$scene /$scene t$threads /" "$work/$scene.t$threads.txt" >> "$work/manifest.txt"
    done
done

status=0
for scene in "${scenes[@]}"; do
    if ! diff -q "$work/$scene.t1.txt" "$work/$scene.t2.txt" > /dev/null; then
        echo "$scene: 1 and 2 threads differ:"
        diff "$work/$scene.t1.txt" "$work/$scene.t2.txt" | grep '^[<>]' | awk '{print "  " $NF}' | sort -u || true
        status=1
    fi
done

case "$mode" in
    record)
        cp "$work/manifest.txt" "$manifest"
        echo "recorded $(wc -l < "$manifest") files to $manifest"
        ;;
    compare)
        # Files whose hash differs, or that exist on one side only.
        diff "$manifest" "$work/manifest.txt" | grep '^[<>]' | awk '{print $2 " " $3 " " $5}' | sort -u |
            while read -r scene threads file; do echo "differs: $scene ($threads) $file"; done || true
        if diff -q "$manifest" "$work/manifest.txt" > /dev/null; then
            echo "identical: $(wc -l < "$manifest") files"
        else
            status=1
        fi
        ;;
    threads)
        [ $status -eq 0 ] && echo "1 and 2 threads give the same bytes"
        ;;
esac
exit $status
