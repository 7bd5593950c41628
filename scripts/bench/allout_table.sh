#!/usr/bin/env bash
# Pop-out against all-out from zero line out (scenarios/frost1999/nominal.toml
# and all-out.toml, whose initial_line_out is 0) at 10, 20, 50, 100 and 200
# beads under each integrator: accepted (rejected) steps, right-hand-side
# evaluations, Jacobians, user-CPU time, and the stability bound of the run
# (tether check's estimate of the steps an explicit method with DOPRI5's
# region needs). docs/benchmarks.md, "Pop-out and all-out".
#
# Usage: scripts/bench/allout_table.sh [TETHER_BIN] [BEADS...]
# DOPRI5 all-out at 200 beads takes a few minutes; the rest about as long.
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${1:-target/release/tether}
shift || true
BEADS=${*:-10 20 50 100 200}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
printf '| beads | deployment | integrator | accepted (rejected) | rhs evals | Jacobians | user s | stability bound | snatch load N |\n|---|---|---|---|---|---|---|---|---|\n'
for n in $BEADS; do
  for dep in nominal all-out; do
    bound=$("$BIN" check "scenarios/frost1999/$dep.toml" --set "tether.beads=$n" 2>/dev/null \
      | grep -E '^DOPRI5 steps at its stability bound' | awk '{print $(NF-1)}' || true)
    for m in dopri5 auto rosenbrock; do
      d="$OUT/$dep-$n-$m"
      if /usr/bin/time -f '%U' -o "$d.time" "$BIN" run "scenarios/frost1999/$dep.toml" \
        --set "tether.beads=$n" --set "simulation.integrator=\"$m\"" \
        --set simulation.max_steps=100000000 --out "$d" --quiet >/dev/null 2>"$d.err"; then
        python3 - "$d/summary.json" "$n" "$dep" "$m" "$(cat "$d.time")" "${bound:-?}" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
i = d["integrator"]
jac = i["dopri5"]["jacobian_evals"] + i["rosenbrock"]["jacobian_evals"]
dep = "pop-out" if sys.argv[3] == "nominal" else "all-out"
print(f"| {sys.argv[2]} | {dep} | {sys.argv[4]} | {d['steps_accepted']:,} ({d['steps_rejected']:,}) | "
      f"{d['rhs_evals']:,} | {jac:,} | {sys.argv[5]} | {sys.argv[6]} | {d['snatch_load_n']:.1f} |")
PY
      else
        echo "| $n | $dep | $m | failed: $(tail -c 120 "$d.err" | tr '\n' ' ') | | | | | |"
      fi
    done
  done
done
