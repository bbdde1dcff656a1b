#!/bin/bash
# Issue 25, experiment d, follow-up: Table 7 (terrain-blind deadbeat) on terrains 2-7 with their
# Table 3 means removed (terrain files: each paper terrain's harmonics with mean 0). Equivalent to
# a controller and metric whose datum is the terrain's mean level. Suggested by terrain 6 alone
# (experiment d: with mean 0 it becomes the lowest P_a for every model); this tests it on the five
# other terrains.
set -e
HOPLAB=${HOPLAB:-target/release/hoplab}
OUT=${OUT:-out/issue25/d2}
GRID=${GRID:-30x30}
mkdir -p "$OUT"
files=()
for t in 2 3 4 5 6 7; do
  "$HOPLAB" terrain --id $t --save "$OUT/t$t.json" > /dev/null
  python3 -c "import json,sys; p=json.load(open(sys.argv[1])); p['mean']=0.0; json.dump(p, open(sys.argv[2], 'w'))" \
    "$OUT/t$t.json" "$OUT/t$t-mean0.json"
  files+=(--terrain-file "$OUT/t$t-mean0.json")
done
"$HOPLAB" deadbeat --grid "$GRID" --steps 1000 --terrains 1 "${files[@]}" --out "$OUT/mean0" --json > /dev/null
echo "terrains 8-13: paper terrains 2-7 with mean 0"
echo
python3 "$(dirname "$0")/summarize.py" p_a "means removed=$OUT/mean0"
