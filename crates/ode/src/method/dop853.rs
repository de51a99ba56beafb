//! Dormand-Prince 8(5,3): the explicit Runge-Kutta method of Hairer's code DOP853.
//!
//! Hairer, Norsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed., Springer
//! 1993, section II.10 (and the Fortran code `dop853.f` by Hairer & Wanner, whose coefficients
//! are transcribed here). Twelve stages `k_i = f(t + c_i h, x + h sum_j a_ij k_j)` give the
//! order-8 solution `x1 = x + h sum_i b_i k_i`; the thirteenth, `f(t + h, x1)`, is the first
//! stage of the next step (FSAL, supplied by the driver).
//!
//! # Error estimate
//!
//! Two embedded estimates are combined as in DOP853: `e5 = h sum_i (b_i - b^_i) k_i` (an
//! order-5 formula, `b - b^` are DOP853's `ER` weights) and `e3 = x1 - x - h (bhh_1 k_1 + bhh_2
//! k_9 + bhh_3 k_12)` (an order-3 formula). With weighted RMS norms `n5 = ||e5||`, `n3 = ||e3||`
//! the error is `err = n5^2 / sqrt(n5^2 + 0.01 n3^2)`, which behaves like `h^6 * h^6 / h^4 =
//! h^8` for small `h`, hence the controller exponent `q = 8`.
//!
//! # Dense output of order 7
//!
//! Three extra stages (`c = 0.1, 0.2, 7/9`, using `f(t + h, x1)` as stage 13) are evaluated
//! lazily in [`Method::prepare_dense`]; the interpolant is DOP853's `CONTD8`,
//! `u(s) = r0 + s (r1 + s' (r2 + s (r3 + s' (r4 + s (r5 + s' (r6 + s r7))))))`, `s' = 1 - s`,
//! with `r0 = x`, `r1 = x1 - x`, `r2 = h f0 - r1`, `r3 = r1 - h f1 - r2` and `r4..r7 = h sum_j
//! d_mj k_j`.
//!
//! # Stiffness detection and stability
//!
//! Stage 12 and stage 13 both have `c = 1`, so `h ||f(t + h, x1) - k_12|| / ||x1 - Y_12||`
//! (Euclidean norms) estimates `h rho(J)` (DOP853 declares stiffness when it exceeds 6.1;
//! Hairer & Wanner, *Solving ODEs II*, IV.2). The stability polynomial of the order-8 solution
//! has degree 12; on the negative real axis `|R(z)| <= 1` exactly for `z` in
//! `[-STABILITY_BOUNDARY, 0]`, `STABILITY_BOUNDARY = 6.3936515228510649` (where `R = -1`; computed from the tableau with
//! 40-digit arithmetic, checked in the tests).

use super::{AttemptResult, Evaluations, Family, Method, StepRequest};
use crate::System;

/// Stages of the step proper.
const STAGES: usize = 12;
/// Stages including the FSAL stage (index 12) and the three dense-output stages (13..15).
const ALL: usize = 16;
// The `unrolled!` stage lists below (1..=11 and 13..=15) are written for these sizes.
const _: () = assert!(STAGES == 12 && ALL == 16);

/// Real stability interval boundary `beta` of the order-8 solution: `|R(z)| <= 1` for real `z`
/// in `[-beta, 0]`.
pub const STABILITY_BOUNDARY: f64 = 6.393_651_522_851_065;

#[allow(clippy::excessive_precision)]
mod coef {
    //! DOP853's coefficients as printed in `dop853.f` (Hairer & Wanner), 30 significant digits.
    use super::{ALL, STAGES};

