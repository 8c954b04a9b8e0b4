//! Inversion-based laws of §3 and §4 of the paper: joint inversion (closed and open loop) and
//! inversion for a point along the link.

use crate::controller::Gains;
use crate::{ControlError, Controller, Reference, Trajectory};
use flexarm_dynamics::{FlexibleArm, Scalar};

use flexarm_dynamics::cast as c;

/// Options shared by the inversion laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct InversionOptions {
    /// Include the F δ̇ term in u* (the paper drops it: damping is rarely known; §3.2).
    pub compensate_damping: bool,
    /// Allow point inversion at or beyond η* (unstable zero dynamics; needed for Figs 18–19).
    pub allow_unstable: bool,
}

/// The constants of u* and u_η* for one model, so that each evaluation is O(m) without
/// allocation. With v = n₂(θ̇, δ) + Kδ + F̃δ̇ (F̃ = F if damping is compensated, else 0),
/// g = B₂₂⁻¹B₁₂, p = Φ(η/L)/η, h = B₂₂⁻¹p and Γ = 1 − pᵀg, the law of §4 is
///
/// u_η* = n₁ + [a + (D₁₂ᵀ + pᵀD₂₂) v] / (d₁₁ + pᵀD₁₂) = n₁ + (a + hᵀv)/(d₁₁Γ) − gᵀv,
///
/// using D₁₂ = −d₁₁g and D₂₂ = B₂₂⁻¹ + d₁₁ggᵀ; η = 0 (p = h = 0, Γ = 1) is u* of §3.
#[derive(Debug, Clone, PartialEq)]
struct Core<T: Scalar> {
    m: usize,
    payload_mass: T,
    phi: Vec<T>,
    /// b₁₁(0) − B₁₂ᵀB₂₂⁻¹B₁₂, so that 1/d₁₁(δ) = this + M_L(Φᵀδ)².
    schur0: T,
    gk: Vec<T>,
    gf: Vec<T>,
    g_phi: T,
    /// Point terms (zero for the joint output).
    p: Vec<T>,
    hk: Vec<T>,
    hf: Vec<T>,
    h_phi: T,
    gamma: T,
}

impl<T: Scalar> Core<T> {
    /// Panics unless `x` has the 2m + 2 entries of the model's state (the hot-path size check
    /// of the inversion laws; `law` names the caller in the message).
    #[track_caller]
    fn assert_state(&self, law: &str, x: &[T]) {
        let expected = 2 * self.m + 2;
        assert!(
            x.len() == expected,
            "{law}: expected a state of 2m + 2 = {expected} entries (m = {}), got {}",
            self.m,
            x.len()
        );
    }

    fn new(
        model: &FlexibleArm<T>,
        p: Option<Vec<T>>,
        compensate_damping: bool,
    ) -> Result<Self, ControlError> {
        let m = model.modes();
        let zero = vec![T::zero(); m];
        let schur0 = T::one() / model.d11(&zero);
        let g = model.b22_inv_b12().clone();
        let k = model.stiffness();
        let f = if compensate_damping {
            model.damping().clone()
        } else {
            nalgebra::DVector::zeros(m)
        };
        let phi: Vec<T> = model.tip_values().iter().copied().collect();
        let (p, h) = match p {
            Some(p) => {
                let h = model.b22_solve(&p);
                (p, h)
            }
            None => (zero.clone(), nalgebra::DVector::zeros(m)),
        };
        let dot = |a: &[T], b: &[T]| a.iter().zip(b).fold(T::zero(), |s, (x, y)| s + *x * *y);
        let gamma = T::one() - dot(&p, g.as_slice());
        Ok(Self {
            m,
            payload_mass: c(model.arm().beam().payload_mass()),
            g_phi: dot(g.as_slice(), &phi),
            h_phi: dot(h.as_slice(), &phi),
            gk: (0..m).map(|i| g[i] * k[i]).collect(),
            gf: (0..m).map(|i| g[i] * f[i]).collect(),
            hk: (0..m).map(|i| h[i] * k[i]).collect(),
            hf: (0..m).map(|i| h[i] * f[i]).collect(),
            phi,
            schur0,
            p,
            gamma,
        })
    }

    /// u_η*(a, θ̇, δ, δ̇) (u* for the joint output).
    fn torque(&self, a: T, theta_dot: T, delta: &[T], delta_dot: &[T]) -> T {
        let mut w = T::zero();
        let mut wd = T::zero();
        let (mut gv, mut hv) = (T::zero(), T::zero());
        for i in 0..self.m {
            w += self.phi[i] * delta[i];
            wd += self.phi[i] * delta_dot[i];
            gv += self.gk[i] * delta[i] + self.gf[i] * delta_dot[i];
            hv += self.hk[i] * delta[i] + self.hf[i] * delta_dot[i];
        }
        // n₂ = −M_L θ̇² w Φ contributes −M_L θ̇² w (gᵀΦ) and −M_L θ̇² w (hᵀΦ).
        let centrifugal = self.payload_mass * theta_dot * theta_dot * w;
        gv -= centrifugal * self.g_phi;
        hv -= centrifugal * self.h_phi;
        let two: T = c(2.0);
        let n1 = two * self.payload_mass * theta_dot * w * wd;
        let inv_d11 = self.schur0 + self.payload_mass * w * w;
        n1 + (a + hv) * inv_d11 / self.gamma - gv
    }

