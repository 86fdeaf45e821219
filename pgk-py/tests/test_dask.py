"""pgk.study on a Dask LocalCluster of two worker processes: its shards merged into the
one-machine result, byte for byte, and an interrupted cluster run resumed."""

from __future__ import annotations

from pathlib import Path

import pytest

import pgk
from pgk import _dask
from conftest import ROOT, assert_same_outputs, pgk_cli

distributed = pytest.importorskip("distributed")

STUDY = ROOT / "studies" / "tilt_and_rods.toml"


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_a_cluster_study_is_the_one_machine_study(tmp_path: Path, client) -> None:
    pgk_cli("study", str(STUDY), "--out", str(tmp_path / "cli"))
    rows = pgk.study(STUDY, tmp_path / "dask", client=client, chunks=5)
    assert_same_outputs(tmp_path / "cli", tmp_path / "dask")
    assert rows.height == 75
    assert not _dask.shards_dir(str(tmp_path / "dask")).exists()


def test_an_interrupted_cluster_study_resumes(tmp_path: Path, client) -> None:
    out = tmp_path / "dask"
    base = _dask.shards_dir(str(out))
    base.mkdir()
    # Two of four shards finished when the cluster went away; the others never ran.
    cmd = ["pgk", "study", str(STUDY), "--out", str(out)]
    for k in (1, 3):
        _dask.run_shard(str(STUDY), str(base / f"shard_{k}_of_4"), k, 4, False, cmd)
    with pytest.raises(pgk.InputError, match="pass resume=True"):
        pgk.study(STUDY, out, client=client, chunks=4)
    pgk.study(STUDY, out, client=client, chunks=4, resume=True)
    pgk_cli("study", str(STUDY), "--out", str(tmp_path / "cli"))
    assert_same_outputs(tmp_path / "cli", out)
    # Complete: resuming again keeps it.
    pgk.study(STUDY, out, client=client, chunks=4, resume=True)
    assert_same_outputs(tmp_path / "cli", out)