    pub(super) const C: [f64; ALL] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510e+00,
        0.281649658092772603273242802490e+00,
        0.333333333333333333333333333333e+00,
        0.25e+00,
        0.307692307692307692307692307692e+00,
        0.651282051282051282051282051282e+00,
        0.6e+00,
        0.857142857142857142857142857142e+00,
        1.0,
        1.0,
        0.1e+00,
        0.2e+00,
        0.777777777777777777777777777778e+00,
    ];

    pub(super) const B: [f64; STAGES] = [
        5.42937341165687622380535766363e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566e0,
        1.89151789931450038304281599044e0,
        -5.8012039600105847814672114227e0,
        3.1116436695781989440891606237e-1,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        4.47106157277725905176885569043e-2,
    ];

    pub(super) const BHH1: f64 = 0.244094488188976377952755905512e+00;
    pub(super) const BHH2: f64 = 0.733846688281611857341361741547e+00;
    pub(super) const BHH3: f64 = 0.220588235294117647058823529412e-01;

    /// `b - b^` (order-5 estimate).
    pub(super) const ER: [f64; STAGES] = [
        0.1312004499419488073250102996e-01,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.1225156446376204440720569753e+01,
        -0.4957589496572501915214079952e+00,
        0.1664377182454986536961530415e+01,
        -0.3503288487499736816886487290e+00,
        0.3341791187130174790297318841e+00,
        0.8192320648511571246570742613e-01,
        -0.2235530786388629525884427845e-01,
    ];

    pub(super) const A: [[f64; ALL]; ALL] = {
        let mut a = [[0.0; ALL]; ALL];
        a[1][0] = 5.26001519587677318785587544488e-2;
        a[2][0] = 1.97250569845378994544595329183e-2;
        a[2][1] = 5.91751709536136983633785987549e-2;
        a[3][0] = 2.95875854768068491816892993775e-2;
        a[3][2] = 8.87627564304205475450678981324e-2;
        a[4][0] = 2.41365134159266685502369798665e-1;
        a[4][2] = -8.84549479328286085344864962717e-1;
        a[4][3] = 9.24834003261792003115737966543e-1;
        a[5][0] = 3.7037037037037037037037037037e-2;
        a[5][3] = 1.70828608729473871279604482173e-1;
        a[5][4] = 1.25467687566822425016691814123e-1;
        a[6][0] = 3.7109375e-2;
        a[6][3] = 1.70252211019544039314978060272e-1;
        a[6][4] = 6.02165389804559606850219397283e-2;
        a[6][5] = -1.7578125e-2;
        a[7][0] = 3.70920001185047927108779319836e-2;
        a[7][3] = 1.70383925712239993810214054705e-1;
        a[7][4] = 1.07262030446373284651809199168e-1;
        a[7][5] = -1.53194377486244017527936158236e-2;
        a[7][6] = 8.27378916381402288758473766002e-3;
        a[8][0] = 6.24110958716075717114429577812e-1;
        a[8][3] = -3.36089262944694129406857109825e0;
        a[8][4] = -8.68219346841726006818189891453e-1;
        a[8][5] = 2.75920996994467083049415600797e1;
        a[8][6] = 2.01540675504778934086186788979e1;
        a[8][7] = -4.34898841810699588477366255144e1;
        a[9][0] = 4.77662536438264365890433908527e-1;
        a[9][3] = -2.48811461997166764192642586468e0;
        a[9][4] = -5.90290826836842996371446475743e-1;
        a[9][5] = 2.12300514481811942347288949897e1;
        a[9][6] = 1.52792336328824235832596922938e1;
        a[9][7] = -3.32882109689848629194453265587e1;
        a[9][8] = -2.03312017085086261358222928593e-2;
        a[10][0] = -9.3714243008598732571704021658e-1;
        a[10][3] = 5.18637242884406370830023853209e0;
        a[10][4] = 1.09143734899672957818500254654e0;
        a[10][5] = -8.14978701074692612513997267357e0;
        a[10][6] = -1.85200656599969598641566180701e1;
        a[10][7] = 2.27394870993505042818970056734e1;
        a[10][8] = 2.49360555267965238987089396762e0;
        a[10][9] = -3.0467644718982195003823669022e0;
        a[11][0] = 2.27331014751653820792359768449e0;
        a[11][3] = -1.05344954667372501984066689879e1;
        a[11][4] = -2.00087205822486249909675718444e0;
        a[11][5] = -1.79589318631187989172765950534e1;
        a[11][6] = 2.79488845294199600508499808837e1;
        a[11][7] = -2.85899827713502369474065508674e0;
        a[11][8] = -8.87285693353062954433549289258e0;
        a[11][9] = 1.23605671757943030647266201528e1;
        a[11][10] = 6.43392746015763530355970484046e-1;
        // FSAL stage f(t + h, x1).
        let mut j = 0;
        while j < STAGES {
            a[12][j] = B[j];
            j += 1;
        }
        // Dense-output stages 14, 15, 16.
        a[13][0] = 5.61675022830479523392909219681e-2;
        a[13][6] = 2.53500210216624811088794765333e-1;
        a[13][7] = -2.46239037470802489917441475441e-1;
        a[13][8] = -1.24191423263816360469010140626e-1;
        a[13][9] = 1.5329179827876569731206322685e-1;
        a[13][10] = 8.20105229563468988491666602057e-3;
        a[13][11] = 7.56789766054569976138603589584e-3;
        a[13][12] = -8.298e-3;
        a[14][0] = 3.18346481635021405060768473261e-2;
        a[14][5] = 2.83009096723667755288322961402e-2;
        a[14][6] = 5.35419883074385676223797384372e-2;
        a[14][7] = -5.49237485713909884646569340306e-2;
        a[14][10] = -1.08347328697249322858509316994e-4;
        a[14][11] = 3.82571090835658412954920192323e-4;
        a[14][12] = -3.40465008687404560802977114492e-4;
        a[14][13] = 1.41312443674632500278074618366e-1;
        a[15][0] = -4.28896301583791923408573538692e-1;
        a[15][5] = -4.69762141536116384314449447206e0;
        a[15][6] = 7.68342119606259904184240953878e0;
        a[15][7] = 4.06898981839711007970213554331e0;
        a[15][8] = 3.56727187455281109270669543021e-1;
        a[15][12] = -1.39902416515901462129418009734e-3;
        a[15][13] = 2.9475147891527723389556272149e0;
        a[15][14] = -9.15095847217987001081870187138e0;
        a
    };

    /// Dense-output weights `d_mj` for `r4..r7` (rows), stage `j` (columns; stages 2..5 unused).
    pub(super) const D: [[f64; ALL]; 4] = [
        [
            -0.84289382761090128651353491142e+01,
            0.0,
            0.0,
            0.0,
            0.0,
            0.56671495351937776962531783590e+00,
            -0.30689499459498916912797304727e+01,
            0.23846676565120698287728149680e+01,
            0.21170345824450282767155149946e+01,
            -0.87139158377797299206789907490e+00,
            0.22404374302607882758541771650e+01,
            0.63157877876946881815570249290e+00,
            -0.88990336451333310820698117400e-01,
            0.18148505520854727256656404962e+02,
            -0.91946323924783554000451984436e+01,
            -0.44360363875948939664310572000e+01,
        ],
        [
            0.10427508642579134603413151009e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            0.24228349177525818288430175319e+03,
            0.16520045171727028198505394887e+03,
            -0.37454675472269020279518312152e+03,
            -0.22113666853125306036270938578e+02,
            0.77334326684722638389603898808e+01,
            -0.30674084731089398182061213626e+02,
            -0.93321305264302278729567221706e+01,
            0.15697238121770843886131091075e+02,
            -0.31139403219565177677282850411e+02,
            -0.93529243588444783865713862664e+01,
            0.35816841486394083752465898540e+02,
        ],
        [
            0.19985053242002433820987653617e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.38703730874935176555105901742e+03,
            -0.18917813819516756882830838328e+03,
            0.52780815920542364900561016686e+03,
            -0.11573902539959630126141871134e+02,
            0.68812326946963000169666922661e+01,
            -0.10006050966910838403183860980e+01,
            0.77771377980534432092869265740e+00,
            -0.27782057523535084065932004339e+01,
            -0.60196695231264120758267380846e+02,
            0.84320405506677161018159903784e+02,
            0.11992291136182789328035130030e+02,
        ],
        [
            -0.25693933462703749003312586129e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.15418974869023643374053993627e+03,
            -0.23152937917604549567536039109e+03,
            0.35763911791061412378285349910e+03,
            0.93405324183624310003907691704e+02,
            -0.37458323136451633156875139351e+02,
            0.10409964950896230045147246184e+03,
            0.29840293426660503123344363579e+02,
            -0.43533456590011143754432175058e+02,
            0.96324553959188282948394950600e+02,
            -0.39177261675615439165231486172e+02,
            -0.14972683625798562581422125276e+03,
        ],
    ];
}

