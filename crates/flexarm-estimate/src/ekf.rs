//! The extended Kalman filter on the non-linear m-mode model.

use crate::kalman::{filter_gain, joseph};
use crate::{EstimateError, Estimator, Kalman, Measurement, SampledModel};
use flexarm_dynamics::{FlexibleArm, Plant};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use num_dual::{Derivative, Dual64, DualSVec64};

/// h·ω_max of one RK4 step of the prediction: at 0.2 the step's relative error in the fastest
/// mode is about (hω)⁵/120 ≈ 3·10⁻⁶, far below any sensor's noise, and the paper's arm with
/// two modes at 1 ms needs one step per sample (ω_max T_s ≈ 0.09).
const MAX_STEP_OMEGA: f64 = 0.2;

/// The extended Kalman filter (Jazwinski, *Stochastic Processes and Filtering Theory*, 1970,
/// ch. 8; Simon, *Optimal State Estimation*, 2006, §13.2) on the controller's non-linear m-mode
/// model ẋ = f(x, u) of [`FlexibleArm`]:
///
/// - prediction: x̂⁻_k = F(x̂_{k−1}, u_{k−1}), the model integrated over one sample with the
///   held torque (classical RK4 in equal substeps with h·ω_max ≤ 0.2, ω_max the model's fastest
///   mode), and P⁻_k = A P_{k−1} Aᵀ + σ_w² g gᵀ with A = ∂F/∂x and g = ∂F/∂u at
///   (x̂_{k−1}, u_{k−1}): the Jacobian of that one-sample map, exact, by forward-mode dual
///   numbers through the same RK4 steps (one pass per direction; the model is generic over
///   the scalar);
/// - update with the readings present (a NaN reading is skipped): H = ∂h/∂x at x̂⁻_k (dual
///   numbers through [`Measurement::read`]; only the accelerometer is not linear),
///   S = H P⁻ Hᵀ + R, K = P⁻ Hᵀ S⁻¹, x̂_k = x̂⁻_k + K (y_k − h(x̂⁻_k, u_{k−1})),
///   P_k = (I − KH) P⁻ (I − KH)ᵀ + K R Kᵀ (Joseph's form, which keeps P symmetric and
///   positive).
///
/// The first sample starts from the initial estimate of [`Estimator::reset`] with the
/// steady-state covariance of the linear filter ([`Kalman::prior_covariance`]). For the
/// two-mode arm (n = 6) the update runs in fixed-size matrices and processes the readings one
/// at a time, each with its innovation linearized at x̂⁻_k (R is diagonal, so x̂_k and P_k are
/// the batch update's above), and the prediction's Jacobian takes one pass of a 6-slot vector
/// dual (the column of θ is e₀: the horizontal arm's dynamics do not depend on θ).
///
/// ```
/// use flexarm_dynamics::{Arm, FlexibleArm};
/// use flexarm_estimate::{Ekf, Estimator, Measurement};
/// let arm = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989()?)?;
/// let sensors = [Measurement::encoder(Some(4096)), Measurement::strain(0.1).noise_std(1e-4)];
/// let mut ekf = Ekf::new(&arm, &sensors, 1e-3, 0.1)?;
/// ekf.reset(&[0.0; 6]);
/// let x_hat = ekf.update(&[0.0, 0.0], 0.0).to_vec();
/// assert!(x_hat.iter().all(|v| v.abs() < 1e-12));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Ekf {
    arm: FlexibleArm<f64>,
    dual: FlexibleArm<Dual64>,
    /// The model in a vector dual of n slots for the arm of two modes (the paper's), whose
    /// one-sample Jacobian then takes one pass instead of n + 1: a slot for each state but θ
    /// (the horizontal arm's dynamics do not depend on θ, so ∂F/∂θ = e₀; checked at
    /// construction) and one for u.
    one_pass: Option<FlexibleArm<DualSVec64<6>>>,
    measurements: Vec<Measurement>,
    sample_time: f64,
    substeps: usize,
    process_noise: f64,
    r: DVector<f64>,
    /// ∂h/∂x of the readings that are linear in x (all but the accelerometer's): constant.
    rows: Vec<Option<DVector<f64>>>,
    p0: DMatrix<f64>,
    p: DMatrix<f64>,
    x: DVector<f64>,
    started: bool,
}

