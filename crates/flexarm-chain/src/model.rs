//! The assumed-mode model of a planar flexible chain: B(q) q̈ + c(q, q̇) + Kδ + Fδ̇ + ∇U(q) = Sτ.

use crate::sweep::{
    Accelerations, Buffers, Dynamic, Job, Layout, Scratch, Workspace, dot, ldl_in_place, ldl_solve,
    lower_at,
};
use crate::{Chain, ChainError};
use flexarm_modes::{Scalar, cast};
use nalgebra::{DMatrix, DVector};

/// The constants of one link in the model's scalar type.
#[derive(Debug, Clone)]
pub(crate) struct LinkTerms<T> {
    pub length: T,
    /// ρA l.
    pub mass: T,
    /// ∫ρA x dx = ρA l²/2.
    pub first: T,
    /// ∫ρA x² dx = ρA l³/3.
    pub second: T,
    /// ∫ρA φ_j dx = ρA l ∫φ_j dξ.
    pub sigma0: Vec<T>,
    /// The body the link carries rigidly at its tip, in its tip frame: the payload (m_p, J_p)
    /// for the last link, nothing (0, 0) for the others (the next hub and links enter at the
    /// next link's step of the sweep, `sweep.rs`).
    pub tip_mass: T,
    pub tip_inertia: T,
    /// The per-mode constants the sweep reads, in one vector so that it slices them once per
    /// link (`sweep.rs`, [`crate::sweep::ModeTerms`] names the parts): σ₀, the two row
    /// coefficients, m_t φ(l), k, f, φ(l), φ'(l) (m entries each), then the mode block
    /// (m × m). The row coefficients are those of B's entries in the rows of the link's own
    /// modes with the tip body folded in (m_t, J_t = `tip_mass`, `tip_inertia`): against the
    /// translation of r_i along n, σ₀ + m_t φ(l); against the frame's turn,
    /// σ₁ + m_t l φ(l) + J_t φ'(l), σ₁ = ∫ρA x φ dx = ρA l² ∫ξφ dξ (the paper's σ_j); the mode
    /// block ∫ρA φφᵀ dx + m_t φ(l)φ(l)ᵀ + J_t φ'(l)φ'(l)ᵀ, row-major.
    pub sweep_terms: Vec<T>,
    /// φ_j(l).
    pub tip_value: Vec<T>,
    /// dφ_j/dx at l (physical slope: φ'_je/l).
    pub tip_slope: Vec<T>,
    /// k_j = EI/l³ ∫(φ_j'')² dξ.
    pub stiffness: Vec<T>,
    /// f_j = c √k_j.
    pub damping: Vec<T>,
    pub hub_inertia: T,
    pub hub_mass: T,
    /// Index of δ_{i,1} in q.
    pub offset: usize,
    /// Index of θ_i in chain order (θ₁, δ₁, θ₂, δ₂, …; see `sweep.rs`): i + Σ_{k<i} m_k.
    pub base: usize,
    /// The f64 shapes, for deflections along the link.
    pub shapes: flexarm_modes::ModeShapes,
}

