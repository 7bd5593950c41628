#!/usr/bin/env bash
# Step counts, evaluations, Jacobians and user CPU time per integrator
# (docs/benchmarks.md, "Stiff integration"): pop-out and all-out deployment
# of the nominal drop at 10-200 beads (all-out from zero line out), each with
# simulation.integrator = dopri5 / rosenbrock / rodas4p / auto.
#
# Usage: scripts/bench/integrators.sh [TETHER_BIN] [--quick]
# Prints one table row per run: case, beads, integrator, accepted, rejected,
# rhs evaluations, Jacobians, user CPU s, and the snatch load / follower range.
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${1:-target/release/tether}
QUICK=${2:-}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
beads_list="10 25 50 100 200"
[ "$QUICK" = --quick ] && beads_list="10 25"
printf '| case | beads | integrator | accepted | rejected | rhs evals | Jacobians | user s | snatch load N | follower range m |\n|---|---|---|---|---|---|---|---|---|---|\n'
run() { # case scenario beads integrator extra-set...
  local case=$1 scen=$2 beads=$3 m=$4; shift 4
  local sets=(--set "tether.beads=$beads" --set "simulation.integrator=\"$m\"")
  for s in "$@"; do sets+=(--set "$s"); done
  local t
  if t=$( { /usr/bin/time -f '%U' "$BIN" run "$scen" "${sets[@]}" --out "$OUT/r" --quiet >/dev/null 2>"$OUT/err"; } 2>&1 ); then
    python3 - "$OUT/r/summary.json" "$case" "$beads" "$m" "$(tail -1 <<<"$t")" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); ig = d.get("integrator", {})
jac = ig.get("rosenbrock", {}).get("jacobian_evals", 0)
f = lambda v: "–" if v is None else f"{v:.2f}"
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {d['steps_accepted']} | {d['steps_rejected']} | {d['rhs_evals']} | {jac} | {sys.argv[5]} | {f(d.get('snatch_load_n'))} | {f(d.get('follower_range_m'))} |")
PY
  else
    echo "| $case | $beads | $m | failed: $(tail -c 120 "$OUT/err" | tr '\n' ' ') | | | | | | |"
  fi
}
for b in $beads_list; do
  for m in dopri5 rosenbrock rodas4p auto; do
    run pop-out scenarios/frost1999/nominal.toml "$b" "$m"
    run "all-out from 0" scenarios/frost1999/all-out.toml "$b" "$m" deployment.initial_line_out=0
  done
done
