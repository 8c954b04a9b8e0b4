//! The assumed-mode model of a planar flexible chain: B(q) q̈ + c(q, q̇) + Kδ + Fδ̇ + ∇U(q) = Sτ.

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
    /// ∫ρA x φ_j dx = ρA l² ∫ξφ_j dξ (the paper's σ_j).
    pub sigma1: Vec<T>,
    /// ∫ρA φ_jφ_k dx, row-major m × m.
    pub mass_phi: Vec<T>,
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
    payload_mass: T,
    payload_inertia: T,
    gravity: T,
    scratch: Scratch<T>,
    /// Per link, the coordinates its base moves with (θ₁ … θ_i and the modes of the links
    /// before it); the last entry, every coordinate (the payload's).
    active: Vec<Vec<usize>>,
    /// For each entry of `active`, its pairs (j, k), k at or before j in the list, with the
    /// index of B's lower-triangle entry (row-major) they add to.
    pairs: Vec<Vec<(usize, usize, usize)>>,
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

/// The buffers of one evaluation of the equations, kept between evaluations so that the
/// right-hand side allocates nothing.
#[derive(Debug, Clone)]
pub(crate) struct Workspace<T: Scalar> {
    a: Vec<T>,
    jx: Vec<T>,
    jy: Vec<T>,
    v: Vec<T>,
    u: Vec<T>,
    /// B's lower triangle, row by row (see `sweep`).
    b: Vec<T>,
    h: DVector<T>,
    /// The reciprocals 1/D of an LDLᵀ factor's diagonal.
    inv: Vec<T>,
    /// A factor of a diagonal block of B (joint inversion's B_δδ), rows of its lower triangle.
    c: Vec<T>,
    /// A right-hand side of the same size.
    r: Vec<T>,
}

impl<T: Scalar> Workspace<T> {
    fn new(n: usize) -> Self {
        Self {
            a: vec![T::zero(); n],
            jx: vec![T::zero(); n],
            jy: vec![T::zero(); n],
            v: vec![T::zero(); n],
            u: vec![T::zero(); n],
            b: vec![T::zero(); n * n],
            h: DVector::zeros(n),
            inv: vec![T::zero(); n],
            c: vec![T::zero(); n * n],
            r: vec![T::zero(); n],
        }
    }
}

/// The model's own workspace for [`FlexibleChain::rhs`] behind a lock, so that the model stays
/// `Sync`; an evaluation that finds it taken (another thread using the same model) uses a fresh
/// one. A clone starts with its own.
struct Scratch<T: Scalar>(std::sync::Mutex<Workspace<T>>, usize);

impl<T: Scalar> Scratch<T> {
    fn new(n: usize) -> Self {
        Self(std::sync::Mutex::new(Workspace::new(n)), n)
    }
}

impl<T: Scalar> Clone for Scratch<T> {
    fn clone(&self) -> Self {
        Self::new(self.1)
    }
}

impl<T: Scalar> std::fmt::Debug for Scratch<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Scratch")
    }
}

/// B = L D Lᵀ in place in the lower triangle of the n × n buffer `b` stored row by row (entry
/// (i, k), i ≥ k, at `i * n + k`; the upper triangle is not read): L's strict lower part
/// replaces B's, and `inv` receives 1/D (unit diagonal of L implied). False if B is not
/// numerically positive definite (some D_i ≤ 0). Written here because nalgebra's Cholesky
/// consumes its matrix and the right-hand side must not allocate; the square-root-free form
/// shortens the dependency chain of the small factorization, and rows are contiguous, so every
/// inner product runs over two slices.
fn ldl_in_place<T: Scalar>(b: &mut [T], n: usize, inv: &mut [T]) -> bool {
    for i in 0..n {
        let (done, rest) = b.split_at_mut(i * n);
        let row = &mut rest[..=i];
        // row[k] holds (L D)_{ik} while the row is built, L_{ik} once it is.
        for j in 0..i {
            let lj = &done[j * n..j * n + j];
            let s = row[..j]
                .iter()
                .zip(lj)
                .fold(T::zero(), |s, (&x, &y)| s + x * y);
            row[j] -= s;
        }
        let mut d = row[i];
        for (j, r) in row[..i].iter_mut().enumerate() {
            let l = *r * inv[j];
            d -= l * *r;
            *r = l;
        }
        if d.partial_cmp(&T::zero()) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        row[i] = d;
        inv[i] = T::one() / d;
    }
    true
}