use super::tableau::{LastStep, combine, norm_pair, stage, unrolled, weighted_sum};
use coef::{A, B, BHH1, BHH2, BHH3, C, D, ER};

/// Dormand-Prince 8(5,3) exactly as in Hairer's DOP853 (Hairer, Norsett & Wanner, *Solving
/// ODEs I*, II.10): 12 stages of order 8, FSAL, the combined 5th/3rd-order error estimator
/// `err = n5^2 / sqrt(n5^2 + 0.01 n3^2)` (behaves like `h^8`, controller exponent 8), and the
/// dense output of order 7 with three extra stages computed lazily in
/// [`Method::prepare_dense`]. Stiffness estimate: `h ||f(t + h, x1) - k_12|| / ||x1 - Y_12||`
/// (both at `c = 1`, as in DOP853). Linearly stable for real `h lambda` in `[-6.3937, 0]`
/// ([`Dop853::STABILITY_BOUNDARY`]).
///
/// A step costs 12 right-hand-side evaluations (11 stages plus `f(t + h, x1)`), the dense
/// output 3 more. All storage is inline.
#[derive(Debug, Clone)]
pub struct Dop853<const N: usize> {
    /// Stages 1..12, `f(t + h, x1)`, and the dense-output stages 14..16.
    k: [[f64; N]; ALL],
    /// Interpolation coefficients `r0..r7`.
    r: [[f64; N]; 8],
    /// The last attempted step.
    last: LastStep<N>,
}

