"""The 6-PGK's inverse dynamics in CasADi SX and its Jacobians, as C, for the comparison
with pgk's generated C in benches/casadi/harness.c (BENCHMARKS.md, "CasADi against pgk").

Two models of the same robot (docs/model.md sections 1-4, massless rods, no drive), both
written here from the equations of docs/model.md, not from pgk's generated code. The first
is in the form pgk-reference uses (Newton-Euler and virtual power):

    q_i = b_i + sigma_i sqrt(b_i^2 - c_i),  n_i = d_i - q_i u_i,  n_i.u_i = -sigma_i sqrt(.)
    J row i = [n_i, r_i x n_i] / (n_i.u_i)             (q' = J (v_P, omega))
    W = Newton-Euler wrench about P of platform (mass at o) and payload (at P)
    f_s,i = m_i (q''_i + g u_i,z)
    tau = J^-T (W - W_ext) + f_s

The second is the Lagrangian form, as a CasADi user who starts from the robot's energies
writes it (pgk's own starting point):

    q(x) from the closure as above,  L = dq/dx,  q' = L x'  (CasADi's jacobian, jtimes)
    T = 1/2 m_o |v_o|^2 + 1/2 omega^T (R J R^T) omega + 1/2 m_p |v_P|^2 + sum 1/2 m_i q'_i^2
    V = g (m_o Z_o + m_p Z_P + sum m_i q_i u_i,z),  o = P - R p,  omega = H(a) a'
    M = d2T/dx'2,  h = (d(dT/dx')/dx) x' - dT/dx,  G = dV/dx,  Q_ext = (F, H^T N)
    tau = L^-T (M x'' + h + G - Q_ext)

with the robot's numbers as constants, as `pgk generate --lang c` folds them. CasADi's
`jacobian` differentiates each tau, its symbolic 6x6 solve included, in x, x' and x''.

    python3 generate.py ROBOT.toml OUT_DIR
    python3 generate.py --parametric OUT_DIR

writes OUT_DIR/casadi_id.c and casadi_id.h with five functions of (x, xd, xdd, w):
of the Newton-Euler model `casadi_id` (tau), `casadi_id_jac2` (tau, dtau/dx, dtau/dxd)
and `casadi_id_jac3` (the same and dtau/dxdd, what pgk_inverse_dynamics_derivatives
returns); of the Lagrangian model `casadi_lag_id` (tau) and `casadi_lag_id_jac3` (tau and
the three Jacobians); matrices dense and column-major. It prints each function's operation
count, the C file's size and the time taken.

With --parametric the same two models read the robot's numbers at run time from a fifth
input p instead, as pgk's Rust API (`pgk_generated::Robot`) reads a `Params`: it writes
OUT_DIR/casadi_par_id.c and casadi_par_id.h with four functions of (x, xd, xdd, w, p),
`casadi_par_id` (tau) and `casadi_par_id_jac3` (tau and the three Jacobians, in x, x' and
x'' only) of the Newton-Euler model, `casadi_par_lag_id` and `casadi_par_lag_id_jac3` of
the Lagrangian one. No robot file: every number is in p. p has 87 entries (PARAMETERS),
13 per leg i = 1..6 at 13 (i - 1):

    B_i (3, OXYZ, m), u_i (3, unit), c_i (3, oxyz, m), rho_i (m), sigma_i (+1 or -1),
    m_i (slider, kg), m_r,i (reflected rotor mass, kg: kinetic only, as in docs/model.md
    section 9, so f_s,i = (m_i + m_r,i) q''_i + m_i g u_i,z and T gains 1/2 m_r,i q'_i^2)

then at 78: m_o (kg), J (3, principal, about the mass centre, kg m^2), m_p (kg), p (3,
P in oxyz, m), g (m/s^2), the end 86. Rods massless in both modes.
"""

import math
import sys
import time
import tomllib
from pathlib import Path

import casadi as ca


def per_leg(v):
    """A robot file's per-leg value: one number for all legs or six."""
    return list(v) if isinstance(v, list) else [v] * 6


