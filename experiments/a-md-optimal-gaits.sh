#!/bin/bash
# Issue 25, experiment a: MD-SLIP on eq. 43's gaits (C0, C1 optimised: isolated, strictly stable)
# instead of the symmetric ones, full grid, Tables 4-6 and Table 7. Confirmed if Table 6
# "returned" is 100 minus Table 5 on terrains 2-7 and the flat-ground failure moves toward 2.74.
set -e
HOPLAB=${HOPLAB:-target/release/hoplab}
OUT=${OUT:-out/issue25/a}
GRID=${GRID:-100x100}
mkdir -p "$OUT"
for g in symmetric optimal; do
  "$HOPLAB" rough-sweep --models md-slip --md-gait $g --grid "$GRID" --steps 1000 --out "$OUT/rough-$g" --json > /dev/null
  "$HOPLAB" deadbeat --models md-slip --md-gait $g --grid "$GRID" --steps 1000 --out "$OUT/deadbeat-$g" --json > /dev/null
done
S="$(dirname "$0")/summarize.py"
for f in fail_pct_robust fail_after_flat_pct_robust returned_pct_robust periodic_pct_robust; do
  python3 "$S" $f "symmetric=$OUT/rough-symmetric" "optimal=$OUT/rough-optimal"
done
for f in p_z p_a; do
  python3 "$S" $f "symmetric=$OUT/deadbeat-symmetric" "optimal=$OUT/deadbeat-optimal"
done
