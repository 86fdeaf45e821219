"""A study of 10⁵ designs on a Dask LocalCluster against the command (docs/python.md,
"Speed").

The study (written to a temporary directory): the default robot with its guide tilt, rod
length, base radius and platform radius drawn as a Latin hypercube of N designs (default
100,000), one rectilinear task of 41 samples, ranked by the peak force. Each pair runs
`pgk study STUDY --out A` (the command, its own thread pool on every core) and
`pgk.study(STUDY, out=B, client=client)` (the designs in 4 × threads shards on a
`LocalCluster` of two single-threaded worker processes started beforehand, merged on the
client), in alternating order; the two results must be byte-identical. The ratio is the
Dask time over the command's, per pair.

Run: `.venv/bin/python pgk-py/scripts/bench_dask.py [N] [PAIRS]` (PGK_BIN names the
command, default target/release/pgk).
"""

from __future__ import annotations

import filecmp
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pgk

ROOT = Path(__file__).resolve().parents[2]

STUDY = """\
robot = "{robot}"
sampling = "latin"
samples = {n}
seed = 1
max_designs = {n}

[[axis]]
key = "guide.tilt_deg"
range = [0, 30]

[[axis]]
key = "rod.length"
range = [0.65, 0.85]

[[axis]]
key = "base.radius"
range = [0.45, 0.55]

[[axis]]
key = "platform.radius"
range = [0.27, 0.33]

[[task]]
name = "rectilinear, T = 2 s"
path = "rectilinear"
period = 2.0
samples = 41

[rank]
objective = "peak_force_N"
"""


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    pairs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    exe = os.environ.get("PGK_BIN", str(ROOT / "target" / "release" / "pgk"))
    import distributed

    with tempfile.TemporaryDirectory() as tmp, distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        study = Path(tmp) / "study.toml"
        robot = ROOT / "robots" / "default.toml"
        study.write_text(STUDY.format(robot=robot.as_posix(), n=n))
        cli_times, dask_times, ratios = [], [], []
        for k in range(pairs):
            cli_out, dask_out = Path(tmp) / f"cli_{k}", Path(tmp) / f"dask_{k}"

            def cli() -> float:
                t0 = time.perf_counter()
                subprocess.run([exe, "study", str(study), "--out", str(cli_out)], check=True,
                               stdout=subprocess.DEVNULL)
                return time.perf_counter() - t0

            def dask() -> float:
                t0 = time.perf_counter()
                pgk.study(str(study), out=str(dask_out), client=client)
                return time.perf_counter() - t0

            if k % 2 == 0:
                c, d = cli(), dask()
            else:
                d, c = dask(), cli()
            for name in ("results.csv", "results.parquet", "ranking.csv"):
                if not filecmp.cmp(cli_out / name, dask_out / name, shallow=False):
                    raise SystemExit(f"{name} differs between the command and Dask")
            cli_times.append(c)
            dask_times.append(d)
            ratios.append(d / c)
            print(f"pair {k + 1}: command {c:.2f} s, Dask {d:.2f} s, ratio {d / c:.3f}", flush=True)
            shutil.rmtree(cli_out)
            shutil.rmtree(dask_out)
    print(
        f"{n} designs, {pairs} pairs: command median {statistics.median(cli_times):.2f} s, "
        f"Dask median {statistics.median(dask_times):.2f} s, ratio median "
        f"{statistics.median(ratios):.3f} (range {min(ratios):.3f}–{max(ratios):.3f})"
    )


if __name__ == "__main__":
    main()
