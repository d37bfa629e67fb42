"""One timed benchmark run of the SymPy side, in a fresh interpreter.

    python3 bench_one.py --mode lm|kane|hand --N N --out FILE.json
                         [--limit SECONDS] [--skip stage1,stage2]

Stages, in order (each one's result is written to FILE.json as soon as it
ends, so a run killed from outside still leaves the finished stages behind):

    setup              symbols, frames, points, bodies, loads (and the method object)
    derive             form_lagranges_equations / kanes_equations / the hand derivation
    mass_forcing_full  mass_matrix_full and forcing_full (or the same blocks by hand)
    cse_mf             sympy.cse of M and f, with the operation count after it
    lambdify_mf        M and f to one numpy function
    rhs_loop_mf        one right-hand side (M, f, numpy.linalg.solve), median of rounds
    sim_mf             solve_ivp RK45 over t in [0, 10], rtol 1e-8, atol 1e-10

Optional stages, run after these where the peer is installed (else
{"status": "skipped", "reason": "numba not installed (...)"}):

    numba_compile      cse of M, f -> scalar Python source -> @njit, with an
                       @njit right-hand side around numpy.linalg.solve
                       (the whole JIT compile, first call included)
    rhs_loop_numba     one numba right-hand side, median of rounds
    sim_numba          the same solve_ivp with the numba right-hand side
    pydy_compile       PyDy generate_ode_function(generator='cython')
    rhs_loop_pydy      one PyDy right-hand side, median of rounds
    sim_pydy           the same solve_ivp with the PyDy right-hand side

--limit is a budget for the whole run.  A stage still running when it runs
out becomes {"status": "timeout"} and the stages after it are not run;
an exception becomes {"status": "error", "message": ...}.  The exit code is
0 when every non-optional stage that was not --skip'ped is ok, 1 otherwise
(the optional stages' outcome is in the JSON and does not change it).
"""
import os

# One BLAS thread, before numpy is imported: the solve is 2x2 to ~10x10, where
# threads only add noise, and our side's runs use the same two cores.
for _var in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS',
             'BLIS_NUM_THREADS', 'VECLIB_MAXIMUM_THREADS', 'NUMEXPR_NUM_THREADS'):
    os.environ[_var] = '1'

import argparse          # noqa: E402
import gc                # noqa: E402
import json              # noqa: E402
import platform          # noqa: E402
import signal            # noqa: E402
import sys               # noqa: E402
import time              # noqa: E402
import traceback         # noqa: E402

import numpy as np       # noqa: E402
import scipy             # noqa: E402
import sympy as sm       # noqa: E402
from scipy.integrate import solve_ivp   # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compiled          # noqa: E402
import models            # noqa: E402

CORE_STAGES = ['setup', 'derive', 'mass_forcing_full', 'cse_mf', 'lambdify_mf',
               'rhs_loop_mf', 'sim_mf']
# run only where the peer is installed; they never change the exit code
OPTIONAL_STAGES = ['numba_compile', 'rhs_loop_numba', 'sim_numba',
                   'pydy_compile', 'rhs_loop_pydy', 'sim_pydy']
STAGES = CORE_STAGES + OPTIONAL_STAGES
# What each stage needs from an earlier one (cse_mf is only measured, nothing
# downstream uses its result).
NEEDS = {'derive': 'setup', 'mass_forcing_full': 'derive',
         'cse_mf': 'mass_forcing_full', 'lambdify_mf': 'mass_forcing_full',
         'rhs_loop_mf': 'lambdify_mf', 'sim_mf': 'lambdify_mf',
         'numba_compile': 'mass_forcing_full', 'rhs_loop_numba': 'numba_compile',
         'sim_numba': 'numba_compile',
         'pydy_compile': 'mass_forcing_full', 'rhs_loop_pydy': 'pydy_compile',
         'sim_pydy': 'pydy_compile'}
