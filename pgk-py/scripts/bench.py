"""The Python package's speed against the Rust core (docs/python.md, "Speed").

1. Batched actuator forces over N states (default 10⁶): `Robot.actuator_forces` from
   numpy arrays into `out=` against the Rust batched path alone
   (`Robot.time_actuator_forces_batch`: the same blocks on the same pool, the states
   gathered beforehand, no numpy, no GIL), in alternating pairs; the ratio per pair.
2. One state: the time of a single `actuator_forces` call, numpy in and out.

Run: `.venv/bin/python pgk-py/scripts/bench.py [N] [PAIRS]`.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

import pgk


def states(n: int, seed: int = 7) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    x = np.column_stack(
        [rng.uniform(-0.08, 0.08, (n, 2)), rng.uniform(0.25, 0.4, n), rng.uniform(-0.2, 0.2, (n, 3))]
    )
    return x, rng.uniform(-0.5, 0.5, (n, 6)), rng.uniform(-2, 2, (n, 6)), rng.uniform(-100, 100, (n, 6))


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000
    pairs = int(sys.argv[2]) if len(sys.argv) > 2 else 11
    robot = pgk.Robot.default()
    x, xd, xdd, w = states(n)
    out = np.empty((n, 6))
    robot.actuator_forces(x, xd, xdd, w, out=out)  # warm-up: pool, pages
    ratios, py_times, rust_times = [], [], []
    for _ in range(pairs):
        t0 = time.perf_counter()
        robot.actuator_forces(x, xd, xdd, w, out=out)
        py = time.perf_counter() - t0
        rust = robot.time_actuator_forces_batch(x, xd, xdd, w)
        ratios.append(py / rust)
        py_times.append(py)
        rust_times.append(rust)
    print(
        f"actuator_forces over {n} states, {pairs} pairs: Python {1e9 * statistics.median(py_times) / n:.1f} ns/state, "
        f"Rust batched {1e9 * statistics.median(rust_times) / n:.1f} ns/state; "
        f"ratio median {statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f})"
    )
    x1, xd1 = x[0].copy(), xd[0].copy()
    calls = 100_000
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            robot.actuator_forces(x1, xd1)
        best = min(best, (time.perf_counter() - t0) / calls)
    print(f"one state: {1e9 * best:.0f} ns per actuator_forces call (best of 5 × {calls})")


if __name__ == "__main__":
    main()
