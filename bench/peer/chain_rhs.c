/*
 * A compiled reference right-hand side of the benchmark chain: a cart
 * (mass M, coordinate X) on a spring k and a damper c, driven by
 * F0 sin(omega t), carrying N uniform rods (mass m_i, length l_i, centroidal
 * inertia m_i l_i^2/12) with absolute angles theta_i from the downward
 * vertical, a viscous damper C_d in every joint, gravity g along -y (see
 * README.md).  State y = [X, theta_1..N, X', theta_1'..N'] (2n numbers,
 * n = N + 1); both routines write ydot = [q', q''].
 *
 *   rhs_dense      the closed form: M (n x n) and f assembled from the
 *                  chain's formulas, O(N^2), then a Cholesky solve, O(N^3);
 *   rhs_recursive  the articulated-body algorithm for the planar chain,
 *                  O(N): spatial (3-vector) velocities, inertias and forces in
 *                  the world frame about the origin, the cart a prismatic
 *                  joint along x, the rods revolute joints with relative
 *                  angles phi_j = theta_j - theta_{j-1} (so the joint damper
 *                  is a joint torque -C_d phi_j'), gravity as an upward
 *                  acceleration of the ground; theta'' = cumulative sum of
 *                  phi''.
 *
 * Plain C99 (+ POSIX clock_gettime), libm only:
 *
 *   cc -O2 -march=native -std=c99 -o chain_rhs chain_rhs.c -lm
 *
 *   chain_rhs eval N    reads lines "t y[0..2n-1] p[0..6+2N]" from stdin,
 *                       p = M k c g C_d F0 omega m_1..m_N l_1..l_N, and
 *                       prints per line q'' of rhs_dense then q'' of
 *                       rhs_recursive (2n numbers, %.17g)
 *   chain_rhs bench N   times both at the nominal values and the initial
 *                       state (t = 0.3): median over 7 rounds of >= 0.1 s
 *                       each; prints JSON
 *                       {"N":..,"dense_ns_per_rhs":..,"recursive_ns_per_rhs":..,...}
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
    int N;
    double M, k, c, g, Cd, F0, omega;
    double *m, *l;              /* N each */
} Chain;

/* ------------------------------------------------------------------------ */
/* the dense closed form                                                    */
/* ------------------------------------------------------------------------ */
/*
 * With mu_j = m_j/2 + sum_{i>j} m_i (the mass "below" the centroid of rod j
 * and the joint to the next rod, as seen from joint j):
 *   M_00 = M + sum m_i
 *   M_0j = l_j mu_j cos(theta_j)
 *   M_jj = l_j^2 (m_j/3 + sum_{i>j} m_i)
 *   M_jk = l_j l_k mu_max(j,k) cos(theta_j - theta_k)      (j != k)
 *   f_0  = F0 sin(omega t) - c X' - k X + sum_j l_j mu_j sin(theta_j) theta_j'^2
 *   f_j  = -g l_j mu_j sin(theta_j)
 *          - sum_{k != j} l_j l_k mu_max(j,k) sin(theta_j - theta_k) theta_k'^2
 *          - C_d (theta_j' - theta_{j-1}') + C_d (theta_{j+1}' - theta_j')
 * (theta_0' = 0, no theta_{N+1} term).
 */
static size_t dense_work_len(int N)
{
    size_t n = (size_t)N + 1;
    return n * n + n + 4 * (size_t)N;
}

