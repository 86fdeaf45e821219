"""pgk.Robot against the Rust API as the `pgk` command prints it (`pgk eval`, `pgk fk`),
to the bit, singly and in batches; shapes, dtypes, `out=`, status arrays and errors."""

from __future__ import annotations

import os
import tomllib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pgk
from conftest import ROOT, eval_json, pgk_cli

ROBOT = pgk.Robot.default()

# Reachable states of the default robot near the paper's workspace (the seed fixes them).
RNG = np.random.default_rng(20261220)
N = 37  # more than a group of lanes and not a multiple of one
X = np.column_stack(
    [
        RNG.uniform(-0.08, 0.08, N),
        RNG.uniform(-0.08, 0.08, N),
        RNG.uniform(0.25, 0.4, N),
        RNG.uniform(-0.2, 0.2, (N, 3)),
    ]
)
XD = RNG.uniform(-0.5, 0.5, (N, 6))
XDD = RNG.uniform(-2.0, 2.0, (N, 6))
W = RNG.uniform(-100.0, 100.0, (N, 6))


def arg(v: np.ndarray) -> str:
    """A vector as the command line takes it (repr round-trips every float)."""
    return ",".join(repr(float(a)) for a in v)


def cli_eval(k: int) -> dict:
    return eval_json(
        "--pose", arg(X[k]), "--vel", arg(XD[k]), "--acc", arg(XDD[k]), "--wrench", arg(W[k])
    )


@pytest.fixture(scope="module")
def cli() -> list[dict]:
    return [cli_eval(k) for k in range(0, N, 6)]


def test_batch_equals_pgk_eval_to_the_bit(cli: list[dict]) -> None:
    q = ROBOT.q(X)
    lj = ROBOT.inverse_jacobian(X)
    m = ROBOT.mass_matrix(X)
    gf = ROBOT.generalized_forces(X, XD, XDD, W)
    tau = ROBOT.actuator_forces(X, XD, XDD, W)
    k6 = ROBOT.stiffness_matrix(X)
    kmin = ROBOT.min_translational_stiffness(X)
    assert q.shape == (N, 6) and lj.shape == (N, 6, 6) and kmin.shape == (N,)
    for i, e in zip(range(0, N, 6), cli):
        assert q[i].tolist() == e["q"]
        assert lj[i].tolist() == e["inverse_jacobian"]
        assert m[i].tolist() == e["mass_matrix"]
        assert gf[i].tolist() == e["generalized_forces"]
        assert tau[i].tolist() == e["actuator_forces"]
        assert k6[i].tolist() == e["stiffness_matrix"]
        assert kmin[i] == e["min_translational_stiffness_N_per_m"]


def test_single_state_equals_pgk_eval_to_the_bit(cli: list[dict]) -> None:
    e = cli[1]
    k = 6
    assert ROBOT.q(X[k]).tolist() == e["q"]
    assert ROBOT.actuator_forces(X[k], XD[k], XDD[k], W[k]).tolist() == e["actuator_forces"]
    assert ROBOT.mass_matrix(X[k]).shape == (6, 6)
    assert float(ROBOT.min_translational_stiffness(X[k])) == e[
        "min_translational_stiffness_N_per_m"
    ]


def test_zxz_and_a_robot_file_equal_pgk_eval() -> None:
    path = ROOT / "robots" / "ballscrew.toml"
    robot = pgk.Robot.from_file(path, convention="zxz")
    x = np.array([0.01, -0.02, 0.3, 0.1, 0.4, -0.1])
    e = eval_json("--robot", str(path), "--convention", "zxz", "--pose", arg(x), "--vel", arg(XD[0]))
    assert robot.actuator_forces(x, XD[0]).tolist() == e["actuator_forces"]
    assert robot.convention == "zxz"


