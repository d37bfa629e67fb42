"""The peer's whole pipeline, as a user runs it, timed in one fresh process.

    python3 end_to_end.py --mode kane|lm|hand --N N --out FILE.json
                          [--csv PATH] [--rhs lambdify|numba]
                          [--t-end 10] [--dt-out 0.01]

From the first line of this script to the last row written: the imports,
building the model with models.py, deriving it, M and f to a numerical
function (``lambdify(..., cse=True)``, or with ``--rhs numba`` the numba
compile of compiled.py, JIT included), ``solve_ivp`` RK45 with rtol 1e-8,
atol 1e-10 over [0, t_end] sampled at the times ``lagrange simulate`` writes
rows (t_k = k dt_out while t_k <= t_end, then t_end itself unless the grid
landed on it to 1e-12), and a CSV of t, q, q' with a header (the column names
of ``lagrange simulate``) to --csv (default: a temporary file, removed after).

The JSON: {"mode", "N", "rhs", "wall_s" (first line of the script to the CSV
written), "stages": {name: {"wall_s": ...}}, "rows", ...}; see README.md.
Exit code 0 on success, 1 when a stage fails, 2 when --rhs numba is asked
for and numba is not installed.
"""
import time

T_SCRIPT = time.perf_counter()          # the first thing the script does

import os  # noqa: E402

# one BLAS thread, as in bench_one.py
for _var in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS',
             'BLIS_NUM_THREADS', 'VECLIB_MAXIMUM_THREADS', 'NUMEXPR_NUM_THREADS'):
    os.environ[_var] = '1'

import argparse          # noqa: E402
import importlib.util    # noqa: E402
import json              # noqa: E402
import platform          # noqa: E402
import statistics        # noqa: E402
import subprocess        # noqa: E402
import sys               # noqa: E402
import tempfile          # noqa: E402
import traceback         # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
MODES = ('kane', 'lm', 'hand')


def since_process_start():
    """Seconds from this process's start (the kernel's record, 10 ms
    resolution) to now; None where /proc is not there."""
    try:
        with open('/proc/self/stat') as fh:
            fields = fh.read().rsplit(')', 1)[1].split()
        start = int(fields[19]) / os.sysconf('SC_CLK_TCK')   # field 22 of stat
        return time.clock_gettime(time.CLOCK_BOOTTIME) - start
    except (OSError, ValueError, IndexError, AttributeError):
        return None


