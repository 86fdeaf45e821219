"""What pgk-py's tests share: the repository's paths and the `pgk` command they compare
the bindings against (PGK_BIN, else target/release/pgk)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PGK = Path(os.environ.get("PGK_BIN", ROOT / "target" / "release" / "pgk"))


def pgk_cli(*args: str, check: bool = True, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Runs the `pgk` command with `args`; `check`: it must succeed."""
    if not PGK.is_file():
        pytest.fail(f"{PGK}: no pgk command (build it with `cargo build --release`)")
    r = subprocess.run(
        [str(PGK), *args], capture_output=True, text=True, cwd=cwd, check=False
    )
    if check and r.returncode != 0:
        pytest.fail(f"pgk {' '.join(args)} failed: {r.stderr}")
    return r


def eval_json(*args: str) -> dict:
    """`pgk eval ARGS` as parsed JSON."""
    return json.loads(pgk_cli("eval", *args).stdout)


def tree(d: Path) -> dict[str, bytes]:
    """Every file under `d` by its relative path, with its bytes."""
    return {
        str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()
    }


def without_command(run_json: bytes) -> dict:
    """A `run.json` without the command line it records (which names the front)."""
    v = json.loads(run_json)
    v.pop("command", None)
    return v


def without_run_json(manifest: bytes) -> dict:
    """A `manifest.json` without its entry of `run.json` (whose bytes hold the command)."""
    v = json.loads(manifest)
    v["files"] = [f for f in v["files"] if Path(f["name"]).name != "run.json"]
    return v


def assert_same_outputs(a: Path, b: Path) -> None:
    """`a` and `b` hold the same files with the same bytes, but for the command line that
    `run.json` records (and so its size and hash in `manifest.json`)."""
    ta, tb = tree(a), tree(b)
    assert sorted(ta) == sorted(tb)
    for name in ta:
        if Path(name).name == "run.json":
            assert without_command(ta[name]) == without_command(tb[name]), name
        elif Path(name).name == "manifest.json":
            assert without_run_json(ta[name]) == without_run_json(tb[name]), name
        else:
            assert ta[name] == tb[name], name