/// The assumed-mode model of a planar chain of n flexible links, generic over the scalar (f64,
/// dual numbers, …), after De Luca & Siciliano (1991).
///
/// **Coordinates.** q = (θ₁ … θ_n, δ₁ … δ_n) with δ_i link i's m_i modal amplitudes; the state
/// is x = (q, q̇), 2N entries, N = n + Σm_i. For n = 1 this is the one-link arm's
/// (θ, δ, θ̇, δ̇).
///
/// **Kinematics.** Link i's frame turns by α_i = Σ_{k≤i} θ_k + Σ_{k<i} w_k'(l_k) (the E_k
/// rotation of link k's tip slope), so α is linear in q. A point at abscissa x of link i is
/// p = r_i + x e(α_i) + w_i(x) n(α_i), e = (cos, sin), n = (−sin, cos), w_i = Σφ_{ij}δ_{ij}; the
/// next joint is r_{i+1} = r_i + l_i e(α_i) + w_i(l_i) n(α_i), r₁ = 0, and r_{n+1} is the tip.
///
/// **Kinetic energy.** T = Σ_i [½Jh_i α̇_i² + ½mh_i|ṙ_i|² + ½∫ρA_i(|ṗ|² − α̇_i² w_i²)dx] +
/// ½m_p|ṙ_{n+1}|² + ½J_p(α̇_n + ẇ_n'(l_n))². Every body is taken exactly in these kinematics
/// except for one term: like the one-link model of De Luca & Siciliano (1989, §2), whose b₁₁
/// keeps the payload's M_L(Φ_eᵀδ)² but not the link's own ρA∫w²dx, each link's own
/// ½α̇_i²∫ρA_i w_i² dx (second order in its own deflection) is omitted. Everything a link
/// carries (the hubs, the links beyond, the payload) enters like the paper's payload. A
/// one-link chain is therefore the project's one-link model term by term. So
/// B(q) = Σ_bodies ∫ JᵀJ dm − Σ_i (∫ρA_i w_i²dx) a_i a_iᵀ, a_i = ∂α_i/∂q.
///
/// **Equations.** Lagrange's equations of T − U − ½δᵀKδ with the Rayleigh damping ½δ̇ᵀFδ̇:
/// B(q)q̈ + c(q, q̇) + Kδ + Fδ̇ + ∇U = Sτ, where c = Σ_bodies ∫Jᵀ(J̇q̇)dm corrected for the
/// omitted term (so c = Ḃq̇ − ½∇_q(q̇ᵀBq̇), the Christoffel terms of B: energy is conserved
/// without damping and torque), U = g Σ m y the gravity potential (exact in the kinematics),
/// and Sτ puts joint torque τ_i on θ_i (the virtual work of τ_i is τ_i δθ_i, θ_i being the
/// rotor's angle relative to the previous link's tip frame).
///
/// Every term is computed in one sweep from the base to the tip, carrying r_i, its Jacobian
/// and its velocity-product acceleration (O(N²) for B, O(N) per link otherwise).
#[derive(Debug, Clone)]
pub struct FlexibleChain<T: Scalar> {
    chain: Chain,
    pub(crate) links: Vec<LinkTerms<T>>,
    pub(crate) dof: usize,
    pub(crate) payload_mass: T,
    pub(crate) gravity: T,
    scratch: Scratch<T>,
    /// For each coordinate of q, its index in the sweep's chain order.
    pub(crate) chain_index: Vec<usize>,
    /// The number of modes of every link when all links have the same, for the sweep's
    /// constant-size instances (`sweep.rs`).
    pub(crate) uniform_modes: Option<usize>,
}

/// The velocity-independent and velocity-dependent terms of the equations at (q, q̇).
#[derive(Debug, Clone)]
pub struct ChainTerms<T: Scalar> {
    /// B(q), N × N, symmetric; positive definite in the small-deflection range (the omitted
    /// term ½α̇²∫ρA w² makes it indefinite for deflections of the order of the link, where the
    /// model does not apply).
    pub inertia: DMatrix<T>,
    /// h = c(q, q̇) + Kδ + Fδ̇ + ∇U(q), N entries: B q̈ + h = Sτ.
    pub bias: DVector<T>,
}