# agreement of the compiled peers with the lambdified one (scaled by
# max(1, max |reference|))
TOL_RHS = 1e-9
TOL_Y_END = 1e-6

T_RHS = 0.3              # the time at which rhs_at_y0 is reported
T_END = 10.0


class OutOfTime(BaseException):
    """Raised by the alarm.  A BaseException, so that the `except Exception`
    blocks inside sympy cannot swallow it."""


def _on_alarm(signum, frame):
    raise OutOfTime()


class Run:
    """Runs the stages under one time budget and keeps FILE.json current."""

    def __init__(self, path, record, limit, skip):
        self.path, self.rec, self.skip = path, record, skip
        self.deadline = time.perf_counter() + limit
        self.out_of_time = False
        self.rec['stages'] = {}
        self.write()

    def write(self):
        # write-then-rename: a reader never sees half a file
        tmp = self.path + '.tmp'
        with open(tmp, 'w') as fh:
            json.dump(self.rec, fh, indent=1)
            fh.write('\n')
        os.replace(tmp, self.path)

    def ok(self, name):
        return self.rec['stages'].get(name, {}).get('status') == 'ok'

    def stage(self, name, fn, unavailable=None):
        """Run fn(); it may return a dict of extra keys for the stage's record.

        'wall_s' is the wall time of fn() as a whole.  `unavailable` is a
        reason not to run it at all (an optional peer that is not installed)."""
        reason = None
        if unavailable:
            reason = unavailable
        elif name in self.skip:
            reason = 'skipped on the command line'
        elif self.out_of_time:
            reason = 'the time limit ran out in an earlier stage'
        elif name in NEEDS and not self.ok(NEEDS[name]):
            reason = f'needs {NEEDS[name]}, which did not finish'
        if reason:
            self.rec['stages'][name] = {'status': 'skipped', 'reason': reason}
            self.write()
            print(f'[{self.rec["mode"]} N={self.rec["N"]}] {name}: skipped ({reason})',
                  flush=True)
            return
        gc.collect()                # outside the timed region
        left = self.deadline - time.perf_counter()
        st = {}
        t0 = time.perf_counter()
        try:
            if left <= 0:
                raise OutOfTime()
            signal.setitimer(signal.ITIMER_REAL, left)
            try:
                extra = fn()
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
            st = {'status': 'ok', 'wall_s': time.perf_counter() - t0}
            st.update(extra or {})
        except OutOfTime:
            self.out_of_time = True
            st = {'status': 'timeout', 'wall_s': time.perf_counter() - t0}
        except Exception as exc:    # noqa: BLE001 -- recorded, not hidden
            if time.perf_counter() >= self.deadline:
                # the alarm went off inside code with a bare `except:` that
                # turned it into an ordinary exception (PyDy's compile does)
                self.out_of_time = True
                st = {'status': 'timeout', 'wall_s': time.perf_counter() - t0,
                      'message': f'{type(exc).__name__}: {exc}'[:1000]}
                self.rec['stages'][name] = st
                self.write()
                print(f'[{self.rec["mode"]} N={self.rec["N"]}] {name}: timeout', flush=True)
                return
            st = {'status': 'error', 'wall_s': time.perf_counter() - t0,
                  'message': f'{type(exc).__name__}: {exc}'[:1000],
                  'traceback': traceback.format_exc()[-3000:]}
        self.rec['stages'][name] = st
        self.write()
        shown = {k: v for k, v in st.items() if k not in ('traceback', 'y_end')}
        print(f'[{self.rec["mode"]} N={self.rec["N"]}] {name}: {shown}', flush=True)


def count_ops_after_cse(exprs):
    """Operations left after common-subexpression elimination: those of the
    replacement definitions plus those of the reduced expressions."""
    reps, reduced = sm.cse(exprs)
    ops = sum(sm.count_ops(e) for _, e in reps) + sum(sm.count_ops(e) for e in reduced)
    return int(ops), len(reps)


