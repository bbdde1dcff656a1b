#!/bin/bash
# Issue 25, experiment d: Table 7 under a terrain-aware deadbeat controller (its state and target
# apex heights above the ground below the apex) beside the terrain-blind one, and with terrain 6's
# mean set to +0.071 and to 0 (as terrain files: terrain 6's harmonics with another mean).
set -e
HOPLAB=${HOPLAB:-target/release/hoplab}
OUT=${OUT:-out/issue25/d}
GRID=${GRID:-30x30}
mkdir -p "$OUT"
"$HOPLAB" terrain --id 6 --save "$OUT/terrain-6.json" > /dev/null
for m in 0 0.071; do
  python3 -c "import json,sys; p=json.load(open(sys.argv[1])); p['mean']=float(sys.argv[2]); json.dump(p, open(sys.argv[3], 'w'))" \
    "$OUT/terrain-6.json" $m "$OUT/terrain-6-mean-$m.json"
done
files=(--terrain-file "$OUT/terrain-6-mean-0.json" --terrain-file "$OUT/terrain-6-mean-0.071.json")
for h in datum ground; do
  "$HOPLAB" deadbeat --grid "$GRID" --steps 1000 --apex-height $h --terrains 2-7 "${files[@]}" --out "$OUT/$h" --json > /dev/null
done
echo "terrain 8: terrain 6 with mean 0; terrain 9: terrain 6 with mean +0.071"
echo
S="$(dirname "$0")/summarize.py"
for f in p_a p_z; do
  python3 "$S" $f "terrain-blind=$OUT/datum" "terrain-aware=$OUT/ground"
done