    /// [`Core::torque`] after checking the sizes of δ and δ̇.
    #[track_caller]
    fn checked_torque(&self, law: &str, a: T, theta_dot: T, delta: &[T], delta_dot: &[T]) -> T {
        for (what, got) in [("delta", delta.len()), ("delta_dot", delta_dot.len())] {
            assert!(
                got == self.m,
                "{law}: expected `{what}` with m = {} entries, got {got}",
                self.m
            );
        }
        self.torque(a, theta_dot, delta, delta_dot)
    }

    /// 1/d₁₁(δ).
    fn inv_d11(&self, delta: &[T]) -> T {
        let w = self
            .phi
            .iter()
            .zip(delta)
            .fold(T::zero(), |s, (p, d)| s + *p * *d);
        self.schur0 + self.payload_mass * w * w
    }

    /// y(η) and ẏ(η) (θ and θ̇ for the joint output).
    fn output(&self, x: &[T]) -> (T, T) {
        let m = self.m;
        let (mut y, mut yd) = (x[0], x[m + 1]);
        for i in 0..m {
            y += self.p[i] * x[1 + i];
            yd += self.p[i] * x[m + 2 + i];
        }
        (y, yd)
    }
}

/// Joint-based inversion (paper §3): u* = n₁ + [a + D₁₂ᵀ(n₂ + Kδ + F̃δ̇)]/d₁₁(δ), which gives
/// θ̈ = a on the exact model.
///
/// * Closed loop (§3.2): u_CL,PD = u*(a, θ̇, δ, δ̇), a = θ̈_d + k_v(θ̇_d − θ̇) + k_p(θ_d − θ),
///   from the measured full state.
/// * Open loop (§3.1, [`JointInversion::open_loop`]): u_OL,PD = u*(θ̈_d, θ̇_d, δ_d, δ̇_d) +
///   [k_p(θ_d − θ) + k_v(θ̇_d − θ̇)]/d₁₁(δ_d), with (δ_d, δ̇_d) from the deflection generator;
///   reads only θ and θ̇.
#[derive(Debug, Clone)]
pub struct JointInversion<T: Scalar> {
    core: Core<T>,
    gains: Gains,
    generator: Option<crate::DeflectionGenerator>,
    /// δ_d, δ̇_d buffers of the open loop (no allocation per call).
    buffers: (Vec<T>, Vec<T>),
}

impl<T: Scalar> JointInversion<T> {
    /// The closed-loop law on the controller's `model`.
    ///
    /// # Errors
    /// None at present: every [`FlexibleArm`] gives the law (the `Result` leaves room for
    /// checks of the options).
    pub fn closed_loop(
        model: &FlexibleArm<T>,
        gains: Gains,
        options: InversionOptions,
    ) -> Result<Self, ControlError> {
        Ok(Self {
            core: Core::new(model, None, options.compensate_damping)?,
            gains,
            generator: None,
            buffers: (Vec::new(), Vec::new()),
        })
    }

    /// u*(a, θ̇, δ, δ̇) itself (paper §3), for any commanded joint acceleration a.
    ///
    /// # Panics
    /// If `delta` or `delta_dot` does not have m entries (a hot accessor: the sizes are the
    /// caller's, as for [`FlexibleArm::b11`]).
    #[track_caller]
    pub fn u_star(&self, a: T, theta_dot: T, delta: &[T], delta_dot: &[T]) -> T {
        self.core
            .checked_torque("JointInversion::u_star", a, theta_dot, delta, delta_dot)
    }

    /// The deflection generator of the open-loop law (None for the closed loop).
    pub fn generator(&self) -> Option<&crate::DeflectionGenerator> {
        self.generator.as_ref()
    }
}

impl JointInversion<f64> {
    /// The open-loop law: integrates the deflection generator of §3.1 for `trajectory` on
    /// [0, `horizon`] from (δ(0), δ̇(0)) (see [`crate::DeflectionGenerator`]). Beyond the
    /// horizon the generator's last state is held.
    ///
    /// # Errors
    /// Those of [`crate::DeflectionGenerator::new`].
    pub fn open_loop(
        model: &FlexibleArm<f64>,
        gains: Gains,
        trajectory: &dyn Trajectory<f64>,
        delta0: &[f64],
        delta_dot0: &[f64],
        horizon: f64,
        options: InversionOptions,
    ) -> Result<Self, ControlError> {
        let generator = crate::DeflectionGenerator::new(
            model,
            trajectory,
            delta0,
            delta_dot0,
            horizon,
            options.compensate_damping,
        )?;
        let m = model.modes();
        Ok(Self {
            core: Core::new(model, None, options.compensate_damping)?,
            gains,
            generator: Some(generator),
            buffers: (vec![0.0; m], vec![0.0; m]),
        })
    }
}

