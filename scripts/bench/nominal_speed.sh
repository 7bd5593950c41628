#!/usr/bin/env bash
# User CPU time of the nominal 100-bead drop per integrator and tolerance,
# each at the loosest tolerance that meets the accuracy targets
# (scripts/bench/tolerance_calibration.sh) beside today's DOPRI5 at 1e-6:
# the runs are interleaved, REPS rounds, and the median per case printed,
# so that a shared machine's load falls on every case alike.
#
# Usage: scripts/bench/nominal_speed.sh [TETHER_BIN] [REPS]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${1:-target/release/tether}
REPS=${2:-3}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
cases=("dopri5 1e-6" "auto 1e-6" "auto 1e-4" "rosenbrock 1e-4" "rodas4p 1e-3")
for r in $(seq "$REPS"); do
  for c in "${cases[@]}"; do
    set -- $c
    /usr/bin/time -f '%U' -o "$OUT/time" "$BIN" run scenarios/frost1999/nominal.toml \
      --set "simulation.integrator=\"$1\"" --set "simulation.rtol=$2" --set "simulation.atol=$2" \
      --set simulation.output_rate=1 --out "$OUT/r" --quiet >/dev/null
    echo "$1 $2 $(cat "$OUT/time")" >> "$OUT/all"
  done
done
printf '| integrator | tol | user s (median of %s) | ratio to dopri5 1e-6 |\n|---|---|---|---|\n' "$REPS"
python3 - "$OUT/all" <<'PY'
import sys, statistics
rows = {}
for line in open(sys.argv[1]):
    m, tol, u = line.split()
    rows.setdefault((m, tol), []).append(float(u))
base = statistics.median(rows[("dopri5", "1e-6")])
for (m, tol), us in rows.items():
    med = statistics.median(us)
    print(f"| {m} | {tol} | {med:.2f} | {base / med:.2f}× |")
PY
