"""pgk.Robot's dynamics derivatives (`actuator_force_derivatives`, `forward_dynamics`,
`forward_dynamics_derivatives`): to the bit what `pgk eval --derivatives` prints, against
central differences of the functions they differentiate (with the ball-screw robot's
friction and rotors), forward dynamics the inverse of the actuator forces, shapes and
refusals."""

from __future__ import annotations

import numpy as np
import pytest

import pgk
from conftest import ROOT, eval_json

DEFAULT = pgk.Robot.default()
BALLSCREW = pgk.Robot.from_file(ROOT / "robots" / "ballscrew.toml")

RNG = np.random.default_rng(20261221)
N = 9  # two groups of lanes and a tail
X = np.column_stack(
    [
        RNG.uniform(-0.06, 0.06, (N, 2)),
        RNG.uniform(0.28, 0.38, N),
        RNG.uniform(-0.15, 0.15, (N, 3)),
    ]
)
XD = RNG.uniform(-0.3, 0.3, (N, 6))
XDD = RNG.uniform(-2.0, 2.0, (N, 6))
W = RNG.uniform(-50.0, 50.0, (N, 6))


def arg(v: np.ndarray) -> str:
    return ",".join(repr(float(a)) for a in v)


def test_equal_pgk_eval_derivatives_to_the_bit() -> None:
    d = DEFAULT.actuator_force_derivatives(X, XD, XDD, W)
    tau = DEFAULT.actuator_forces(X, XD, XDD, W)
    f = DEFAULT.forward_dynamics_derivatives(X, XD, tau, W)
    assert d.shape == (N, 3, 6, 6) and f.shape == (N, 3, 6, 6)
    for k in (0, 4, 8):
        e = eval_json(
            "--pose", arg(X[k]), "--vel", arg(XD[k]), "--acc", arg(XDD[k]), "--wrench",
            arg(W[k]), "--derivatives",
        )
        assert d[k, 0].tolist() == e["d_actuator_forces_d_pose"]
        assert d[k, 1].tolist() == e["d_actuator_forces_d_vel"]
        assert d[k, 2].tolist() == e["d_actuator_forces_d_acc"]
        assert f[k, 0].tolist() == e["d_acc_d_pose"]
        assert f[k, 1].tolist() == e["d_acc_d_vel"]
        assert f[k, 2].tolist() == e["d_acc_d_force"]


def test_a_batch_is_its_states_one_by_one() -> None:
    d = BALLSCREW.actuator_force_derivatives(X, XD, XDD, W)
    tau = BALLSCREW.actuator_forces(X, XD, XDD, W)
    a = BALLSCREW.forward_dynamics(X, XD, tau, W)
    f = BALLSCREW.forward_dynamics_derivatives(X, XD, tau, W)
    for k in range(N):
        assert np.array_equal(d[k], BALLSCREW.actuator_force_derivatives(X[k], XD[k], XDD[k], W[k]))
        assert np.array_equal(a[k], BALLSCREW.forward_dynamics(X[k], XD[k], tau[k], W[k]))
        assert np.array_equal(f[k], BALLSCREW.forward_dynamics_derivatives(X[k], XD[k], tau[k], W[k]))


def central(fun, v: np.ndarray, h: float) -> np.ndarray:
    """Columns of the central difference of `fun` at `v`, step h."""
    cols = []
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        cols.append((fun(v + e) - fun(v - e)) / (2 * h))
    return np.column_stack(cols)


def close(what: str, got: np.ndarray, fd: np.ndarray) -> None:
    # Central differences at h = 1e-6 (m, rad, m/s, …, N): truncation of order h² times
    # the third derivative, and rounding of order 1e-16/h of the function's scale, which
    # dominates: at these states the largest difference is 2.2e-8 of the block's largest
    # entry (∂ẍ/∂τ, whose inputs are forces of hundreds of newtons).
    scale = max(np.abs(fd).max(), 1e-300)
    assert np.abs(got - fd).max() <= 1e-7 * scale, f"{what}: {np.abs(got - fd).max() / scale:.2e}"


@pytest.mark.parametrize("k", [0, 3, 7])
def test_against_central_differences_with_friction_and_rotors(k: int) -> None:
    r = BALLSCREW
    x, xd, xdd, w = X[k], XD[k], XDD[k], W[k]
    h = 1e-6
    d = r.actuator_force_derivatives(x, xd, xdd, w)
    close("dtau/dx", d[0], central(lambda v: r.actuator_forces(v, xd, xdd, w), x, h))
    close("dtau/dxd", d[1], central(lambda v: r.actuator_forces(x, v, xdd, w), xd, h))
    close("dtau/dxdd", d[2], central(lambda v: r.actuator_forces(x, xd, v, w), xdd, h))
    tau = r.actuator_forces(x, xd, xdd, w)
    f = r.forward_dynamics_derivatives(x, xd, tau, w)
    close("dxdd/dx", f[0], central(lambda v: r.forward_dynamics(v, xd, tau, w), x, h))
    close("dxdd/dxd", f[1], central(lambda v: r.forward_dynamics(x, v, tau, w), xd, h))
    close("dxdd/dtau", f[2], central(lambda v: r.forward_dynamics(x, xd, v, w), tau, h))


def test_forward_dynamics_inverts_the_actuator_forces() -> None:
    for r in (DEFAULT, BALLSCREW):
        tau = r.actuator_forces(X, XD, XDD, W)
        np.testing.assert_allclose(r.forward_dynamics(X, XD, tau, W), XDD, rtol=0, atol=1e-9)
        # ∂ẍ/∂τ · ∂τ/∂ẍ = I: the one map inverts the other.
        d = r.actuator_force_derivatives(X, XD, XDD, W)
        f = r.forward_dynamics_derivatives(X, XD, tau, W)
        for k in range(N):
            np.testing.assert_allclose(f[k, 2] @ d[k, 2], np.eye(6), rtol=0, atol=1e-9)


def test_refusals_and_shapes() -> None:
    x = X[:5].copy()
    x[1, 0] = 0.9  # beyond a leg's reach
    d, status = DEFAULT.actuator_force_derivatives(x, XD[:5], XDD[:5], W[:5], errors="status")
    assert status.tolist() == [0, pgk.STATUS.index("unreachable"), 0, 0, 0]
    assert np.isnan(d[1]).all() and not np.isnan(d[[0, 2, 3, 4]]).any()
    with pytest.raises(pgk.ModelError, match="state 1"):
        DEFAULT.forward_dynamics_derivatives(x, XD[:5], np.zeros((5, 6)))
    with pytest.raises(ValueError, match="tau"):
        DEFAULT.forward_dynamics(X, XD, np.zeros((N - 1, 6)))
    single = DEFAULT.forward_dynamics(X[0], XD[0], np.zeros(6))
    assert single.shape == (6,)
    assert DEFAULT.forward_dynamics_derivatives(X[0], XD[0], np.zeros(6)).shape == (3, 6, 6)
    out = np.empty((N, 3, 6, 6))
    got = DEFAULT.actuator_force_derivatives(X, XD, XDD, W, out=out)
    assert got is out or np.shares_memory(got, out)
