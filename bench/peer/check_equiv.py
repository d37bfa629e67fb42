"""Check (untimed) that every derivation in the benchmark gives the same equations.

    python3 check_equiv.py [--N 1,2,3] [--lagrange PATH] [--points 6] [--seed 1]

For each N it builds the system with LagrangesMethod, KanesMethod and by hand
(models.py), and has our tool write and derive the same model:

    lagrange example chain --links N -o DIR/chainN.lag
    lagrange derive DIR/chainN.lag --format json

It then evaluates M, f and q'' = M^-1 f of all four at the initial state with
the nominal parameters, and at random states with random (positive)
parameters -- random ones because with every rod alike a mix-up of rod
indices would go unnoticed.  Two results agree when they differ by at most
1e-10 times max(1, the largest entry of the reference).  All four use the
same coordinate order and Lagrange form (Kane with u = q'), so M and f
themselves must agree, not only q''.

The model our tool writes is checked too: its coordinates, rate names,
initial state and parameter values must be the ones models.py uses.

Exit status 0 when everything agrees, 1 on any disagreement, 2 when our tool
cannot be run.
"""
import os

os.environ['OPENBLAS_NUM_THREADS'] = '1'     # before numpy; results do not depend on it

import argparse          # noqa: E402
import json              # noqa: E402
import subprocess        # noqa: E402
import sys               # noqa: E402
import tempfile          # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np       # noqa: E402
import sympy as sm       # noqa: E402
from sympy.parsing.sympy_parser import parse_expr   # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
import models            # noqa: E402

TOL = 1e-10


class ToolError(Exception):
    pass


def run_tool(exe, args):
    try:
        res = subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=600)
    except OSError as exc:
        raise ToolError(f'cannot run {exe}: {exc}') from exc
    if res.returncode != 0:
        raise ToolError(f'{exe} {" ".join(args)} failed ({res.returncode}):\n{res.stderr}')
    return res.stdout


def tool_derivation(exe, N, workdir):
    path = Path(workdir) / f'chain{N}.lag'
    run_tool(exe, ['example', 'chain', '--links', str(N), '-o', str(path)])
    return json.loads(run_tool(exe, ['derive', str(path), '--format', 'json']))


def tool_system(data, N):
    """M and f from our tool's JSON as sympy matrices in models.py's symbols,
    plus a list of problems with the model it wrote."""
    problems = []
    qs, us = models.plain_states(N)
    params = models.parameter_symbols(N)
    coords = data['coordinates']
    names = [c['name'] for c in coords]
    if names != [s.name for s in qs]:
        problems.append(f'coordinates {names}, expected {[s.name for s in qs]}')
    if [c['velocity'] for c in coords] != [s.name for s in us]:
        problems.append(f'rate names {[c["velocity"] for c in coords]}')
    init = [float(sm.Rational(c['initial'])) for c in coords] + \
        [float(sm.Rational(c['initial_rate'] or 0)) for c in coords]
    if not np.allclose(init, models.initial_state(N), rtol=0, atol=1e-15):
        problems.append(f'initial state {init}, expected {models.initial_state(N)}')
    pvals = {p['name']: float(sm.Rational(p['value'])) for p in data['parameters']}
    expected = dict(zip((s.name for s in params), models.parameter_values(N)))
    if pvals != expected:
        problems.append(f'parameters {pvals}, expected {expected}')
    if data.get('definitions') or data.get('inputs'):
        problems.append('the model has definitions or inputs; not handled here')

    # Only the names we know are symbols; anything else in an expression
    # (a name we did not expect) is caught by the free-symbol check below.
    local = {s.name: s for s in qs + us + params}
    local[data.get('time', 't')] = models.T_SYM

    def parse(text):
        return parse_expr(text.replace('^', '**'), local_dict=local)

    Mt = sm.Matrix([[parse(e) for e in row] for row in data['mass_matrix']])
    ft = sm.Matrix([parse(e) for e in data['forcing']])
    allowed = set(qs + us + params + [models.T_SYM])
    stray = (Mt.free_symbols | ft.free_symbols) - allowed
    if stray:
        problems.append(f'unknown symbols in M or f: {sorted(map(str, stray))}')
    sysm = models.System('lagrange', N, qs, us, params, Mt, ft,
                         sm.diag(sm.eye(N + 1), Mt), sm.Matrix(us).col_join(ft))
    return sysm, problems


