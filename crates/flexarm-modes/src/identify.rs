//! Identification of EI, ρA, M_L and J_L from stated eigenfrequencies and modal stiffnesses.
//!
//! The paper (§5) states L = 4 ft, f₁ = 2.12 Hz, f₂ = 14.3 Hz, k₁ = 5.54 and k₂ = 198.56 lbf/ft
//! for its two-mode arm, but not the beam parameters behind them. [`identify`] recovers them
//! from the clamped-mass eigenproblem, without typing any of them in.

use crate::frequency::ScanCache;
use crate::{Beam, BeamParameters, ModeShape, ModesError};
use std::f64::consts::PI;

/// Stated modal data of an arm: the first clamped-mass eigenfrequencies and the modal
/// stiffnesses k_i = EI/L³∫(φ_i'')² of the normalized clamped-mass modes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalTargets {
    /// Link length L.
    pub length: f64,
    /// f_1, f_2, … (Hz), at least one.
    pub frequencies_hz: Vec<f64>,
    /// k_1, k_2, … (force/length), at least one.
    pub stiffnesses: Vec<f64>,
}

impl ModalTargets {
    /// The figures of §5 of the paper: L = 4 ft, f = (2.12, 14.3) Hz, k = (5.54, 198.56) lbf/ft.
    pub fn de_luca_siciliano_1989() -> Self {
        Self {
            length: 4.0,
            frequencies_hz: vec![2.12, 14.3],
            stiffnesses: vec![5.54, 198.56],
        }
    }

    /// The targets that `beam` itself produces for its first `n_freq` frequencies and
    /// `n_stiff` stiffnesses (used for round-trip checks).
    ///
    /// # Errors
    /// As [`crate::ModalQuantities::for_beam`] for max(`n_freq`, `n_stiff`) modes.
    pub fn of_beam(beam: &Beam, n_freq: usize, n_stiff: usize) -> Result<Self, ModesError> {
        let q = crate::ModalQuantities::for_beam(
            beam,
            crate::ModeBasis::ClampedMass,
            n_freq.max(n_stiff),
        )?;
        Ok(Self {
            length: beam.length(),
            frequencies_hz: q.frequency_hz[..n_freq].to_vec(),
            stiffnesses: q.stiffness[..n_stiff].to_vec(),
        })
    }

    fn validate(&self) -> Result<(), ModesError> {
        let bad = |field: String, value: f64, reason| ModesError::InvalidTarget {
            field,
            value,
            reason,
        };
        if !(self.length.is_finite() && self.length > 0.0) {
            return Err(bad("length".into(), self.length, "must be finite and > 0"));
        }
        for (name, v) in [
            ("frequencies_hz", &self.frequencies_hz),
            ("stiffnesses", &self.stiffnesses),
        ] {
            if v.is_empty() {
                return Err(bad(format!("{name}.len"), 0.0, "need at least one value"));
            }
            for (i, &x) in v.iter().enumerate() {
                if !(x.is_finite() && x > 0.0) {
                    return Err(bad(format!("{name}[{i}]"), x, "must be finite and > 0"));
                }
                if i > 0 && x <= v[i - 1] {
                    return Err(bad(
                        format!("{name}[{i}]"),
                        x,
                        "must increase with the mode index",
                    ));
                }
            }
        }
        if self.frequencies_hz.len() + self.stiffnesses.len() < 4 {
            return Err(bad(
                "frequencies_hz.len + stiffnesses.len".into(),
                (self.frequencies_hz.len() + self.stiffnesses.len()) as f64,
                "need at least four figures for four unknowns",
            ));
        }
        Ok(())
    }
}

/// Result of [`identify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The identified beam (L from the targets; EI, ρA, M_L, J_L fitted).
    pub beam: Beam,
    /// Relative residuals f_i(model)/f_i(target) − 1.
    pub frequency_residuals: Vec<f64>,
    /// Relative residuals k_i(model)/k_i(target) − 1.
    pub stiffness_residuals: Vec<f64>,
    /// Sum of squares of all relative residuals.
    pub cost: f64,
    /// Levenberg–Marquardt iterations used.
    pub iterations: usize,
    /// Every distinct optimum found, best (lowest cost) first; the first is the one above.
    pub candidates: Vec<Candidate>,
}