static void rhs_dense(const Chain *ch, double t, const double *y, double *ydot,
                      double *work)
{
    const int N = ch->N, n = N + 1;
    double *A = work;                   /* n x n, row-major, lower triangle */
    double *b = A + (size_t)n * n;      /* n */
    double *mu = b + n;                 /* N */
    double *below = mu + N;             /* N: sum_{i>j} m_i */
    double *sn = below + N, *cs = sn + N;
    const double *th = y + 1, *w = y + n + 1;
    double X = y[0], Xd = y[n];
    double acc = 0.0;

    for (int j = N - 1; j >= 0; --j) {
        below[j] = acc;
        mu[j] = 0.5 * ch->m[j] + acc;
        acc += ch->m[j];
        sn[j] = sin(th[j]);
        cs[j] = cos(th[j]);
    }
    A[0] = ch->M + acc;
    b[0] = ch->F0 * sin(ch->omega * t) - ch->c * Xd - ch->k * X;
    for (int j = 0; j < N; ++j) {
        double lm = ch->l[j] * mu[j];
        A[(size_t)(j + 1) * n] = lm * cs[j];
        b[0] += lm * sn[j] * w[j] * w[j];
        A[(size_t)(j + 1) * n + j + 1] = ch->l[j] * ch->l[j] * (ch->m[j] / 3.0 + below[j]);
        double fj = -ch->g * lm * sn[j];
        double wprev = j > 0 ? w[j - 1] : 0.0;
        fj -= ch->Cd * (w[j] - wprev);
        if (j + 1 < N)
            fj += ch->Cd * (w[j + 1] - w[j]);
        for (int k = 0; k < N; ++k) {
            if (k == j)
                continue;
            double L = ch->l[j] * ch->l[k] * mu[j > k ? j : k];
            fj -= L * (sn[j] * cs[k] - cs[j] * sn[k]) * w[k] * w[k];
            if (k < j)
                A[(size_t)(j + 1) * n + k + 1] = L * (cs[j] * cs[k] + sn[j] * sn[k]);
        }
        b[j + 1] = fj;
    }
    /* Cholesky, A = L L^T, L over the lower triangle of A */
    for (int j = 0; j < n; ++j) {
        double *Aj = A + (size_t)j * n;
        double d = Aj[j];
        for (int p = 0; p < j; ++p)
            d -= Aj[p] * Aj[p];
        d = sqrt(d);
        Aj[j] = d;
        for (int i = j + 1; i < n; ++i) {
            double *Ai = A + (size_t)i * n;
            double s = Ai[j];
            for (int p = 0; p < j; ++p)
                s -= Ai[p] * Aj[p];
            Ai[j] = s / d;
        }
    }
    for (int i = 0; i < n; ++i) {       /* L z = b */
        const double *Ai = A + (size_t)i * n;
        double s = b[i];
        for (int p = 0; p < i; ++p)
            s -= Ai[p] * b[p];
        b[i] = s / Ai[i];
    }
    for (int i = n - 1; i >= 0; --i) {  /* L^T x = z */
        double s = b[i];
        for (int p = i + 1; p < n; ++p)
            s -= A[(size_t)p * n + i] * b[p];
        b[i] = s / A[(size_t)i * n + i];
    }
    memcpy(ydot, y + n, sizeof(double) * n);
    memcpy(ydot + n, b, sizeof(double) * n);
}

/* ------------------------------------------------------------------------ */
/* the articulated-body algorithm                                           */
/* ------------------------------------------------------------------------ */
/*
 * Planar spatial vectors about the world origin: motion (w, vx, vy), force
 * (n, fx, fy).  Body 0 is the cart, body j (1..N) rod j, parent of body i is
 * i-1, all in the one world frame, so no coordinate transforms are needed.
 */
enum { BODY = 3 + 3 + 3 + 9 + 3 + 3 + 3 };   /* s, v, c, IA, pA, U, (D, u, qdd) */

static size_t recursive_work_len(int N)
{
    return (size_t)(N + 1) * BODY;
}

/* v x m for motion vectors */
static void crm(const double *v, const double *m, double *out)
{
    out[0] = 0.0;
    out[1] = -v[0] * m[2] + v[2] * m[0];
    out[2] = v[0] * m[1] - v[1] * m[0];
}

/* v x* f for force vectors */
static void crf(const double *v, const double *f, double *out)
{
    out[0] = v[1] * f[2] - v[2] * f[1];
    out[1] = -v[0] * f[2];
    out[2] = v[0] * f[1];
}

/* the spatial inertia about the origin: mass m, centroid (cx, cy), Ic */
static void inertia(double m, double cx, double cy, double Ic, double *I)
{
    I[0] = Ic + m * (cx * cx + cy * cy); I[1] = -m * cy; I[2] = m * cx;
    I[3] = -m * cy;                      I[4] = m;       I[5] = 0.0;
    I[6] = m * cx;                       I[7] = 0.0;     I[8] = m;
}

static void mat3_vec(const double *I, const double *v, double *out)
{
    for (int r = 0; r < 3; ++r)
        out[r] = I[3 * r] * v[0] + I[3 * r + 1] * v[1] + I[3 * r + 2] * v[2];
}

