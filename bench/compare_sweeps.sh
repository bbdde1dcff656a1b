#!/bin/bash
# Times two hoplab binaries one after the other on the issue-24 sweeps, and compares their
# numbers. usage: bench/compare_sweeps.sh BASE_BIN HEAD_BIN OUT_DIR [ROUNDS]
# Writes OUT_DIR/times.txt; then `python3 bench/summary_diff.py A/summary.json B/summary.json`
# lists every percentage that moved. Run it on an otherwise idle machine.
set -u
B=$1; H=$2; O=$3; R=${4:-2}
mkdir -p "$O"
run() { # name bin args...
  local name=$1 bin=$2; shift 2
  rm -rf "$O/$name"; local s; s=$(date +%s.%N)
  "$bin" "$@" --out "$O/$name" > "$O/$name.log" 2>&1
  echo "$name: $(echo "$(date +%s.%N) - $s" | bc) s" | tee -a "$O/times.txt"
}
for r in $(seq 1 "$R"); do
  run "rs-base-$r" "$B" rough-sweep --grid 20x20 --steps 1000
  run "rs-head-$r" "$H" rough-sweep --grid 20x20 --steps 1000
  run "db-base-$r" "$B" deadbeat --grid 12x12 --steps 1000
  run "db-head-$r" "$H" deadbeat --grid 12x12 --steps 1000
done
for x in rough-sweep.csv; do cmp -s "$O/rs-base-1/$x" "$O/rs-head-1/$x" && echo "$x: identical" || echo "$x: differs"; done
for x in deadbeat.csv summary.json; do cmp -s "$O/db-base-1/$x" "$O/db-head-1/$x" && echo "deadbeat $x: identical" || echo "deadbeat $x: differs"; done
