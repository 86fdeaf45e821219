#!/usr/bin/env python3
"""Prints BENCHMARKS.md's table from criterion's estimates in target/criterion.

Each benchmark evaluates 64 states per iteration (benches/dynamics.rs), so the time per
call is the criterion mean divided by 64. Usage: python3 tools/bench_table.py
"""
import json
import pathlib
import sys

STATES = 64
root = pathlib.Path(__file__).resolve().parent.parent / "target" / "criterion"
rows = {}
for est in root.glob("*/*/*/new/estimates.json"):
    group, func, who = est.parts[-5], est.parts[-4], est.parts[-3]
    mean_ns = json.loads(est.read_text())["mean"]["point_estimate"] / STATES
    rows.setdefault((group, func), {})[who] = mean_ns

if not rows:
    sys.exit("no criterion results under target/criterion: run `cargo bench --bench dynamics` first")

order = ["inverse_kinematics", "inverse_jacobian", "mass_matrix", "coriolis_vector",
         "coriolis_matrix", "gravity", "generalized_forces", "actuator_forces"]
print("| convention | function | generated (ns) | checked API (ns) | reference (ns) | reference / generated | reference / API | specialised (ns) |")
print("|---|---|---:|---:|---:|---:|---:|---:|")
for group in sorted({g for g, _ in rows}):
    for func in order:
        r = rows.get((group, func))
        if not r:
            continue
        fmt = lambda k: f"{r[k]:.0f}" if k in r else "–"
        ratio = lambda a, b: f"{r[b] / r[a]:.2f}×" if a in r and b in r else "–"
        print(f"| {group} | {func} | {fmt('generated')} | {fmt('api')} | {fmt('reference')} | "
              f"{ratio('generated', 'reference')} | {ratio('api', 'reference')} | {fmt('specialised')} |")
