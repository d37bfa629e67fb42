//! Adaptive one-step integrators with dense output: Dormand–Prince 5(4), DOP853
//! (8th order with 5th/3rd-order error estimates and 7th-order dense output), and
//! ROS2, a 2-stage L-stable Rosenbrock method for stiff models. Coefficients are
//! those published by Hairer, Nørsett & Wanner (Solving ODEs I, dopri5/dop853) and
//! Verwer et al. (ROS2). Every buffer is allocated once, at construction.

// Stage arithmetic indexes several arrays by the same component: index loops
// read like the published formulas.
#![allow(clippy::needless_range_loop)]

use crate::error::SimError;
use crate::linalg::lu_solve;

/// The integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 5(4), the default.
    Dopri5,
    /// Dormand–Prince 8(5,3), for tight tolerances.
    Dop853,
    /// Rosenbrock 2(1), L-stable, for stiff models.
    Ros2,
}

impl Method {
    /// Order of the propagated solution (for step-size control).
    fn order(self) -> f64 {
        match self {
            Method::Dopri5 => 5.0,
            Method::Dop853 => 8.0,
            Method::Ros2 => 2.0,
        }
    }

    /// The methods' names, as [`Method::from_name`] reads them.
    pub fn names() -> &'static [&'static str] {
        &["dopri5", "dop853", "ros2"]
    }

    /// Parses `dopri5`, `dop853`, `ros2`.
    pub fn from_name(s: &str) -> Option<Method> {
        Some(match s {
            "dopri5" | "rk45" => Method::Dopri5,
            "dop853" => Method::Dop853,
            "ros2" | "stiff" => Method::Ros2,
            _ => return None,
        })
    }
}

/// The right-hand side ẏ = f(t, y).
pub trait OdeRhs {
    /// Writes f(t, y) into `dy`.
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError>;
}

/// Counters of the work done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
}

/// An integrator with its scratch space.
pub struct Stepper {
    method: Method,
    n: usize,
    rtol: f64,
    atol: f64,
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    /// The proposed new state of the last `attempt`.
    pub y_new: Vec<f64>,
    fsal_valid: bool,
    dense: Vec<Vec<f64>>,
    dense_t: f64,
    dense_h: f64,
    /// DOPRI5: the dense-output coefficients of the last step are still to compute.
    dense_pending: bool,
    /// DOPRI5: k[6] holds f at the new point, to become k[0] when the next step starts.
    fsal_pending: bool,
    jac: Vec<f64>,
    w: Vec<f64>,
    ft: Vec<f64>,
    perm: Vec<usize>,
    /// Work counters.
    pub stats: Stats,
}

