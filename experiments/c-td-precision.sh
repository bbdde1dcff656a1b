#!/bin/bash
# Issue 25, experiment c: TD-SLIP's Table 6 "returned" share against the control precision of
# its gaits (each cell's theta_td and alpha rounded to a multiple of P), on all seven terrains.
# Confirmed if one precision gives 15-18 % returned on all seven while Tables 4-5 do not move.
set -e
HOPLAB=${HOPLAB:-target/release/hoplab}
OUT=${OUT:-out/issue25/c}
GRID=${GRID:-20x20}
mkdir -p "$OUT"
args=()
for p in 0 1e-8 1e-7 1e-6 3e-6 1e-5 3e-5 1e-4; do
  "$HOPLAB" rough-sweep --models td-slip --grid "$GRID" --steps 1000 --td-precision $p --out "$OUT/p$p" --json > /dev/null
  args+=("P $p=$OUT/p$p")
done
for f in returned_pct_robust fail_pct_robust fail_after_flat_pct_robust returned_pct; do
  python3 "$(dirname "$0")/summarize.py" $f "${args[@]}"
done