def python_startup_s(repeats=5):
    """Median wall time of `python3 -c pass` (this interpreter), untimed."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, '-c', 'pass'], check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def sample_times(t_end, dt):
    """The times at which `lagrange simulate` writes rows."""
    ts, k = [], 0
    while k * dt <= t_end:
        ts.append(k * dt)
        k += 1
    if abs(ts[-1] - t_end) > 1e-12 * max(abs(t_end), 1.0):
        ts.append(t_end)
    return ts


def main():
    to_process_start = since_process_start()
    before_script = None if to_process_start is None \
        else to_process_start - (time.perf_counter() - T_SCRIPT)
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--mode', choices=MODES, required=True)
    ap.add_argument('--N', type=int, required=True, help='number of rods')
    ap.add_argument('--out', required=True, help='the JSON file to write')
    ap.add_argument('--csv', help='the CSV to write (default: a temporary file)')
    ap.add_argument('--rhs', choices=('lambdify', 'numba'), default='lambdify')
    ap.add_argument('--t-end', type=float, default=10.0)
    ap.add_argument('--dt-out', type=float, default=0.01)
    args = ap.parse_args()
    if args.N < 1:
        ap.error('--N must be at least 1')
    if args.t_end <= 0 or args.dt_out <= 0:
        ap.error('--t-end and --dt-out must be positive')

    stages, rec = {}, {'mode': args.mode, 'N': args.N, 'rhs': args.rhs,
                       't_end': args.t_end, 'dt_out': args.dt_out,
                       'python': platform.python_version()}
    env = {}

    def stage(name, fn):
        t0 = time.perf_counter()
        try:
            extra = fn() or {}
        except Exception as exc:         # noqa: BLE001 -- recorded, then exit 1
            stages[name] = {'status': 'error', 'wall_s': time.perf_counter() - t0,
                            'message': f'{type(exc).__name__}: {exc}'[:1000],
                            'traceback': traceback.format_exc()[-3000:]}
            raise
        stages[name] = {'status': 'ok', 'wall_s': time.perf_counter() - t0, **extra}

    def imports():
        import numpy as np
        import scipy
        import sympy as sm
        from scipy.integrate import solve_ivp
        sys.path.insert(0, HERE)
        import models                    # imports sympy.physics.mechanics
        env.update(np=np, solve_ivp=solve_ivp, models=models)
        rec.update(sympy=sm.__version__, scipy=scipy.__version__, numpy=np.__version__)

    def setup():
        env['builder'] = env['models'].BUILDERS[args.mode](args.N)
        env['builder'].setup()

    def lambdify():
        np, fn, n = env['np'], env['system'].lambdify_mf(cse=True), args.N + 1
        pv = env['models'].parameter_values(args.N)

        def rhs(t, y):                   # as bench_one.make_rhs
            Mv, fv = fn(t, *y.tolist(), *pv)
            return np.concatenate((y[n:], np.linalg.solve(Mv, fv.reshape(n))))
        env['rhs'] = rhs

    def numba_compile():
        import compiled
        why = compiled.numba_available()
        if why:
            raise RuntimeError(why)
        env['rhs'], timings = compiled.build_numba_rhs(
            env['system'], env['models'].parameter_values(args.N))
        return timings

    def simulate():
        np = env['np']
        ts = sample_times(args.t_end, args.dt_out)
        y0 = np.array(env['models'].initial_state(args.N), dtype=float)
        sol = env['solve_ivp'](env['rhs'], (0.0, args.t_end), y0, method='RK45',
                               rtol=1e-8, atol=1e-10, t_eval=ts)
        if not sol.success:
            raise RuntimeError(f'solve_ivp failed: {sol.message}')
        env['sol'] = sol
        return {'nfev': int(sol.nfev), 'y_end': [float(v) for v in sol.y[:, -1]]}

    def write_csv():
        sol, models = env['sol'], env['models']
        names = models.coordinate_names(args.N)
        header = ','.join(['t'] + names + [s + '_dot' for s in names])
        lines = [header]
        for t, row in zip(sol.t.tolist(), sol.y.T.tolist()):
            lines.append(','.join(map(repr, [t] + row)))
        with open(env['csv'], 'w') as fh:
            fh.write('\n'.join(lines) + '\n')
        env['rows'] = len(lines) - 1

    if args.rhs == 'numba' and importlib.util.find_spec('numba') is None:
        # refuse early, with a clear message (find_spec does not import it:
        # the import is timed inside numba_compile)
        print('end_to_end.py: --rhs numba: numba not installed; '
              'install it with `python3 -m pip install numba`', file=sys.stderr)
        return 2
    if args.csv:
        env['csv'], tmp_csv = args.csv, None
    else:
        fd, tmp_csv = tempfile.mkstemp(suffix='.csv', prefix='peer_e2e_')
        os.close(fd)
        env['csv'] = tmp_csv
    status = 0
    try:
        stage('imports', imports)
        stage('setup', setup)
        stage('derive', lambda: env['builder'].derive())
        stage('mass_forcing', lambda: env.update(system=env['builder'].mass_forcing()))
        if args.rhs == 'numba':
            stage('numba_compile', numba_compile)
        else:
            stage('lambdify', lambdify)
        stage('simulate', simulate)
        stage('write_csv', write_csv)
    except Exception:                    # noqa: BLE001 -- in the JSON
        status = 1
    wall = time.perf_counter() - T_SCRIPT
    rec.update(status='ok' if status == 0 else 'error', wall_s=wall, stages=stages,
               rows=env.get('rows'), csv=None if tmp_csv else env['csv'])
    rec['before_script_s'] = before_script
    rec['process_wall_s'] = None if before_script is None else before_script + wall
    rec['python_startup_s'] = python_startup_s()
    if tmp_csv:
        os.remove(tmp_csv)
    with open(args.out, 'w') as fh:
        json.dump(rec, fh, indent=1)
        fh.write('\n')
    shown = {k: round(v['wall_s'], 4) for k, v in stages.items()}
    print(f'[{args.mode} N={args.N} rhs={args.rhs}] wall_s={wall:.3f} '
          f'rows={rec["rows"]} stages={shown}', flush=True)
    return status


if __name__ == '__main__':
    sys.exit(main())
