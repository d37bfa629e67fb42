"""The independent side of crates/mech/tests/hamilton.rs: each model's
Lagrangian built here from first principles with SymPy (positions, rotation
matrices, the angular velocity from R^T dR/dt, T = 1/2 m v.v + 1/2 w.I w,
V = m g height), then its momenta p = dL/dqdot, the Hamiltonian by the
Legendre transform (qdot solved from p = dL/dqdot by the adjugate of
M = d2L/dqdot2, then H = p.qdot - L), Hamilton's equations qdot = dH/dp, pdot = -dH/dq + Q, the
cyclic coordinates (dL/dq = 0, Q = 0), the Jacobi integral
h = sum qdot dL/dqdot - L with whether it equals T + V, and for the Routh
cases the effective potential. Nothing here comes from lagrange.

Run: python3 sympy_reference.py > reference.json (about three minutes)
"""

import json
import sys
import time

import sympy as sp

t = sp.Symbol("t")


def rot(axis, a):
    c, s = sp.cos(a), sp.sin(a)
    if axis == "x":
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


class Case:
    def __init__(self, names):
        self.names = names
        self.f = [sp.Function(n)(t) for n in names]
        self.q = [sp.Symbol(n) for n in names]
        self.qd = [sp.Symbol(n + "_dot") for n in names]
        self.p = [sp.Symbol("p_" + n) for n in names]

    def plain(self, e):
        """Functions of t to symbols: derivatives first."""
        e = e.subs({sp.Derivative(f, t): v for f, v in zip(self.f, self.qd)})
        return e.subs(dict(zip(self.f, self.q)))

    def ddt(self, e):
        return self.plain(sp.diff(e, t))


def angular_velocity_body(case, R):
    Rd = R.applyfunc(lambda e: sp.diff(e, t))
    W = (R.T * Rd).applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])


def legendre(case, L):
    """qdot(q, p) solved from p = dL/dqdot (linear: M qdot = p - b, by the
    adjugate over det M), and H = p.qdot - L at those rates."""
    n = len(case.q)
    p_expr = [sp.expand(sp.diff(L, v)) for v in case.qd]
    M = sp.Matrix(n, n, lambda i, j: sp.diff(p_expr[i], case.qd[j]))
    rest = {v: 0 for v in case.qd}
    b = sp.Matrix([pe.subs(rest) for pe in p_expr])
    det = sp.factor(sp.trigsimp(M.det()))
    adj = M.adjugate().applyfunc(lambda e: sp.trigsimp(sp.expand(e)))
    qdot = adj * (sp.Matrix(case.p) - b) / det
    sol = dict(zip(case.qd, qdot))
    H = sum(ps * sol[v] for ps, v in zip(case.p, case.qd)) - L.subs(sol)
    return p_expr, sol, H


def text(e):
    """SymPy's expression in the model file's syntax (^ for powers)."""
    return sp.sstr(e).replace("**", "^")


def analyse(case, T, V, Q=None, routh=None):
    n = len(case.q)
    Q = Q or [0] * n
    T = sp.expand(sp.trigsimp(sp.expand(case.plain(T))))
    V = sp.trigsimp(sp.expand(case.plain(V)))
    L = T - V
    cyclic = [
        name
        for name, q, Qi in zip(case.names, case.q, Q)
        if sp.expand(sp.diff(L, q)) == 0 and Qi == 0
    ]
    p_expr, sol, H = legendre(case, L)
    out = {
        "coordinates": case.names,
        "T": text(T),
        "V": text(V),
        "cyclic": cyclic,
        "momenta": [text(pe) for pe in p_expr],
        "H": text(H),
        "qdot": [text(sp.diff(H, ps)) for ps in case.p],
        "pdot": [text(-sp.diff(H, q) + Qi) for q, Qi in zip(case.q, Q)],
    }
    h = sp.expand(sum(v * sp.diff(L, v) for v in case.qd) - L)
    out["jacobi"] = text(h)
    out["jacobi_conserved"] = sp.diff(L, t) == 0 and all(Qi == 0 for Qi in Q)
    out["jacobi_is_energy"] = sp.expand(sp.trigsimp(h - (T + V))) == 0
    if routh:
        out["routh"] = routh
        out["effective_potential"] = effective_potential(case, L, routh)
    return out


