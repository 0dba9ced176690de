#!/bin/bash
# Times two focal builds on the same presets in one run (ratios stay meaningful on a shared VM).
# Usage: scripts/compare_builds.sh BASE_FOCAL NEW_FOCAL VOLUME [THREADS] [FRAMES] [PRESET...]
# Prints, per preset and build, the median and min frame_ms of FRAMES frames and the load average.
set -euo pipefail
base=$1; new=$2; volume=$3; threads=${4:-1}; frames=${5:-7}
shift $(( $# < 5 ? $# : 5 ))
presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(presets/anchor-vtk.json presets/liver-boundary.json \
    presets/liver-iso.json presets/liver-dmip.json presets/liver-dvr.json)
stats=$(mktemp --suffix=.json); png=$(mktemp --suffix=.png)
trap 'rm -f "$stats" "$png"' EXIT
echo "# $(date -u +%FT%TZ) $(nproc) cores, threads=$threads frames=$frames, load $(cut -d' ' -f1-3 /proc/loadavg)"
for p in "${presets[@]}"; do
    for which in base new; do
        bin=$base; [ $which = new ] && bin=$new
        "$bin" render "$volume" --preset "$p" --threads "$threads" --repeat "$frames" \
            --stats "$stats" --out "$png" >/dev/null 2>&1
        python3 - "$p" "$which" "$stats" <<'PY'
import json, sys
d = json.load(open(sys.argv[3])); a = sorted(d["frame_ms_all"])
print("%s %s median %.0f min %.0f samples %d load %s" % (sys.argv[1], sys.argv[2], a[len(a) // 2],
      a[0], d["samples"], open("/proc/loadavg").read().split()[0]))
PY
    done
done