/// One optimum of the identification problem (see [`identify`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The beam of this optimum.
    pub beam: Beam,
    /// Relative residuals f_i(model)/f_i(target) − 1.
    pub frequency_residuals: Vec<f64>,
    /// Relative residuals k_i(model)/k_i(target) − 1.
    pub stiffness_residuals: Vec<f64>,
    /// Sum of squares of all relative residuals.
    pub cost: f64,
    /// Levenberg–Marquardt iterations used.
    pub iterations: usize,
}

/// Residuals and scale factors at dimensionless payload (M, J).
struct Fit {
    residuals: Vec<f64>,
    /// c_f with f_i = c_f β_i², i.e. c_f = √(EI/ρA)/(2πL²).
    c_f: f64,
    /// c_k with k_i = c_k β_i⁴ (1 + Mφ_ie² + Jφ'_ie²), i.e. c_k = EI/L³.
    c_k: f64,
}

fn evaluate(t: &ModalTargets, cache: &mut ScanCache, m: f64, j: f64) -> Result<Fit, ModesError> {
    let n = t.frequencies_hz.len().max(t.stiffnesses.len());
    let betas = cache.frequency_roots(n, m, j)?;
    let a: Vec<f64> = t
        .frequencies_hz
        .iter()
        .zip(&betas)
        .map(|(f, b)| b * b / f)
        .collect();
    let k: Vec<f64> = t
        .stiffnesses
        .iter()
        .zip(&betas)
        .map(|(k, &b)| {
            let tip = ModeShape::from_root(b, m, j).tip();
            b.powi(4) * (1.0 + m * tip.value * tip.value + j * tip.slope * tip.slope) / k
        })
        .collect();
    // For fixed (M, J) the optimal scale c minimizing Σ(c·a_i − 1)² is Σa_i / Σa_i².
    let best = |v: &[f64]| v.iter().sum::<f64>() / v.iter().map(|x| x * x).sum::<f64>();
    let (c_f, c_k) = (best(&a), best(&k));
    let residuals = a
        .iter()
        .map(|x| c_f * x - 1.0)
        .chain(k.iter().map(|x| c_k * x - 1.0))
        .collect();
    Ok(Fit {
        residuals,
        c_f,
        c_k,
    })
}