impl<T: Scalar> Controller<T> for JointInversion<T> {
    /// # Panics
    /// If `x` does not have the 2m + 2 entries of the model's state (also for the open loop,
    /// which reads only θ and θ̇).
    #[track_caller]
    fn torque(&mut self, t: T, x: &[T], r: &Reference<T>) -> T {
        self.core.assert_state("JointInversion::torque", x);
        let m = self.core.m;
        let e = r.y - x[0];
        let e_dot = r.y_dot - x[m + 1];
        match &self.generator {
            None => {
                let a = r.y_ddot + self.gains.feedback(e, e_dot);
                self.core.torque(a, x[m + 1], &x[1..m + 1], &x[m + 2..])
            }
            Some(generator) => {
                let (d, dd) = &mut self.buffers;
                generator.sample_into(t, d, dd);
                let ff = self.core.torque(r.y_ddot, r.y_dot, d, dd);
                ff + self.gains.feedback(e, e_dot) * self.core.inv_d11(d)
            }
        }
    }
    fn state_dim(&self) -> Option<usize> {
        // The open-loop law reads θ and θ̇ only, but its δ_d has the model's meaning.
        Some(2 * self.core.m + 2)
    }
}

/// Inversion for the angular position y(η) = θ + Φᵀ(η/L)δ/η of a point along the link
/// (paper §4): u_η*(a, θ̇, δ, δ̇) with a = ÿ_d + k_v(ẏ_d − ẏ) + k_p(y_d − y), which gives
/// ÿ(η) = a on the exact model. Refused for η at or beyond η* (the first zero of Γ) unless
/// [`InversionOptions::allow_unstable`].
#[derive(Debug, Clone)]
pub struct PointInversion<T: Scalar> {
    core: Core<T>,
    gains: Gains,
    eta: f64,
}

impl<T: Scalar> PointInversion<T> {
    /// The law for output point `eta` ∈ (0, L] on the controller's `model`.
    ///
    /// # Errors
    /// [`ControlError::InvalidEta`] for η outside (0, L], [`ControlError::UnstableDesign`]
    /// for η at or beyond η* (unless allowed), [`ControlError::InvalidParameter`] where
    /// Γ(η) = 0, and [`ControlError::Dynamics`] from the model's f64 twin.
    pub fn new(
        model: &FlexibleArm<T>,
        eta: f64,
        gains: Gains,
        options: InversionOptions,
    ) -> Result<Self, ControlError> {
        let length = model.arm().beam().length();
        if !(eta > 0.0 && eta <= length) {
            return Err(ControlError::InvalidEta { eta, length });
        }
        // η* from an f64 twin of the model (same arm, same shapes).
        let twin = FlexibleArm::<f64>::with_shapes(model.arm(), model.shapes().clone())?;
        let gamma = twin.gamma(eta)?;
        if let Some(eta_star) = twin.eta_star()? {
            if eta >= eta_star && !options.allow_unstable {
                return Err(ControlError::UnstableDesign { eta, eta_star });
            }
        }
        if gamma.abs() < 1e-12 {
            return Err(ControlError::InvalidParameter {
                name: "eta",
                value: eta,
                reason: "Gamma(eta) = 0 there: the input does not affect the output's acceleration",
            });
        }
        let p = model
            .link_point(eta)?
            .phi_over_eta()
            .iter()
            .copied()
            .collect();
        Ok(Self {
            core: Core::new(model, Some(p), options.compensate_damping)?,
            gains,
            eta,
        })
    }
    /// η.
    pub fn eta(&self) -> f64 {
        self.eta
    }
    /// Γ(η).
    pub fn gamma(&self) -> T {
        self.core.gamma
    }
    /// y(η) and ẏ(η) of the state x.
    ///
    /// # Panics
    /// If `x` does not have the 2m + 2 entries of the model's state.
    #[track_caller]
    pub fn output(&self, x: &[T]) -> (T, T) {
        self.core.assert_state("PointInversion::output", x);
        self.core.output(x)
    }
    /// u_η*(a, θ̇, δ, δ̇) itself (paper §4).
    ///
    /// # Panics
    /// If `delta` or `delta_dot` does not have m entries (a hot accessor, as
    /// [`JointInversion::u_star`]).
    #[track_caller]
    pub fn u_star(&self, a: T, theta_dot: T, delta: &[T], delta_dot: &[T]) -> T {
        self.core
            .checked_torque("PointInversion::u_star", a, theta_dot, delta, delta_dot)
    }
}

impl<T: Scalar> Controller<T> for PointInversion<T> {
    /// # Panics
    /// If `x` does not have the 2m + 2 entries of the model's state.
    #[track_caller]
    fn torque(&mut self, _t: T, x: &[T], r: &Reference<T>) -> T {
        self.core.assert_state("PointInversion::torque", x);
        let m = self.core.m;
        let (y, y_dot) = self.core.output(x);
        let a = r.y_ddot + self.gains.feedback(r.y - y, r.y_dot - y_dot);
        self.core.torque(a, x[m + 1], &x[1..m + 1], &x[m + 2..])
    }
    fn state_dim(&self) -> Option<usize> {
        Some(2 * self.core.m + 2)
    }
    fn output_eta(&self) -> f64 {
        self.eta
    }
}
