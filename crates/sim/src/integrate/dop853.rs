//! DOP853: Dormand–Prince 8(5,3) — twelve stages (the thirteenth is the next
//! step's first), error estimates of orders 5 and 3 combined, and 7th-order dense
//! output from three extra stages, evaluated only for the steps where a sample
//! or an event falls. Coefficients digit for digit as in Hairer's dop853.f.

// Stage arithmetic indexes several arrays by the same component: index loops
// read like the published formulas.
#![allow(clippy::needless_range_loop)]

use super::{cached_derivative, Attempt, OdeRhs, Registration, Scheme, Stats};
use crate::error::SimError;
use tableau::*;

pub(crate) const REGISTRATION: Registration = Registration {
    names: &["dop853"],
    summary: "Dormand–Prince 8(5,3), explicit, for tight tolerances",
    stiff: false,
    make: |dim, rtol, atol| Box::new(Dop853::new(dim, rtol, atol)),
};

/// DOP853 coefficients (Hairer's dop853.f), kept digit for digit as published.
#[allow(clippy::excessive_precision)]
mod tableau {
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

pub(crate) struct Dop853 {
    n: usize,
    rtol: f64,
    atol: f64,
    /// Stage s lives in k[s − 1] (17 stages with the dense output's).
    k: Vec<Vec<f64>>,
    ytmp: Vec<f64>,
    y_new: Vec<f64>,
    /// k[0] holds f at the current point.
    fsal_valid: bool,
    /// Stage 13 of the last step (f at its end) is to become k[0] when the next
    /// step starts: until then the dense output may still need the old k[0].
    fsal_pending: bool,
    dense: Vec<Vec<f64>>,
    /// The last accepted step: its start, its size and the state it started from.
    dense_t: f64,
    dense_h: f64,
    y_old: Vec<f64>,
    /// Its dense output's extra stages are still to evaluate.
    dense_pending: bool,
}

impl Dop853 {
    fn new(n: usize, rtol: f64, atol: f64) -> Dop853 {
        Dop853 {
            n,
            rtol,
            atol,
            k: vec![vec![0.0; n]; 17],
            ytmp: vec![0.0; n],
            y_new: vec![0.0; n],
            fsal_valid: false,
            fsal_pending: false,
            dense: vec![vec![0.0; n]; 8],
            dense_t: 0.0,
            dense_h: 0.0,
            y_old: vec![0.0; n],
            dense_pending: false,
        }
    }

    /// ytmp = y + h Σ a_j k_j (stages numbered from 1, as in the tableau).
    fn combine(&mut self, y: &[f64], h: f64, terms: &[(usize, f64)]) {
        let n = self.n;
        self.ytmp[..n].copy_from_slice(&y[..n]);
        for &(j, a) in terms {
            let ha = h * a;
            for (t, kv) in self.ytmp[..n].iter_mut().zip(&self.k[j - 1][..n]) {
                *t += ha * kv;
            }
        }
    }

    fn eval(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        stage: usize,
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        stats.evaluations += 1;
        f.eval(t, &self.ytmp, &mut self.k[stage - 1])
    }
}

impl Scheme for Dop853 {
    fn order(&self) -> f64 {
        8.0
    }

    fn start_derivative(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<&[f64], SimError> {
        if self.fsal_pending {
            let last = std::mem::take(&mut self.k[12]);
            self.k[0].copy_from_slice(&last);
            self.k[12] = last;
            self.fsal_pending = false;
            self.dense_pending = false;
        }
        cached_derivative(f, t, y, &mut self.k[0], &mut self.fsal_valid, stats)
    }

    fn attempt(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<Attempt, SimError> {
        self.start_derivative(f, t, y, stats)?;
        for s in 2..=12 {
            self.combine(y, h, A[s]);
            self.eval(f, t + C[s] * h, s, stats)?;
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
        Ok(Attempt::Error(
            h.abs() * e5 * (1.0 / (n as f64 * deno)).sqrt(),
        ))
    }

    fn accept(
        &mut self,
        f: &mut dyn OdeRhs,
        t: f64,
        y: &[f64],
        h: f64,
        stats: &mut Stats,
    ) -> Result<(), SimError> {
        let n = self.n;
        self.dense_t = t;
        self.dense_h = h;
        // stage 13 = f(t + h, y_new): the next step's first stage too
        self.ytmp.copy_from_slice(&self.y_new);
        self.eval(f, t + h, 13, stats)?;
        for i in 0..n {
            let k = &self.k;
            let ydiff = self.y_new[i] - y[i];
            let bspl = h * k[0][i] - ydiff;
            self.dense[0][i] = y[i];
            self.dense[1][i] = ydiff;
            self.dense[2][i] = bspl;
            self.dense[3][i] = ydiff - h * k[12][i] - bspl;
        }
        self.y_old[..n].copy_from_slice(&y[..n]);
        // the extra stages wait until a sample or an event asks for them; k[0]
        // becomes stage 13 when the next step starts
        self.dense_pending = true;
        self.fsal_pending = true;
        self.fsal_valid = true;
        Ok(())
    }

    fn prepare_dense(&mut self, f: &mut dyn OdeRhs, stats: &mut Stats) -> Result<(), SimError> {
        if !self.dense_pending {
            return Ok(());
        }
        self.dense_pending = false;
        let (n, h, t) = (self.n, self.dense_h, self.dense_t);
        let y = std::mem::take(&mut self.y_old);
        for s in 14..=16 {
            self.combine(&y, h, A[s]);
            self.eval(f, t + C[s] * h, s, stats)?;
        }
        for (r, row) in D.iter().enumerate() {
            for i in 0..n {
                let k = &self.k;
                let s: f64 = row.iter().map(|&(j, d)| d * k[j - 1][i]).sum();
                self.dense[4 + r][i] = h * s;
            }
        }
        self.y_old = y;
        Ok(())
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn interpolate(&mut self, t: f64, out: &mut [f64]) {
        let h = self.dense_h;
        let th = if h == 0.0 {
            1.0
        } else {
            (t - self.dense_t) / h
        };
        let th1 = 1.0 - th;
        let d = &self.dense;
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            let tmp = d[4][i] + th * (d[5][i] + th1 * (d[6][i] + th * d[7][i]));
            *o = d[0][i] + th * (d[1][i] + th1 * (d[2][i] + th * (d[3][i] + th1 * tmp)));
        }
    }

    fn reset(&mut self) {
        self.fsal_valid = false;
        self.fsal_pending = false;
        self.dense_pending = false;
    }
}