static void rhs_recursive(const Chain *ch, double t, const double *y, double *ydot,
                          double *work)
{
    const int N = ch->N, n = N + 1;
    const double *th = y + 1, *w = y + n + 1;
    double px = y[0], py = 0.0;         /* the current joint point */
    double vprev[3] = {0.0, 0.0, 0.0};

    /* pass 1, outwards: velocities, velocity-product accelerations, bias forces */
    for (int i = 0; i <= N; ++i) {
        double *B = work + (size_t)i * BODY;
        double *s = B, *v = B + 3, *c = B + 6, *IA = B + 9, *pA = B + 18;
        double qd, sq[3], h[3];
        if (i == 0) {                   /* the cart: prismatic along x */
            s[0] = 0.0; s[1] = 1.0; s[2] = 0.0;
            qd = y[n];
            inertia(ch->M, y[0], 0.0, 0.0, IA);
        } else {                        /* rod i: revolute at (px, py) */
            int j = i - 1;
            double e_x = sin(th[j]), e_y = -cos(th[j]), l = ch->l[j], m = ch->m[j];
            s[0] = 1.0; s[1] = py; s[2] = -px;
            qd = w[j] - (j > 0 ? w[j - 1] : 0.0);
            inertia(m, px + 0.5 * l * e_x, py + 0.5 * l * e_y, m * l * l / 12.0, IA);
            px += l * e_x;
            py += l * e_y;
        }
        for (int r = 0; r < 3; ++r) {
            sq[r] = s[r] * qd;
            v[r] = vprev[r] + sq[r];
        }
        crm(v, sq, c);
        mat3_vec(IA, v, h);
        crf(v, h, pA);
        memcpy(vprev, v, sizeof vprev);
    }
    /* pass 2, inwards: articulated inertias and bias forces */
    for (int i = N; i >= 0; --i) {
        double *B = work + (size_t)i * BODY;
        double *s = B, *c = B + 6, *IA = B + 9, *pA = B + 18, *U = B + 21, *Du = B + 24;
        double tau;
        if (i == 0)
            tau = ch->F0 * sin(ch->omega * t) - ch->c * y[n] - ch->k * y[0];
        else
            tau = -ch->Cd * (w[i - 1] - (i > 1 ? w[i - 2] : 0.0));
        mat3_vec(IA, s, U);
        double D = s[0] * U[0] + s[1] * U[1] + s[2] * U[2];
        double u = tau - (s[0] * pA[0] + s[1] * pA[1] + s[2] * pA[2]);
        Du[0] = D;
        Du[1] = u;
        if (i > 0) {
            double *P = work + (size_t)(i - 1) * BODY;
            double *IP = P + 9, *pP = P + 18, Ia[9], Iac[3];
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q)
                    Ia[3 * r + q] = IA[3 * r + q] - U[r] * U[q] / D;
            mat3_vec(Ia, c, Iac);
            for (int r = 0; r < 9; ++r)
                IP[r] += Ia[r];
            for (int r = 0; r < 3; ++r)
                pP[r] += pA[r] + Iac[r] + U[r] * u / D;
        }
    }
    /* pass 3, outwards: accelerations; gravity as the ground accelerating up */
    double a[3] = {0.0, 0.0, ch->g};
    double thdd = 0.0;
    for (int i = 0; i <= N; ++i) {
        double *B = work + (size_t)i * BODY;
        double *s = B, *c = B + 6, *U = B + 21, *Du = B + 24;
        for (int r = 0; r < 3; ++r)
            a[r] += c[r];
        double qdd = (Du[1] - (U[0] * a[0] + U[1] * a[1] + U[2] * a[2])) / Du[0];
        for (int r = 0; r < 3; ++r)
            a[r] += s[r] * qdd;
        if (i == 0) {
            ydot[n] = qdd;
        } else {
            thdd += qdd;                /* theta_j'' = sum of the phi'' */
            ydot[n + i] = thdd;
        }
    }
    memcpy(ydot, y + n, sizeof(double) * n);
}

/* ------------------------------------------------------------------------ */
/* driver                                                                   */
/* ------------------------------------------------------------------------ */
typedef void (*RhsFn)(const Chain *, double, const double *, double *, double *);

static Chain chain_alloc(int N)
{
    Chain ch;
    ch.N = N;
    ch.m = malloc(sizeof(double) * (size_t)N);
    ch.l = malloc(sizeof(double) * (size_t)N);
    if (!ch.m || !ch.l) {
        fprintf(stderr, "chain_rhs: out of memory\n");
        exit(2);
    }
    return ch;
}