impl<T: Scalar> FlexibleChain<T> {
    /// The model of `chain`: every link's modes ([`Chain::link_shapes`]) and modal integrals
    /// are computed in f64 and converted to `T`.
    ///
    /// ∫φ dξ = (φ'''(1) − φ'''(0))/β⁴ (the beam equation φ'''' = β⁴φ integrated once) and the
    /// other integrals are those of the modes crate ([`flexarm_modes::ModeShapes`]).
    ///
    /// # Errors
    /// [`ChainError::Modes`] for a link whose eigenproblem fails, [`ChainError::NonFinite`] for
    /// a modal constant that overflows f64.
    ///
    /// ```
    /// use flexarm_chain::{Chain, FlexibleChain};
    /// let model = FlexibleChain::<f64>::new(&Chain::two_link_benchmark()?)?;
    /// assert_eq!(model.state_dim(), 12);
    /// # Ok::<(), flexarm_chain::ChainError>(())
    /// ```
    pub fn new(chain: &Chain) -> Result<Self, ChainError> {
        let mut links = Vec::with_capacity(chain.len());
        for (i, l) in chain.links().iter().enumerate() {
            let (shapes, q) = chain.link_problem(i)?;
            let (len, rho) = (l.length(), l.mass_per_length());
            let m = l.modes();
            let mut mass_phi = vec![0.0; m * m];
            for j in 0..m {
                for k in 0..m {
                    mass_phi[j * m + k] = rho * len * shapes.mass_integral(j, k);
                }
            }
            let sigma0: Vec<f64> = shapes
                .shapes()
                .iter()
                .map(|s| {
                    let (t, r) = (s.tip(), s.root());
                    rho * len * (t.shear - r.shear) / s.beta().powi(4)
                })
                .collect();
            let first_bad = |quantity: &'static str, v: &[f64]| {
                v.iter()
                    .find(|x| !x.is_finite())
                    .map(|&value| ChainError::NonFinite {
                        link: i,
                        quantity,
                        value,
                    })
            };
            let damping: Vec<f64> = q
                .stiffness
                .iter()
                .map(|k| l.modal_damping() * k.sqrt())
                .collect();
            let scalars = [rho * len, rho * len * len / 2.0, rho * len.powi(3) / 3.0];
            for (quantity, v) in [
                ("mass, first or second moment", &scalars[..]),
                ("integral of its mode shapes", &sigma0[..]),
                ("first moments", &q.sigma[..]),
                ("modal mass matrix", &mass_phi[..]),
                ("tip values", &q.tip_value[..]),
                ("tip slopes", &q.tip_slope[..]),
                ("modal stiffnesses", &q.stiffness[..]),
                ("modal damping", &damping[..]),
            ] {
                if let Some(e) = first_bad(quantity, v) {
                    return Err(e);
                }
            }
            let cv = |v: &[f64]| v.iter().map(|&x| cast::<T>(x)).collect::<Vec<T>>();
            // The payload rides on the last link's tip: its terms in that link's mode rows are
            // constants (see `LinkTerms::sweep_terms`).
            let (mt, jt) = if i + 1 == chain.len() {
                (chain.payload().mass, chain.payload().inertia)
            } else {
                (0.0, 0.0)
            };
            let slope: Vec<f64> = q.tip_slope.iter().map(|s| s / len).collect();
            let tv = &q.tip_value;
            let row_translation: Vec<f64> =
                sigma0.iter().zip(tv).map(|(s, v)| s + mt * v).collect();
            let row_turn: Vec<f64> = q
                .sigma
                .iter()
                .zip(tv)
                .zip(&slope)
                .map(|((s, v), d)| s + mt * len * v + jt * d)
                .collect();
            let mut row_modes = mass_phi;
            for j in 0..m {
                for k in 0..m {
                    row_modes[j * m + k] += mt * tv[j] * tv[k] + jt * slope[j] * slope[k];
                }
            }
            links.push(LinkTerms {
                length: cast(len),
                mass: cast(rho * len),
                first: cast(rho * len * len / 2.0),
                second: cast(rho * len.powi(3) / 3.0),
                sigma0: cv(&sigma0),
                tip_mass: cast(mt),
                tip_inertia: cast(jt),
                sweep_terms: cv(&[
                    &sigma0[..],
                    &row_translation,
                    &row_turn,
                    &tv.iter().map(|v| mt * v).collect::<Vec<_>>(),
                    &q.stiffness,
                    &damping,
                    tv,
                    &slope,
                    &row_modes,
                ]
                .concat()),
                tip_value: cv(&q.tip_value),
                tip_slope: cv(&slope),
                stiffness: cv(&q.stiffness),
                damping: cv(&damping),
                hub_inertia: cast(l.hub_inertia()),
                hub_mass: cast(l.hub_mass()),
                offset: chain.delta_offset(i),
                base: i + chain.links()[..i].iter().map(|l| l.modes()).sum::<usize>(),
                shapes,
            });
        }
        let mut chain_index = vec![0; chain.dof()];
        for (i, l) in links.iter().enumerate() {
            chain_index[i] = l.base;
            for k in 0..l.tip_value.len() {
                chain_index[l.offset + k] = l.base + 1 + k;
            }
        }
        Ok(Self {
            chain: chain.clone(),
            links,
            dof: chain.dof(),
            payload_mass: cast(chain.payload().mass),
            gravity: cast(chain.gravity()),
            scratch: Scratch::new(chain.dof()),
            chain_index,
            uniform_modes: match chain.links() {
                [first, rest @ ..] if rest.iter().all(|l| l.modes() == first.modes()) => {
                    Some(first.modes())
                }
                _ => None,
            },
        })
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }
    /// N = n + Σm_i.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// 2N.
    pub fn state_dim(&self) -> usize {
        2 * self.dof
    }
    /// Number of links (and joint torques) n.
    pub fn links(&self) -> usize {
        self.links.len()
    }
    /// The modal stiffnesses k_{i,j} of link i.
    ///
    /// # Panics
    /// If `i` is not below [`FlexibleChain::links`].
    #[track_caller]
    pub fn stiffness(&self, i: usize) -> &[T] {
        &self.links[i].stiffness
    }

    #[track_caller]
    fn check_len(&self, what: &'static str, v: &[T]) -> Result<(), ChainError> {
        if v.len() == self.dof {
            Ok(())
        } else {
            Err(ChainError::DimensionMismatch {
                what,
                expected: self.dof,
                got: v.len(),
            })
        }
    }

    /// B(q) and h(q, q̇) (see the type's docs): the equations are B q̈ + h = Sτ.
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `q` and `qdot` have N entries.
    pub fn terms(&self, q: &[T], qdot: &[T]) -> Result<ChainTerms<T>, ChainError> {
        self.check_len("q", q)?;
        self.check_len("qdot", qdot)?;
        let mut ws = Workspace::new(self.dof);
        self.sweep(&mut ws, q, qdot);
        let (n, c) = (self.dof, &self.chain_index);
        Ok(ChainTerms {
            inertia: DMatrix::from_fn(n, n, |i, k| ws.b_at(c[i], c[k])),
            bias: DVector::from_fn(n, |i, _| ws.h[c[i]]),
        })
    }

    /// B(q) alone.
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `q` has N entries.
    pub fn inertia(&self, q: &[T]) -> Result<DMatrix<T>, ChainError> {
        let zero = vec![T::zero(); self.dof];
        Ok(self.terms(q, &zero)?.inertia)
    }

    /// The generalized accelerations q̈ = B(q)⁻¹(Sτ − h(q, q̇)) for joint torques τ (n entries).
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] for wrong lengths, [`ChainError::NotPositiveDefinite`]
    /// if the LDLᵀ factorization of B fails (B not positive definite).
    pub fn accelerations(&self, q: &[T], qdot: &[T], tau: &[T]) -> Result<DVector<T>, ChainError> {
        if tau.len() != self.links.len() {
            return Err(ChainError::DimensionMismatch {
                what: "tau",
                expected: self.links.len(),
                got: tau.len(),
            });
        }
        self.check_len("q", q)?;
        self.check_len("qdot", qdot)?;
        let mut ws = Workspace::new(self.dof);
        let mut out = DVector::zeros(self.dof);
        if self.accelerations_in(&mut ws, q, qdot, tau, out.as_mut_slice()) {
            Ok(out)
        } else {
            Err(ChainError::NotPositiveDefinite)
        }
    }

    /// q̈ into `out` with the buffers of `ws` (sizes checked by the callers); false if B is not
    /// positive definite.
    fn accelerations_in(
        &self,
        ws: &mut Workspace<T>,
        q: &[T],
        qdot: &[T],
        tau: &[T],
        out: &mut [T],
    ) -> bool {
        self.sweep(ws, q, qdot);
        self.solve_in_chain_order(ws.buffers(), tau, out, Dynamic)
    }

    /// Runs `f` with the model's own workspace (a fresh one when another thread holds it).
    pub(crate) fn with_scratch<R>(&self, f: impl FnOnce(&mut Workspace<T>) -> R) -> R {
        match self.scratch.0.try_lock() {
            Ok(mut ws) => f(&mut ws),
            Err(_) => f(&mut Workspace::new(self.dof)),
        }
    }

    /// The generalized forces Q = B(q) q̈ + h(q, q̇) that give the accelerations q̈ (inverse
    /// dynamics, N entries; for a chain without modes the joint torques: the rigid chain's
    /// computed torque). No allocation.
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `q`, `qdot`, `qddot` and `out` have N entries.
    pub fn generalized_forces(
        &self,
        q: &[T],
        qdot: &[T],
        qddot: &[T],
        out: &mut [T],
    ) -> Result<(), ChainError> {
        for (what, v) in [("q", q), ("qdot", qdot), ("qddot", qddot)] {
            self.check_len(what, v)?;
        }
        self.check_len("out", out)?;
        let c = &self.chain_index;
        self.with_scratch(|ws| {
            self.sweep(ws, q, qdot);
            for (o, &ci) in out.iter_mut().zip(c) {
                let mut v = ws.h[ci];
                for (&ck, &a) in c.iter().zip(qddot) {
                    v += ws.b_at(ci, ck) * a;
                }
                *o = v;
            }
        });
        Ok(())
    }

    /// The joint torques τ for which the joints accelerate as θ̈ = a (n entries) with the
    /// deflections free: the δ rows of B q̈ + h = Sτ give δ̈ = −B_δδ⁻¹(B_δθ a + h_δ), the θ rows
    /// τ = B_θθ a + B_θδ δ̈ + h_θ (joint inversion, the paper's §3.2 for n joints). No
    /// allocation.
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] for wrong lengths, [`ChainError::NotPositiveDefinite`]
    /// if B_δδ is not positive definite at q.
    pub fn joint_inversion_torques(
        &self,
        q: &[T],
        qdot: &[T],
        a: &[T],
        tau: &mut [T],
    ) -> Result<(), ChainError> {
        self.check_len("q", q)?;
        self.check_len("qdot", qdot)?;
        let nj = self.links.len();
        for (what, v) in [("a", a.len()), ("tau", tau.len())] {
            if v != nj {
                return Err(ChainError::DimensionMismatch {
                    what,
                    expected: nj,
                    got: v,
                });
            }
        }
        if self.with_buffers(JointInversion { q, qdot, a, tau }) {
            Ok(())
        } else {
            Err(ChainError::NotPositiveDefinite)
        }
    }

    /// ẋ = (q̇, q̈) for the state x = (q, q̇) and joint torques τ (n entries). A state at which
    /// B is not positive definite (far outside the small-deflection range) gives NaN
    /// accelerations, which the simulator reports as a divergence. No allocation: chains of up
    /// to three links with the same number of modes each and up to ten coordinates N run on
    /// stack arrays of constant size, others on the model's own workspace (allocated once).
    ///
    /// # Panics
    /// If `x` or `dx` does not have 2N entries or `tau` n entries.
    #[track_caller]
    pub fn rhs(&self, x: &[T], tau: &[T], dx: &mut [T]) {
        let n = self.dof;
        assert!(
            x.len() == 2 * n && dx.len() == 2 * n && tau.len() == self.links.len(),
            "state {} / derivative {} / torques {} entries, expected {} / {} / {}",
            x.len(),
            dx.len(),
            tau.len(),
            2 * n,
            2 * n,
            self.links.len()
        );
        let (q, qd) = x.split_at(n);
        let (dq, dqd) = dx.split_at_mut(n);
        dq.copy_from_slice(qd);
        let ok = self.with_buffers(Accelerations {
            q,
            qd,
            tau,
            out: dqd,
        });
        if !ok {
            dqd.fill(cast(f64::NAN));
        }
    }

    /// The total energy ½q̇ᵀB(q)q̇ + ½δᵀKδ + U(q) (U = g Σ m y).
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `x` has 2N entries.
    pub fn energy(&self, x: &[T]) -> Result<T, ChainError> {
        if x.len() != 2 * self.dof {
            return Err(ChainError::DimensionMismatch {
                what: "x",
                expected: 2 * self.dof,
                got: x.len(),
            });
        }
        let (q, qd) = x.split_at(self.dof);
        let b = self.inertia(q)?;
        let v = DVector::from_column_slice(qd);
        let kinetic = (v.transpose() * &b * &v)[(0, 0)] * cast::<T>(0.5);
        let mut elastic = T::zero();
        for l in &self.links {
            for (j, &k) in l.stiffness.iter().enumerate() {
                elastic += k * q[l.offset + j] * q[l.offset + j];
            }
        }
        Ok(kinetic + elastic * cast::<T>(0.5) + self.potential(q))
    }

    /// The gravity potential U(q) = g Σ m y of hubs, links and payload.
    fn potential(&self, q: &[T]) -> T {
        let g = self.gravity;
        let (mut alpha, mut ry) = (T::zero(), T::zero());
        let mut u = T::zero();
        for (i, l) in self.links.iter().enumerate() {
            alpha += q[i];
            let (s, c) = alpha.sin_cos();
            let d = &q[l.offset..l.offset + l.tip_value.len()];
            u += l.hub_mass * ry;
            u += l.mass * ry + l.first * s + dot(&l.sigma0, d) * c;
            ry += l.length * s + dot(&l.tip_value, d) * c;
            alpha += dot(&l.tip_slope, d);
        }
        u += self.payload_mass * ry;
        u * g
    }

    /// The joint positions r₁ = 0, r₂, …, r_n and the tip r_{n+1} in the base frame (length
    /// units), n + 1 points.
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `q` has N entries.
    pub fn joint_positions(&self, q: &[T]) -> Result<Vec<[T; 2]>, ChainError> {
        self.check_len("q", q)?;
        let mut out = vec![[T::zero(); 2]];
        self.walk_joints(q, |r| out.push(r));
        Ok(out)
    }

    /// r₂, …, r_{n+1} from the base (r_{i+1} = r_i + l_i e_i + w_i(l_i) n_i) handed to `f` in
    /// turn; q has N entries (the caller's to check).
    fn walk_joints(&self, q: &[T], mut f: impl FnMut([T; 2])) {
        let (mut alpha, mut r) = (T::zero(), [T::zero(); 2]);
        for (i, l) in self.links.iter().enumerate() {
            alpha += q[i];
            let (s, c) = alpha.sin_cos();
            let d = dot(&l.tip_value, &q[l.offset..l.offset + l.tip_value.len()]);
            r = [r[0] + l.length * c - d * s, r[1] + l.length * s + d * c];
            f(r);
            alpha += dot(&l.tip_slope, &q[l.offset..l.offset + l.tip_value.len()]);
        }
    }

    /// Link i's deflection w_i(x) = Σ_j φ_{ij}(x/l_i) δ_{ij} at abscissa x ∈ [0, l_i] (length
    /// units), in the link's own frame.
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `q` has N entries or for `i` out of range,
    /// [`ChainError::InvalidParameter`] (key `x`) for x outside [0, l_i].
    pub fn deflection(&self, i: usize, x: f64, q: &[T]) -> Result<T, ChainError> {
        self.check_len("q", q)?;
        let l = self.links.get(i).ok_or(ChainError::DimensionMismatch {
            what: "link index",
            expected: self.links.len(),
            got: i,
        })?;
        let len = flexarm_modes::to_f64(l.length);
        if !(0.0..=len).contains(&x) {
            return Err(ChainError::InvalidParameter {
                key: "x".into(),
                value: x,
                reason: "must lie on the link, in [0, l]",
            });
        }
        let m = l.tip_value.len();
        let mut w = T::zero();
        for (s, &d) in l.shapes.shapes().iter().zip(&q[l.offset..l.offset + m]) {
            w += cast::<T>(s.value(x / len).map_err(|_| ChainError::InvalidParameter {
                key: "x".into(),
                value: x,
                reason: "must lie on the link, in [0, l]",
            })?) * d;
        }
        Ok(w)
    }

    /// The tip position r_{n+1} (length units).
    ///
    /// # Errors
    /// [`ChainError::DimensionMismatch`] unless `q` has N entries.
    pub fn tip_position(&self, q: &[T]) -> Result<[T; 2], ChainError> {
        self.check_len("q", q)?;
        let mut r = [T::zero(); 2];
        self.walk_joints(q, |p| r = p);
        Ok(r)
    }
}

