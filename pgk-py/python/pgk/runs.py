"""Runs, paper reproductions and studies: the root package's library functions (the
same the ``pgk`` command calls), their files read back as polars DataFrames."""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from typing import Any

import polars as pl

from . import _pgk
from ._pgk import CheckError

StrPath = str | os.PathLike[str]


class PgkWarning(UserWarning):
    """A run's warning (saturation, interference, deflection), the line the ``pgk``
    command prints after ``warning: ``."""


def _value(v: Any) -> str:
    """A value as the command line takes it: floats by ``repr`` (which round-trips)."""
    if isinstance(v, bool):
        raise TypeError("motion parameters are numbers or names, not bool")
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return ",".join(_value(x) for x in v)
    return str(v)


def _flags(options: dict[str, Any]) -> list[str]:
    """``--key value`` for each option given (``_`` written ``-``), ``--key`` for a true
    switch."""
    args: list[str] = []
    for key, v in options.items():
        if v is None or v is False:
            continue
        args.append("--" + key.replace("_", "-"))
        if v is not True:
            args.append(_value(v))
    return args


def _verdicts(
    report: tuple[str, list[str], list[str], list[str]],
    fail_on_saturation: bool,
    fail_on_interference: bool,
    verbose: bool,
) -> None:
    """The summary printed (``verbose``), each warning as a :class:`PgkWarning`, then the
    first failure asked for, with the command's message."""
    text, saturation, interference, deflection = report
    if verbose:
        print(text, end="")
    for w in saturation + interference + deflection:
        warnings.warn(w, PgkWarning, stacklevel=3)
    if saturation and fail_on_saturation:
        raise CheckError(
            f"{len(saturation)} run(s) exceed an actuator's capacity (see the warnings above)"
        )
    if interference and fail_on_interference:
        raise CheckError(
            f"{len(interference)} run(s) interfere or exceed a joint limit (see the warnings above)"
        )
    if deflection:
        raise CheckError(
            f"{len(deflection)} run(s) exceed the tolerance on the deflection of P "
            "(see the warnings above)"
        )


def simulate(
    out: StrPath,
    *,
    robot: StrPath | None = None,
    motion: StrPath | None = None,
    trajectory: StrPath | None = None,
    force: bool = False,
    fail_on_saturation: bool = False,
    fail_on_interference: bool = False,
    verbose: bool = False,
    **params: Any,
) -> pl.DataFrame:
    """``pgk simulate``: one test motion (a motion file and/or the motion parameters as
    keywords: ``path``, ``law``, ``period``, ``cutting_force``, ``tilt_deg`` … the keys of
    a motion file) or a trajectory CSV, written into ``out`` exactly as the command
    writes it; returns the rows of ``out/motion.csv``. ``verbose`` prints the command's
    summary."""
    options = {"robot": robot, "motion": motion, "trajectory": trajectory, **params}
    command = ["pgk", "simulate", *_flags(options), "--out", os.fspath(out)]
    if force:
        command.append("--force")
    report = _pgk.simulate(
        os.fspath(out),
        robot=None if robot is None else os.fspath(robot),
        motion=None if motion is None else os.fspath(motion),
        trajectory=None if trajectory is None else os.fspath(trajectory),
        config=params,
        force=force,
        command=command,
    )
    _verdicts(report, fail_on_saturation, fail_on_interference, verbose)
    return pl.read_csv(Path(out) / "motion.csv")


def paper(
    out: StrPath,
    *,
    robot: StrPath | None = None,
    force: bool = False,
    fail_on_saturation: bool = False,
    fail_on_interference: bool = False,
    verbose: bool = False,
) -> pl.DataFrame:
    """``pgk paper``: the paper's test sets into ``out``, as the command writes them;
    returns one row per run (``figure``, ``run``, and the run's summary from
    ``out/summary.json``, nested values as structs)."""
    command = ["pgk", "paper", *_flags({"robot": robot}), "--out", os.fspath(out)]
    if force:
        command.append("--force")
    report = _pgk.paper(
        os.fspath(out),
        robot=None if robot is None else os.fspath(robot),
        force=force,
        command=command,
    )
    _verdicts(report, fail_on_saturation, fail_on_interference, verbose)
    summary = json.loads((Path(out) / "summary.json").read_text())
    rows = [
        {"figure": figure, "run": k, **run}
        for figure, runs in summary.items()
        if isinstance(runs, list)
        for k, run in enumerate(runs)
    ]
    return pl.DataFrame(rows)


def study(
    path: StrPath,
    out: StrPath,
    *,
    shard: tuple[int, int] | None = None,
    force: bool = False,
    resume: bool = False,
    restart: bool = False,
    progress: bool = False,
    client: Any = None,
    chunks: int | None = None,
) -> pl.DataFrame:
    """``pgk study PATH --out OUT``: every design × task, written into ``out`` exactly as
    the command writes it; returns ``read_results(out)``. With a ``distributed.Client``,
    the designs run as Dask tasks, ``chunks`` shards of the study (default: four per
    worker thread), merged by ``pgk study merge``'s code into the one-machine result
    (docs/studies.md)."""
    command = [
        "pgk",
        "study",
        os.fspath(path),
        "--out",
        os.fspath(out),
        *_flags({"force": force, "resume": resume, "restart": restart}),
    ]
    if client is not None:
        if shard is not None:
            raise ValueError("shard: not with client (the client runs every shard)")
        from ._dask import study_on_cluster

        study_on_cluster(
            client,
            os.fspath(path),
            os.fspath(out),
            chunks=chunks,
            force=force,
            resume=resume,
            restart=restart,
            progress=progress,
            command=command,
        )
        return read_results(out)
    if shard is not None:
        command[4:4] = ["--shard", f"{shard[0]}/{shard[1]}"]
    _pgk.study(
        os.fspath(path),
        os.fspath(out),
        shard=shard,
        force=force,
        resume=resume,
        restart=restart,
        progress=progress,
        command=command,
    )
    return read_results(out)


def study_merge(
    path: StrPath, shards: list[StrPath], out: StrPath, *, force: bool = False
) -> pl.DataFrame:
    """``pgk study merge PATH SHARD_DIR… --out OUT``: the complete outputs of the study's
    N shards (any order) joined into the one-machine result; returns its rows."""
    dirs = [os.fspath(s) for s in shards]
    command = ["pgk", "study", "merge", os.fspath(path), *dirs, "--out", os.fspath(out)]
    if force:
        command.append("--force")
    _pgk.study_merge(os.fspath(path), dirs, os.fspath(out), force=force, command=command)
    return read_results(out)


def read_results(dir: StrPath) -> pl.DataFrame:
    """The rows of a study's output directory (``results.parquet``, else
    ``results.csv``): one per design × task, its axis values and sizing metrics or why
    it failed."""
    d = Path(dir)
    if (d / "results.parquet").is_file():
        return pl.read_parquet(d / "results.parquet")
    if (d / "results.csv").is_file():
        return pl.read_csv(d / "results.csv")
    raise FileNotFoundError(f"{d}: holds neither results.parquet nor results.csv")
