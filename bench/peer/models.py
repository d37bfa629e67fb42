"""The benchmark system, derived three ways with SymPy.

A cart (mass M, coordinate X) on a spring k and a damper c to ground, driven by
the horizontal force F0 sin(omega t), carries a chain of N uniform rods (mass
m_i, length l_i, centroidal inertia m_i l_i^2 / 12).  theta_i is the absolute
angle of rod i from the downward vertical; rod 1 is pinned to the cart at
(X, 0), rod i to the tip of rod i-1.  Every joint has a viscous damper C_d: a
moment -C_d (theta_i' - theta_{i-1}') on rod i and the opposite moment on rod
i-1, with theta_0' = 0 (the cart does not rotate).  Gravity g acts along -y.
This is the model `lagrange example chain --links N` writes.

Three derivations of  M(q) q'' = f(t, q, q'):

* ``lagranges(N)``: ``sympy.physics.mechanics.LagrangesMethod``; gravity and
  the spring enter through the bodies' potential energies, the damping and the
  drive through the force list;
* ``kanes(N)``: ``KanesMethod`` with the speeds u_i = q_i' (all loads,
  gravity and spring included, in the load list, as Kane's method wants);
* ``by_hand(N)``: plain ``sympy`` symbols, T and V written out and
  d/dt(dL/dq') - dL/dq = Q differentiated with the chain rule.

Each derivation is split into the same three steps (setup, derive,
mass_forcing) so that ``bench_one.py`` can time them one by one; the functions
above simply run all three.  Whatever the route, the result is a ``System``
whose expressions use the same plain symbols, named like the ones in our
tool's JSON (X, theta1, X_dot, theta1_dot, t, M, k, ..., m1, l1, ...), so that
every mode hands the same kind of expression to the numerical stages and the
results can be compared name by name.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sm
# imported here, not inside the builders, so that bench_one.py's setup stage
# times building the model and not loading the module
import sympy.physics.mechanics as me

# Nominal values; the model file written by our tool uses the same numbers.
NOMINAL = dict(M=1.0, k=20.0, c=0.5, g=9.81, C_d=0.02, F0=2.0, omega=3.0)
ROD_MASS = 0.5
ROD_LENGTH = 0.4

T_SYM = sm.Symbol('t')


# ---------------------------------------------------------------------------
# common symbols and numbers
# ---------------------------------------------------------------------------
def coordinate_names(N: int) -> list[str]:
    return ['X'] + [f'theta{i}' for i in range(1, N + 1)]


def plain_states(N: int) -> tuple[list[sm.Symbol], list[sm.Symbol]]:
    """Plain symbols for the coordinates and their rates (X, X_dot, ...)."""
    names = coordinate_names(N)
    return ([sm.Symbol(s) for s in names],
            [sm.Symbol(s + '_dot') for s in names])


def parameter_symbols(N: int) -> list[sm.Symbol]:
    """All parameters, in the fixed order used for numerical argument lists."""
    names = list(NOMINAL) + [f'm{i}' for i in range(1, N + 1)] \
        + [f'l{i}' for i in range(1, N + 1)]
    return [sm.Symbol(s) for s in names]


def parameter_values(N: int) -> list[float]:
    """Nominal values in the order of ``parameter_symbols(N)``."""
    return list(NOMINAL.values()) + [ROD_MASS] * N + [ROD_LENGTH] * N


def initial_state(N: int) -> list[float]:
    """[X, theta_1..N, X', theta_1'..N'] at t = 0."""
    q0 = [0.1] + [0.3 + 0.05 * (i - 1) for i in range(1, N + 1)]
    u0 = [0.0, 0.5] + [0.0] * (N - 1)
    return q0 + u0


def _unpack(p: list[sm.Symbol], N: int):
    M, k, c, g, Cd, F0, omega = p[:7]
    return M, k, c, g, Cd, F0, omega, p[7:7 + N], p[7 + N:7 + 2 * N]


# ---------------------------------------------------------------------------
# the result
# ---------------------------------------------------------------------------
@dataclass
class System:
    """M q'' = f in plain symbols, plus the full (first-order) forms.

    ``mass`` (n x n) and ``forcing`` (n x 1) are the dynamic block; the full
    forms are what the method returned (mechanics symbols for LM and Kane),
    kept so that the caller can see the route's own object.
    """
    mode: str
    N: int
    q: list[sm.Symbol]
    u: list[sm.Symbol]
    params: list[sm.Symbol]
    mass: sm.Matrix
    forcing: sm.Matrix
    mass_full: sm.Matrix = field(repr=False)
    forcing_full: sm.Matrix = field(repr=False)
    t: sm.Symbol = T_SYM

    def values(self) -> list[float]:
        """Nominal parameter values, in the order of ``self.params``."""
        return parameter_values(self.N)

    def arguments(self) -> list[sm.Symbol]:
        """Flat argument list for lambdify: t, q, u, parameters."""
        return [self.t] + self.q + self.u + self.params

    def lambdify_mf(self, cse: bool = True):
        """A numpy function (t, *q, *u, *p) -> (M, f)."""
        return sm.lambdify(self.arguments(), [self.mass, self.forcing],
                           modules='numpy', cse=cse)


def _full_to_dynamic(Mfull: sm.Matrix, ffull: sm.Matrix, n: int):
    """Lower-right block of the full forms.

    With q' = u the upper (kinematic) block is [I 0] q'... = u; the numerical
    side solves only the n x n dynamic system, so make sure that is all the
    upper block says.
    """
    if Mfull[:n, :n] != sm.eye(n) or Mfull[:n, n:] != sm.zeros(n, n) \
            or Mfull[n:, :n] != sm.zeros(n, n):
        raise ValueError('unexpected kinematic block in the full mass matrix')
    return Mfull[n:, n:], ffull[n:, :]


# ---------------------------------------------------------------------------
# LagrangesMethod
# ---------------------------------------------------------------------------
class LagrangesBuilder:
    mode = 'lm'

    def __init__(self, N: int):
        self.N = N

    def setup(self):
        N = self.N
        t = me.dynamicsymbols._t
        p = parameter_symbols(N)
        M, k, c, g, Cd, F0, omega, m, l = _unpack(p, N)
        q = me.dynamicsymbols(coordinate_names(N))
        X, th = q[0], q[1:]
        thd = [a.diff(t) for a in th]

        A = me.ReferenceFrame('A')          # inertial, y up
        O = me.Point('O')
        O.set_vel(A, 0)
        joint = O.locatenew('P0', X * A.x)
        joint.set_vel(A, X.diff(t) * A.x)
        cart = me.Particle('cart', joint, M)
        cart.potential_energy = k * X**2 / 2
        bodies = [cart]
        loads = [(joint, (F0 * sm.sin(omega * t) - c * X.diff(t)) * A.x)]

        parent = None                       # the cart has no frame of its own
        for i in range(N):
            B = me.ReferenceFrame(f'B{i + 1}')
            B.orient_axis(A, A.z, th[i])    # absolute angle
            # -B.y is the rod axis: straight down when theta_i = 0
            G = joint.locatenew(f'G{i + 1}', -l[i] / 2 * B.y)
            G.v2pt_theory(joint, A, B)
            tip = joint.locatenew(f'P{i + 1}', -l[i] * B.y)
            tip.v2pt_theory(joint, A, B)
            Izz = m[i] * l[i]**2 / 12
            rod = me.RigidBody(f'rod{i + 1}', G, B, m[i],
                               (me.inertia(B, Izz, 0, Izz), G))
            rod.potential_energy = m[i] * g * G.pos_from(O).dot(A.y)
            bodies.append(rod)
            rel = thd[i] - (thd[i - 1] if i > 0 else 0)
            loads.append((B, -Cd * rel * A.z))
            if parent is not None:
                loads.append((parent, Cd * rel * A.z))
            joint, parent = tip, B

        L = me.Lagrangian(A, *bodies)
        self.q, self.qd, self.params = q, [a.diff(t) for a in q], p
        self.method = me.LagrangesMethod(L, q, forcelist=loads, frame=A)

    def derive(self):
        self.method.form_lagranges_equations()

    def mass_forcing(self) -> System:
        # xreplace looks at Derivative(X(t), t) before it descends to X(t)
        return _system_of(self, self.qd)


def _system_of(builder, speeds) -> System:
    """M and f of a SymPy method's full form, in the plain state symbols."""
    n = builder.N + 1
    Mfull = builder.method.mass_matrix_full
    ffull = builder.method.forcing_full
    qs, us = plain_states(builder.N)
    rep = dict(zip(speeds, us)) | dict(zip(builder.q, qs))
    Md, fd = _full_to_dynamic(Mfull, ffull, n)
    return System(builder.mode, builder.N, qs, us, builder.params,
                  Md.xreplace(rep), fd.xreplace(rep), Mfull, ffull)


# ---------------------------------------------------------------------------
# KanesMethod
# ---------------------------------------------------------------------------
class KanesBuilder:
    mode = 'kane'

    def __init__(self, N: int):
        self.N = N

    def setup(self):
        N = self.N
        t = me.dynamicsymbols._t
        p = parameter_symbols(N)
        M, k, c, g, Cd, F0, omega, m, l = _unpack(p, N)
        names = coordinate_names(N)
        q = me.dynamicsymbols(names)
        u = me.dynamicsymbols([s + '_u' for s in names])
        X, th = q[0], q[1:]
        w = u[1:]

        A = me.ReferenceFrame('A')
        O = me.Point('O')
        O.set_vel(A, 0)
        joint = O.locatenew('P0', X * A.x)
        joint.set_vel(A, u[0] * A.x)        # velocities in terms of u from the start
        bodies = [me.Particle('cart', joint, M)]
        loads = [(joint, (F0 * sm.sin(omega * t) - c * u[0] - k * X) * A.x)]

        parent = None
        for i in range(N):
            B = me.ReferenceFrame(f'B{i + 1}')
            B.orient_axis(A, A.z, th[i])
            B.set_ang_vel(A, w[i] * A.z)
            G = joint.locatenew(f'G{i + 1}', -l[i] / 2 * B.y)
            G.v2pt_theory(joint, A, B)
            tip = joint.locatenew(f'P{i + 1}', -l[i] * B.y)
            tip.v2pt_theory(joint, A, B)
            Izz = m[i] * l[i]**2 / 12
            bodies.append(me.RigidBody(f'rod{i + 1}', G, B, m[i],
                                       (me.inertia(B, Izz, 0, Izz), G)))
            loads.append((G, -m[i] * g * A.y))
            rel = w[i] - (w[i - 1] if i > 0 else 0)
            loads.append((B, -Cd * rel * A.z))
            if parent is not None:
                loads.append((parent, Cd * rel * A.z))
            joint, parent = tip, B

        kd = [qi.diff(t) - ui for qi, ui in zip(q, u)]
        self.q, self.u, self.params = q, u, p
        self.bodies, self.loads = bodies, loads
        self.method = me.KanesMethod(A, q_ind=q, u_ind=u, kd_eqs=kd)

    def derive(self):
        self.method.kanes_equations(self.bodies, self.loads)

    def mass_forcing(self) -> System:
        # u_i = q_i', so the speeds map onto the same X_dot, theta_i_dot
        return _system_of(self, self.u)


# ---------------------------------------------------------------------------
# by hand, plain sympy
# ---------------------------------------------------------------------------
class HandBuilder:
    mode = 'hand'

    def __init__(self, N: int):
        self.N = N

    def setup(self):
        N = self.N
        t = T_SYM
        p = parameter_symbols(N)
        M, k, c, g, Cd, F0, omega, m, l = _unpack(p, N)
        q, u = plain_states(N)
        a = [sm.Symbol(s.name.replace('_dot', '_ddot')) for s in u]
        X, th = q[0], q[1:]
        w = u[1:]
        Jq = sm.Matrix(q)
        Uq = sm.Matrix(u)

        def velocity(pos):                  # positions depend on q only
            return sm.Matrix(pos).jacobian(Jq) * Uq

        T = M * u[0]**2 / 2
        V = k * X**2 / 2
        # (force, velocity of its point) pairs and (moment, angular velocity)
        # pairs; the virtual power of each gives the generalized forces
        applied = [(sm.Matrix([F0 * sm.sin(omega * t) - c * u[0], 0]),
                    sm.Matrix([u[0], 0]))]
        xj, yj = X, sm.S.Zero               # the current joint
        for i in range(N):
            xg = xj + l[i] / 2 * sm.sin(th[i])
            yg = yj - l[i] / 2 * sm.cos(th[i])
            v = velocity([xg, yg])
            T += m[i] * v.dot(v) / 2 + m[i] * l[i]**2 / 12 * w[i]**2 / 2
            V += m[i] * g * yg
            # the joint damper acts on the relative rate, so its power is
            # the moment times (theta_i' - theta_{i-1}')
            rel = w[i] - (w[i - 1] if i > 0 else 0)
            applied.append((sm.Matrix([-Cd * rel]), sm.Matrix([rel])))
            xj += l[i] * sm.sin(th[i])
            yj -= l[i] * sm.cos(th[i])

        # Q_j = sum F . d v / d u_j with F held fixed (it depends on u too)
        Q = [sum((F.dot(vel.diff(uj)) for F, vel in applied), sm.S.Zero)
             for uj in u]
        self.t, self.q, self.u, self.a, self.params = t, q, u, a, p
        self.L, self.Q = T - V, Q

    def derive(self):
        q, u, a, t, L = self.q, self.u, self.a, self.t, self.L

        def ddt(expr):                      # chain rule along a trajectory
            return (sum(expr.diff(x) * xd for x, xd in zip(q, u))
                    + sum(expr.diff(x) * xd for x, xd in zip(u, a))
                    + expr.diff(t))

        self.eom = sm.Matrix([ddt(L.diff(uj)) - L.diff(qj) - Qj
                              for qj, uj, Qj in zip(q, u, self.Q)])

    def mass_forcing(self) -> System:
        n = self.N + 1
        Md = self.eom.jacobian(self.a)
        fd = -self.eom.xreplace({ai: 0 for ai in self.a})
        # the same block forms LagrangesMethod.mass_matrix_full/forcing_full build
        Mfull = sm.diag(sm.eye(n), Md)
        ffull = sm.Matrix(self.u).col_join(fd)
        return System(self.mode, self.N, self.q, self.u, self.params,
                      Md, fd, Mfull, ffull)


BUILDERS = {'lm': LagrangesBuilder, 'kane': KanesBuilder, 'hand': HandBuilder}


def build(mode: str, N: int) -> System:
    b = BUILDERS[mode](N)
    b.setup()
    b.derive()
    return b.mass_forcing()


def lagranges(N: int) -> System:
    return build('lm', N)


def kanes(N: int) -> System:
    return build('kane', N)


def by_hand(N: int) -> System:
    return build('hand', N)