/// x ← (L D Lᵀ)⁻¹ x for the factor of [`ldl_in_place`].
fn ldl_solve<T: Scalar>(l: &[T], n: usize, inv: &[T], x: &mut [T]) {
    for i in 0..n {
        let s = l[i * n..i * n + i]
            .iter()
            .zip(&x[..i])
            .fold(T::zero(), |s, (&a, &b)| s + a * b);
        x[i] -= s;
    }
    for (xi, &d) in x.iter_mut().zip(inv) {
        *xi *= d;
    }
    // Lᵀ x = y by columns of Lᵀ, i.e. rows of L.
    for i in (0..n).rev() {
        let xi = x[i];
        for (xk, &lik) in x[..i].iter_mut().zip(&l[i * n..i * n + i]) {
            *xk -= lik * xi;
        }
    }
}

fn dot<T: Scalar>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).fold(T::zero(), |s, (&x, &y)| s + x * y)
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
            links.push(LinkTerms {
                length: cast(len),
                mass: cast(rho * len),
                first: cast(rho * len * len / 2.0),
                second: cast(rho * len.powi(3) / 3.0),
                sigma0: cv(&sigma0),
                sigma1: cv(&q.sigma),
                mass_phi: cv(&mass_phi),
                tip_value: cv(&q.tip_value),
                tip_slope: cv(&q.tip_slope.iter().map(|s| s / len).collect::<Vec<_>>()),
                stiffness: cv(&q.stiffness),
                damping: cv(&damping),
                hub_inertia: cast(l.hub_inertia()),
                hub_mass: cast(l.hub_mass()),
                offset: chain.delta_offset(i),
                shapes,
            });
        }
        let n = chain.dof();
        let mut active = Vec::with_capacity(chain.len() + 1);
        let mut current: Vec<usize> = Vec::with_capacity(n);
        for (i, l) in links.iter().enumerate() {
            current.push(i);
            active.push(current.clone());
            current.extend(l.offset..l.offset + l.tip_value.len());
        }
        active.push(current);
        let pairs = active
            .iter()
            .map(|set| {
                let mut v = Vec::with_capacity(set.len() * (set.len() + 1) / 2);
                for (p, &j) in set.iter().enumerate() {
                    for &k in &set[..=p] {
                        v.push((j.max(k) * n + j.min(k), j, k));
                    }
                }
                v
            })
            .collect();
        Ok(Self {
            chain: chain.clone(),
            links,
            dof: chain.dof(),
            payload_mass: cast(chain.payload().mass),
            payload_inertia: cast(chain.payload().inertia),
            gravity: cast(chain.gravity()),
            scratch: Scratch::new(chain.dof()),
            active,
            pairs,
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
        let n = self.dof;
        let b = DMatrix::from_fn(n, n, |i, k| ws.b[i.max(k) * n + i.min(k)]);
        Ok(ChainTerms {
            inertia: b,
            bias: ws.h,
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
        for (o, &h) in out.iter_mut().zip(ws.h.iter()) {
            *o = -h;
        }
        for (o, &t) in out.iter_mut().zip(tau) {
            *o += t;
        }
        let n = self.dof;
        if !ldl_in_place(&mut ws.b, n, &mut ws.inv) {
            return false;
        }
        ldl_solve(&ws.b, n, &ws.inv, out);
        true
    }

    /// Runs `f` with the model's own workspace (a fresh one when another thread holds it).
    fn with_scratch<R>(&self, f: impl FnOnce(&mut Workspace<T>) -> R) -> R {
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
        let n = self.dof;
        self.with_scratch(|ws| {
            self.sweep(ws, q, qdot);
            let b = &ws.b;
            for (i, o) in out.iter_mut().enumerate() {
                let mut v = ws.h[i];
                for (k, &a) in qddot.iter().enumerate() {
                    v += b[i.max(k) * n + i.min(k)] * a;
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
        let (n, flex) = (self.dof, self.dof - nj);
        let ok = self.with_scratch(|ws| {
            self.sweep(ws, q, qdot);
            let Workspace {
                b, h, c, r, inv, ..
            } = ws;
            let at = |i: usize, k: usize| b[i.max(k) * n + i.min(k)];
            // B_δδ into c (rows of its lower triangle), −(B_δθ a + h_δ) into r.
            for i in 0..flex {
                for k in 0..=i {
                    c[i * flex + k] = at(nj + i, nj + k);
                }
                let mut v = h[nj + i];
                for (k, &ak) in a.iter().enumerate() {
                    v += at(nj + i, k) * ak;
                }
                r[i] = -v;
            }
            if flex > 0 {
                if !ldl_in_place(&mut c[..flex * flex], flex, &mut inv[..flex]) {
                    return false;
                }
                ldl_solve(&c[..flex * flex], flex, &inv[..flex], &mut r[..flex]);
            }
            for (i, t) in tau.iter_mut().enumerate() {
                let mut v = h[i];
                for (k, &ak) in a.iter().enumerate() {
                    v += at(i, k) * ak;
                }
                for (k, &dk) in r[..flex].iter().enumerate() {
                    v += at(i, nj + k) * dk;
                }
                *t = v;
            }
            true
        });
        if ok {
            Ok(())
        } else {
            Err(ChainError::NotPositiveDefinite)
        }
    }

    /// ẋ = (q̇, q̈) for the state x = (q, q̇) and joint torques τ (n entries). A state at which
    /// B is not positive definite (far outside the small-deflection range) gives NaN
    /// accelerations, which the simulator reports as a divergence.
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
        let ok = self.with_scratch(|ws| self.accelerations_in(ws, q, qd, tau, dqd));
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
        let (mut alpha, mut r) = (T::zero(), [T::zero(); 2]);
        let mut out = vec![r];
        for (i, l) in self.links.iter().enumerate() {
            alpha += q[i];
            let (s, c) = alpha.sin_cos();
            let d = dot(&l.tip_value, &q[l.offset..l.offset + l.tip_value.len()]);
            r = [r[0] + l.length * c - d * s, r[1] + l.length * s + d * c];
            out.push(r);
            alpha += dot(&l.tip_slope, &q[l.offset..l.offset + l.tip_value.len()]);
        }
        Ok(out)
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
        let points = self.joint_positions(q)?;
        Ok(points[points.len() - 1])
    }

    /// The one sweep from the base: B into the lower triangle of `ws.b`, stored row
    /// by row (entry (i, k), i ≥ k, at `i * N + k`; the rest is not written), and h into `ws.h`.
    ///
    /// Link i's terms involve only the coordinates its base moves with (θ₁ … θ_i and the
    /// modes of links before it, kept in `self.active`, with their pairs in `self.pairs`) and its own modes, so each product runs
    /// over those; every point mass at r_i (hub and link) enters B as one product.
    fn sweep(&self, ws: &mut Workspace<T>, q: &[T], qd: &[T]) {
        let n = self.dof;
        let zero = T::zero();
        let two: T = cast(2.0);
        let g = self.gravity;
        let Workspace {
            a,
            jx,
            jy,
            v,
            u,
            b,
            h,
            ..
        } = ws;
        for x in [&mut *a, &mut *jx, &mut *jy] {
            x.fill(zero);
        }
        b.fill(zero);
        h.fill(zero);
        let b = b.as_mut_slice();
        let h = h.as_mut_slice();
        let (mut alpha, mut alpha_dot) = (zero, zero);
        // The part of r̈_i that does not depend on q̈.
        let (mut bx, mut by) = (zero, zero);
        for (i, l) in self.links.iter().enumerate() {
            let m = l.tip_value.len();
            let (off, end) = (l.offset, l.offset + m);
            let (dl, ddl) = (&q[off..end], &qd[off..end]);
            a[i] += T::one();
            let active = &self.active[i];
            alpha += q[i];
            alpha_dot += qd[i];
            let (sn, cs) = alpha.sin_cos();
            let (ex, ey, nx, ny) = (cs, sn, -sn, cs);
            let ad = alpha_dot;
            // Every mass at r_i: the hub's, and the link's as if there.
            let mass = l.hub_mass + l.mass;
            let w0 = dot(&l.sigma0, dl);
            let w0d = dot(&l.sigma0, ddl);
            // ∫ρA (x n − w e) dx, the moment arm of the link about r_i.
            let (px, py) = (l.first * nx - w0 * ex, l.first * ny - w0 * ey);
            {
                // v = J_rᵀ p, u = J_rᵀ n on the active coordinates.
                for &j in active.iter() {
                    v[j] = jx[j] * px + jy[j] * py;
                    u[j] = jx[j] * nx + jy[j] * ny;
                }
                // m J_rᵀJ_r + (v aᵀ + a vᵀ) + (Jh + J₀) a aᵀ, the rotor turning with the frame.
                let c_aa = l.hub_inertia + l.second;
                for &(at, j, k) in &self.pairs[i] {
                    b[at] += mass * (jx[j] * jx[k] + jy[j] * jy[k])
                        + v[j] * a[k]
                        + a[j] * v[k]
                        + c_aa * a[j] * a[k];
                }
                // The link's own modes (indices above every active one): the cross terms
                // J_rᵀ n σ₀ᵀ + a σ₁ᵀ and ∫ρA φφᵀ.
                for kk in 0..m {
                    let row = off + kk;
                    for &j in active.iter() {
                        b[row * n + j] += u[j] * l.sigma0[kk] + a[j] * l.sigma1[kk];
                    }
                    for k2 in 0..=kk {
                        b[row * n + off + k2] += l.mass_phi[kk * m + k2];
                    }
                }
            }
            // Velocity-product terms: the masses at r_i, the distributed part of ∫Jᵀ(J̇q̇) dm
            // (the link's own α̇²∫ρA w² terms cancel against the omitted energy term, see the
            // type's docs), and gravity.
            let fx = mass * bx - ad * ad * (l.first * ex + w0 * nx) - two * ad * w0d * ex;
            let fy = mass * (by + g) - ad * ad * (l.first * ey + w0 * ny) - two * ad * w0d * ey;
            let moment = px * bx + py * (by + g);
            let normal = nx * bx + ny * (by + g);
            for &j in active.iter() {
                h[j] += jx[j] * fx + jy[j] * fy + a[j] * moment;
            }
            for k in 0..m {
                h[off + k] += l.sigma0[k] * normal + l.stiffness[k] * dl[k] + l.damping[k] * ddl[k];
            }
            // Advance to r_{i+1} = r_i + l e + w(l) n.
            let d = dot(&l.tip_value, dl);
            let dd = dot(&l.tip_value, ddl);
            let (qx, qy) = (l.length * nx - d * ex, l.length * ny - d * ey);
            for &j in active.iter() {
                let aj = a[j];
                jx[j] += qx * aj;
                jy[j] += qy * aj;
            }
            for k in 0..m {
                jx[off + k] += nx * l.tip_value[k];
                jy[off + k] += ny * l.tip_value[k];
                // The next frame turns with this link's tip slope.
                a[off + k] += l.tip_slope[k];
            }
            bx += -ad * ad * (l.length * ex + d * nx) - two * ad * dd * ex;
            by += -ad * ad * (l.length * ey + d * ny) - two * ad * dd * ey;
            alpha += dot(&l.tip_slope, dl);
            alpha_dot += dot(&l.tip_slope, ddl);
        }
        // The payload: its mass at the tip, its inertia turning with the tip's frame.
        let (mp, jp) = (self.payload_mass, self.payload_inertia);
        let last = self.links.len();
        if mp != zero || jp != zero {
            for &(at, j, k) in &self.pairs[last] {
                b[at] += mp * (jx[j] * jx[k] + jy[j] * jy[k]) + jp * a[j] * a[k];
            }
        }
        if mp != zero {
            for &j in &self.active[last] {
                h[j] += mp * (jx[j] * bx + jy[j] * (by + g));
            }
        }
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
        assert_eq!(x.len(), 2 * self.dof, "a state of the chain");
        self.links
            .iter()
            .map(|l| dot(&l.tip_value, &x[l.offset..l.offset + l.tip_value.len()]))
            .collect()
    }
}
