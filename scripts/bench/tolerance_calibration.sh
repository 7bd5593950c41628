#!/usr/bin/env bash
# For each integrator, the loosest tolerance (rtol = atol) at which the user
# metrics of the nominal 100-bead drop meet the accuracy targets against a
# tight DOPRI5 reference (rtol = atol = 1e-10): snatch load within 1 %,
# snatch time and follower impact time within 1 ms, follower range within
# 1 m, maximum follower acceleration within 1 % (docs/model.md, "Integrator").
#
# Usage: scripts/bench/tolerance_calibration.sh [TETHER_BIN] [SCENARIO]
# Prints one table row per (integrator, tolerance) with each metric's error
# and whether all targets are met. Takes a few minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${1:-target/release/tether}
SCEN=${2:-scenarios/frost1999/nominal.toml}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
run() { # dir integrator tol
  "$BIN" run "$SCEN" --set "simulation.integrator=\"$2\"" --set "simulation.rtol=$3" \
    --set "simulation.atol=$3" --set simulation.max_steps=100000000 --out "$OUT/$1" --quiet \
    >/dev/null 2>"$OUT/$1.err"
}
run ref dopri5 1e-10
printf '| integrator | tol | steps | rhs evals | snatch load %% | snatch time ms | follower impact ms | follower range m | max accel %% | targets met |\n|---|---|---|---|---|---|---|---|---|---|\n'
for m in dopri5 rosenbrock rodas4p auto; do
  for tol in 1e-3 1e-4 1e-5 1e-6 1e-7 1e-8; do
    if run "$m-$tol" "$m" "$tol"; then
      python3 - "$OUT/ref/summary.json" "$OUT/$m-$tol/summary.json" "$m" "$tol" <<'PY'
import json, sys
r, d = (json.load(open(p)) for p in sys.argv[1:3])
def rel(k): return 100 * abs(d[k] - r[k]) / abs(r[k])
def ms(k): return 1e3 * abs(d[k] - r[k])
e = [rel("snatch_load_n"), ms("snatch_time_s"), ms("follower_impact_time_s"),
     abs(d["follower_range_m"] - r["follower_range_m"]), rel("max_follower_accel_g")]
ok = e[0] <= 1 and e[1] <= 1 and e[2] <= 1 and e[3] <= 1 and e[4] <= 1
print(f"| {sys.argv[3]} | {sys.argv[4]} | {d['steps_accepted']} | {d['rhs_evals']} | "
      f"{e[0]:.3f} | {e[1]:.3f} | {e[2]:.3f} | {e[3]:.3f} | {e[4]:.3f} | {'yes' if ok else 'no'} |")
PY
    else
      echo "| $m | $tol | failed: $(tail -c 100 "$OUT/$m-$tol.err" | tr '\n' ' ') | | | | | | | |"
    fi
  done
done