def make_rhs(fn, n, pvals):
    """The first-order right-hand side [q', q''] from the lambdified (M, f).

    y.tolist() because the generated code is scalar arithmetic: Python floats
    are faster there than numpy scalars (about 10 % here)."""
    pv = list(pvals)

    def rhs(t, y):
        Mv, fv = fn(t, *y.tolist(), *pv)
        qdd = np.linalg.solve(Mv, fv.reshape(n))
        return np.concatenate((y[n:], qdd))
    return rhs


def agreement(values, reference, tol):
    """How far `values` are from `reference`: the largest absolute difference,
    the scale max(1, max |reference|) and whether diff <= tol * scale."""
    a = np.asarray(values, dtype=float)
    b = np.asarray(reference, dtype=float)
    diff = float(np.max(np.abs(a - b)))
    scale = float(max(1.0, np.max(np.abs(b))))
    return {'max_abs_diff': diff, 'scale': scale, 'tol': tol,
            'ok': bool(diff <= tol * scale)}


def median_us_per_call(call, rounds=7, round_s=0.15):
    """Median over `rounds` rounds of the mean time of one call, in µs.

    The number of calls per round is set from a short calibration so that a
    round takes about round_s whatever the size of the system."""
    call()                                   # warm caches
    reps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < 0.02:
        call()
        reps += 1
    per_call = (time.perf_counter() - t0) / reps
    calls = max(10, int(round_s / per_call))
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(calls):
            call()
        times.append((time.perf_counter() - t0) / calls * 1e6)
    return float(np.median(times)), calls, times


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--mode', choices=sorted(models.BUILDERS), required=True)
    ap.add_argument('--N', type=int, required=True, help='number of rods')
    ap.add_argument('--out', required=True, help='the JSON file to write')
    ap.add_argument('--limit', type=float, default=300.0,
                    help='time budget of the whole run, seconds (default 300)')
    ap.add_argument('--skip', default='',
                    help='comma-separated stage names not to run: ' + ','.join(STAGES))
    args = ap.parse_args()
    skip = {s.strip() for s in args.skip.split(',') if s.strip()}
    # Names of stages this script does not have are ignored, not refused, so
    # that a harness written for a longer stage list can still drive it.
    unknown = sorted(skip - set(STAGES))
    if unknown:
        print(f'bench_one.py: ignoring unknown stage(s) in --skip: {", ".join(unknown)}',
              file=sys.stderr)
    skip &= set(STAGES)
    if args.N < 1:
        ap.error('--N must be at least 1')

    signal.signal(signal.SIGALRM, _on_alarm)
    N, n = args.N, args.N + 1
    record = {'mode': args.mode, 'N': N, 'sympy': sm.__version__,
              'scipy': scipy.__version__, 'numpy': np.__version__,
              'python': platform.python_version(), 'limit_s': args.limit,
              'started': time.strftime('%Y-%m-%dT%H:%M:%S')}
    if unknown:
        record['skip_ignored'] = unknown
    run = Run(args.out, record, args.limit, skip)
    builder = models.BUILDERS[args.mode](N)
    pvals = models.parameter_values(N)
    y0 = np.array(models.initial_state(N), dtype=float)
    S = {}                                   # results handed between stages

    run.stage('setup', builder.setup)
    run.stage('derive', builder.derive)

    def mass_forcing_full():
        S['system'] = builder.mass_forcing()
        return {'shape': list(S['system'].mass_full.shape)}
    run.stage('mass_forcing_full', mass_forcing_full)

    def cse_mf():
        # the dynamic block only: the kinematic block of the full forms is
        # I and u, no operations, and the numerical side never evaluates it
        s = S['system']
        ops, nsub = count_ops_after_cse(list(s.mass) + list(s.forcing))
        return {'ops': ops, 'subexpressions': nsub}
    run.stage('cse_mf', cse_mf)

    def lambdify_mf():
        S['fn'] = S['system'].lambdify_mf(cse=True)
    run.stage('lambdify_mf', lambdify_mf)

    if run.ok('lambdify_mf'):
        # not timed: the number both sides are compared on
        try:
            rhs = make_rhs(S['fn'], n, pvals)
            run.rec['rhs_at_y0'] = [float(v) for v in rhs(T_RHS, y0)]
        except Exception as exc:             # noqa: BLE001
            run.rec['rhs_at_y0_error'] = f'{type(exc).__name__}: {exc}'
        run.write()

    def rhs_loop_mf():
        rhs = make_rhs(S['fn'], n, pvals)
        us, calls, rounds = median_us_per_call(lambda: rhs(T_RHS, y0))
        return {'us_per_rhs': us, 'calls_per_round': calls, 'rounds_us': rounds}
    run.stage('rhs_loop_mf', rhs_loop_mf)

    def simulate(rhs):
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, T_END), y0, method='RK45', rtol=1e-8, atol=1e-10)
        wall = time.perf_counter() - t0
        if not sol.success:
            raise RuntimeError(f'solve_ivp failed: {sol.message}')
        return {'sim_wall_s': wall, 'nfev': int(sol.nfev), 'steps': int(sol.t.size - 1),
                'y_end': [float(v) for v in sol.y[:, -1]]}

    run.stage('sim_mf', lambda: simulate(make_rhs(S['fn'], n, pvals)))

    # -- the optional compiled peers --------------------------------------
    run.rec['checks'] = {}
    for peer, available, build in (
            ('numba', compiled.numba_available, compiled.build_numba_rhs),
            ('pydy', compiled.pydy_available, compiled.build_pydy_rhs)):
        why, import_s = None, None
        if f'{peer}_compile' not in skip and not run.out_of_time \
                and run.ok('mass_forcing_full'):
            # the import is outside the timed stage, reported as import_s
            t0 = time.perf_counter()
            why = available()
            import_s = time.perf_counter() - t0

        def compile_stage(peer=peer, build=build, import_s=import_s):
            S[peer], timings = build(S['system'], pvals)
            return {'import_s': import_s, **timings}
        run.stage(f'{peer}_compile', compile_stage, unavailable=why)

        if run.ok(f'{peer}_compile'):
            # untimed: the same numbers as rhs_at_y0, from the compiled code
            try:
                vals = [float(v) for v in S[peer](T_RHS, y0)]
                run.rec[f'rhs_at_y0_{peer}'] = vals
                if 'rhs_at_y0' in run.rec:
                    run.rec['checks'][f'rhs_at_y0_{peer}'] = agreement(
                        vals, run.rec['rhs_at_y0'], TOL_RHS)
            except Exception as exc:         # noqa: BLE001
                run.rec[f'rhs_at_y0_{peer}_error'] = f'{type(exc).__name__}: {exc}'
            run.write()

        def rhs_loop_stage(peer=peer):
            rhs = S[peer]
            us, calls, rounds = median_us_per_call(lambda: rhs(T_RHS, y0))
            return {'us_per_rhs': us, 'calls_per_round': calls, 'rounds_us': rounds}
        run.stage(f'rhs_loop_{peer}', rhs_loop_stage, unavailable=why)
        run.stage(f'sim_{peer}', lambda peer=peer: simulate(S[peer]), unavailable=why)
        if run.ok(f'sim_{peer}') and run.ok('sim_mf'):
            sim, ref = run.rec['stages'][f'sim_{peer}'], run.rec['stages']['sim_mf']
            check = agreement(sim['y_end'], ref['y_end'], TOL_Y_END)
            check['same_nfev'] = sim['nfev'] == ref['nfev']
            run.rec['checks'][f'y_end_{peer}'] = check
            run.write()

    run.rec['finished'] = time.strftime('%Y-%m-%dT%H:%M:%S')
    run.write()
    requested = [s for s in CORE_STAGES if s not in skip]
    return 0 if all(run.ok(s) for s in requested) else 1


if __name__ == '__main__':
    sys.exit(main())