impl Ekf {
    /// The filter of `arm` (the controller's model) reading `measurements` every
    /// `sample_time` (s) under a torque disturbance σ_w = `process_noise`.
    ///
    /// # Errors
    /// Those of [`SampledModel::new`] and [`Kalman::new`] (its steady-state covariance is the
    /// initial one).
    pub fn new(
        arm: &FlexibleArm<f64>,
        measurements: &[Measurement],
        sample_time: f64,
        process_noise: f64,
    ) -> Result<Self, EstimateError> {
        let linear = Kalman::new(
            SampledModel::new(arm, measurements, sample_time)?,
            process_noise,
        )?;
        let p0 = linear.prior_covariance().clone();
        // The rows of the readings linear in x are those of the linear model, exactly.
        let rows = measurements
            .iter()
            .enumerate()
            .map(|(i, m)| m.is_linear().then(|| linear.model().c.row(i).transpose()))
            .collect();
        let substeps =
            ((arm.fastest_mode_frequency() * sample_time / MAX_STEP_OMEGA).ceil() as usize).max(1);
        let n = arm.state_dim();
        let dual = arm.map(Dual64::from);
        Ok(Self {
            arm: arm.clone(),
            dual,
            one_pass: (n == 6 && ignores_theta(arm)).then(|| arm.map(DualSVec64::<6>::from_re)),
            measurements: measurements.to_vec(),
            sample_time,
            substeps,
            process_noise,
            r: DVector::from_iterator(
                measurements.len(),
                measurements.iter().map(Measurement::variance),
            ),
            rows,
            p: p0.clone(),
            p0,
            x: DVector::zeros(n),
            started: false,
        })
    }

    /// The a-posteriori covariance P_k of the last update.
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// RK4 substeps per sample of the prediction.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// One sample of the model from `x` under the held torque `u`, in any scalar, with the
    /// stage buffers `k` (four of n entries) and `tmp` (n).
    fn step<T: flexarm_dynamics::Scalar>(
        plant: &FlexibleArm<T>,
        x: &mut [T],
        (u, h, substeps): (T, T, usize),
        k: &mut [&mut [T]; 4],
        tmp: &mut [T],
    ) {
        let n = x.len();
        let two = T::one() + T::one();
        let six = two * (two + T::one());
        let t = T::zero();
        // Once per call: a division of dual numbers is costly, and its value is the same.
        let (half, sixth) = (h / two, h / six);
        for _ in 0..substeps {
            plant.rhs(t, x, u, k[0]);
            for i in 0..n {
                tmp[i] = x[i] + half * k[0][i];
            }
            plant.rhs(t, tmp, u, k[1]);
            for i in 0..n {
                tmp[i] = x[i] + half * k[1][i];
            }
            plant.rhs(t, tmp, u, k[2]);
            for i in 0..n {
                tmp[i] = x[i] + h * k[2][i];
            }
            plant.rhs(t, tmp, u, k[3]);
            for i in 0..n {
                x[i] += sixth * (k[0][i] + two * (k[1][i] + k[2][i]) + k[3][i]);
            }
        }
    }

    /// The one-sample map F(x, u) of the prediction (the model integrated over T_s from `x`
    /// under the held torque `u`) and its Jacobians A = ∂F/∂x (n × n) and g = ∂F/∂u, exact
    /// for the RK4 steps taken (one dual pass per direction).
    ///
    /// # Panics
    /// If `x` does not have the model's 2m + 2 entries.
    #[track_caller]
    pub fn transition(
        &self,
        x: &DVector<f64>,
        u: f64,
    ) -> (DVector<f64>, DMatrix<f64>, DVector<f64>) {
        let n = x.len();
        if let (Some(model), 6) = (&self.one_pass, n) {
            let (value, a, g) = Self::transition_in_one_pass(
                model,
                &SVector::<f64, 6>::from_column_slice(x.as_slice()),
                u,
                self.sample_time,
                self.substeps,
            );
            return (
                DVector::from_column_slice(value.as_slice()),
                DMatrix::from_column_slice(6, 6, a.as_slice()),
                DVector::from_column_slice(g.as_slice()),
            );
        }
        let h = Dual64::from(self.sample_time / self.substeps as f64);
        let mut a = DMatrix::zeros(n, n);
        let mut g = DVector::zeros(n);
        let mut value = DVector::zeros(n);
        let zero = Dual64::from(0.0);
        let mut stages = vec![zero; 4 * n];
        let mut tmp = vec![zero; n];
        let mut xd = vec![zero; n];
        for j in 0..=n {
            for (d, &v) in xd.iter_mut().zip(x.iter()) {
                *d = Dual64::from(v);
            }
            let mut ud = Dual64::from(u);
            if j < n {
                xd[j].eps = 1.0;
            } else {
                ud.eps = 1.0;
            }
            let (k0, rest) = stages.split_at_mut(n);
            let (k1, rest) = rest.split_at_mut(n);
            let (k2, k3) = rest.split_at_mut(n);
            Self::step(
                &self.dual,
                &mut xd,
                (ud, h, self.substeps),
                &mut [k0, k1, k2, k3],
                &mut tmp,
            );
            for i in 0..n {
                if j < n {
                    a[(i, j)] = xd[i].eps;
                } else {
                    g[i] = xd[i].eps;
                }
                value[i] = xd[i].re;
            }
        }
        (value, a, g)
    }