fn cost(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// Finds EI, ρA, M_L ≥ 0 and J_L ≥ 0 that best reproduce `targets`.
///
/// With f_i = β_i²√(EI/ρA)/(2πL²) and k_i = EI/L³ · β_i⁴(1 + Mφ_ie² + Jφ'_ie²) (clamped-mass
/// modes, paper §2), the problem is a least-squares fit of the relative residuals
/// r = (f_i(model)/f_i − 1, k_i(model)/k_i − 1), all weighted equally. For fixed dimensionless
/// payload (M, J) the optimal √(EI/ρA) and EI have closed forms (each is a single scale factor),
/// so only (M, J) ≥ 0 are searched: a logarithmic grid over [10⁻³, 10²]² ∪ {0} gives the local
/// minima to start from, and a projected Levenberg–Marquardt iteration with an active set for
/// the bounds converges from each. An optimum on the bound J = 0 (as for the paper's arm) is
/// reported as such, never as a negative, unphysical J_L.
///
/// Four figures need not determine (M, J) uniquely: two different payloads can reproduce the
/// same (f₁, f₂, k₁, k₂) exactly. Every distinct converged optimum is kept in
/// [`Identification::candidates`], best first; more figures (a third frequency or stiffness)
/// remove the ambiguity.
///
/// # Errors
/// [`ModesError::InvalidTarget`] for a non-positive or non-finite length, frequency or stiffness
/// (or no figures at all), and [`ModesError::IdentificationFailed`] when no start of the search
/// converges; the errors of the eigenproblem ([`crate::frequency_roots`]) for the payloads tried.
pub fn identify(targets: &ModalTargets) -> Result<Identification, ModesError> {
    targets.validate()?;
    let cache = &mut ScanCache::default();
    let mut grid = vec![0.0];
    grid.extend((0..=20).map(|i| 10f64.powf(-3.0 + 0.25 * i as f64)));
    let g = grid.len();
    let mut costs = vec![0.0; g * g];
    for (a, &m) in grid.iter().enumerate() {
        for (b, &j) in grid.iter().enumerate() {
            costs[a * g + b] = cost(&evaluate(targets, cache, m, j)?.residuals);
        }
    }
    // Local minima of the grid (no lower 8-neighbour), best first; at most six starts.
    let mut starts: Vec<(f64, usize, usize)> = Vec::new();
    for a in 0..g {
        for b in 0..g {
            let c = costs[a * g + b];
            let lower = (a.saturating_sub(1)..=(a + 1).min(g - 1)).any(|x| {
                (b.saturating_sub(1)..=(b + 1).min(g - 1))
                    .any(|y| (x, y) != (a, b) && costs[x * g + y] < c)
            });
            if !lower {
                starts.push((c, a, b));
            }
        }
    }
    starts.sort_by(|x, y| x.0.total_cmp(&y.0));
    starts.truncate(6);
    let mut optima: Vec<([f64; 2], Fit, f64, usize)> = Vec::new();
    let mut last_failure = None;
    for &(_, a, b) in &starts {
        match refine(targets, cache, [grid[a], grid[b]]) {
            Ok(opt) => {
                let same = |o: &([f64; 2], Fit, f64, usize)| {
                    (o.0[0] - opt.0[0]).abs() <= 1e-6 * (1e-3 + opt.0[0])
                        && (o.0[1] - opt.0[1]).abs() <= 1e-6 * (1e-3 + opt.0[1])
                };
                if !optima.iter().any(same) {
                    optima.push(opt);
                }
            }
            Err(e) => last_failure = Some(e),
        }
    }
    if optima.is_empty() {
        return Err(last_failure.unwrap_or(ModesError::IdentificationFailed {
            iterations: 0,
            cost: f64::INFINITY,
        }));
    }
    optima.sort_by(|x, y| x.2.total_cmp(&y.2));
    let nf = targets.frequencies_hz.len();
    let l = targets.length;
    let mut results = Vec::with_capacity(optima.len());
    for (p, fit, c, iterations) in optima {
        let ei = fit.c_k * l.powi(3);
        let rho_a = ei / (2.0 * PI * l * l * fit.c_f).powi(2);
        let beam = Beam::new(BeamParameters {
            length: l,
            mass_per_length: rho_a,
            flexural_rigidity: ei,
            payload_mass: p[0] * rho_a * l,
            payload_inertia: p[1] * rho_a * l.powi(3),
        })?;
        results.push(Candidate {
            beam,
            frequency_residuals: fit.residuals[..nf].to_vec(),
            stiffness_residuals: fit.residuals[nf..].to_vec(),
            cost: c,
            iterations,
        });
    }
    let best = results[0].clone();
    Ok(Identification {
        beam: best.beam,
        frequency_residuals: best.frequency_residuals,
        stiffness_residuals: best.stiffness_residuals,
        cost: best.cost,
        iterations: best.iterations,
        candidates: results,
    })
}

/// Projected Levenberg–Marquardt on (M, J) ≥ 0 from `p`.
fn refine(
    targets: &ModalTargets,
    cache: &mut ScanCache,
    mut p: [f64; 2],
) -> Result<([f64; 2], Fit, f64, usize), ModesError> {
    let mut f = |m: f64, j: f64| evaluate(targets, cache, m, j);
    let mut fit = f(p[0], p[1])?;
    let mut c = cost(&fit.residuals);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = c < 1e-28;
    while !converged && iterations < 500 {
        iterations += 1;
        // Jacobian by central differences (forward at the bound 0).
        let mut jac = [vec![], vec![]];
        for k in 0..2 {
            let h = 1e-6 * p[k].max(1e-3);
            let mut hi = p;
            hi[k] += h;
            let mut lo = p;
            let (den, rlo) = if p[k] - h >= 0.0 {
                lo[k] -= h;
                (2.0 * h, f(lo[0], lo[1])?.residuals)
            } else {
                (h, fit.residuals.clone())
            };
            let rhi = f(hi[0], hi[1])?.residuals;
            jac[k] = rhi.iter().zip(&rlo).map(|(a, b)| (a - b) / den).collect();
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let g = [dot(&jac[0], &fit.residuals), dot(&jac[1], &fit.residuals)];
        let h = [
            [dot(&jac[0], &jac[0]), dot(&jac[0], &jac[1])],
            [dot(&jac[1], &jac[0]), dot(&jac[1], &jac[1])],
        ];
        // Active set: a parameter at its bound with the gradient pushing it negative is frozen.
        let free = [p[0] > 0.0 || g[0] < 0.0, p[1] > 0.0 || g[1] < 0.0];
        let mut accepted = false;
        while lambda < 1e20 {
            let a = |i: usize, k: usize| match (free[i] && free[k], i == k) {
                (true, true) => h[i][i] * (1.0 + lambda) + 1e-300,
                (true, false) => h[i][k],
                (false, true) => 1.0,
                (false, false) => 0.0,
            };
            let rhs = [
                if free[0] { -g[0] } else { 0.0 },
                if free[1] { -g[1] } else { 0.0 },
            ];
            let det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
            let step = [
                (rhs[0] * a(1, 1) - a(0, 1) * rhs[1]) / det,
                (a(0, 0) * rhs[1] - a(1, 0) * rhs[0]) / det,
            ];
            let q = [(p[0] + step[0]).max(0.0), (p[1] + step[1]).max(0.0)];
            let trial = f(q[0], q[1])?;
            let ct = cost(&trial.residuals);
            if ct < c {
                let moved = (q[0] - p[0]).abs() + (q[1] - p[1]).abs();
                converged =
                    moved <= 1e-13 * (1.0 + p[0] + p[1]) || c - ct <= 1e-15 * c || ct < 1e-28;
                p = q;
                fit = trial;
                c = ct;
                lambda = (lambda / 3.0).max(1e-12);
                accepted = true;
                break;
            }
            lambda *= 4.0;
        }
        if !accepted {
            // No descent direction left: p is a (bound-constrained) stationary point.
            converged = true;
        }
    }
    if !converged {
        return Err(ModesError::IdentificationFailed {
            iterations,
            cost: c,
        });
    }
    Ok((p, fit, c, iterations))
}

impl Identification {
    /// The paper's benchmark beam, identified from the figures of §5
    /// ([`ModalTargets::de_luca_siciliano_1989`]).
    ///
    /// [`identify`] runs once per process: the result (the same for every call, since the
    /// targets are fixed) is kept and cloned on later calls, so a command that needs the
    /// benchmark arm in several places (its beam, its residuals, each scenario of `paper`)
    /// pays for one identification.
    ///
    /// # Errors
    /// Those of [`identify`] (none for these targets; the tests run it).
    pub fn de_luca_siciliano_1989() -> Result<Self, ModesError> {
        static BENCHMARK: std::sync::OnceLock<Identification> = std::sync::OnceLock::new();
        if let Some(id) = BENCHMARK.get() {
            return Ok(id.clone());
        }
        let id = identify(&ModalTargets::de_luca_siciliano_1989())?;
        Ok(BENCHMARK.get_or_init(|| id).clone())
    }
}

impl Beam {
    /// The paper's benchmark beam (§5), identified from L = 4 ft, f = (2.12, 14.3) Hz and
    /// k = (5.54, 198.56) lbf/ft by [`identify`]; see [`Identification::de_luca_siciliano_1989`]
    /// for the residuals.
    ///
    /// The identification's result is stored here (the shortest decimal forms of its f64
    /// values), so that a process that only needs the beam — every `flexarm run` of a scenario
    /// on the benchmark arm — does not pay the 1.6 ms of the identification; the test
    /// `the_stored_benchmark_beam_is_the_identified_one` checks that it is
    /// [`identify`]'s result bit for bit.
    ///
    /// # Errors
    /// Those of [`Beam::new`] (none for these stored values).
    pub fn de_luca_siciliano_1989() -> Result<Self, ModesError> {
        Self::new(BeamParameters {
            length: 4.0,
            mass_per_length: 0.005156777078222824,
            flexural_rigidity: 28.75235334602283,
            payload_mass: 0.00248528043101714,
            payload_inertia: 0.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stored_benchmark_beam_is_the_identified_one() {
        let identified = identify(&ModalTargets::de_luca_siciliano_1989())
            .unwrap()
            .beam;
        let stored = Beam::de_luca_siciliano_1989().unwrap();
        let bits = |b: &Beam| {
            let p = b.parameters();
            [
                p.length,
                p.mass_per_length,
                p.flexural_rigidity,
                p.payload_mass,
                p.payload_inertia,
            ]
            .map(f64::to_bits)
        };
        assert_eq!(bits(&stored), bits(&identified));
    }
}
