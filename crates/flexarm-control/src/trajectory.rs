//! Desired output trajectories: the paper's cycloidal profile, rest-to-rest polynomials and
//! closures.

use crate::ControlError;
use flexarm_dynamics::Scalar;

/// The desired output and its first two time derivatives at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<T> {
    /// y_d (rad).
    pub y: T,
    /// ẏ_d (rad/s).
    pub y_dot: T,
    /// ÿ_d (rad/s²).
    pub y_ddot: T,
}

/// A desired output trajectory y_d(t). One required method; any
/// `Fn(T) -> Reference<T>` closure is one.
pub trait Trajectory<T: Scalar> {
    /// (y_d, ẏ_d, ÿ_d) at time t (s).
    fn sample(&self, t: T) -> Reference<T>;
    /// Duration of the motion, after which the output is held (None if it never ends).
    fn duration(&self) -> Option<f64> {
        None
    }
}

impl<T: Scalar, F: Fn(T) -> Reference<T>> Trajectory<T> for F {
    fn sample(&self, t: T) -> Reference<T> {
        self(t)
    }
}

use flexarm_dynamics::cast as c;

/// The held reference of a rest-to-rest motion outside (0, T): y₀ before, y₀ + Δ after.
fn held<T: Scalar>(t: T, tf: T, y0: T, dy: T) -> Option<Reference<T>> {
    let at = |y| {
        Some(Reference {
            y,
            y_dot: T::zero(),
            y_ddot: T::zero(),
        })
    };
    if t <= T::zero() {
        at(y0)
    } else if t >= tf {
        at(y0 + dy)
    } else {
        None
    }
}

fn check_motion(start: f64, end: f64, duration: f64) -> Result<(), ControlError> {
    for (name, v) in [("start", start), ("end", end)] {
        if !v.is_finite() {
            return Err(ControlError::InvalidParameter {
                name,
                value: v,
                reason: "must be finite",
            });
        }
    }
    if !(duration.is_finite() && duration > 0.0) {
        return Err(ControlError::InvalidParameter {
            name: "duration",
            value: duration,
            reason: "must be finite and > 0",
        });
    }
    Ok(())
}

/// The cycloidal rest-to-rest profile of §5 of the paper: from y₀ to y₁ in time T with
/// ẏ_d = (Δ/T)(1 − cos(2πt/T)), Δ = y₁ − y₀ (the paper: 0 → 90°, T = 2 s, "360t/T" in degrees);
/// y_d = y₀ + Δ(t/T − sin(2πt/T)/(2π)), ÿ_d = (2πΔ/T²) sin(2πt/T); held at y₀ before 0 and at
/// y₁ after T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycloidal {
    start: f64,
    end: f64,
    duration: f64,
}

impl Cycloidal {
    /// From `start` to `end` (rad) in `duration` (s).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a non-finite `start` or `end`, or a `duration`
    /// that is not finite and > 0.
    pub fn new(start: f64, end: f64, duration: f64) -> Result<Self, ControlError> {
        check_motion(start, end, duration)?;
        Ok(Self {
            start,
            end,
            duration,
        })
    }
    /// The paper's profile: 0 → π/2 rad in 2 s.
    pub fn de_luca_siciliano_1989() -> Self {
        Self {
            start: 0.0,
            end: std::f64::consts::FRAC_PI_2,
            duration: 2.0,
        }
    }
}

impl<T: Scalar> Trajectory<T> for Cycloidal {
    fn sample(&self, t: T) -> Reference<T> {
        let tf = c::<T>(self.duration);
        let (y0, dy) = (c::<T>(self.start), c::<T>(self.end - self.start));
        if let Some(r) = held(t, tf, y0, dy) {
            return r;
        }
        let w = T::two_pi() / tf;
        let (s, co) = ((w * t).sin(), (w * t).cos());
        Reference {
            y: y0 + dy * (t / tf - s / T::two_pi()),
            y_dot: dy / tf * (T::one() - co),
            y_ddot: dy / tf * w * s,
        }
    }
    fn duration(&self) -> Option<f64> {
        Some(self.duration)
    }
}

/// A rest-to-rest polynomial y₀ + Δ·S_k(t/T) whose first k derivatives vanish at both ends
/// (k = 1: cubic, 2: quintic, 3: septic, …): S_k(τ) = τ^{k+1} Σ_{j=0}^{k} C(k+j, j)(1 − τ)^j,
/// of degree 2k + 1. Held before 0 and after T.
#[derive(Debug, Clone, PartialEq)]
pub struct RestToRest {
    start: f64,
    end: f64,
    duration: f64,
    /// Monomial coefficients of S_k(τ), lowest degree first.
    coeffs: Vec<f64>,
}

impl RestToRest {
    /// From `start` to `end` (rad) in `duration` (s) with `smoothness` = k ∈ 1..=8 vanishing
    /// derivatives at the ends.
    ///
    /// # Errors
    /// As [`Cycloidal::new`], and [`ControlError::InvalidParameter`] for a `smoothness`
    /// outside 1..=8.
    pub fn new(
        start: f64,
        end: f64,
        duration: f64,
        smoothness: usize,
    ) -> Result<Self, ControlError> {
        check_motion(start, end, duration)?;
        if !(1..=8).contains(&smoothness) {
            return Err(ControlError::InvalidParameter {
                name: "smoothness",
                value: smoothness as f64,
                reason: "must be an integer in 1..=8",
            });
        }
        let k = smoothness;
        let binom =
            |n: usize, r: usize| (0..r).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64);
        let mut coeffs = vec![0.0; 2 * k + 2];
        for j in 0..=k {
            // C(k+j, j) τ^{k+1} (1 − τ)^j = C(k+j, j) Σ_i C(j, i)(−1)^i τ^{k+1+i}.
            for i in 0..=j {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                coeffs[k + 1 + i] += binom(k + j, j) * binom(j, i) * sign;
            }
        }
        Ok(Self {
            start,
            end,
            duration,
            coeffs,
        })
    }
}

impl<T: Scalar> Trajectory<T> for RestToRest {
    fn sample(&self, t: T) -> Reference<T> {
        let tf = c::<T>(self.duration);
        let (y0, dy) = (c::<T>(self.start), c::<T>(self.end - self.start));
        if let Some(r) = held(t, tf, y0, dy) {
            return r;
        }
        let tau = t / tf;
        // Horner for S, S', S'' together.
        let (mut s, mut s1, mut s2) = (T::zero(), T::zero(), T::zero());
        for &a in self.coeffs.iter().rev() {
            s2 = s2 * tau + c::<T>(2.0) * s1;
            s1 = s1 * tau + s;
            s = s * tau + c::<T>(a);
        }
        Reference {
            y: y0 + dy * s,
            y_dot: dy * s1 / tf,
            y_ddot: dy * s2 / (tf * tf),
        }
    }
    fn duration(&self) -> Option<f64> {
        Some(self.duration)
    }
}
