"""Compiled right-hand sides of a ``models.System``: numba and PyDy (Cython).

Both are optional peers.  ``numba_available()`` / ``pydy_available()`` say
whether they can be used here (and why not); the builders return a plain
``rhs(t, y)`` of the same form as ``bench_one.make_rhs`` -- the state
derivative ``[q', q'']`` -- plus a dict of timings of the build's parts.

numba
    ``sympy.cse`` of the n x n ``M`` and the n ``f`` (the same expressions the
    lambdify stage gets), printed as scalar Python statements (``math.sin``
    ...) into a function ``mf(t, y, p, M_out, f_out)``, which is ``@njit``-ed;
    a second ``@njit`` function allocates ``M``, ``f``, calls it and returns
    ``[u, numpy.linalg.solve(M, f)]``.  Both are compiled eagerly for one
    signature (``float64, float64[:], float64[:]``, any layout), so the build
    includes all of the JIT work and nothing is left for the first call;
    ``cache=False``, so every process compiles afresh.

PyDy
    ``pydy.codegen.ode_function_generators.generate_ode_function`` with
    ``generator='cython'`` and the minimal form ``M(q) u' = f``, ``q' = u``
    (``coordinate_derivatives = u``), ``linear_sys_solver='numpy'``.  PyDy's
    generated function has no time argument inside the C code, so the time
    ``t`` (it appears in the drive ``F0 sin(omega t)``) is handed in as a
    *specified* input ``tau(t)`` whose value is the current time.  The
    function PyDy returns hands back one preallocated array from every call,
    so the wrapper returns a copy (solve_ivp keeps earlier results).
"""
from __future__ import annotations

import math
import time

import numpy as np
import sympy as sm
from sympy.printing.pycode import PythonCodePrinter

_MISSING = {}


def _try_import(name):
    if name not in _MISSING:
        try:
            __import__(name)
            _MISSING[name] = None
        except Exception as exc:            # noqa: BLE001 -- reported, not hidden
            _MISSING[name] = f'{type(exc).__name__}: {exc}'
    return _MISSING[name]


def numba_available() -> str | None:
    """None when numba can be used, else the reason it cannot."""
    err = _try_import('numba')
    return None if err is None else f'numba not installed ({err})'


def pydy_available() -> str | None:
    """None when PyDy's Cython generator can be used, else why not."""
    err = _try_import('pydy')
    if err is not None:
        return f'pydy not installed ({err})'
    err = _try_import('Cython')
    if err is not None:
        return f'cython not installed ({err})'
    return None


# ---------------------------------------------------------------------------
# numba
# ---------------------------------------------------------------------------
def numba_source(system, reps, reduced) -> str:
    """Python source of mf(t, y, p, M_out, f_out) from the output of sympy.cse."""
    n = system.N + 1
    names = [s.name for s in system.q + system.u + system.params] + [system.t.name]
    reserved = {'y', 'p', 'M_out', 'f_out', 'math'}
    clash = sorted(set(names) & reserved)
    if clash or len(set(names)) != len(names):
        raise ValueError(f'symbol names clash with the generated code: {clash or names}')
    pr = PythonCodePrinter({'fully_qualified_modules': True})
    lines = [f'def mf({system.t.name}, y, p, M_out, f_out):']
    lines += [f'    {s.name} = y[{i}]' for i, s in enumerate(system.q + system.u)]
    lines += [f'    {s.name} = p[{i}]' for i, s in enumerate(system.params)]
    lines += [f'    {s.name} = {pr.doprint(e)}' for s, e in reps]
    lines += [f'    M_out[{k // n}, {k % n}] = {pr.doprint(e)}'
              for k, e in enumerate(reduced[:n * n])]
    lines += [f'    f_out[{k}] = {pr.doprint(e)}' for k, e in enumerate(reduced[n * n:])]
    lines.append('    return 0')
    return '\n'.join(lines) + '\n'


def build_numba_rhs(system, pvals):
    """(rhs(t, y), timings): the state derivative from numba-compiled code.

    timings: cse_s (sympy.cse), codegen_s (printing the source),
    jit_s (exec + eager @njit of both functions + the first call),
    source_chars, subexpressions."""
    import numba
    n = system.N + 1
    timings = {}
    t0 = time.perf_counter()
    reps, reduced = sm.cse(list(system.mass) + list(system.forcing),
                           symbols=sm.numbered_symbols('cse_'))
    t1 = time.perf_counter()
    src = numba_source(system, reps, reduced)
    t2 = time.perf_counter()
    ns = {'math': math}
    exec(compile(src, f'<numba mf, N={system.N}>', 'exec'), ns)   # noqa: S102
    sig_mf = numba.int64(numba.float64, numba.float64[:], numba.float64[:],
                         numba.float64[:, :], numba.float64[:])
    mf = numba.njit(sig_mf, cache=False)(ns['mf'])

    @numba.njit(numba.float64[:](numba.float64, numba.float64[:], numba.float64[:]),
                cache=False)
    def rhs_nb(t, y, p):
        M_out = np.empty((n, n))
        f_out = np.empty(n)
        mf(t, y, p, M_out, f_out)
        out = np.empty(2 * n)
        out[:n] = y[n:]
        out[n:] = np.linalg.solve(M_out, f_out)
        return out

    p = np.asarray(pvals, dtype=float)

    def rhs(t, y):
        return rhs_nb(t, y, p)
    rhs(0.0, np.zeros(2 * n) + 0.1)          # the first call, inside the timing
    t3 = time.perf_counter()
    timings.update(cse_s=t1 - t0, codegen_s=t2 - t1, jit_s=t3 - t2,
                   source_chars=len(src), subexpressions=len(reps))
    return rhs, timings


# ---------------------------------------------------------------------------
# PyDy
# ---------------------------------------------------------------------------
def build_pydy_rhs(system, pvals):
    """(rhs(t, y), timings): the state derivative from PyDy's Cython code.

    timings: generate_s (substitution + generate_ode_function: PyDy's own
    cse, the C and Cython sources, the compile in a subprocess, the import)."""
    import sympy.physics.mechanics as me
    from pydy.codegen.ode_function_generators import generate_ode_function
    n = system.N + 1
    t0 = time.perf_counter()
    tau = me.dynamicsymbols('tau_time')       # the current time, as an input
    rep = {system.t: tau}
    mass = system.mass.xreplace(rep)
    forcing = system.forcing.xreplace(rep)
    f = generate_ode_function(forcing, system.q, system.u, system.params,
                              mass_matrix=mass,
                              coordinate_derivatives=sm.Matrix(system.u),
                              specifieds=[tau], generator='cython',
                              linear_sys_solver='numpy',
                              constants_arg_type='array',
                              specifieds_arg_type='array')
    p = np.asarray(pvals, dtype=float)
    r = np.empty(1)

    def rhs(t, y):
        r[0] = t
        # PyDy returns the same preallocated array from every call; solve_ivp
        # keeps references to earlier results (RK45's f at the last step), so
        # without the copy they are overwritten and the integration goes wrong
        return f(y, t, r, p).copy()
    rhs(0.0, np.zeros(2 * n) + 0.1)
    return rhs, {'generate_s': time.perf_counter() - t0}