impl<const N: usize> Dop853<N> {
    /// Real stability interval boundary: the step is linearly stable on `x' = lambda x` for real
    /// `h lambda` in `[-STABILITY_BOUNDARY, 0]`.
    pub const STABILITY_BOUNDARY: f64 = STABILITY_BOUNDARY;

    /// A fresh method with zeroed counters.
    pub fn new() -> Self {
        Self {
            k: [[0.0; N]; ALL],
            r: [[0.0; N]; 8],
            last: LastStep::new(),
        }
    }

    /// Fills `r` from the stored stages (all sixteen must be present).
    fn build_dense(&mut self) {
        let h = self.last.h;
        for n in 0..N {
            let d = self.last.x1[n] - self.last.x0[n];
            let bspl = h * self.k[0][n] - d;
            self.r[0][n] = self.last.x0[n];
            self.r[1][n] = d;
            self.r[2][n] = bspl;
            self.r[3][n] = d - h * self.k[12][n] - bspl;
        }
        for m in 0..4 {
            let s = weighted_sum(&D[m], &self.k);
            for n in 0..N {
                self.r[4 + m][n] = h * s[n];
            }
        }
        self.last.dense_ready = true;
    }
}

impl<const N: usize> Dop853<N> {
    /// Component `n` of `CONTD8` at `theta` (the cubic Hermite interpolant before the dense
    /// stages exist).
    #[inline]
    fn contd8(&self, theta: f64, n: usize) -> f64 {
        let (s, s1) = (theta, 1.0 - theta);
        if self.last.dense_ready {
            let r = &self.r;
            let par = r[4][n] + s * (r[5][n] + s1 * (r[6][n] + s * r[7][n]));
            r[0][n] + s * (r[1][n] + s1 * (r[2][n] + s * (r[3][n] + s1 * par)))
        } else {
            self.last.hermite(theta, n, self.k[0][n], self.k[12][n])
        }
    }
}