def sample_points(N, count, rng):
    """(t, state, parameters): the benchmark's own point first, then random."""
    n = N + 1
    pts = [(0.3, np.array(models.initial_state(N)), np.array(models.parameter_values(N)))]
    nominal = np.array(models.parameter_values(N))
    for _ in range(count - 1):
        t = rng.uniform(0, 10)
        y = np.concatenate((rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n)))
        # positive parameters within a factor of ~3 of the nominal ones keep
        # M well conditioned, so differences reflect the equations, not round-off
        p = nominal * rng.uniform(0.3, 3.0, nominal.size)
        pts.append((t, y, p))
    return pts


def evaluate(fn, n, t, y, p):
    Mv, fv = fn(t, *y.tolist(), *p.tolist())
    Mv = np.asarray(Mv, dtype=float)
    fv = np.asarray(fv, dtype=float).reshape(n)
    return Mv, fv, np.linalg.solve(Mv, fv)


def scaled_diff(a, ref):
    return float(np.max(np.abs(a - ref)) / max(1.0, float(np.max(np.abs(ref)))))


def check_N(N, exe, points, rng, workdir):
    n = N + 1
    systems = {mode: models.build(mode, N) for mode in ('lm', 'kane', 'hand')}
    data = tool_derivation(exe, N, workdir)     # a ToolError ends the whole check
    try:
        systems['lagrange'], problems = tool_system(data, N)
    except (KeyError, ValueError, TypeError, SyntaxError, sm.SympifyError) as exc:
        problems = [f'cannot read our tool\'s JSON: {exc!r}']
    fns = {mode: s.lambdify_mf() for mode, s in systems.items()}

    worst = {mode: [0.0, 0.0, 0.0] for mode in fns if mode != 'lm'}
    for t, y, p in sample_points(N, points, rng):
        Mr, fr, ar = evaluate(fns['lm'], n, t, y, p)
        for mode in worst:
            Mv, fv, av = evaluate(fns[mode], n, t, y, p)
            for i, d in enumerate((scaled_diff(Mv, Mr), scaled_diff(fv, fr),
                                   scaled_diff(av, ar))):
                worst[mode][i] = max(worst[mode][i], d)

    ok = not problems
    for msg in problems:
        print(f'N={N}: our tool\'s model: {msg}')
    for mode, (dM, df, da) in worst.items():
        agree = max(dM, df, da) <= TOL
        ok &= agree
        print(f'N={N}: {mode:8s} vs lm: M {dM:.1e}  f {df:.1e}  q\'\' {da:.1e}  '
              f'{"agree" if agree else "DISAGREE"}')
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--N', default='1,2,3', help='comma-separated numbers of rods')
    ap.add_argument('--lagrange', default=str(REPO / 'target/release/lagrange'),
                    help='our tool\'s binary (default: target/release/lagrange '
                         'in the repository)')
    ap.add_argument('--points', type=int, default=6,
                    help='states compared per N, the benchmark\'s initial one included')
    ap.add_argument('--seed', type=int, default=1)
    args = ap.parse_args()
    Ns = [int(s) for s in args.N.split(',') if s.strip()]
    exe = Path(args.lagrange)      # a path given by hand is relative to the caller

    rng = np.random.default_rng(args.seed)
    all_ok = True
    try:
        with tempfile.TemporaryDirectory(prefix='peer_check_') as workdir:
            for N in Ns:
                all_ok &= check_N(N, exe, args.points, rng, workdir)
    except ToolError as exc:
        print(exc, file=sys.stderr)
        return 2
    print('all agree' if all_ok else 'DISAGREEMENT')
    return 0 if all_ok else 1


if __name__ == '__main__':
    sys.exit(main())