// ---- Dormand–Prince 5(4) ------------------------------------------------------
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// DOP853 coefficients (Hairer's dop853.f), kept digit for digit as published.
#[allow(clippy::excessive_precision)]
mod dop853 {
    pub const C: [f64; 17] = [
        0.0,
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510,
        0.281649658092772603273242802490,
        0.333333333333333333333333333333,
        0.25,
        0.307692307692307692307692307692,
        0.651282051282051282051282051282,
        0.6,
        0.857142857142857142857142857142,
        1.0,
        1.0,
        0.1,
        0.2,
        0.777777777777777777777777777778,
    ];
    /// A[i] lists (j, a_ij) for stage i (1-based stages as in the paper).
    pub const A: &[&[(usize, f64)]] = &[
        &[],
        &[],
        &[(1, 5.26001519587677318785587544488e-02)],
        &[
            (1, 1.97250569845378994544595329183e-02),
            (2, 5.91751709536136983633785987549e-02),
        ],
        &[
            (1, 2.95875854768068491816892993775e-02),
            (3, 8.87627564304205475450678981324e-02),
        ],
        &[
            (1, 2.41365134159266685502369798665e-01),
            (3, -8.84549479328286085344864962717e-01),
            (4, 9.24834003261792003115737966543e-01),
        ],
        &[
            (1, 3.7037037037037037037037037037e-02),
            (4, 1.70828608729473871279604482173e-01),
            (5, 1.25467687566822425016691814123e-01),
        ],
        &[
            (1, 3.7109375e-02),
            (4, 1.70252211019544039314978060272e-01),
            (5, 6.02165389804559606850219397283e-02),
            (6, -1.7578125e-02),
        ],
        &[
            (1, 3.70920001185047927108779319836e-02),
            (4, 1.70383925712239993810214054705e-01),
            (5, 1.07262030446373284651809199168e-01),
            (6, -1.53194377486244017527936158236e-02),
            (7, 8.27378916381402288758473766002e-03),
        ],
        &[
            (1, 6.24110958716075717114429577812e-01),
            (4, -3.36089262944694129406857109825),
            (5, -8.68219346841726006818189891453e-01),
            (6, 2.75920996994467083049415600797e+01),
            (7, 2.01540675504778934086186788979e+01),
            (8, -4.34898841810699588477366255144e+01),
        ],
        &[
            (1, 4.77662536438264365890433908527e-01),
            (4, -2.48811461997166764192642586468),
            (5, -5.90290826836842996371446475743e-01),
            (6, 2.12300514481811942347288949897e+01),
            (7, 1.52792336328824235832596922938e+01),
            (8, -3.32882109689848629194453265587e+01),
            (9, -2.03312017085086261358222928593e-02),
        ],
        &[
            (1, -9.3714243008598732571704021658e-01),
            (4, 5.18637242884406370830023853209),
            (5, 1.09143734899672957818500254654),
            (6, -8.14978701074692612513997267357),
            (7, -1.85200656599969598641566180701e+01),
            (8, 2.27394870993505042818970056734e+01),
            (9, 2.49360555267965238987089396762),
            (10, -3.0467644718982195003823669022),
        ],
        &[
            (1, 2.27331014751653820792359768449),
            (4, -1.05344954667372501984066689879e+01),
            (5, -2.00087205822486249909675718444),
            (6, -1.79589318631187989172765950534e+01),
            (7, 2.79488845294199600508499808837e+01),
            (8, -2.85899827713502369474065508674),
            (9, -8.87285693353062954433549289258),
            (10, 1.23605671757943030647266201528e+01),
            (11, 6.43392746015763530355970484046e-01),
        ],
        &[],
        &[
            (1, 5.61675022830479523392909219681e-02),
            (7, 2.53500210216624811088794765333e-01),
            (8, -2.46239037470802489917441475441e-01),
            (9, -1.24191423263816360469010140626e-01),
            (10, 1.5329179827876569731206322685e-01),
            (11, 8.20105229563468988491666602057e-03),
            (12, 7.56789766054569976138603589584e-03),
            (13, -8.298e-03),
        ],
        &[
            (1, 3.18346481635021405060768473261e-02),
            (6, 2.83009096723667755288322961402e-02),
            (7, 5.35419883074385676223797384372e-02),
            (8, -5.49237485713909884646569340306e-02),
            (11, -1.08347328697249322858509316994e-04),
            (12, 3.82571090835658412954920192323e-04),
            (13, -3.40465008687404560802977114492e-04),
            (14, 1.41312443674632500278074618366e-01),
        ],
        &[
            (1, -4.28896301583791923408573538692e-01),
            (6, -4.69762141536116384314449447206),
            (7, 7.68342119606259904184240953878),
            (8, 4.06898981839711007970213554331),
            (9, 3.56727187455281109270669543021e-01),
            (13, -1.39902416515901462129418009734e-03),
            (14, 2.9475147891527723389556272149),
            (15, -9.15095847217987001081870187138),
        ],
    ];
    pub const B: [(usize, f64); 8] = [
        (1, 5.42937341165687622380535766363e-02),
        (6, 4.45031289275240888144113950566),
        (7, 1.89151789931450038304281599044),
        (8, -5.8012039600105847814672114227),
        (9, 3.1116436695781989440891606237e-01),
        (10, -1.52160949662516078556178806805e-01),
        (11, 2.01365400804030348374776537501e-01),
        (12, 4.47106157277725905176885569043e-02),
    ];
    pub const BHH: [(usize, f64); 3] = [
        (1, 0.244094488188976377952755905512),
        (9, 0.733846688281611857341361741547),
        (12, 0.220588235294117647058823529412e-01),
    ];
    pub const ER: [(usize, f64); 8] = [
        (1, 0.1312004499419488073250102996e-01),
        (6, -0.1225156446376204440720569753e+01),
        (7, -0.4957589496572501915214079952),
        (8, 0.1664377182454986536961530415e+01),
        (9, -0.3503288487499736816886487290),
        (10, 0.3341791187130174790297318841),
        (11, 0.8192320648511571246570742613e-01),
        (12, -0.2235530786388629525884427845e-01),
    ];
    /// Dense-output coefficients d4..d7 on stages 1, 6..13 (before the extra
    /// stages) and on 13..16 (after).
    pub const D: [[(usize, f64); 12]; 4] = [
        [
            (1, -0.84289382761090128651353491142e+01),
            (6, 0.56671495351937776962531783590),
            (7, -0.30689499459498916912797304727e+01),
            (8, 0.23846676565120698287728149680e+01),
            (9, 0.21170345824450282767155149946e+01),
            (10, -0.87139158377797299206789907490),
            (11, 0.22404374302607882758541771650e+01),
            (12, 0.63157877876946881815570249290),
            (13, -0.88990336451333310820698117400e-01),
            (14, 0.18148505520854727256656404962e+02),
            (15, -0.91946323924783554000451984436e+01),
            (16, -0.44360363875948939664310572000e+01),
        ],
        [
            (1, 0.10427508642579134603413151009e+02),
            (6, 0.24228349177525818288430175319e+03),
            (7, 0.16520045171727028198505394887e+03),
            (8, -0.37454675472269020279518312152e+03),
            (9, -0.22113666853125306036270938578e+02),
            (10, 0.77334326684722638389603898808e+01),
            (11, -0.30674084731089398182061213626e+02),
            (12, -0.93321305264302278729567221706e+01),
            (13, 0.15697238121770843886131091075e+02),
            (14, -0.31139403219565177677282850411e+02),
            (15, -0.93529243588444783865713862664e+01),
            (16, 0.35816841486394083752465898540e+02),
        ],
        [
            (1, 0.19985053242002433820987653617e+02),
            (6, -0.38703730874935176555105901742e+03),
            (7, -0.18917813819516756882830838328e+03),
            (8, 0.52780815920542364900561016686e+03),
            (9, -0.11573902539959630126141871134e+02),
            (10, 0.68812326946963000169666922661e+01),
            (11, -0.10006050966910838403183860980e+01),
            (12, 0.77771377980534432092869265740),
            (13, -0.27782057523535084065932004339e+01),
            (14, -0.60196695231264120758267380846e+02),
            (15, 0.84320405506677161018159903784e+02),
            (16, 0.11992291136182789328035130030e+02),
        ],
        [
            (1, -0.25693933462703749003312586129e+02),
            (6, -0.15418974869023643374053993627e+03),
            (7, -0.23152937917604549567536039109e+03),
            (8, 0.35763911791061412378285349910e+03),
            (9, 0.93405324183624310003907691704e+02),
            (10, -0.37458323136451633156875139351e+02),
            (11, 0.10409964950896230045147246184e+03),
            (12, 0.29840293426660503123344363579e+02),
            (13, -0.43533456590011143754432175058e+02),
            (14, 0.96324553959188282948394950600e+02),
            (15, -0.39177261675615439165231486172e+02),
            (16, -0.14972683625798562581422125276e+03),
        ],
    ];
}

