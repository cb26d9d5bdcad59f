#!/bin/bash
# Blue-noise quality over seeds (issue 29's table): for each seed, `pdm
# bluenoise` on the periodic unit square, then `pdm analyze --torus`; prints
# one row per seed and the summary (mean/min/max of the valence-6 share, δ_X,
# mean nearest distance, radial peak, low-frequency power, seconds).
# Run it alone, sequentially (one thread):
#   scripts/bluenoise_sweep.sh build/release/examples/pdm 1024 1 48
set -euo pipefail
PDM=${1:?path to the pdm tool}; N=${2:-1024}; FIRST=${3:-1}; LAST=${4:-48}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
printf "seed rounds v6 delta_X mean_nn peak low seconds\n"
for s in $(seq "$FIRST" "$LAST"); do
  "$PDM" bluenoise -n "$N" --seed "$s" --threads 1 --quiet -o "$WORK/p.txt" 2> "$WORK/log"
  "$PDM" analyze "$WORK/p.txt" --torus --out "$WORK/a" > /dev/null
  rounds=$(sed -n 's/.*rounds \([0-9]*\),.*/\1/p' "$WORK/log")
  secs=$(sed -n 's/.*time \([0-9.e+-]*\) s$/\1/p' "$WORK/log")
  awk -v s="$s" -v r="$rounds" -v t="$secs" '{v[$1] = $2}
    END {printf "%d %d %.3f %.3f %.3f %.2f %.4f %.3f\n", s, r, v["valence6_share"], v["delta_min"],
         v["delta_mean"], v["peak_power"], v["low_frequency_power"], t}' "$WORK/a/stats.txt"
done | tee "$WORK/rows"
awk 'NR > 0 {for (c = 3; c <= 8; ++c) {sum[c] += $c; if (NR == 1 || $c < lo[c]) lo[c] = $c; if (NR == 1 || $c > hi[c]) hi[c] = $c}; rounds += $2}
  END {split("v6 delta_X mean_nn peak low seconds", name, " ");
       for (c = 3; c <= 8; ++c) printf "%s mean %.4f min %.4f max %.4f\n", name[c - 2], sum[c] / NR, lo[c], hi[c];
       printf "rounds mean %.2f; total seconds %.1f over %d seeds\n", rounds / NR, sum[8], NR}' "$WORK/rows"