static void chain_nominal(Chain *ch)
{
    ch->M = 1.0; ch->k = 20.0; ch->c = 0.5; ch->g = 9.81; ch->Cd = 0.02;
    ch->F0 = 2.0; ch->omega = 3.0;
    for (int i = 0; i < ch->N; ++i) {
        ch->m[i] = 0.5;
        ch->l[i] = 0.4;
    }
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

volatile double g_sink;                 /* every result ends up here */
static volatile double g_x0 = 0.1;      /* X is re-read for every call */

/* median ns per call over `rounds` rounds of at least min_round_s each */
static double time_rhs(RhsFn fn, const Chain *ch, double *y, double *ydot,
                       double *work, int rounds, double min_round_s, long *calls_out)
{
    RhsFn volatile call = fn;           /* a call the compiler cannot inline */
    const int n2 = 2 * (ch->N + 1);
    double sink = 0.0, times[64];
    long calls = 1;
    for (;;) {                          /* calibrate: double until one round is long enough */
        double t0 = now_s();
        for (long r = 0; r < calls; ++r) {
            y[0] = g_x0;
            call(ch, 0.3, y, ydot, work);
            sink += ydot[n2 - 1];
        }
        double dt = now_s() - t0;
        if (dt >= min_round_s) {
            calls = (long)ceil(1.1 * (double)calls * min_round_s / dt);
            break;
        }
        calls *= 2;
    }
    for (int k = 0; k < rounds; ++k) {
        double t0 = now_s();
        for (long r = 0; r < calls; ++r) {
            y[0] = g_x0;
            call(ch, 0.3, y, ydot, work);
            sink += ydot[n2 - 1];
        }
        times[k] = (now_s() - t0) / (double)calls * 1e9;
    }
    g_sink = sink;
    qsort(times, (size_t)rounds, sizeof(double), cmp_double);
    *calls_out = calls;
    return times[rounds / 2];
}

static int usage(void)
{
    fprintf(stderr, "usage: chain_rhs eval N   (lines \"t y[2n] p[7+2N]\" on stdin)\n"
                    "       chain_rhs bench N\n");
    return 2;
}

int main(int argc, char **argv)
{
    if (argc != 3)
        return usage();
    char *end;
    long Nl = strtol(argv[2], &end, 10);
    if (*end != '\0' || Nl < 1 || Nl > 100000) {
        fprintf(stderr, "chain_rhs: N must be a whole number >= 1, got '%s'\n", argv[2]);
        return 2;
    }
    const int N = (int)Nl, n = N + 1;
    Chain ch = chain_alloc(N);
    size_t wl = dense_work_len(N) > recursive_work_len(N) ? dense_work_len(N)
                                                          : recursive_work_len(N);
    double *work = malloc(sizeof(double) * wl);
    double *y = malloc(sizeof(double) * 2 * (size_t)n);
    double *yd1 = malloc(sizeof(double) * 2 * (size_t)n);
    double *yd2 = malloc(sizeof(double) * 2 * (size_t)n);
    if (!work || !y || !yd1 || !yd2) {
        fprintf(stderr, "chain_rhs: out of memory\n");
        return 2;
    }

    if (strcmp(argv[1], "eval") == 0) {
        int line = 0;
        for (;;) {
            double t;
            int got = scanf("%lf", &t);
            if (got == EOF)
                break;
            ++line;
            int ok = got == 1;
            for (int i = 0; ok && i < 2 * n; ++i)
                ok = scanf("%lf", &y[i]) == 1;
            double p[7];
            for (int i = 0; ok && i < 7; ++i)
                ok = scanf("%lf", &p[i]) == 1;
            for (int i = 0; ok && i < N; ++i)
                ok = scanf("%lf", &ch.m[i]) == 1;
            for (int i = 0; ok && i < N; ++i)
                ok = scanf("%lf", &ch.l[i]) == 1;
            if (!ok) {
                fprintf(stderr, "chain_rhs: input line %d: expected %d numbers "
                        "(t, 2n states, 7+2N parameters)\n", line, 1 + 2 * n + 7 + 2 * N);
                return 2;
            }
            ch.M = p[0]; ch.k = p[1]; ch.c = p[2]; ch.g = p[3]; ch.Cd = p[4];
            ch.F0 = p[5]; ch.omega = p[6];
            rhs_dense(&ch, t, y, yd1, work);
            rhs_recursive(&ch, t, y, yd2, work);
            for (int i = 0; i < n; ++i)
                printf("%.17g ", yd1[n + i]);
            for (int i = 0; i < n; ++i)
                printf("%.17g%c", yd2[n + i], i + 1 < n ? ' ' : '\n');
        }
        return 0;
    }
    if (strcmp(argv[1], "bench") == 0) {
        chain_nominal(&ch);
        y[0] = 0.1;                     /* the benchmark's initial state */
        for (int i = 1; i <= N; ++i)
            y[i] = 0.3 + 0.05 * (i - 1);
        for (int i = 0; i < n; ++i)
            y[n + i] = 0.0;
        y[n + 1] = 0.5;
        const int rounds = 7;
        long cd, cr;
        double dense = time_rhs(rhs_dense, &ch, y, yd1, work, rounds, 0.1, &cd);
        double rec = time_rhs(rhs_recursive, &ch, y, yd1, work, rounds, 0.1, &cr);
        printf("{\"N\": %d, \"dense_ns_per_rhs\": %.6g, \"recursive_ns_per_rhs\": %.6g, "
               "\"rounds\": %d, \"min_round_s\": 0.1, \"dense_calls_per_round\": %ld, "
               "\"recursive_calls_per_round\": %ld}\n", N, dense, rec, rounds, cd, cr);
        return 0;
    }
    return usage();
}