def test_forward_kinematics_equals_pgk_fk() -> None:
    q = ROBOT.q(X[:5])
    poses = ROBOT.forward_kinematics(q)
    for k in range(5):
        out = pgk_cli("fk", "--q", arg(q[k]))
        import json

        assert poses[k].tolist() == json.loads(out.stdout)["pose"]
    np.testing.assert_allclose(poses, X[:5], atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(min_value=1, max_value=70),
    seed=st.integers(min_value=0, max_value=2**32 - 1),
)
def test_a_batch_is_its_states_one_by_one(n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = np.column_stack(
        [rng.uniform(-0.1, 0.1, (n, 2)), rng.uniform(0.2, 0.45, n), rng.uniform(-0.3, 0.3, (n, 3))]
    )
    xd, xdd, w = (rng.uniform(-1, 1, (n, 6)) for _ in range(3))
    tau, status = ROBOT.actuator_forces(x, xd, xdd, w, errors="status")
    m, mstatus = ROBOT.mass_matrix(x, errors="status")
    for k in range(n):
        one, s = ROBOT.actuator_forces(x[k], xd[k], xdd[k], w[k], errors="status")
        assert s == status[k]
        assert np.array_equal(one, tau[k], equal_nan=True)
        mk, ms = ROBOT.mass_matrix(x[k], errors="status")
        assert ms == mstatus[k] and np.array_equal(mk, m[k], equal_nan=True)
    # NaN exactly where a status says why.
    assert np.array_equal(np.isnan(tau).any(axis=1), status != 0)


def test_large_batch_runs_on_the_pool_and_equals_small_batches() -> None:
    n = 3 * pgk.BATCH_BLOCK + 5
    x = np.tile(X, (n // N + 1, 1))[:n]
    xd = np.tile(XD, (n // N + 1, 1))[:n]
    tau = ROBOT.actuator_forces(x, xd)
    assert np.array_equal(tau[:N], ROBOT.actuator_forces(X, XD))
    assert np.array_equal(tau[-N:], ROBOT.actuator_forces(x[-N:], xd[-N:]))


def test_refusals_raise_or_give_a_status() -> None:
    x = X[:4].copy()
    x[2, 2] = 5.0  # far above the strokes
    with pytest.raises(pgk.ModelError, match=r"^state 2: actuator \d leaves its stroke"):
        ROBOT.q(x)
    q, status = ROBOT.q(x, errors="status")
    assert status.dtype == np.uint8 and status.tolist() == [0, 0, pgk.STATUS.index("stroke"), 0]
    assert np.isnan(q[2]).all() and not np.isnan(q[[0, 1, 3]]).any()
    x[1, 0] = np.nan
    _, status = ROBOT.q(x, errors="status")
    assert pgk.STATUS[status[1]] == "non_finite_input"
    with pytest.raises(pgk.ModelError):
        ROBOT.actuator_forces(x[2])
    r = pgk_cli("eval", "--pose", arg(x[2]), check=False)
    assert r.returncode == 1
    with pytest.raises(pgk.ModelError) as e:
        ROBOT.q(x[2])
    # The same refusal as the command's line, which names the quantity first.
    assert r.stderr.strip() == f"error: actuator positions: {e.value}"


def test_out_is_written_in_place() -> None:
    out = np.empty((N, 6))
    r = ROBOT.actuator_forces(X, XD, out=out)
    assert r is out
    assert np.array_equal(out, ROBOT.actuator_forces(X, XD))
    m = np.empty((N, 6, 6))
    assert ROBOT.mass_matrix(X, out=m) is m
    with pytest.raises(ValueError, match=r"^out: expected shape \(37, 6\), got \(36, 6\)"):
        ROBOT.q(X, out=np.empty((N - 1, 6)))
    with pytest.raises(TypeError, match="^out: expected a float64"):
        ROBOT.q(X, out=np.empty((N, 6), dtype=np.float32))
    with pytest.raises(ValueError, match="^out: expected a C-contiguous"):
        ROBOT.q(X, out=np.empty((6, N)).T)


def test_any_layout_and_sequences_give_the_same_bits() -> None:
    fortran = np.asfortranarray(X)
    strided = np.repeat(X, 2, axis=0)[::2]
    assert not fortran.flags.c_contiguous and not strided.flags.c_contiguous
    ref = ROBOT.q(X)
    assert np.array_equal(ROBOT.q(fortran), ref)
    assert np.array_equal(ROBOT.q(strided), ref)
    assert np.array_equal(ROBOT.q(X.tolist()), ref)


def test_wrong_shapes_and_dtypes_name_the_argument() -> None:
    with pytest.raises(ValueError, match=r"^x: expected shape \(6,\) or \(N, 6\), got \(5,\)"):
        ROBOT.q(np.zeros(5))
    with pytest.raises(ValueError, match=r"^x: expected shape \(6,\) or \(N, 6\), got \(2, 3, 6\)"):
        ROBOT.mass_matrix(np.zeros((2, 3, 6)))
    with pytest.raises(TypeError, match="^x: expected a float64 array, got dtype int64"):
        ROBOT.q(np.zeros((3, 6), dtype=np.int64))
    with pytest.raises(ValueError, match=r"^xd: expected shape \(37, 6\) \(the shape of x\)"):
        ROBOT.actuator_forces(X, XD[:3])
    with pytest.raises(ValueError, match="^errors: expected"):
        ROBOT.q(X, errors="ignore")
    with pytest.raises(ValueError, match="^convention: expected"):
        pgk.Robot.default(convention="xyz")


def test_params_round_trip_to_a_robot_file(tmp_path) -> None:
    for robot in [ROBOT, pgk.Robot.from_file(ROOT / "robots" / "ballscrew.toml")]:
        p = robot.params
        assert p == tomllib.loads(robot.to_toml())
        again = pgk.Robot.from_params(p)
        assert again.to_toml() == robot.to_toml()
        path = tmp_path / "robot.toml"
        path.write_text(robot.to_toml())
        assert pgk.Robot.from_file(path).params == p
    changed = ROBOT.params
    changed["guide"]["tilt_deg"] = [10.0] * 6
    assert pgk.Robot.from_params(changed).params["guide"]["tilt_deg"] == [10.0] * 6


def test_robot_file_errors_are_the_commands_line(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    text = ROBOT.to_toml().replace("[guide]", "[guide]\nnonsense = 1", 1)
    bad.write_text(text)
    r = pgk_cli("eval", "--robot", str(bad), "--pose", arg(X[0]), check=False)
    with pytest.raises(pgk.InputError) as e:
        pgk.Robot.from_file(bad)
    assert r.stderr.strip() == f"error: {e.value}"
    with pytest.raises(pgk.FileError):
        pgk.Robot.from_file(tmp_path / "absent.toml")


def test_clearances_are_the_geometry_of_the_pose() -> None:
    c = ROBOT.clearances(X)
    assert c.shape == (N, 4)
    assert np.isfinite(c).all()
    # The guides do not move: the same at every pose.
    assert (c[:, 0] == c[0, 0]).all()


@pytest.mark.skipif(not hasattr(os, "fork"), reason="fork is POSIX")
def test_a_fork_after_a_batch_does_not_deadlock() -> None:
    x = np.tile(X, (200, 1))
    ref = ROBOT.actuator_forces(x, np.tile(XD, (200, 1)))
    pid = os.fork()
    if pid == 0:
        try:
            again = ROBOT.actuator_forces(x, np.tile(XD, (200, 1)))
            os._exit(0 if np.array_equal(again, ref) else 3)
        except BaseException:
            os._exit(4)
    import time

    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            assert os.waitstatus_to_exitcode(status) == 0
            return
        time.sleep(0.05)
    os.kill(pid, 9)
    pytest.fail("the forked child's batch did not finish in 60 s")


def test_the_gil_is_released_over_a_batch() -> None:
    import threading

    x = np.tile(X, (2000, 1))
    ticks = 0
    stop = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1

    t = threading.Thread(target=count)
    t.start()
    before = ticks
    for _ in range(3):
        ROBOT.actuator_forces(x)
    during = ticks - before
    stop.set()
    t.join()
    # A held GIL lets the counter run only at the interpreter's switch interval.
    assert during > 1000