impl<const N: usize> Default for Dop853<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Method<N> for Dop853<N> {
    fn name(&self) -> &'static str {
        "dop853"
    }

    fn error_exponent(&self) -> f64 {
        8.0
    }

    fn attempt<S: System<N>>(&mut self, sys: &S, at: &StepRequest<'_, N>) -> AttemptResult<N> {
        let StepRequest { t, x, fx, h, tol } = *at;
        self.last.begin(t, x, h);
        self.k[0] = *fx;
        let mut y12 = *x;
        unrolled!(i in [1 2 3 4 5 6 7 8 9 10 11] {
            let y = stage(sys, (t, C[i], h), x, &A[i][..i], &mut self.k[..=i]);
            if i == STAGES - 1 {
                y12 = y;
            }
        });
        self.last.evals.rhs += (STAGES - 1) as u64;
        let x1 = combine(x, h, &B, &self.k[..STAGES]);
        let mut e5 = weighted_sum(&ER, &self.k[..STAGES]);
        let mut e3 = [0.0; N];
        for n in 0..N {
            e5[n] *= h;
            e3[n] = x1[n]
                - x[n]
                - h * (BHH1 * self.k[0][n] + BHH2 * self.k[8][n] + BHH3 * self.k[11][n]);
        }
        let mut f1 = [0.0; N];
        sys.rhs(t + h, &x1, &mut f1);
        self.last.evals.rhs += 1;
        self.k[12] = f1;
        let [n5, n3] = norm_pair(tol, (&e5, &e3), x, &x1);
        let deno = n5 * n5 + 0.01 * n3 * n3;
        let error = if deno > 0.0 {
            n5 * n5 / deno.sqrt()
        } else {
            0.0
        };
        let stiff = (&f1, &self.k[11]);
        self.last
            .finish(x1, f1, error, n3.is_finite(), stiff, (&x1, &y12))
    }

    fn prepare_dense<S: System<N>>(&mut self, sys: &S) {
        if !self.last.needs_dense() {
            return;
        }
        let (t0, h) = (self.last.t0, self.last.h);
        unrolled!(i in [13 14 15] {
            stage(sys, (t0, C[i], h), &self.last.x0, &A[i][..i], &mut self.k[..=i]);
        });
        self.last.evals.rhs += 3;
        self.build_dense();
    }

    /// DOP853's `CONTD8`; before [`Method::prepare_dense`] (a driver bug, caught by a debug
    /// assertion) it falls back to the cubic Hermite interpolant of `x0, f0, x1, f1`.
    fn dense(&self, theta: f64, out: &mut [f64; N]) {
        if let Some(end) = self.last.endpoint(theta) {
            *out = *end;
            return;
        }
        debug_assert!(self.last.dense_ready, "Dop853::dense before prepare_dense");
        for (n, v) in out.iter_mut().enumerate() {
            *v = self.contd8(theta, n);
        }
    }

    fn dense_component(&self, theta: f64, k: usize) -> f64 {
        if let Some(end) = self.last.endpoint(theta) {
            return end[k];
        }
        debug_assert!(self.last.dense_ready, "Dop853::dense before prepare_dense");
        self.contd8(theta, k)
    }

    fn dense_order(&self) -> usize {
        7
    }

    fn stiffness_estimate(&self) -> Option<f64> {
        self.last.stiffness
    }

    fn reset(&mut self) {
        self.last.reset();
    }

    fn family(&self) -> Family {
        Family::Explicit
    }

    fn evaluations(&self) -> Evaluations {
        self.last.evals
    }
}