/// γ of ROS2: 1 + 1/√2 (L-stable).
const ROS2_GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

impl Stepper {
    /// A stepper for states of `n` components.
    pub fn new(method: Method, n: usize, rtol: f64, atol: f64) -> Stepper {
        let stages = match method {
            Method::Dopri5 => 8,
            Method::Dop853 => 17,
            Method::Ros2 => 4,
        };
        let dense_parts = match method {
            Method::Dopri5 => 5,
            Method::Dop853 => 8,
            Method::Ros2 => 4,
        };
        let jac_len = if method == Method::Ros2 { n * n } else { 0 };
        Stepper {
            method,
            n,
            rtol,
            atol,
            k: vec![vec![0.0; n]; stages],
            ytmp: vec![0.0; n],
            y_new: vec![0.0; n],
            fsal_valid: false,
            dense: vec![vec![0.0; n]; dense_parts],
            dense_t: 0.0,
            dense_h: 0.0,
            dense_pending: false,
            fsal_pending: false,
            jac: vec![0.0; jac_len],
            w: vec![0.0; jac_len],
            ft: vec![0.0; if method == Method::Ros2 { n } else { 0 }],
            perm: vec![0; n],
            stats: Stats::default(),
        }
    }

    /// Forgets the derivative at the current point (after the state or the
    /// right-hand side changed discontinuously, at an event).
    pub fn reset(&mut self) {
        self.fsal_valid = false;
        self.fsal_pending = false;
        self.dense_pending = false;
    }