def robot(path):
    """The numbers the model needs, from a robot file (docs/model.md section 8)."""
    t = tomllib.loads(Path(path).read_text())
    if "drive" in t or "mass" in t.get("rod", {}) or "density" in t.get("rod", {}):
        sys.exit(f"{path}: this comparison's model has massless rods and no drive")
    base_r, base_a = per_leg(t["base"]["radius"]), per_leg(t["base"]["angles_deg"])
    plat_r, plat_a = per_leg(t["platform"]["radius"]), per_leg(t["platform"]["angles_deg"])
    tilt = per_leg(t["guide"]["tilt_deg"])
    branch = per_leg(t["guide"]["branch"])
    rho = per_leg(t["rod"]["length"])
    slider = per_leg(t["slider"]["mass"])
    legs = []
    for i in range(6):
        dl, lam, dp = (math.radians(base_a[i]), math.radians(tilt[i]), math.radians(plat_a[i]))
        legs.append(
            {
                "B": [base_r[i] * math.cos(dl), base_r[i] * math.sin(dl), 0.0],
                "u": [math.sin(lam) * math.sin(dl), -math.sin(lam) * math.cos(dl), math.cos(lam)],
                "c": [plat_r[i] * math.cos(dp), plat_r[i] * math.sin(dp), 0.0],
                "rho": rho[i],
                "sigma": float(branch[i]),
                "m": slider[i],
            }
        )
    return {
        "legs": legs,
        "p": t["payload"]["point"],
        "m_o": t["platform"]["mass"],
        "J": t["platform"]["inertia"],
        "m_p": t["payload"]["mass"],
        "g": t["gravity"],
    }


PARAMETERS = 13 * 6 + 9


def parameters(p):
    """The robot of `robot`'s shape with every number an entry of the SX vector p (the
    layout of the module's docstring) and the rotor masses `mr` added."""
    legs = []
    for i in range(6):
        k = 13 * i
        legs.append(
            {
                "B": p[k : k + 3],
                "u": p[k + 3 : k + 6],
                "c": p[k + 6 : k + 9],
                "rho": p[k + 9],
                "sigma": p[k + 10],
                "m": p[k + 11],
                "mr": p[k + 12],
            }
        )
    k = 78
    return {
        "legs": legs,
        "m_o": p[k],
        "J": p[k + 1 : k + 4],
        "m_p": p[k + 4],
        "p": p[k + 5 : k + 8],
        "g": p[k + 8],
    }


def vec(v):
    """A robot's vector as CasADi takes it: a constant from a list of numbers, or the SX
    slice itself."""
    return ca.DM(v) if isinstance(v, list) else v


def column(items):
    """A column of per-leg values: a constant if they are all numbers, else an SX."""
    if all(isinstance(v, (int, float)) for v in items):
        return ca.DM(items)
    return ca.vertcat(*items)


def inertial(leg):
    """The mass a leg's slider moves with: m_i, plus m_r,i where the robot has one."""
    return leg["m"] + leg["mr"] if "mr" in leg else leg["m"]


def rpy(a, ad):
    """R = Rz(g) Ry(b) Rx(a), H with omega = H a', and H' (docs/model.md section 1)."""
    sa, ca_ = ca.sin(a[0]), ca.cos(a[0])
    sb, cb = ca.sin(a[1]), ca.cos(a[1])
    sg, cg = ca.sin(a[2]), ca.cos(a[2])
    rot = ca.vertcat(
        ca.horzcat(cg * cb, cg * sb * sa - sg * ca_, cg * sb * ca_ + sg * sa),
        ca.horzcat(sg * cb, sg * sb * sa + cg * ca_, sg * sb * ca_ - cg * sa),
        ca.horzcat(-sb, cb * sa, cb * ca_),
    )
    h = ca.vertcat(
        ca.horzcat(cb * cg, -sg, 0), ca.horzcat(cb * sg, cg, 0), ca.horzcat(-sb, 0, 1)
    )
    bd, gd = ad[1], ad[2]
    hd = ca.vertcat(
        ca.horzcat(-sb * cg * bd - cb * sg * gd, -cg * gd, 0),
        ca.horzcat(-sb * sg * bd + cb * cg * gd, -sg * gd, 0),
        ca.horzcat(-cb * bd, 0, 0),
    )
    return rot, h, hd