#[cfg(test)]
mod tests {
    use super::super::problems::*;
    use super::super::verner65::butcher::Trees;
    use super::*;
    use crate::Tolerances;
    use crate::method::AttemptFailure;

    /// Logistic equation `x' = x (1 - x)`, `x = 1 / (1 + e^-t)`.
    struct Logistic;
    impl System<1> for Logistic {
        fn rhs(&self, _t: f64, x: &[f64; 1], dx: &mut [f64; 1]) {
            dx[0] = x[0] * (1.0 - x[0]);
        }
    }
    fn logistic_exact(t: f64) -> [f64; 1] {
        [1.0 / (1.0 + (-t).exp())]
    }

    #[test]
    fn row_sums_equal_abscissae() {
        assert_row_sums(&A, &C);
    }

    #[test]
    fn order_conditions() {
        let tr = Trees::up_to(9);
        let phi = tr.phi(&tableau(&A, STAGES));
        for n in 1..=8 {
            let r = tr.residual(&phi, &B, 1.0, n);
            assert!(r < 1e-12, "b, trees of order {n}: residual {r}");
        }
        assert!(tr.residual(&phi, &B, 1.0, 9) > 1e-7, "b is not of order 9");
        let b5: Vec<f64> = (0..STAGES).map(|j| B[j] - ER[j]).collect();
        for n in 1..=5 {
            let r = tr.residual(&phi, &b5, 1.0, n);
            assert!(r < 1e-12, "b^ (order 5), trees of order {n}: residual {r}");
        }
        assert!(tr.residual(&phi, &b5, 1.0, 6) > 1e-6);
        let mut b3 = vec![0.0; STAGES];
        b3[0] = BHH1;
        b3[8] = BHH2;
        b3[11] = BHH3;
        for n in 1..=3 {
            let r = tr.residual(&phi, &b3, 1.0, n);
            assert!(r < 1e-14, "bhh (order 3), trees of order {n}: residual {r}");
        }
        assert!(tr.residual(&phi, &b3, 1.0, 4) > 1e-4);
    }

    /// `b_j(theta)` read off the implementation: `h = 1`, `x0 = 0`, stage `j` the unit vector.
    fn dense_weights(theta: f64) -> [f64; ALL] {
        let mut m = Dop853::<ALL>::new();
        m.last.unit_step(&B);
        m.k = unit_stages();
        m.build_dense();
        dense_at(&m, theta)
    }

    #[test]
    fn continuous_order_conditions() {
        let tr = Trees::up_to(8);
        let phi = tr.phi(&tableau(&A, ALL));
        for j in 0..=10 {
            let theta = j as f64 / 10.0;
            let b = dense_weights(theta);
            for n in 1..=7 {
                let r = tr.residual(&phi, &b, theta, n);
                assert!(r < 1e-11, "theta {theta}, trees of order {n}: residual {r}");
            }
        }
        assert!(tr.residual(&phi, &dense_weights(0.5), 0.5, 8) > 1e-8);
    }

    /// Global errors of an order-8 method reach rounding level after a few dozen steps, so the
    /// step counts are chosen per problem to sit in the asymptotic range above it.
    #[test]
    fn global_order_eight() {
        let cases = [
            (
                "rotation",
                global_order(Dop853::new, &Rotation, rotation_exact, 10.0, 10),
            ),
            (
                "kepler",
                global_order(Dop853::new, &Kepler, kepler_exact, 10.0, 40),
            ),
            (
                "logistic",
                global_order(Dop853::new, &Logistic, logistic_exact, 4.0, 4),
            ),
        ];
        for (name, p) in cases {
            eprintln!("dop853 {name}: global order {p:.3}");
            assert!((p - 8.0).abs() < 0.3, "{name}: measured global order {p}");
        }
    }