def effective_potential(case, L, cyclic):
    """V_eff = -R(qdot_reduced = 0), R = L - sum p_c qdot_c with qdot_c from
    p_c = dL/dqdot_c; the reduced rates set to zero."""
    idx = [case.names.index(c) for c in cyclic]
    reduced = [i for i in range(len(case.names)) if i not in idx]
    eqs = [sp.diff(L, case.qd[i]) - case.p[i] for i in idx]
    sol = sp.solve(eqs, [case.qd[i] for i in idx], dict=True)[0]
    R = L - sum(case.p[i] * sol[case.qd[i]] for i in idx)
    R = R.subs(sol).subs({case.qd[i]: 0 for i in reduced})
    return text(sp.factor_terms(sp.cancel(-R)))


def cart_pendulum():
    c = Case(["X", "theta"])
    X, th = c.f
    M, m, l, k, g = sp.symbols("M m l k g")
    vc = sp.diff(X, t)
    G = sp.Matrix([X + l / 2 * sp.sin(th), -l / 2 * sp.cos(th)])
    vG = G.diff(t)
    T = M * vc**2 / 2 + m * (vG.dot(vG)) / 2 + m * l**2 / 12 * sp.diff(th, t) ** 2 / 2
    V = m * g * G[1] + k * X**2 / 2
    return analyse(c, T, V)


def spherical_pendulum():
    c = Case(["phi", "theta"])
    phi, th = c.f
    m, l, g = sp.symbols("m l g")
    R = rot("z", phi) * rot("y", th)
    r = R * sp.Matrix([0, 0, -l])
    v = r.diff(t)
    T = m * v.dot(v) / 2
    V = m * g * r[2]
    return analyse(c, T, V, routh=["phi"])


def rigid(c, R, to, m, inertia, g):
    """A body turned by R about a fixed pivot, its mass centre at -R*to."""
    G = -R * sp.Matrix(to)
    vG = G.diff(t)
    w = angular_velocity_body(c, R)
    T = m * vG.dot(vG) / 2 + (w.T * inertia * w)[0] / 2
    V = m * g * G[2]
    return T, V


def heavy_top():
    c = Case(["phi", "theta", "psi"])
    phi, th, psi = c.f
    m, h, A, C, g = sp.symbols("m h A C g")
    R = rot("z", phi) * rot("x", th) * rot("z", psi)
    T, V = rigid(c, R, [0, 0, -h], m, sp.diag(A, A, C), g)
    return analyse(c, T, V, routh=["phi", "psi"])


def rigid_pendulum():
    c = Case(["phi", "theta", "psi"])
    phi, th, psi = c.f
    m, l, A, B, C, g = sp.symbols("m l A B C g")
    R = rot("z", phi) * rot("x", th) * rot("z", psi)
    T, V = rigid(c, R, [0, 0, l], m, sp.diag(A, B, C), g)
    return analyse(c, T, V)


def bead_on_hoop():
    c = Case(["theta"])
    (th,) = c.f
    m, R, g, w = sp.symbols("m R g omega")
    r = sp.Matrix(
        [R * sp.sin(th) * sp.cos(w * t), R * sp.sin(th) * sp.sin(w * t), -R * sp.cos(th)]
    )
    v = r.diff(t)
    T = m * v.dot(v) / 2
    V = m * g * r[2]
    return analyse(c, T, V)


if __name__ == "__main__":
    cases = {}
    for build in [cart_pendulum, spherical_pendulum, heavy_top, rigid_pendulum, bead_on_hoop]:
        start = time.time()
        cases[build.__name__] = build()
        print(f"{build.__name__}: {time.time() - start:.1f} s", file=sys.stderr)
    print(json.dumps(cases, indent=1, sort_keys=True))