    fn take_fsal(&mut self) {
        if self.fsal_pending {
            self.k.swap(0, 6);
            self.fsal_pending = false;
            self.dense_pending = false;
        }
    }

    /// Computes the DOPRI5 dense-output coefficients of the last accepted step.
    fn prepare_dense(&mut self) {
        if !self.dense_pending {
            return;
        }
        self.dense_pending = false;
        let (n, h) = (self.n, self.dense_h);
        let k = &self.k;
        let [d0, d1, d2, d3, d4] = &mut self.dense[..] else {
            unreachable!("five dense-output vectors for dopri5")
        };
        for i in 0..n {
            let ydiff = self.y_new[i] - d0[i];
            let bspl = h * k[0][i] - ydiff;
            d1[i] = ydiff;
            d2[i] = bspl;
            d3[i] = ydiff - h * k[6][i] - bspl;
            d4[i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
    }

    fn eval(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        stage: usize,
        from_tmp: bool,
        y: &[f64],
    ) -> Result<(), SimError> {
        self.stats.evaluations += 1;
        let (src, k) = (
            if from_tmp { &self.ytmp[..] } else { y },
            &mut self.k[stage],
        );
        f.eval(t, src, k)
    }

    fn ensure_f0(&mut self, f: &mut dyn OdeRhs, t: f64, y: &[f64]) -> Result<(), SimError> {
        self.take_fsal();
        if !self.fsal_valid {
            self.stats.evaluations += 1;
            f.eval(t, y, &mut self.k[0])?;
            self.fsal_valid = true;
        }
        Ok(())
    }

    /// A first step size (Hairer's heuristic).
    pub fn initial_step(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        span: f64,
    ) -> Result<f64, SimError> {
        self.ensure_f0(f, t, y)?;
        let n = self.n;
        let sc = |i: usize, y: &[f64]| self.atol + self.rtol * y[i].abs();
        let d0 = ((0..n).map(|i| (y[i] / sc(i, y)).powi(2)).sum::<f64>() / n as f64).sqrt();
        let d1 = ((0..n)
            .map(|i| (self.k[0][i] / sc(i, y)).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let h0 = h0.min(span.abs());
        for i in 0..n {
            self.ytmp[i] = y[i] + h0 * self.k[0][i];
        }
        self.stats.evaluations += 1;
        let (k0, rest) = self.k.split_at_mut(1);
        f.eval(t + h0, &self.ytmp, &mut rest[0])?;
        let d2 = ((0..n)
            .map(|i| ((rest[0][i] - k0[0][i]) / sc(i, y)).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt()
            / h0;
        let p = self.method.order();
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / p)
        };
        Ok((100.0 * h0).min(h1).min(span.abs()))
    }

    fn norm(&self, y: &[f64], err: &[f64]) -> f64 {
        let n = self.n;
        let s: f64 = (0..n)
            .map(|i| {
                let sc = self.atol + self.rtol * y[i].abs().max(self.y_new[i].abs());
                (err[i] / sc).powi(2)
            })
            .sum();
        (s / n as f64).sqrt()
    }

    /// Attempts one step of size h from (t, y); the proposal is in `y_new`.
    /// Returns the scaled error norm (accept when ≤ 1).
    pub fn attempt(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<f64, SimError> {
        self.ensure_f0(f, t, y)?;
        match self.method {
            Method::Dopri5 => self.attempt_dopri5(f, t, y, h),
            Method::Dop853 => self.attempt_dop853(f, t, y, h),
            Method::Ros2 => self.attempt_ros2(f, t, y, h),
        }
    }

    /// ytmp = y + h Σ a_j k_j for a fixed number of terms: one pass over the
    /// components with the sum unrolled (the DOPRI5 stages).
    fn stage<const T: usize>(&mut self, y: &[f64], h: f64, terms: [(usize, f64); T]) {
        let n = self.n;
        let k = &self.k;
        let ks: [&[f64]; T] = std::array::from_fn(|m| &k[terms[m].0][..n]);
        let a: [f64; T] = std::array::from_fn(|m| h * terms[m].1);
        let (y, out) = (&y[..n], &mut self.ytmp[..n]);
        for i in 0..n {
            let mut s = y[i];
            for m in 0..T {
                s += a[m] * ks[m][i];
            }
            out[i] = s;
        }
    }

    /// ytmp = y + h Σ a_j k_j, one stage at a time over contiguous vectors.
    fn combine(&mut self, y: &[f64], h: f64, terms: &[(usize, f64)]) {
        let n = self.n;
        self.ytmp[..n].copy_from_slice(&y[..n]);
        for &(j, a) in terms {
            let ha = h * a;
            for (t, kv) in self.ytmp[..n].iter_mut().zip(&self.k[j][..n]) {
                *t += ha * kv;
            }
        }
    }

    fn attempt_dopri5(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<f64, SimError> {
        self.stage(y, h, [(0, A21)]);
        self.eval(f, t + C2 * h, 1, true, y)?;
        self.stage(y, h, [(0, A31), (1, A32)]);
        self.eval(f, t + C3 * h, 2, true, y)?;
        self.stage(y, h, [(0, A41), (1, A42), (2, A43)]);
        self.eval(f, t + C4 * h, 3, true, y)?;
        self.stage(y, h, [(0, A51), (1, A52), (2, A53), (3, A54)]);
        self.eval(f, t + C5 * h, 4, true, y)?;
        self.stage(y, h, [(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)]);
        self.eval(f, t + h, 5, true, y)?;
        self.stage(y, h, [(0, A71), (2, A73), (3, A74), (4, A75), (5, A76)]);
        self.y_new.copy_from_slice(&self.ytmp);
        self.eval(f, t + h, 6, true, y)?;
        let n = self.n;
        let mut err = std::mem::take(&mut self.k[7]);
        for (i, e) in err.iter_mut().enumerate().take(n) {
            let k = &self.k;
            *e = h
                * (E1 * k[0][i]
                    + E3 * k[2][i]
                    + E4 * k[3][i]
                    + E5 * k[4][i]
                    + E6 * k[5][i]
                    + E7 * k[6][i]);
        }
        let e = self.norm(y, &err);
        self.k[7] = err;
        Ok(e)
    }

    fn attempt_dop853(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<f64, SimError> {
        use dop853::*;
        // stage s lives in k[s - 1]
        let shifted = |terms: &[(usize, f64)]| -> [(usize, f64); 12] {
            let mut out = [(0usize, 0.0f64); 12];
            for (o, &(j, a)) in out.iter_mut().zip(terms) {
                *o = (j - 1, a);
            }
            out
        };
        for s in 2..=12 {
            let terms = shifted(A[s]);
            self.combine(y, h, &terms[..A[s].len()]);
            self.eval(f, t + C[s] * h, s - 1, true, y)?;
        }
        let n = self.n;
        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..n {
            let k = &self.k;
            let inc: f64 = B.iter().map(|&(j, b)| b * k[j - 1][i]).sum();
            self.y_new[i] = y[i] + h * inc;
        }
        for i in 0..n {
            let k = &self.k;
            let inc: f64 = B.iter().map(|&(j, b)| b * k[j - 1][i]).sum();
            let sc = self.atol + self.rtol * y[i].abs().max(self.y_new[i].abs());
            let err3 = inc - BHH.iter().map(|&(j, b)| b * k[j - 1][i]).sum::<f64>();
            let err5: f64 = ER.iter().map(|&(j, b)| b * k[j - 1][i]).sum();
            e3 += (err3 / sc).powi(2);
            e5 += (err5 / sc).powi(2);
        }
        let mut deno = e5 + 0.01 * e3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        Ok(h.abs() * e5 * (1.0 / (n as f64 * deno)).sqrt())
    }

    fn attempt_ros2(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<f64, SimError> {
        let n = self.n;
        // Jacobian ∂f/∂y and ∂f/∂t by forward differences
        for j in 0..n {
            self.ytmp.copy_from_slice(y);
            let d = f64::EPSILON.sqrt() * y[j].abs().max(1.0);
            self.ytmp[j] += d;
            self.eval(f, t, 1, true, y)?;
            for i in 0..n {
                self.jac[i * n + j] = (self.k[1][i] - self.k[0][i]) / d;
            }
        }
        let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
        self.eval(f, t + dt, 1, false, y)?;
        for i in 0..n {
            self.ft[i] = (self.k[1][i] - self.k[0][i]) / dt;
        }
        let g = ROS2_GAMMA;
        // W = I − γ h J, factored afresh for each of the two solves
        let build_w = |w: &mut [f64], jac: &[f64]| {
            for i in 0..n {
                for j in 0..n {
                    w[i * n + j] = if i == j { 1.0 } else { 0.0 } - g * h * jac[i * n + j];
                }
            }
        };
        build_w(&mut self.w, &self.jac);
        let mut k1 = std::mem::take(&mut self.k[2]);
        for i in 0..n {
            k1[i] = self.k[0][i] + g * h * self.ft[i];
        }
        let singular = |s: &Self| SimError::SingularMassMatrix {
            t,
            state: format!("{:?}", &y[..s.n]),
        };
        lu_solve(&mut self.w, n, &mut k1, &mut self.perm).map_err(|_| singular(self))?;
        for i in 0..n {
            self.ytmp[i] = y[i] + h * k1[i];
        }
        self.eval(f, t + h, 1, true, y)?;
        let mut k2 = std::mem::take(&mut self.k[3]);
        for i in 0..n {
            k2[i] = self.k[1][i] - 2.0 * k1[i] - g * h * self.ft[i];
        }
        build_w(&mut self.w, &self.jac);
        lu_solve(&mut self.w, n, &mut k2, &mut self.perm).map_err(|_| singular(self))?;
        let mut err = std::mem::take(&mut self.ytmp);
        for i in 0..n {
            self.y_new[i] = y[i] + h * (1.5 * k1[i] + 0.5 * k2[i]);
            err[i] = 0.5 * h * (k1[i] + k2[i]);
        }
        let e = self.norm(y, &err);
        self.ytmp = err;
        self.k[2] = k1;
        self.k[3] = k2;
        Ok(e)
    }

    /// A new step size after an attempt with error norm `err`.
    pub fn next_step(&self, h: f64, err: f64) -> f64 {
        let p = match self.method {
            Method::Dopri5 => 5.0,
            Method::Dop853 => 8.0,
            Method::Ros2 => 2.0,
        };
        let fac = if err == 0.0 {
            10.0
        } else {
            0.9 * err.powf(-1.0 / p)
        };
        let fac = if err > 1.0 {
            fac.clamp(0.2, 1.0)
        } else {
            fac.clamp(0.2, 10.0)
        };
        h * fac
    }

    /// Accepts the last attempt: prepares dense output over [t, t + h] and makes
    /// f(t + h, y_new) the first stage of the next step.
    pub fn accept(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
    ) -> Result<(), SimError> {
        self.stats.steps += 1;
        let n = self.n;
        self.dense_t = t;
        self.dense_h = h;
        match self.method {
            Method::Dopri5 => {
                // dense output is prepared only when asked for (most steps of a
                // run with sparse output never are); the first stage of the next
                // step is the last of this one, swapped in when that step starts
                self.dense[0][..n].copy_from_slice(&y[..n]);
                self.dense_pending = true;
                self.fsal_pending = true;
            }
            Method::Dop853 => {
                use dop853::*;
                // stage 13 = f(t + h, y_new): the next step's first stage too
                self.ytmp.copy_from_slice(&self.y_new);
                self.eval(f, t + h, 12, true, y)?;
                for i in 0..n {
                    let k = &self.k;
                    let ydiff = self.y_new[i] - y[i];
                    let bspl = h * k[0][i] - ydiff;
                    self.dense[0][i] = y[i];
                    self.dense[1][i] = ydiff;
                    self.dense[2][i] = bspl;
                    self.dense[3][i] = ydiff - h * k[12][i] - bspl;
                }
                for s in 14..=16 {
                    let mut terms = [(0usize, 0.0f64); 12];
                    for (o, &(j, a)) in terms.iter_mut().zip(A[s]) {
                        *o = (j - 1, a);
                    }
                    self.combine(y, h, &terms[..A[s].len()]);
                    self.eval(f, t + C[s] * h, s - 1, true, y)?;
                }
                for (r, row) in D.iter().enumerate() {
                    for i in 0..n {
                        let k = &self.k;
                        let s: f64 = row.iter().map(|&(j, d)| d * k[j - 1][i]).sum();
                        self.dense[4 + r][i] = h * s;
                    }
                }
                let last = std::mem::take(&mut self.k[12]);
                self.k[0].copy_from_slice(&last);
                self.k[12] = last;
            }
            Method::Ros2 => {
                // cubic Hermite on (y, f(y)) and (y_new, f(y_new))
                self.ytmp.copy_from_slice(&self.y_new);
                self.eval(f, t + h, 1, true, y)?;
                for i in 0..n {
                    self.dense[0][i] = y[i];
                    self.dense[1][i] = self.y_new[i];
                    self.dense[2][i] = h * self.k[0][i];
                    self.dense[3][i] = h * self.k[1][i];
                }
                let last = std::mem::take(&mut self.k[1]);
                self.k[0].copy_from_slice(&last);
                self.k[1] = last;
            }
        }
        self.fsal_valid = true;
        Ok(())
    }

    /// The dense-output state at time `t` inside the last accepted step.
    pub fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        self.prepare_dense();
        let h = self.dense_h;
        let th = if h == 0.0 {
            1.0
        } else {
            (t - self.dense_t) / h
        };
        let th1 = 1.0 - th;
        let d = &self.dense;
        match self.method {
            Method::Dopri5 => {
                for (i, o) in out.iter_mut().enumerate().take(self.n) {
                    *o =
                        d[0][i] + th * (d[1][i] + th1 * (d[2][i] + th * (d[3][i] + th1 * d[4][i])));
                }
            }
            Method::Dop853 => {
                for (i, o) in out.iter_mut().enumerate().take(self.n) {
                    let tmp = d[4][i] + th * (d[5][i] + th1 * (d[6][i] + th * d[7][i]));
                    *o = d[0][i] + th * (d[1][i] + th1 * (d[2][i] + th * (d[3][i] + th1 * tmp)));
                }
            }
            Method::Ros2 => {
                let (h00, h10) = ((1.0 + 2.0 * th) * th1 * th1, th * th1 * th1);
                let (h01, h11) = (th * th * (3.0 - 2.0 * th), th * th * (th - 1.0));
                for (i, o) in out.iter_mut().enumerate().take(self.n) {
                    *o = h00 * d[0][i] + h10 * d[2][i] + h01 * d[1][i] + h11 * d[3][i];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẏ = A y for a rotation-plus-decay (known solution).
    struct Linear;
    impl OdeRhs for Linear {
        fn eval(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), SimError> {
            dy[0] = -0.1 * y[0] + y[1];
            dy[1] = -y[0] - 0.1 * y[1];
            Ok(())
        }
    }

    fn exact(t: f64) -> [f64; 2] {
        let e = (-0.1 * t).exp();
        [e * t.cos(), -e * t.sin()]
    }

    fn run(method: Method, rtol: f64) -> (f64, f64, Stats) {
        let mut s = Stepper::new(method, 2, rtol, rtol * 1e-2);
        let mut f = Linear;
        let mut y = vec![1.0, 0.0];
        let mut t = 0.0;
        let mut h = s.initial_step(&mut f, t, &y, 10.0).unwrap();
        let mut worst_dense: f64 = 0.0;
        while t < 10.0 {
            h = h.min(10.0 - t);
            let err = s.attempt(&mut f, t, &y, h).unwrap();
            if err <= 1.0 {
                s.accept(&mut f, t, &y, h).unwrap();
                let mut mid = [0.0; 2];
                s.interpolate(t + 0.37 * h, &mut mid);
                let ex = exact(t + 0.37 * h);
                worst_dense = worst_dense.max((mid[0] - ex[0]).abs().max((mid[1] - ex[1]).abs()));
                t += h;
                y.copy_from_slice(&s.y_new);
            } else {
                s.stats.rejected += 1;
            }
            h = s.next_step(h, err);
        }
        let ex = exact(10.0);
        (
            (y[0] - ex[0]).abs().max((y[1] - ex[1]).abs()),
            worst_dense,
            s.stats,
        )
    }

    #[test]
    fn methods_reach_their_tolerance_with_accurate_dense_output() {
        // expected accuracy from the analytic solution; the dense output between
        // steps must be as accurate as the steps themselves
        for (m, rtol, tol) in [
            (Method::Dopri5, 1e-8, 1e-7),
            (Method::Dopri5, 1e-11, 1e-10),
            (Method::Dop853, 1e-11, 1e-10),
            (Method::Ros2, 1e-6, 1e-4),
        ] {
            let (err, dense, stats) = run(m, rtol);
            assert!(err < tol, "{m:?} rtol {rtol}: end error {err}");
            assert!(dense < tol, "{m:?} rtol {rtol}: dense error {dense}");
            assert!(stats.steps > 0);
        }
        // the 8th-order method needs fewer steps than the 5th at tight tolerance
        assert!(run(Method::Dop853, 1e-11).2.steps < run(Method::Dopri5, 1e-11).2.steps);
    }
}
