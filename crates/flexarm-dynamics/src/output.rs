//! The link-point output y(η) of §4 of the paper, Γ(η), its zeros and η*.

use crate::model::c;
use crate::{DynamicsError, FlexibleArm, Scalar};
use flexarm_modes::find_root_bracketed;
use nalgebra::DVector;

/// A point η along the link, with the precomputed row Φᵀ(η/L)/η (1/length) of the output
/// y(η) = θ + Φᵀ(η/L)δ/η (paper §4). At η = 0 the row is zero (the clamp), so y(0) = θ.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPoint<T: Scalar> {
    eta: f64,
    phi_over_eta: DVector<T>,
}

impl<T: Scalar> LinkPoint<T> {
    /// η (length).
    pub fn eta(&self) -> f64 {
        self.eta
    }
    /// Φ(η/L)/η (m entries, 1/length).
    pub fn phi_over_eta(&self) -> &DVector<T> {
        &self.phi_over_eta
    }
}

/// φ(ξ)/η for one mode, accurate down to η → 0 (limit 0).
///
/// For βξ < 0.05 the direct quotient would lose digits (φ ≈ φ''(0)ξ²/2 is computed from O(1)
/// terms), so the Taylor series about the clamp is used instead. With φ(0) = φ'(0) = 0 and
/// φ'''' = β⁴φ, the only non-zero derivatives up to the 7th are φ'', φ''', φ⁽⁶⁾ = β⁴φ''(0) and
/// φ⁽⁷⁾ = β⁴φ'''(0); the first neglected term is (βξ)⁸/8! ≈ 1e-15 relative at βξ = 0.05.
fn phi_over_eta(shape: &flexarm_modes::ModeShape, xi: f64, length: f64) -> f64 {
    if xi == 0.0 {
        return 0.0;
    }
    let b = shape.beta();
    if b * xi < 0.05 {
        let r = shape.root();
        let b4 = b.powi(4);
        (r.curvature * xi / 2.0
            + r.shear * xi * xi / 6.0
            + b4 * (r.curvature * xi.powi(5) / 720.0 + r.shear * xi.powi(6) / 5040.0))
            / length
    } else {
        shape.value(xi).unwrap_or(f64::NAN) / (xi * length)
    }
}

impl<T: Scalar> FlexibleArm<T> {
    /// The link point at η ∈ [0, L] (length units).
    pub fn link_point(&self, eta: f64) -> Result<LinkPoint<T>, DynamicsError> {
        let l = self.arm().beam().length();
        if !(0.0..=l).contains(&eta) {
            return Err(DynamicsError::PositionOutOfRange {
                eta,
                length: l,
                range: "[0, L]",
            });
        }
        let xi = (eta / l).min(1.0);
        let row = self
            .shapes()
            .shapes()
            .iter()
            .map(|s| c::<T>(phi_over_eta(s, xi, l)));
        Ok(LinkPoint {
            eta,
            phi_over_eta: DVector::from_iterator(self.m, row),
        })
    }

    /// y(η) = θ + Φᵀ(η/L)δ/η (rad) at state x (paper §4).
    pub fn output(&self, point: &LinkPoint<T>, x: &[T]) -> Result<T, DynamicsError> {
        self.check("state", x.len(), self.state_dim())?;
        self.check("link point", point.phi_over_eta.len(), self.m)?;
        let m = self.m;
        Ok(x[0]
            + point
                .phi_over_eta
                .iter()
                .zip(&x[1..m + 1])
                .fold(T::zero(), |s, (p, d)| s + *p * *d))
    }

    /// ẏ(η) = θ̇ + Φᵀ(η/L)δ̇/η (rad/s) at state x.
    pub fn output_rate(&self, point: &LinkPoint<T>, x: &[T]) -> Result<T, DynamicsError> {
        self.check("state", x.len(), self.state_dim())?;
        self.check("link point", point.phi_over_eta.len(), self.m)?;
        let m = self.m;
        Ok(x[m + 1]
            + point
                .phi_over_eta
                .iter()
                .zip(&x[m + 2..])
                .fold(T::zero(), |s, (p, d)| s + *p * *d))
    }

    /// Γ(η) = 1 − Φᵀ(η/L) B₂₂⁻¹B₁₂ / η (paper §4) — also the determinant of the zero-dynamics
    /// inertia factor I − B₂₂⁻¹B₁₂Φᵀ/η (matrix determinant lemma). Γ(0) = 1.
    pub fn gamma(&self, eta: f64) -> Result<T, DynamicsError> {
        let p = self.link_point(eta)?;
        Ok(T::one() - p.phi_over_eta.dot(&self.g))
    }

    /// End-point position p = R(θ)·[L, w(L)]ᵀ = (L cos θ − w_e sin θ, L sin θ + w_e cos θ)
    /// with w_e = Φ_eᵀδ (DESIGN §3), at state x.
    pub fn tip_position(&self, x: &[T]) -> Result<(T, T), DynamicsError> {
        self.check("state", x.len(), self.state_dim())?;
        let w = self.tip_deflection_unchecked(&x[1..self.m + 1]);
        let (s, co) = (x[0].sin(), x[0].cos());
        Ok((self.length * co - w * s, self.length * s + w * co))
    }

    /// Angular accelerations ÿ(η) = θ̈ + Φᵀ(η/L)δ̈/η of the points `etas` when the torque u is
    /// applied to the arm at rest (paper Fig. 14), from the forward dynamics. They equal
    /// u·d₁₁(0)·Γ(η), so they change sign exactly at the zeros of Γ.
    pub fn angular_acceleration_distribution(
        &self,
        u: T,
        etas: &[f64],
    ) -> Result<Vec<T>, DynamicsError> {
        let rest = vec![T::zero(); self.state_dim()];
        let acc = self.forward_dynamics(&rest, u)?;
        etas.iter()
            .map(|&eta| {
                let p = self.link_point(eta)?;
                Ok(acc.theta_ddot + p.phi_over_eta.dot(&acc.delta_ddot))
            })
            .collect()
    }
}

impl FlexibleArm<f64> {
    /// All zeros of Γ(η) on (0, L] (length units), increasing: sign changes of Γ on a grid of
    /// 400(m + 1) points (Γ has at most ~m oscillations), each refined by Brent's method, plus
    /// η = L if Γ(L) = 0 exactly.
    pub fn gamma_zeros(&self) -> Result<Vec<f64>, DynamicsError> {
        let l = self.arm().beam().length();
        let n = 400 * (self.m + 1);
        let gamma = |eta: f64| self.gamma(eta).unwrap_or(f64::NAN);
        let mut zeros = Vec::new();
        let mut a = 0.0;
        let mut ga: f64 = 1.0;
        for i in 1..=n {
            let b = l * i as f64 / n as f64;
            let gb = gamma(b);
            if gb == 0.0 {
                zeros.push(b);
            } else if ga != 0.0 && ga.signum() != gb.signum() {
                if let Some(z) = find_root_bracketed(gamma, a, b) {
                    zeros.push(z);
                }
            }
            a = b;
            ga = gb;
        }
        Ok(zeros)
    }

    /// η*: the first zero of Γ on (0, L] (paper §4), `None` if Γ has none. Inversion for
    /// points η ∈ [0, η*) has stable zero dynamics.
    pub fn eta_star(&self) -> Result<Option<f64>, DynamicsError> {
        Ok(self.gamma_zeros()?.first().copied())
    }
}