/// Joint inversion's torques ([`FlexibleChain::joint_inversion_torques`], lengths checked
/// there) on a [`Buffers`]; false if B_δδ is not positive definite.
struct JointInversion<'a, T> {
    q: &'a [T],
    qdot: &'a [T],
    a: &'a [T],
    tau: &'a mut [T],
}

impl<T: Scalar> Job<T> for JointInversion<'_, T> {
    type Out = bool;
    #[inline(always)]
    fn run<S: Layout>(self, model: &FlexibleChain<T>, mut w: Buffers<'_, T>, sizes: S) -> bool {
        let Self { q, qdot, a, tau } = self;
        model.sweep_into(&mut w, q, qdot, sizes);
        let Buffers {
            b, h, c, r, inv, ..
        } = w;
        // The sizes as the layout states them (constants for `Uniform`, so that the loops
        // below unroll and their indices fold).
        let n = h.len();
        let links = &model.links[..sizes.links(model.links.len())];
        let nj = links.len();
        let flex = n - nj;
        // In chain order (`sweep.rs`) the joints sit at their links' `base`, the deflections,
        // in the model's order, at increasing positions: the δ rows' entries of B's lower
        // triangle are read directly, a θ column through the symmetry.
        let b = &*b;
        let sym = |i: usize, k: usize| lower_at(b, n, i, k);
        let pos = |j: usize| sizes.position(j, &model.chain_index);
        let joint = |i: usize| sizes.base(i, links[i].base);
        // B_δδ into c (rows of its lower triangle), −(B_δθ a + h_δ) into r.
        for i in 0..flex {
            let fi = pos(nj + i);
            for (k, ck) in c[i * flex..=i * flex + i].iter_mut().enumerate() {
                *ck = b[fi * n + pos(nj + k)];
            }
            let mut v = h[fi];
            for (l, &ak) in a[..nj].iter().enumerate() {
                v += sym(fi, joint(l)) * ak;
            }
            r[i] = -v;
        }
        if flex > 0 {
            if !ldl_in_place(&mut c[..flex * flex], flex, &mut inv[..flex]) {
                return false;
            }
            ldl_solve(&c[..flex * flex], flex, &inv[..flex], &mut r[..flex]);
        }
        for (i, t) in tau[..nj].iter_mut().enumerate() {
            let ti = joint(i);
            let mut v = h[ti];
            for (l, &ak) in a[..nj].iter().enumerate() {
                v += sym(ti, joint(l)) * ak;
            }
            for (k, &dk) in r[..flex].iter().enumerate() {
                v += sym(ti, pos(nj + k)) * dk;
            }
            *t = v;
        }
        true
    }
}

