"""pgk.simulate, pgk.paper and pgk.study write what the `pgk` command writes, byte for
byte (run.json but the command line it records), and print the same summary."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import polars as pl
import pytest

import pgk
from conftest import ROOT, assert_same_outputs, pgk_cli

STUDY = ROOT / "studies" / "tilt_and_rods.toml"


def test_simulate_writes_what_pgk_simulate_writes(tmp_path: Path, capsys) -> None:
    cli = pgk_cli(
        "simulate", "--path", "curvilinear", "--tilt-deg", "45", "--period", "0.5",
        "--cutting-force", "200", "--out", str(tmp_path / "cli"),
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rows = pgk.simulate(
            tmp_path / "py", path="curvilinear", tilt_deg=45.0, period=0.5,
            cutting_force=200.0, verbose=True,
        )
    assert capsys.readouterr().out == cli.stdout
    assert [f"warning: {w.message}" for w in caught] == cli.stderr.splitlines()
    assert_same_outputs(tmp_path / "cli", tmp_path / "py")
    command = json.loads((tmp_path / "py" / "run.json").read_text())["command"]
    assert command == [
        "pgk", "simulate", "--path", "curvilinear", "--tilt-deg", "45.0", "--period", "0.5",
        "--cutting-force", "200.0", "--out", str(tmp_path / "py"),
    ]
    assert isinstance(rows, pl.DataFrame) and rows.height == 401
    assert rows.equals(pl.read_csv(tmp_path / "cli" / "motion.csv"))


def test_simulate_with_a_motion_file_and_its_refusals(tmp_path: Path) -> None:
    motion = tmp_path / "m.toml"
    motion.write_text('path = "rectilinear"\nperiod = 2.0\n')
    pgk_cli("simulate", "--motion", str(motion), "--samples", "51", "--out", str(tmp_path / "cli"))
    pgk.simulate(tmp_path / "py", motion=motion, samples=51)
    assert_same_outputs(tmp_path / "cli", tmp_path / "py")
    r = pgk_cli("simulate", "--rise", "0.1", "--out", str(tmp_path / "no"), check=False)
    with pytest.raises(pgk.InputError) as e:
        pgk.simulate(tmp_path / "no", rise=0.1)
    assert r.stderr.strip() == f"error: {e.value}"
    with pytest.raises(pgk.CheckError, match="exceed an actuator's capacity"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pgk.simulate(
                tmp_path / "sat", path="curvilinear", tilt_deg=45.0, period=0.5,
                cutting_force=200.0, fail_on_saturation=True,
            )
    assert (tmp_path / "sat" / "summary.json").is_file()  # written, then refused
    with pytest.raises(TypeError, match="unexpected motion parameter"):
        pgk.simulate(tmp_path / "x", speed=3.0)


def test_paper_writes_what_pgk_paper_writes(tmp_path: Path, capsys) -> None:
    cli = pgk_cli("paper", "--out", str(tmp_path / "cli"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rows = pgk.paper(tmp_path / "py", verbose=True)
    assert capsys.readouterr().out == cli.stdout
    assert [f"warning: {w.message}" for w in caught] == cli.stderr.splitlines()
    assert_same_outputs(tmp_path / "cli", tmp_path / "py")
    summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert rows.height == sum(len(v) for v in summary.values() if isinstance(v, list))
    assert set(rows["figure"]) == {k for k, v in summary.items() if isinstance(v, list)}


def test_study_writes_what_pgk_study_writes(tmp_path: Path) -> None:
    pgk_cli("study", str(STUDY), "--out", str(tmp_path / "cli"))
    rows = pgk.study(STUDY, tmp_path / "py")
    assert_same_outputs(tmp_path / "cli", tmp_path / "py")
    assert rows.equals(pgk.read_results(tmp_path / "cli"))
    assert rows.height == 25 * 3
    csv = pl.read_csv(tmp_path / "py" / "results.csv")
    assert csv.columns == rows.columns and csv.height == rows.height


def test_shards_merged_from_python_equal_the_command(tmp_path: Path) -> None:
    for k in (1, 2, 3):
        pgk.study(STUDY, tmp_path / f"s{k}", shard=(k, 3))
    merged = pgk.study_merge(STUDY, [tmp_path / "s3", tmp_path / "s1", tmp_path / "s2"], tmp_path / "m")
    pgk_cli("study", str(STUDY), "--out", str(tmp_path / "one"))
    assert_same_outputs(tmp_path / "one", tmp_path / "m")
    assert merged.height == 75
    again = pgk.study(STUDY, tmp_path / "one", resume=True)
    assert again.equals(merged)


def test_study_refusals_are_the_commands_lines(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(STUDY.read_text().replace("[base]", "[base]\nunknown_key = 1", 1))
    r = pgk_cli("study", str(bad), "--out", str(tmp_path / "cli"), check=False)
    assert r.returncode == 1
    with pytest.raises(pgk.Error) as e:
        pgk.study(bad, tmp_path / "py")
    assert r.stderr.strip() == f"error: {e.value}"
    with pytest.raises(ValueError, match="^shard: need"):
        pgk.study(STUDY, tmp_path / "py", shard=(4, 3))
    with pytest.raises(FileNotFoundError):
        pgk.read_results(tmp_path / "nothing")