    /// [`Ekf::transition`] for the two-mode arm (n = 6): every direction in one RK4 pass of a
    /// vector dual of 6 slots (slot j − 1 seeds x_j for j = 1 … 5, slot 5 seeds u), on the
    /// stack; the column of θ is e₀, exactly, for a model whose dynamics ignore θ
    /// ([`ignores_theta`]). The same numbers as the pass per direction (each slot's derivative
    /// is computed as alone).
    fn transition_in_one_pass(
        model: &FlexibleArm<DualSVec64<6>>,
        x: &SVector<f64, 6>,
        u: f64,
        sample_time: f64,
        substeps: usize,
    ) -> (SVector<f64, 6>, SMatrix<f64, 6, 6>, SVector<f64, 6>) {
        let seed = |j: usize| {
            let mut eps = SVector::<f64, 6>::zeros();
            eps[j] = 1.0;
            Derivative::some(eps)
        };
        let mut xd: [DualSVec64<6>; 6] = std::array::from_fn(|j| {
            if j == 0 {
                DualSVec64::from_re(x[0])
            } else {
                DualSVec64::new(x[j], seed(j - 1))
            }
        });
        let ud = DualSVec64::new(u, seed(5));
        let zero = DualSVec64::<6>::from_re(0.0);
        let mut k = [[zero; 6]; 4];
        let mut tmp = [zero; 6];
        let h = DualSVec64::<6>::from_re(sample_time / substeps as f64);
        let [k0, k1, k2, k3] = &mut k;
        Self::step(
            model,
            &mut xd,
            (ud, h, substeps),
            &mut [k0, k1, k2, k3],
            &mut tmp,
        );
        let mut a = SMatrix::<f64, 6, 6>::zeros();
        let mut g = SVector::<f64, 6>::zeros();
        let mut value = SVector::<f64, 6>::zeros();
        a[(0, 0)] = 1.0;
        for i in 0..6 {
            let e = xd[i].eps.unwrap_generic(nalgebra::Const::<6>, nalgebra::U1);
            for j in 1..6 {
                a[(i, j)] = e[j - 1];
            }
            g[i] = e[5];
            value[i] = xd[i].re;
        }
        (value, a, g)
    }

    /// ∂h/∂x of reading `i` at `x` under u_{k−1} = `u_prev` and its innovation y_i − h(x): the
    /// constant row of a reading linear in x (no mode shape evaluated per sample), or, for the
    /// accelerometer, the value from the f64 model and its row by one dual pass per state
    /// (exact).
    fn reading_row(&self, i: usize, x: &[f64], y: f64, u_prev: f64) -> (DVector<f64>, f64) {
        if let Some(row) = &self.rows[i] {
            let value: f64 = row.iter().zip(x).map(|(r, v)| r * v).sum();
            return (row.clone(), y - value);
        }
        let meas = self.measurements[i];
        let value = meas
            .read(&self.arm, x, u_prev)
            .expect("a reading that is not linear (the accelerometer's) evaluates no mode shape");
        let n = x.len();
        let mut row = DVector::zeros(n);
        let mut xd: Vec<Dual64> = x.iter().map(|&v| Dual64::from(v)).collect();
        for j in 0..n {
            if j > 0 {
                xd[j - 1].eps = 0.0;
            }
            xd[j].eps = 1.0;
            row[j] = meas
                .read(&self.dual, &xd, Dual64::from(u_prev))
                .expect(
                    "a reading that is not linear (the accelerometer's) evaluates no mode shape",
                )
                .eps;
        }
        (row, y - value)
    }

