"""Check the C reference right-hand sides of chain_rhs.c against SymPy.

    python3 check_c_rhs.py [--N 1,2,5,10] [--mode kane] [--points 4] [--seed 1]
                           [--cross 20,50,100] [--cc cc] [--source chain_rhs.c]
                           [--keep PATH]

Compiles chain_rhs.c with ``cc -O2 -march=native -std=c99 ... -lm``; then for
every N in --N derives the system with models.py (--mode, default kane: the
quickest derivation at N = 10), and at the benchmark's initial state (t = 0.3,
nominal parameters) plus --points random states (random angles, rates, time
and random positive parameters) compares q'' from SymPy (the lambdified M, f
and numpy.linalg.solve) with q'' of both C routines (dense closed form +
Cholesky, and the O(N) articulated-body one).  They must agree to 1e-10,
scaled by max(1, max |q''|).  For the N in --cross (no SymPy: its derivation
would take too long) the two C routines are compared with each other, to
the same tolerance.

Exit code 0 when everything agrees, 1 on a disagreement, 2 when the C
compiler is missing or the build fails.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import models            # noqa: E402

TOL = 1e-10
T_RHS = 0.3


def build(cc, source, out):
    """Compile chain_rhs.c to `out`; exit 2 with a clear message on failure."""
    exe = shutil.which(cc)
    if exe is None:
        print(f'check_c_rhs.py: C compiler {cc!r} not found on PATH '
              f'(install one, e.g. `apt-get install gcc`, or pass --cc)', file=sys.stderr)
        sys.exit(2)
    cmd = [exe, '-O2', '-march=native', '-std=c99', '-Wall', '-Wextra',
           '-o', out, source, '-lm']
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        print(f'check_c_rhs.py: build failed: {" ".join(cmd)}\n{res.stderr}',
              file=sys.stderr)
        sys.exit(2)
    if res.stderr.strip():
        print(f'compiler warnings:\n{res.stderr}', file=sys.stderr)
    return cmd


def c_qdd(exe, N, rows):
    """q'' of (dense, recursive) for rows of [t, y..., p...]."""
    text = '\n'.join(' '.join(repr(float(v)) for v in row) for row in rows) + '\n'
    res = subprocess.run([exe, 'eval', str(N)], input=text, capture_output=True,
                         text=True, check=True)
    out = np.array([[float(v) for v in line.split()]
                    for line in res.stdout.strip().splitlines()])
    n = N + 1
    if out.shape != (len(rows), 2 * n):
        raise RuntimeError(f'chain_rhs eval {N}: unexpected output shape {out.shape}')
    return out[:, :n], out[:, n:]


def states(N, points, rng):
    """(t, y, p) at the initial state and nominal values, then random ones."""
    out = [(T_RHS, np.array(models.initial_state(N)), np.array(models.parameter_values(N)))]
    for _ in range(points):
        q = np.concatenate(([rng.uniform(-1, 1)], rng.uniform(-np.pi, np.pi, N)))
        u = rng.uniform(-3, 3, N + 1)
        p = np.concatenate((rng.uniform(0.5, 2.0, 7), rng.uniform(0.2, 1.5, N),
                            rng.uniform(0.2, 1.0, N)))
        out.append((rng.uniform(0, 10), np.concatenate((q, u)), p))
    return out


def rel_err(a, b):
    return float(np.max(np.abs(a - b)) / max(1.0, np.max(np.abs(b))))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--N', default='1,2,5,10', help='chains checked against SymPy')
    ap.add_argument('--mode', choices=sorted(models.BUILDERS), default='kane')
    ap.add_argument('--points', type=int, default=4, help='random states per N')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--cross', default='20,50,100',
                    help='chains where only dense and recursive are compared')
    ap.add_argument('--cc', default=os.environ.get('CC', 'cc'))
    ap.add_argument('--source', default=os.path.join(HERE, 'chain_rhs.c'),
                    help='the C file to check (default: chain_rhs.c beside this script)')
    ap.add_argument('--keep', help='also copy the built program to this path')
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        exe = os.path.join(tmp, 'chain_rhs')
        cmd = build(args.cc, args.source, exe)
        print('built:', ' '.join(cmd))
        for N in [int(s) for s in args.N.split(',') if s.strip()]:
            n = N + 1
            system = models.build(args.mode, N)
            fn = system.lambdify_mf(cse=True)
            pts = states(N, args.points, rng)
            rows = [np.concatenate(([t], y, p)) for t, y, p in pts]
            dense, rec = c_qdd(exe, N, rows)
            for k, (t, y, p) in enumerate(pts):
                Mv, fv = fn(t, *y, *p)
                ref = np.linalg.solve(np.asarray(Mv, float), np.asarray(fv, float).reshape(n))
                ed, er = rel_err(dense[k], ref), rel_err(rec[k], ref)
                ok = ed <= TOL and er <= TOL
                failures += not ok
                what = 'initial state' if k == 0 else f'random state {k}'
                print(f'N={N:3d} {what:15s} |q\'\'|max={np.max(np.abs(ref)):10.4g}  '
                      f'dense {ed:.2e}  recursive {er:.2e}  {"ok" if ok else "DISAGREE"}')
        for N in [int(s) for s in args.cross.split(',') if s.strip()]:
            pts = states(N, args.points, rng)
            rows = [np.concatenate(([t], y, p)) for t, y, p in pts]
            dense, rec = c_qdd(exe, N, rows)
            for k in range(len(pts)):
                e = rel_err(rec[k], dense[k])
                ok = e <= TOL and np.all(np.isfinite(dense[k]))
                failures += not ok
                what = 'initial state' if k == 0 else f'random state {k}'
                print(f'N={N:3d} {what:15s} |q\'\'|max={np.max(np.abs(dense[k])):10.4g}  '
                      f'recursive vs dense {e:.2e}  {"ok" if ok else "DISAGREE"}')
        if args.keep:
            shutil.copy(exe, args.keep)
    print('all agree' if not failures else f'{failures} disagreement(s)')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