def inverse_dynamics(r, x, xd, xdd, w):
    """tau (N) at the state, the wrench w = (F, N) at P in OXYZ."""
    pos, a = x[0:3], x[3:6]
    v, ad = xd[0:3], xd[3:6]
    acc, add = xdd[0:3], xdd[3:6]
    rot, h, hd = rpy(a, ad)
    omega = ca.mtimes(h, ad)
    eps = ca.mtimes(h, add) + ca.mtimes(hd, ad)
    p = vec(r["p"])
    rows, fs = [], []
    for leg in r["legs"]:
        u = vec(leg["u"])
        rv = ca.mtimes(rot, vec(leg["c"]) - p)
        d = pos + rv - vec(leg["B"])
        b = ca.dot(d, u)
        c = ca.dot(d, d) - leg["rho"] ** 2
        root = ca.sqrt(b * b - c)
        q = b + leg["sigma"] * root
        n = d - q * u
        nu = -leg["sigma"] * root
        cd = v + ca.cross(omega, rv)
        qd = ca.dot(n, cd) / nu
        ndot = cd - qd * u
        cdd = acc + ca.cross(eps, rv) + ca.cross(omega, ca.cross(omega, rv))
        qdd = (ca.dot(n, cdd) + ca.dot(ndot, ndot)) / nu
        nn = n / nu
        rows.append(ca.horzcat(nn.T, ca.cross(rv, nn).T))
        if "mr" in leg:
            fs.append(leg["m"] * (qdd + r["g"] * leg["u"][2]) + leg["mr"] * qdd)
        else:
            fs.append(leg["m"] * (qdd + r["g"] * leg["u"][2]))
    jac = ca.vertcat(*rows)
    up = column([0.0, 0.0, r["g"]])
    s = -ca.mtimes(rot, p)
    iw = ca.mtimes(ca.mtimes(rot, ca.diag(vec(r["J"]))), rot.T)
    a_o = acc + ca.cross(eps, s) + ca.cross(omega, ca.cross(omega, s))
    f_o = r["m_o"] * (a_o + up)
    force = f_o + r["m_p"] * (acc + up)
    moment = ca.cross(s, f_o) + ca.mtimes(iw, eps) + ca.cross(omega, ca.mtimes(iw, omega))
    wrench = ca.vertcat(force - w[0:3], moment - w[3:6])
    return ca.solve(jac.T, wrench) + ca.vertcat(*fs)


def lagrangian_inverse_dynamics(r, x, xd, xdd, w):
    """tau (N) from the robot's Lagrangian (docs/model.md sections 3-4), as a CasADi user
    who starts from T and V writes it: L = dq/dx of the closure, M = d2T/dxd2, the
    Coriolis and centrifugal vector h = (d(dT/dxd)/dx) xd - dT/dx, G = dV/dx, and
    tau = L^-T (M xdd + h + G - Q_ext)."""
    pos, a = x[0:3], x[3:6]
    v, ad = xd[0:3], xd[3:6]
    rot, h, _ = rpy(a, ad)
    p = vec(r["p"])
    qs = []
    for leg in r["legs"]:
        u = vec(leg["u"])
        d = pos + ca.mtimes(rot, vec(leg["c"]) - p) - vec(leg["B"])
        b = ca.dot(d, u)
        c = ca.dot(d, d) - leg["rho"] ** 2
        qs.append(b + leg["sigma"] * ca.sqrt(b * b - c))
    q = ca.vertcat(*qs)
    lmat = ca.jacobian(q, x)
    qd = ca.jtimes(q, x, xd)
    o = pos - ca.mtimes(rot, p)
    v_o = ca.jtimes(o, x, xd)
    omega = ca.mtimes(h, ad)
    iw = ca.mtimes(ca.mtimes(rot, ca.diag(vec(r["J"]))), rot.T)
    masses = column([inertial(leg) for leg in r["legs"]])
    kinetic = 0.5 * (
        r["m_o"] * ca.dot(v_o, v_o)
        + ca.dot(omega, ca.mtimes(iw, omega))
        + r["m_p"] * ca.dot(v, v)
        + ca.dot(masses, qd * qd)
    )
    heights = column([leg["m"] * leg["u"][2] for leg in r["legs"]])
    potential = r["g"] * (r["m_o"] * o[2] + r["m_p"] * pos[2] + ca.dot(heights, q))
    momentum = ca.gradient(kinetic, xd)
    mass = ca.jacobian(momentum, xd)
    coriolis = ca.mtimes(ca.jacobian(momentum, x), xd) - ca.gradient(kinetic, x)
    gravity = ca.gradient(potential, x)
    q_ext = ca.vertcat(w[0:3], ca.mtimes(h.T, w[3:6]))
    return ca.solve(lmat.T, ca.mtimes(mass, xdd) + coriolis + gravity - q_ext)


