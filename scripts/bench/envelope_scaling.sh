#!/usr/bin/env bash
# Envelope speed-up on 1 vs 2 cores, and peak memory (max RSS) of a nominal
# run and of 100- and 1000-run envelopes, with GNU time (/usr/bin/time -v).
#
#   cargo build --release -p tether-cli -p tether-core --example nominal
#   scripts/bench/envelope_scaling.sh [REPEATS] [BEADS]
#
# The envelope sweeps the nominal scenario's drag ratio from 1.25 to 5
# (`tether envelope scenarios/frost1999/nominal.toml --param drag-ratio`)
# at BEADS beads (default 25, so that 1000 runs take a minute or two); the
# 1- and 2-job runs alternate REPEATS times (default 3) and the medians
# are compared, so that load from other processes hits both alike.
# Prints a markdown table; raw figures go to target/bench-envelope/.
set -euo pipefail

REPEATS=${1:-3}
BEADS=${2:-25}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
TETHER="$ROOT/target/release/tether"
NOMINAL_EXAMPLE="$ROOT/target/release/examples/nominal"
SCENARIO="$ROOT/scenarios/frost1999/nominal.toml"
WORK="$ROOT/target/bench-envelope"
mkdir -p "$WORK"
[ -x "$TETHER" ] || { echo "build first: cargo build --release -p tether-cli" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "GNU time (/usr/bin/time) is needed" >&2; exit 2; }

# measure NAME CMD...: runs CMD under GNU time; prints "wall_s max_rss_kb".
measure() {
    local name=$1; shift
    /usr/bin/time -v -o "$WORK/$name.time" "$@" >"$WORK/$name.out" 2>&1
    local wall rss
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$WORK/$name.time" |
        awk -F: '{ if (NF == 3) print $1*3600 + $2*60 + $3; else print $1*60 + $2 }')
    rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$WORK/$name.time")
    echo "$wall $rss"
}

# envelope_args RUNS JOBS OUTDIR: the `tether envelope` command line.
envelope_args() {
    echo "$TETHER" envelope "$SCENARIO" --set "tether.beads=$BEADS" --param drag-ratio \
        --from 1.25 --to 5 --steps "$1" --jobs "$2" --out "$3" --quiet
}

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

: >"$WORK/j1.txt"; : >"$WORK/j2.txt"
for r in $(seq "$REPEATS"); do
    read -r w1 m1 < <(measure "env100-j1-$r" $(envelope_args 100 1 "$WORK/env100-j1"))
    read -r w2 m2 < <(measure "env100-j2-$r" $(envelope_args 100 2 "$WORK/env100-j2"))
    echo "$w1 $m1" >>"$WORK/j1.txt"
    echo "$w2 $m2" >>"$WORK/j2.txt"
    echo "repeat $r: 1 job ${w1} s, 2 jobs ${w2} s" >&2
done
t1=$(awk '{print $1}' "$WORK/j1.txt" | median)
t2=$(awk '{print $1}' "$WORK/j2.txt" | median)
rss100=$(awk '{print $2}' "$WORK/j2.txt" | sort -g | tail -1)
read -r w1000 rss1000 < <(measure env1000-j2 $(envelope_args 1000 2 "$WORK/env1000-j2"))
read -r wrun rssrun < <(measure run-nominal "$TETHER" run "$SCENARIO" --out "$WORK/run-nominal" --quiet)
if [ -x "$NOMINAL_EXAMPLE" ]; then
    read -r wlib rsslib < <(measure lib-nominal "$NOMINAL_EXAMPLE" 100 pop-out)
else
    wlib=NA; rsslib=NA
fi

echo
echo "| measurement | wall (s) | max RSS (MiB) |"
echo "|---|---:|---:|"
printf '| 100-run envelope, %s beads, 1 job (median of %s) | %s | %s |\n' "$BEADS" "$REPEATS" "$t1" \
    "$(awk '{print $2}' "$WORK/j1.txt" | sort -g | tail -1 | awk '{printf "%.1f", $1/1024}')"
printf '| 100-run envelope, %s beads, 2 jobs (median of %s) | %s | %s |\n' "$BEADS" "$REPEATS" "$t2" \
    "$(awk -v k="$rss100" 'BEGIN {printf "%.1f", k/1024}')"
printf '| 1000-run envelope, %s beads, 2 jobs | %s | %s |\n' "$BEADS" "$w1000" \
    "$(awk -v k="$rss1000" 'BEGIN {printf "%.1f", k/1024}')"
printf '| `tether run` nominal (100 beads, MCAP + CSV + JSON output) | %s | %s |\n' "$wrun" \
    "$(awk -v k="$rssrun" 'BEGIN {printf "%.1f", k/1024}')"
printf '| library nominal run (example `nominal`, summary only) | %s | %s |\n' "$wlib" \
    "$(awk -v k="$rsslib" 'BEGIN {if (k == "NA") print "NA"; else printf "%.1f", k/1024}')"
echo
awk -v a="$t1" -v b="$t2" 'BEGIN {printf "speed-up 2 jobs / 1 job: %.2fx\n", a / b}'
awk -v a="$rss100" -v b="$rss1000" 'BEGIN {printf "max RSS 1000 runs / 100 runs: %.2f\n", b / a}'
