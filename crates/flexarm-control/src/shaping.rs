//! Input shaping of a reference trajectory (Singer & Seering, *Preshaping command inputs to
//! reduce system vibration*, ASME J. Dyn. Syst. Meas. Control 112, 1990; Singhose, Seering &
//! Singer, *Residual vibration reduction using vector diagrams to generate shaping inputs*,
//! ASME J. Mech. Design 116, 1994).
//!
//! A shaper is a train of impulses (t_i, A_i), Σ A_i = 1, t_1 = 0. Convolving a reference with
//! it, y_s(t) = Σ A_i y_d(t − t_i) (and likewise ẏ and ÿ, so the shaped reference is as smooth
//! as the original: the acceleration profile is shaped, not a step), leaves in a linear mode
//! of natural frequency ω and damping ratio ζ the fraction
//!
//! V(ω, ζ) = |Σ A_i e^{ζω t_i} e^{i ω_d t_i}|, ω_d = ω√(1 − ζ²),
//!
//! of the residual vibration the unshaped reference leaves at the same instant (exactly, for a
//! linear time-invariant mode: the response is the same superposition of shifted responses).
//! Singer & Seering's percentage vibration is e^{−ζω t_N} V (the shaped residual against that
//! of one unit impulse at the last impulse time t_N); both vanish together. With
//! K = e^{−ζπ/√(1−ζ²)} and the half damped period Δ = π/ω_d:
//!
//! * ZV: A = (1, K)/(1 + K) at (0, Δ): V = 0 at the design frequency.
//! * ZVD: A = (1, 2K, K²)/(1 + K)² at (0, Δ, 2Δ): V = 0 and ∂V/∂ω = 0 there (undamped,
//!   V = cos²(πr/2) at r = ω/ω₀, 2.4 % at ±10 %).
//! * EI (extra-insensitive, undamped design): A = ((1+V_tol)/4, (1−V_tol)/2, (1+V_tol)/4) at
//!   (0, Δ, 2Δ): V = V_tol at the design frequency with ∂V/∂ω = 0, and zero vibration at two
//!   frequencies around it, which widens the band of low vibration. Only for ζ = 0 here (the
//!   damped EI has no closed form; its published curve fits are not reproduced).
//!
//! Several modes: the convolution of one shaper per mode ([`Shaper::convolve`]). Every shaper
//! lengthens the move by its last impulse time (ZV: half a period, ZVD and EI: one period of
//! the slowest shaped mode).

use crate::{ControlError, Reference, Trajectory};

/// The kind of a shaper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShaperKind {
    /// Zero vibration (two impulses).
    Zv,
    /// Zero vibration and derivative (three impulses).
    Zvd,
    /// Extra-insensitive with vibration tolerance `vtol` at the design frequency (three
    /// impulses; undamped modes only).
    Ei {
        /// V_tol, in (0, 1) (Singer & Seering use 0.05).
        vtol: f64,
    },
}

/// A train of impulses (t_i, A_i), t ascending from 0, Σ A_i = 1 (see the
/// [module docs](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Shaper {
    impulses: Vec<(f64, f64)>,
}