def operations(f):
    """The function's arithmetic: its instructions less inputs, outputs and constants."""
    skip = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}
    return sum(1 for k in range(f.n_instructions()) if f.instruction_id(k) not in skip)


def parametric(out):
    """The two models with the robot's numbers the input p: casadi_par_id.c and .h."""
    start = time.perf_counter()
    x, xd, xdd, w = (ca.SX.sym(n, 6) for n in ("x", "xd", "xdd", "w"))
    p = ca.SX.sym("p", PARAMETERS)
    r = parameters(p)
    ins = [x, xd, xdd, w, p]
    tau = inverse_dynamics(r, x, xd, xdd, w)
    dx, dxd, dxdd = (ca.densify(ca.jacobian(tau, v)) for v in (x, xd, xdd))
    lag = lagrangian_inverse_dynamics(r, x, xd, xdd, w)
    lag_dx, lag_dxd, lag_dxdd = (ca.densify(ca.jacobian(lag, v)) for v in (x, xd, xdd))
    funcs = [
        ca.Function("casadi_par_id", ins, [tau]),
        ca.Function("casadi_par_id_jac3", ins, [tau, dx, dxd, dxdd]),
        ca.Function("casadi_par_lag_id", ins, [lag]),
        ca.Function("casadi_par_lag_id_jac3", ins, [lag, lag_dx, lag_dxd, lag_dxdd]),
    ]
    gen = ca.CodeGenerator("casadi_par_id.c", {"with_header": True})
    for f in funcs:
        gen.add(f)
        print(f"{f.name()}: {operations(f)} operations ({f.n_instructions()} instructions)")
    out.mkdir(parents=True, exist_ok=True)
    gen.generate(str(out) + "/")
    size = (out / "casadi_par_id.c").stat().st_size
    print(
        f"casadi {ca.__version__}: wrote {out}/casadi_par_id.c ({size:,} bytes) and"
        f" casadi_par_id.h in {time.perf_counter() - start:.1f} s"
    )


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--parametric":
        parametric(Path(sys.argv[2]))
        return
    if len(sys.argv) != 3:
        sys.exit("usage: generate.py ROBOT.toml OUT_DIR | generate.py --parametric OUT_DIR")
    start = time.perf_counter()
    r = robot(sys.argv[1])
    out = Path(sys.argv[2])
    x, xd, xdd, w = (ca.SX.sym(n, 6) for n in ("x", "xd", "xdd", "w"))
    ins = [x, xd, xdd, w]
    tau = inverse_dynamics(r, x, xd, xdd, w)
    dx, dxd, dxdd = (ca.densify(ca.jacobian(tau, v)) for v in (x, xd, xdd))
    lag = lagrangian_inverse_dynamics(r, x, xd, xdd, w)
    lag_dx, lag_dxd, lag_dxdd = (ca.densify(ca.jacobian(lag, v)) for v in (x, xd, xdd))
    funcs = [
        ca.Function("casadi_id", ins, [tau]),
        ca.Function("casadi_id_jac2", ins, [tau, dx, dxd]),
        ca.Function("casadi_id_jac3", ins, [tau, dx, dxd, dxdd]),
        ca.Function("casadi_lag_id", ins, [lag]),
        ca.Function("casadi_lag_id_jac3", ins, [lag, lag_dx, lag_dxd, lag_dxdd]),
    ]
    gen = ca.CodeGenerator("casadi_id.c", {"with_header": True})
    for f in funcs:
        gen.add(f)
        print(f"{f.name()}: {operations(f)} operations ({f.n_instructions()} instructions)")
    out.mkdir(parents=True, exist_ok=True)
    gen.generate(str(out) + "/")
    size = (out / "casadi_id.c").stat().st_size
    print(
        f"casadi {ca.__version__}: wrote {out}/casadi_id.c ({size:,} bytes) and casadi_id.h"
        f" in {time.perf_counter() - start:.1f} s"
    )


if __name__ == "__main__":
    main()