    /// Orders from halving `h` in one step from the exact state: the combined estimate and the
    /// maximum dense-output error over the step both scale like `h^8`. (The `O(h^9)` local error
    /// of `x1` itself drops to rounding level before it is asymptotic, so it is not measured.)
    #[test]
    fn orders_of_estimate_and_dense_output() {
        fn check<const N: usize, S: System<N>>(
            name: &str,
            sys: &S,
            exact: fn(f64) -> [f64; N],
            h: f64,
            estimate: bool,
            dense: bool,
        ) {
            let (_, e1, d1) = local(Dop853::new(), sys, exact, 0.3, h);
            let (_, e2, d2) = local(Dop853::new(), sys, exact, 0.3, h / 2.0);
            let (pe, pd) = (order(e1, e2), order(d1, d2));
            eprintln!("dop853 {name}, h {h}: estimate {pe:.3}, dense {pd:.3}");
            if estimate {
                assert!((pe - 8.0).abs() < 0.3, "{name}: estimate order {pe}");
            }
            if dense {
                assert!((pd - 8.0).abs() < 0.3, "{name}: dense order {pd}");
            }
        }
        check("kepler", &Kepler, kepler_exact, 0.25, true, true);
        check("rotation", &Rotation, rotation_exact, 0.5, true, true);
        // Estimate only: the dense error of this problem is at rounding level for h = 0.25.
        check("logistic", &Logistic, logistic_exact, 0.5, true, false);
        // Dense only: for this scalar problem the h^6 term of e5 nearly vanishes, so the estimate
        // is pre-asymptotic at these step sizes.
        check("riccati", &Riccati, riccati_exact, 0.5, false, true);
    }

    #[test]
    fn stiffness_estimate_is_h_lambda() {
        let lambda = -1000.0;
        let sys = Linear(lambda);
        let tol = Tolerances::default();
        // x1 - Y_12 is a difference of two accurate approximations; rounding limits the
        // relative accuracy of the quotient to about eps / |x1 - Y_12|.
        for h in [1e-3, 3e-3, 6e-3] {
            let mut m = Dop853::<1>::new();
            m.attempt(&sys, &StepRequest::new(0.0, &[1.0], &[lambda], h, &tol))
                .unwrap();
            let est = m.stiffness_estimate().unwrap();
            assert!(
                (est - h * lambda.abs()).abs() < 1e-6 * h * lambda.abs(),
                "h {h}: {est}"
            );
        }
    }

    #[test]
    fn stability_boundary() {
        let beta = Dop853::<1>::STABILITY_BOUNDARY;
        assert!((stability_function(Dop853::new(), -beta).abs() - 1.0).abs() < 1e-12);
        assert!(stability_function(Dop853::new(), -beta * (1.0 + 1e-6)).abs() > 1.0);
        for j in 1..1000 {
            let z = -beta * j as f64 / 1000.0;
            assert!(
                stability_function(Dop853::new(), z).abs() < 1.0,
                "|R({z})| >= 1"
            );
        }
    }

    #[test]
    fn non_finite_is_reported() {
        let mut m = Dop853::<1>::new();
        let r = m.attempt(
            &Blowup,
            &StepRequest::new(0.0, &[1.0], &[1.0], 2.0, &Tolerances::default()),
        );
        assert_eq!(r.unwrap_err(), AttemptFailure::NonFinite);
    }

    #[test]
    fn evaluation_counts_and_idempotent_dense() {
        let mut m = Dop853::<2>::default();
        let tol = Tolerances::default();
        let x = rotation_exact(0.0);
        let mut fx = [0.0; 2];
        Rotation.rhs(0.0, &x, &mut fx);
        let a = m
            .attempt(&Rotation, &StepRequest::new(0.0, &x, &fx, 0.1, &tol))
            .unwrap();
        assert_eq!(m.evaluations().rhs, 12);
        m.prepare_dense(&Rotation);
        m.prepare_dense(&Rotation);
        assert_eq!(m.evaluations().rhs, 15);
        let mut u = [0.0; 2];
        m.dense(0.0, &mut u);
        assert_eq!(u, x);
        m.dense(1.0, &mut u);
        assert_eq!(u, a.x1);
    }
}
