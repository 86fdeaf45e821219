"""A study's designs as Dask tasks: each task a shard (``pgk study --shard K/N``) that the
Rust core computes on a worker into a directory every worker and the client share, then
the shards joined by ``pgk study merge``'s code, so that the result is the one-machine
study's, byte for byte."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from . import _pgk


def shards_dir(out: str) -> Path:
    """Where the shards of a study into ``out`` are written: beside ``out``, hidden."""
    o = Path(out)
    return o.parent / f".{o.name}.pgk-shards"


def run_shard(
    path: str, shard_out: str, k: int, n: int, restart: bool, command: list[str]
) -> tuple[int, int]:
    """Shard ``k`` of ``n`` of the study ``path`` into ``shard_out`` (on a worker). A shard
    that a lost worker or an interrupted run left is continued (``--resume``), a
    complete one kept; returns (designs, feasible)."""
    designs, feasible, _ = _pgk.study(
        path,
        shard_out,
        shard=(k, n),
        resume=not restart,
        restart=restart,
        command=[*command, "--shard", f"{k}/{n}"],
    )
    return designs, feasible


def study_on_cluster(
    client: Any,
    path: str,
    out: str,
    *,
    chunks: int | None,
    force: bool,
    resume: bool,
    restart: bool,
    progress: bool,
    command: list[str],
) -> None:
    """The study ``path`` into ``out`` on the workers of ``client`` (``chunks`` shards),
    with Dask's retries of a lost worker's shard and, with ``progress``, Dask's progress
    bar; merged, then the shards removed."""
    if resume and restart:
        raise ValueError("resume and restart: give at most one of them")
    designs = _pgk.study_designs(path)
    if chunks is None:
        threads = sum(client.nthreads().values()) or 1
        chunks = 4 * threads
    if chunks < 1:
        raise ValueError(f"chunks: need at least 1, got {chunks}")
    n = max(1, min(chunks, designs))
    base = shards_dir(out)
    if resume and not base.exists() and (Path(out) / "run.json").exists():
        # Nothing interrupted on the cluster: the complete output of this study is kept
        # (and another study's refused), as `pgk study --resume` does.
        _pgk.study(path, out, resume=True, command=command)
        return
    if not resume and base.exists():
        if not restart:
            raise _pgk.InputError(
                f"--out {out}: an interrupted run left {base}; pass resume=True to finish "
                "it, or restart=True to discard it"
            )
        shutil.rmtree(base)
    base.mkdir(parents=True, exist_ok=True)
    dirs = [str(base / f"shard_{k}_of_{n}") for k in range(1, n + 1)]
    futures = [
        client.submit(
            run_shard,
            path,
            d,
            k,
            n,
            restart,
            command,
            key=f"pgk-study-shard-{k}-of-{n}-{base.name}",
            pure=False,
            retries=3,
        )
        for k, d in enumerate(dirs, start=1)
    ]
    if progress:
        import distributed

        distributed.progress(futures)
    client.gather(futures)
    _pgk.study_merge(path, dirs, out, force=force, command=command)
    shutil.rmtree(base)
