#!/bin/bash
# Issue 25, experiment e: the robust reading's rest-length rule with the apex height measured
# from the ground below the apex (z_a - h(y_a) < 1) instead of the datum (z_a < 1), full grid.
set -e
HOPLAB=${HOPLAB:-target/release/hoplab}
OUT=${OUT:-out/issue25/e}
GRID=${GRID:-100x100}
mkdir -p "$OUT"
"$HOPLAB" rough-sweep --grid "$GRID" --steps 1000 --out "$OUT/datum" --json > /dev/null
"$HOPLAB" rough-sweep --grid "$GRID" --steps 1000 --rest-from ground --out "$OUT/ground" --json > /dev/null
for f in fail_pct_robust fail_after_flat_pct_robust fail_pct; do
  python3 "$(dirname "$0")/summarize.py" $f "datum rule=$OUT/datum" "ground rule=$OUT/ground"
done