/// The chain as a plant with n inputs, the joint torques: ẋ = [`FlexibleChain::rhs`] (no
/// allocation after the first call; the time t does not enter).
impl<T: Scalar> flexarm_dynamics::MultiPlant<T> for FlexibleChain<T> {
    fn state_dim(&self) -> usize {
        2 * self.dof
    }
    fn inputs(&self) -> usize {
        self.links.len()
    }
    /// # Panics
    /// As [`FlexibleChain::rhs`].
    #[track_caller]
    fn rhs_inputs(&self, _t: T, x: &[T], u: &[T], dx: &mut [T]) {
        self.rhs(x, u, dx);
    }
    /// [`Chain::evaluation_work`]: 2N + N³/200 for N coordinates (with the state size alone,
    /// sixteen links of fifty modes would have had an hour and more of default budget).
    fn evaluation_work(&self) -> f64 {
        self.chain().evaluation_work()
    }
    fn kinematics(&self) -> Option<&dyn flexarm_dynamics::ChainKinematics<T>> {
        Some(self)
    }
}

/// The chain's kinematics for the simulator's record.
impl<T: Scalar> flexarm_dynamics::ChainKinematics<T> for FlexibleChain<T> {
    fn link_lengths(&self) -> Vec<f64> {
        self.chain.links().iter().map(|l| l.length()).collect()
    }
    /// # Panics
    /// If `x` does not have 2N entries.
    #[track_caller]
    fn joint_positions(&self, x: &[T]) -> Vec<[T; 2]> {
        assert_eq!(x.len(), 2 * self.dof, "a state of the chain");
        self.joint_positions(&x[..self.dof])
            .expect("q has N entries")
    }
    /// # Panics
    /// If `x` does not have 2N entries.
    #[track_caller]
    fn tip_deflections(&self, x: &[T]) -> Vec<T> {
        let mut out = vec![T::zero(); self.links.len()];
        flexarm_dynamics::ChainKinematics::tip_deflections_into(self, x, &mut out);
        out
    }
    /// [`FlexibleChain::tip_position`] of the state's q (no allocation).
    ///
    /// # Panics
    /// If `x` does not have 2N entries.
    #[track_caller]
    fn tip_position(&self, x: &[T]) -> [T; 2] {
        assert_eq!(x.len(), 2 * self.dof, "a state of the chain");
        self.tip_position(&x[..self.dof]).expect("q has N entries")
    }
    /// No allocation.
    ///
    /// # Panics
    /// If `x` does not have 2N entries or `out` n.
    #[track_caller]
    fn tip_deflections_into(&self, x: &[T], out: &mut [T]) {
        assert_eq!(x.len(), 2 * self.dof, "a state of the chain");
        assert_eq!(out.len(), self.links.len(), "one deflection per link");
        for (o, l) in out.iter_mut().zip(&self.links) {
            *o = dot(&l.tip_value, &x[l.offset..l.offset + l.tip_value.len()]);
        }
    }
}
