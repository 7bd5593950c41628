#!/usr/bin/env python3
"""Markdown tables of the criterion results under target/criterion/.

After ``cargo bench --bench rhs --bench nominal_runs --bench arenstorf``::

    python3 scripts/bench/criterion_table.py [TARGET_DIR]

prints one table per benchmark group: the median and the 95 % confidence
interval of the median (criterion's bootstrap), and for the right-hand-side
groups (those with an element throughput: beads) the time per bead.
Only the standard library is needed.
"""

from __future__ import annotations

import json
import os
import sys
from collections import defaultdict

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def fmt_time(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def param_key(value: str):
    try:
        return (0, float(value))
    except ValueError:
        return (1, value)


def main() -> int:
    target = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "target")
    root = os.path.join(target, "criterion")
    if not os.path.isdir(root):
        print(f"no criterion results under {root}: run cargo bench first", file=sys.stderr)
        return 2
    groups = defaultdict(list)
    for dirpath, _dirs, files in os.walk(root):
        if os.path.basename(dirpath) != "new" or "estimates.json" not in files:
            continue
        with open(os.path.join(dirpath, "benchmark.json")) as f:
            bench = json.load(f)
        with open(os.path.join(dirpath, "estimates.json")) as f:
            est = json.load(f)
        groups[bench["group_id"]].append((bench, est))
    for group in sorted(groups):
        rows = sorted(groups[group], key=lambda be: param_key(be[0].get("value_str") or be[0]["function_id"] or ""))
        per_elem = any((b.get("throughput") or {}).get("Elements") for b, _ in rows)
        print(f"\n**{group}**\n")
        if per_elem:
            print("| beads | median per call | 95 % CI | per bead (ns) |")
            print("|---:|---:|---|---:|")
        else:
            print("| case | median | 95 % CI |")
            print("|---|---:|---|")
        for b, e in rows:
            med = e["median"]["point_estimate"]
            lo = e["median"]["confidence_interval"]["lower_bound"]
            hi = e["median"]["confidence_interval"]["upper_bound"]
            name = b.get("value_str") or b.get("function_id") or b["title"]
            if per_elem:
                n = b["throughput"]["Elements"]
                print(f"| {name} | {fmt_time(med)} | {fmt_time(lo)} – {fmt_time(hi)} | {med / n:.1f} |")
            else:
                print(f"| {name} | {fmt_time(med)} | {fmt_time(lo)} – {fmt_time(hi)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