impl Shaper {
    /// The shaper of `kind` for one mode of natural frequency `omega` (rad/s, > 0) and damping
    /// ratio `zeta` ∈ [0, 1).
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] for a frequency or damping out of range, or
    /// an EI shaper for a damped mode or with V_tol outside (0, 1).
    ///
    /// ```
    /// use flexarm_control::{Shaper, ShaperKind};
    /// let zvd = Shaper::new(ShaperKind::Zvd, 13.457, 0.0)?;
    /// assert_eq!(zvd.impulses().len(), 3);
    /// assert!(zvd.residual_vibration(13.457, 0.0) < 1e-12); // no vibration left at the design
    /// assert!((zvd.residual_vibration(0.9 * 13.457, 0.0) - 0.0245).abs() < 1e-3); // cos²(0.45π)
    /// # Ok::<(), flexarm_control::ControlError>(())
    /// ```
    pub fn new(kind: ShaperKind, omega: f64, zeta: f64) -> Result<Self, ControlError> {
        if !(omega.is_finite() && omega > 0.0) {
            return Err(ControlError::InvalidParameter {
                name: "shaper frequency",
                value: omega,
                reason: "must be finite and > 0 (rad/s)",
            });
        }
        if !(zeta.is_finite() && (0.0..1.0).contains(&zeta)) {
            return Err(ControlError::InvalidParameter {
                name: "shaper damping ratio",
                value: zeta,
                reason: "must be in [0, 1)",
            });
        }
        let root = (1.0 - zeta * zeta).sqrt();
        let k = (-zeta * std::f64::consts::PI / root).exp();
        let half = std::f64::consts::PI / (omega * root);
        let impulses = match kind {
            ShaperKind::Zv => vec![(0.0, 1.0 / (1.0 + k)), (half, k / (1.0 + k))],
            ShaperKind::Zvd => {
                let d = (1.0 + k) * (1.0 + k);
                vec![(0.0, 1.0 / d), (half, 2.0 * k / d), (2.0 * half, k * k / d)]
            }
            ShaperKind::Ei { vtol } => {
                if !(vtol > 0.0 && vtol < 1.0) {
                    return Err(ControlError::InvalidParameter {
                        name: "shaper vtol",
                        value: vtol,
                        reason: "must be in (0, 1)",
                    });
                }
                if zeta != 0.0 {
                    return Err(ControlError::InvalidParameter {
                        name: "shaper damping ratio",
                        value: zeta,
                        reason: "the EI shaper is designed for undamped modes only (use zvd)",
                    });
                }
                vec![
                    (0.0, (1.0 + vtol) / 4.0),
                    (half, (1.0 - vtol) / 2.0),
                    (2.0 * half, (1.0 + vtol) / 4.0),
                ]
            }
        };
        Ok(Self { impulses })
    }

    /// The shaper for several modes `(ω, ζ)`: the convolution of one shaper of `kind` per
    /// mode.
    ///
    /// # Errors
    /// As [`Shaper::new`], and [`ControlError::InvalidParameter`] for an empty list.
    pub fn for_modes(kind: ShaperKind, modes: &[(f64, f64)]) -> Result<Self, ControlError> {
        let mut out: Option<Shaper> = None;
        for &(omega, zeta) in modes {
            let s = Self::new(kind, omega, zeta)?;
            out = Some(match out {
                None => s,
                Some(prev) => prev.convolve(&s),
            });
        }
        out.ok_or(ControlError::InvalidParameter {
            name: "shaper modes",
            value: 0.0,
            reason: "at least one mode is needed",
        })
    }

    /// The convolution with `other`: impulses (t_i + t_j, A_i A_j), equal times merged.
    pub fn convolve(&self, other: &Shaper) -> Shaper {
        let mut all: Vec<(f64, f64)> = self
            .impulses
            .iter()
            .flat_map(|&(t1, a1)| {
                other
                    .impulses
                    .iter()
                    .map(move |&(t2, a2)| (t1 + t2, a1 * a2))
            })
            .collect();
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, f64)> = Vec::with_capacity(all.len());
        for (t, a) in all {
            match merged.last_mut() {
                Some(last) if (t - last.0).abs() <= 1e-12 * t.abs().max(1.0) => last.1 += a,
                _ => merged.push((t, a)),
            }
        }
        Shaper { impulses: merged }
    }

    /// The impulses (t_i in s, A_i).
    pub fn impulses(&self) -> &[(f64, f64)] {
        &self.impulses
    }

    /// The time of the last impulse (s): how much the shaper lengthens a move.
    pub fn length(&self) -> f64 {
        self.impulses.last().map_or(0.0, |i| i.0)
    }

    /// V(ω, ζ): the fraction of the unshaped residual vibration (at the same instant) left in
    /// a mode of natural frequency `omega` and damping ratio `zeta` (see the
    /// [module docs](self)).
    pub fn residual_vibration(&self, omega: f64, zeta: f64) -> f64 {
        let wd = omega * (1.0 - zeta * zeta).sqrt();
        let (c, s) = self.impulses.iter().fold((0.0, 0.0), |(c, s), &(t, a)| {
            let w = a * (zeta * omega * t).exp();
            (c + w * (wd * t).cos(), s + w * (wd * t).sin())
        });
        c.hypot(s)
    }

    /// `trajectory` convolved with this shaper.
    pub fn shape<Tr>(self, trajectory: Tr) -> Shaped<Tr> {
        Shaped {
            inner: trajectory,
            shaper: self,
        }
    }
}

/// A reference convolved with a [`Shaper`]: y_s(t) = Σ A_i y_d(t − t_i), and the same for
/// ẏ and ÿ. The inner trajectory must hold its start before t = 0 (the rest-to-rest
/// trajectories of this crate do).
#[derive(Debug, Clone, PartialEq)]
pub struct Shaped<Tr> {
    inner: Tr,
    shaper: Shaper,
}

impl<Tr> Shaped<Tr> {
    /// The shaper.
    pub fn shaper(&self) -> &Shaper {
        &self.shaper
    }
    /// The unshaped trajectory.
    pub fn inner(&self) -> &Tr {
        &self.inner
    }
}

impl<Tr: Trajectory<f64>> Trajectory<f64> for Shaped<Tr> {
    fn sample(&self, t: f64) -> Reference<f64> {
        self.shaper.impulses.iter().fold(
            Reference {
                y: 0.0,
                y_dot: 0.0,
                y_ddot: 0.0,
            },
            |acc, &(ti, a)| {
                let r = self.inner.sample(t - ti);
                Reference {
                    y: acc.y + a * r.y,
                    y_dot: acc.y_dot + a * r.y_dot,
                    y_ddot: acc.y_ddot + a * r.y_ddot,
                }
            },
        )
    }
    fn duration(&self) -> Option<f64> {
        self.inner.duration().map(|d| d + self.shaper.length())
    }
}