    /// [`Estimator::update`] of the two-mode arm in fixed-size (stack) matrices: the prediction
    /// of [`Ekf::transition_in_one_pass`], then the readings present processed one at a time
    /// (R is diagonal, so the scalar updates, each with its innovation linearized at the prior,
    /// x̂ and P equal the batch update's): with h the reading's row, ν = y − h(x̂⁻) − h (x̂ − x̂⁻),
    /// s = h P hᵀ + r, K = P hᵀ / s, x̂ += K ν, P = (I − K h) P (I − K h)ᵀ + r K Kᵀ (expanded,
    /// in O(n²)).
    fn update_two_modes(&mut self, y: &[f64], u_prev: f64) {
        let Some(model) = &self.one_pass else {
            return;
        };
        let mut p = SMatrix::<f64, 6, 6>::from_column_slice(self.p.as_slice());
        let mut x = SVector::<f64, 6>::from_column_slice(self.x.as_slice());
        if self.started {
            let (next, a, g) =
                Self::transition_in_one_pass(model, &x, u_prev, self.sample_time, self.substeps);
            // A P Aᵀ + σ_w² g gᵀ, its upper triangle from A P and mirrored (exactly symmetric).
            let ap = a * p;
            let w2 = self.process_noise * self.process_noise;
            for c in 0..6 {
                for r in 0..=c {
                    let e = ap.row(r).dot(&a.row(c)) + w2 * g[r] * g[c];
                    p[(r, c)] = e;
                    p[(c, r)] = e;
                }
            }
            x = next;
        }
        self.started = true;
        let prior = x;
        for i in (0..y.len()).filter(|&i| !y[i].is_nan()) {
            let (h, innovation) = match &self.rows[i] {
                Some(row) => {
                    let h = SVector::<f64, 6>::from_column_slice(row.as_slice());
                    (h, y[i] - h.dot(&prior))
                }
                None => {
                    let (row, nu) = self.reading_row(i, prior.as_slice(), y[i], u_prev);
                    (SVector::<f64, 6>::from_column_slice(row.as_slice()), nu)
                }
            };
            let nu = innovation - h.dot(&(x - prior));
            let ph = p * h;
            let s = h.dot(&ph) + self.r[i];
            let k = ph / s;
            x += k * nu;
            // Joseph's form (I − K h) P (I − K h)ᵀ + r K Kᵀ, expanded (an identity for any
            // gain K): P − K vᵀ − v Kᵀ + s K Kᵀ with v = P hᵀ, in O(n²), the upper triangle
            // mirrored so that P stays exactly symmetric.
            for c in 0..6 {
                for r in 0..=c {
                    let e = p[(r, c)] - k[r] * ph[c] - ph[r] * k[c] + s * k[r] * k[c];
                    p[(r, c)] = e;
                    p[(c, r)] = e;
                }
            }
        }
        self.p.copy_from_slice(p.as_slice());
        self.x.copy_from_slice(x.as_slice());
    }
}

/// Whether `arm`'s right-hand side does not depend on θ (the arm in a horizontal plane, the
/// paper's: no gravity), checked on a state away from rest: then the one-sample map commutes
/// with a shift of θ, F(x + c e₀) = F(x) + c e₀, and its Jacobian's column of θ is e₀.
fn ignores_theta(arm: &FlexibleArm<f64>) -> bool {
    let n = arm.state_dim();
    let x: Vec<f64> = (0..n).map(|i| 0.01 * (i as f64 + 1.0)).collect();
    let mut shifted = x.clone();
    shifted[0] += 1.0;
    let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
    arm.rhs(0.0, &x, 0.7, &mut a);
    arm.rhs(0.0, &shifted, 0.7, &mut b);
    a == b
}

impl Estimator for Ekf {
    /// # Panics
    /// If `y` does not have one entry per measurement (never on a numerical failure: the
    /// readings evaluated per sample evaluate no mode shape, and S ⪰ R ≻ 0).
    #[track_caller]
    fn update(&mut self, y: &[f64], u_prev: f64) -> &[f64] {
        let p_count = self.measurements.len();
        assert_eq!(
            y.len(),
            p_count,
            "Ekf::update: {} measurements given, the filter has {p_count}",
            y.len()
        );
        let n = self.x.len();
        if self.one_pass.is_some() && n == 6 {
            self.update_two_modes(y, u_prev);
            return self.x.as_slice();
        }
        if self.started {
            let (x, a, g) = self.transition(&self.x, u_prev);
            let q = &g * g.transpose() * (self.process_noise * self.process_noise);
            self.p = &a * &self.p * a.transpose() + q;
            self.x = x;
        }
        self.started = true;
        // The rows read at this sample, their innovations and H.
        let present: Vec<usize> = (0..p_count).filter(|&i| !y[i].is_nan()).collect();
        if present.is_empty() {
            return self.x.as_slice();
        }
        let mut hm = DMatrix::zeros(present.len(), n);
        let mut innovation = DVector::zeros(present.len());
        for (r, &i) in present.iter().enumerate() {
            let (row, nu) = self.reading_row(i, self.x.as_slice(), y[i], u_prev);
            innovation[r] = nu;
            hm.row_mut(r).copy_from(&row.transpose());
        }
        let r = DMatrix::from_diagonal(&DVector::from_iterator(
            present.len(),
            present.iter().map(|&i| self.r[i]),
        ));
        // S = H P Hᵀ + R ⪰ R ≻ 0 (Kalman::new refuses a singular R): the solve succeeds.
        let gain = filter_gain(&hm, &self.p, &r).expect("H P Hᵀ + R is positive definite");
        self.x += &gain * innovation;
        self.p = joseph(&self.p, &gain, &hm, &r);
        self.x.as_slice()
    }

    fn reset(&mut self, x0: &[f64]) {
        self.x.copy_from_slice(x0);
        self.p.copy_from(&self.p0);
        self.started = false;
    }
}
