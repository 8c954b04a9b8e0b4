//! The equations' terms in one sweep from the base to the tip, and the small LDLᵀ
//! factorization that solves them: the right-hand side's inner loop.
//!
//! **Chain order.** Inside the sweep the coordinates are numbered along the chain,
//! θ₁, δ₁, θ₂, δ₂, …, θ_n, δ_n (the model's q is θ₁ … θ_n, δ₁ … δ_n; for one link the two
//! orders agree). In chain order everything link i's base moves with (θ₁ … θ_i and the modes of
//! the links before it) is the leading block [0, p_i), p_i = i + Σ_{k<i} m_k, and link i's own
//! modes follow at [p_i, p_i + m_i): every product of the sweep runs over contiguous slices,
//! which the compiler vectorizes and checks once, instead of over index lists.
//!
//! **Fixed sizes.** For a chain of one, two or three links with the same number of modes M
//! each and N ≤ [`FIXED_MAX`] coordinates, the right-hand side and joint inversion's torques
//! run the same sweep, factorization and solve on stack arrays of the constant size N
//! ([`Fixed`]) with the chain's sizes as constants ([`Uniform`]): no lock and no heap
//! workspace, and every length and loop count the compiler sees is a constant (the sweep is
//! inlined into each (L, M) instance, and its loops unroll). Other chains use the model's heap
//! [`Workspace`] and the sizes it holds ([`Dynamic`]); both give the same numbers, bit for bit
//! (the same operations in the same order). BENCHMARKS.md (section "Chains") has the effect on
//! the two-link benchmark.

use crate::FlexibleChain;
use flexarm_modes::{Scalar, cast};

/// The buffers of one evaluation of the equations, kept between evaluations so that the
/// right-hand side allocates nothing. Vectors of N entries in chain order (see the module's
/// docs) unless said otherwise.
#[derive(Debug, Clone)]
pub(crate) struct Workspace<T: Scalar> {
    /// ∂α/∂q of the current link's frame.
    a: Vec<T>,
    /// ∂r/∂q of the current joint, x and y.
    jx: Vec<T>,
    jy: Vec<T>,
    v: Vec<T>,
    u: Vec<T>,
    /// B's lower triangle, row by row: entry (i, k), i ≥ k, at `i * N + k` (the upper
    /// triangle is not written).
    pub b: Vec<T>,
    /// h = c + Kδ + Fδ̇ + ∇U.
    pub h: Vec<T>,
    /// The reciprocals 1/D of an LDLᵀ factor's diagonal.
    pub inv: Vec<T>,
    /// A factor of a diagonal block of B (joint inversion's B_δδ), rows of its lower triangle.
    pub c: Vec<T>,
    /// A right-hand side of N entries.
    pub r: Vec<T>,
}

/// The buffers of one evaluation, borrowed from a [`Workspace`] or a [`Fixed`]: vectors of N
/// entries and two N × N row-major buffers (fields as [`Workspace`]'s).
pub(crate) struct Buffers<'w, T> {
    a: &'w mut [T],
    jx: &'w mut [T],
    jy: &'w mut [T],
    v: &'w mut [T],
    u: &'w mut [T],
    pub b: &'w mut [T],
    pub h: &'w mut [T],
    pub inv: &'w mut [T],
    pub c: &'w mut [T],
    pub r: &'w mut [T],
}

impl<T: Scalar> Workspace<T> {
    /// The buffers for a sweep: the ones it accumulates into (a, jx, jy, b, h) zeroed.
    pub fn cleared(&mut self) -> Buffers<'_, T> {
        let zero = T::zero();
        for x in [
            &mut self.a,
            &mut self.jx,
            &mut self.jy,
            &mut self.h,
            &mut self.b,
        ] {
            x.fill(zero);
        }
        self.buffers()
    }

    /// The buffers as they are.
    pub fn buffers(&mut self) -> Buffers<'_, T> {
        Buffers {
            a: &mut self.a,
            jx: &mut self.jx,
            jy: &mut self.jy,
            v: &mut self.v,
            u: &mut self.u,
            b: &mut self.b,
            h: &mut self.h,
            inv: &mut self.inv,
            c: &mut self.c,
            r: &mut self.r,
        }
    }

    pub fn new(n: usize) -> Self {
        Self {
            a: vec![T::zero(); n],
            jx: vec![T::zero(); n],
            jy: vec![T::zero(); n],
            v: vec![T::zero(); n],
            u: vec![T::zero(); n],
            b: vec![T::zero(); n * n],
            h: vec![T::zero(); n],
            inv: vec![T::zero(); n],
            c: vec![T::zero(); n * n],
            r: vec![T::zero(); n],
        }
    }

    /// B's entry (i, k) in chain order, either triangle.
    #[inline]
    pub fn b_at(&self, i: usize, k: usize) -> T {
        lower_at(&self.b, self.h.len(), i, k)
    }
}

/// Entry (i, k), either triangle, of the symmetric n × n matrix whose lower triangle `b` holds
/// row by row (entry (i, k), i ≥ k, at `i * n + k`).
#[inline(always)]
pub(crate) fn lower_at<T: Copy>(b: &[T], n: usize, i: usize, k: usize) -> T {
    b[i.max(k) * n + i.min(k)]
}

/// The largest N for which [`FlexibleChain::rhs`] runs on stack arrays of constant size
/// ([`Fixed`]; see the module's docs): one or two links with up to four modes each, three with
/// up to two.
pub(crate) const FIXED_MAX: usize = 10;

/// Where the sweep finds a chain's sizes: the number of links, each link's modes, and the
/// positions of its coordinates in chain order (`base`, θ_i's index) and in the model's order
/// (`offset`, its first mode's index). [`Dynamic`] reads them from the model; [`Uniform`]
/// states them as constants for chains whose links all have the same number of modes, so that
/// in its instances every loop of the sweep has a constant trip count and unrolls.
pub(crate) trait Layout: Copy {
    /// The number of links, given the model's `n`.
    fn links(self, n: usize) -> usize;
    /// Link i's number of modes, given the model's `m`.
    fn modes(self, m: usize) -> usize;
    /// θ_i's index in chain order, given the model's.
    fn base(self, i: usize, base: usize) -> usize;
    /// Link i's first mode's index in the model's order, given the model's.
    fn offset(self, i: usize, offset: usize) -> usize;
    /// The position in chain order of the model's coordinate j, given the model's table
    /// (`FlexibleChain::chain_index`, read only by [`Dynamic`]).
    fn position(self, j: usize, table: &[usize]) -> usize;
}

/// The sizes as the model holds them.
#[derive(Clone, Copy)]
pub(crate) struct Dynamic;

impl Layout for Dynamic {
    #[inline(always)]
    fn links(self, n: usize) -> usize {
        n
    }
    #[inline(always)]
    fn modes(self, m: usize) -> usize {
        m
    }
    #[inline(always)]
    fn base(self, _i: usize, base: usize) -> usize {
        base
    }
    #[inline(always)]
    fn offset(self, _i: usize, offset: usize) -> usize {
        offset
    }
    #[inline(always)]
    fn position(self, j: usize, table: &[usize]) -> usize {
        table[j]
    }
}

/// L links of M modes each: θ_i at i (M + 1) in chain order, link i's modes at L + i M in the
/// model's order. Only for such a chain (checked in debug builds).
#[derive(Clone, Copy)]
pub(crate) struct Uniform<const L: usize, const M: usize>;

impl<const L: usize, const M: usize> Layout for Uniform<L, M> {
    #[inline(always)]
    fn links(self, n: usize) -> usize {
        debug_assert_eq!(n, L);
        L
    }
    #[inline(always)]
    fn modes(self, m: usize) -> usize {
        debug_assert_eq!(m, M);
        M
    }
    #[inline(always)]
    fn base(self, i: usize, base: usize) -> usize {
        debug_assert_eq!(base, i * (M + 1));
        i * (M + 1)
    }
    #[inline(always)]
    fn offset(self, i: usize, offset: usize) -> usize {
        debug_assert_eq!(offset, L + i * M);
        L + i * M
    }
    /// θ_j at j (M + 1); link i's mode k (model index L + i M + k) at i (M + 1) + 1 + k.
    #[inline(always)]
    fn position(self, j: usize, table: &[usize]) -> usize {
        let p = if j < L {
            j * (M + 1)
        } else {
            let d = j - L;
            (d / M) * (M + 1) + 1 + d % M
        };
        debug_assert_eq!(p, table[j]);
        p
    }
}

/// The buffers of one evaluation for N coordinates, N a constant (see the module's docs).
pub(crate) struct Fixed<T, const N: usize> {
    a: [T; N],
    jx: [T; N],
    jy: [T; N],
    v: [T; N],
    u: [T; N],
    b: [[T; N]; N],
    h: [T; N],
    inv: [T; N],
    c: [[T; N]; N],
    r: [T; N],
}

impl<T: Scalar, const N: usize> Fixed<T, N> {
    #[inline(always)]
    fn new() -> Self {
        let z = T::zero();
        Self {
            a: [z; N],
            jx: [z; N],
            jy: [z; N],
            v: [z; N],
            u: [z; N],
            b: [[z; N]; N],
            h: [z; N],
            inv: [z; N],
            c: [[z; N]; N],
            r: [z; N],
        }
    }

    #[inline(always)]
    fn buffers(&mut self) -> Buffers<'_, T> {
        Buffers {
            a: &mut self.a,
            jx: &mut self.jx,
            jy: &mut self.jy,
            v: &mut self.v,
            u: &mut self.u,
            b: self.b.as_flattened_mut(),
            h: &mut self.h,
            inv: &mut self.inv,
            c: self.c.as_flattened_mut(),
            r: &mut self.r,
        }
    }
}

/// A link's per-mode constants as the sweep reads them (`LinkTerms::sweep_terms`, split): m
/// entries each, `row_modes` m × m.
pub(crate) struct ModeTerms<'a, T> {
    sigma0: &'a [T],
    row_translation: &'a [T],
    row_turn: &'a [T],
    tip_body: &'a [T],
    stiffness: &'a [T],
    damping: &'a [T],
    tip_value: &'a [T],
    tip_slope: &'a [T],
    row_modes: &'a [T],
}

impl<'a, T> ModeTerms<'a, T> {
    /// The parts of `packed` for m modes: one bounds check for the whole (`m` a constant in
    /// the sweep's fixed-size instances, so the splits cost nothing).
    #[inline(always)]
    fn of(packed: &'a [T], m: usize) -> Self {
        let packed = &packed[..8 * m + m * m];
        let (v, row_modes) = packed.split_at(8 * m);
        let part = |k: usize| &v[k * m..(k + 1) * m];
        Self {
            sigma0: part(0),
            row_translation: part(1),
            row_turn: part(2),
            tip_body: part(3),
            stiffness: part(4),
            damping: part(5),
            tip_value: part(6),
            tip_slope: part(7),
            row_modes,
        }
    }
}

/// Work done on a [`Buffers`] by [`FlexibleChain::with_buffers`]; `run` is inlined into each
/// size's instance.
pub(crate) trait Job<T: Scalar> {
    type Out;
    fn run<S: Layout>(self, model: &FlexibleChain<T>, w: Buffers<'_, T>, sizes: S) -> Self::Out;
}

/// q̈ for the state (q, q̇) and torques τ into `out` (model order); false if B is not
/// positive definite. Lengths are the caller's to check.
pub(crate) struct Accelerations<'a, T> {
    pub q: &'a [T],
    pub qd: &'a [T],
    pub tau: &'a [T],
    pub out: &'a mut [T],
}

impl<T: Scalar> Job<T> for Accelerations<'_, T> {
    type Out = bool;
    #[inline(always)]
    fn run<S: Layout>(self, model: &FlexibleChain<T>, mut w: Buffers<'_, T>, sizes: S) -> bool {
        model.sweep_into(&mut w, self.q, self.qd, sizes);
        model.solve_in_chain_order(w, self.tau, self.out, sizes)
    }
}

/// The model's own workspace for [`FlexibleChain::rhs`] behind a lock, so that the model stays
/// `Sync`; an evaluation that finds it taken (another thread using the same model) uses a fresh
/// one. A clone starts with its own.
pub(crate) struct Scratch<T: Scalar>(pub std::sync::Mutex<Workspace<T>>, usize);

impl<T: Scalar> Scratch<T> {
    pub fn new(n: usize) -> Self {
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
/// consumes its matrix and the right-hand side must not allocate. Right-looking (Golub & Van
/// Loan, *Matrix Computations*, §4.1, column by column: each pivot's column scales, then updates
/// the trailing rows): the updates of one column are independent of each other, so the chain
/// of dependent operations from one pivot to the next is a division, two products and a
/// difference; the square-root-free form keeps a square root off that chain. On the two-link
/// benchmark's 6 × 6 B this ran the right-hand side 6 % faster than the left-looking
/// (row-by-row inner products) form (BENCHMARKS.md, section "Chains").
#[inline(always)]
pub(crate) fn ldl_in_place<T: Scalar>(b: &mut [T], n: usize, inv: &mut [T]) -> bool {
    for k in 0..n {
        let d = b[k * n + k];
        if d.partial_cmp(&T::zero()) != Some(std::cmp::Ordering::Greater) {
            return false;
        }
        let ik = T::one() / d;
        inv[k] = ik;
        // Column k below the pivot, (L D)_{jk}, into inv[k+1..] (free until their pivots).
        for j in k + 1..n {
            inv[j] = b[j * n + k];
        }
        let (_, col) = inv.split_at_mut(k + 1);
        for i in k + 1..n {
            let l = col[i - k - 1] * ik;
            let row = &mut b[i * n..=i * n + i];
            for (r, &t) in row[k + 1..].iter_mut().zip(&col[..i - k]) {
                *r -= l * t;
            }
            row[k] = l;
        }
    }
    true
}

/// x ← (L D Lᵀ)⁻¹ x for the factor of [`ldl_in_place`].
#[inline(always)]
pub(crate) fn ldl_solve<T: Scalar>(l: &[T], n: usize, inv: &[T], x: &mut [T]) {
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

pub(crate) fn dot<T: Scalar>(a: &[T], b: &[T]) -> T {
    a.iter().zip(b).fold(T::zero(), |s, (&x, &y)| s + x * y)
}

/// B's rows 0 … p − 1 (lower triangle) += m JᵀJ + (v aᵀ + a vᵀ) + c a aᵀ over the leading p
/// coordinates: a body of mass m whose points move with the frame (r, α) of Jacobians
/// J = (jx, jy) and a, first moment v (through J) and moment of inertia c about r.
#[inline(always)]
fn add_body<T: Scalar>(b: &mut [T], n: usize, body: (T, T), jac: (&[T], &[T], &[T]), v: &[T]) {
    let (mass, c) = body;
    let (jx, jy, a) = jac;
    for (j, (((&xj, &yj), &aj), &vj)) in jx.iter().zip(jy).zip(a).zip(v).enumerate() {
        let row = &mut b[j * n..=j * n + j];
        let (mx, my, ca) = (mass * xj, mass * yj, c * aj);
        for ((((r, &xk), &yk), &ak), &vk) in row.iter_mut().zip(jx).zip(jy).zip(a).zip(v) {
            *r += mx * xk + my * yk + vj * ak + aj * vk + ca * ak;
        }
    }
}

impl<T: Scalar> FlexibleChain<T> {
    /// The one sweep from the base: B into the lower triangle of `ws.b` and h into `ws.h`, both
    /// in chain order (see the module's docs), for q and q̇ in the model's order.
    ///
    /// Link i's terms involve only the coordinates its base moves with (the leading p_i in
    /// chain order) and its own modes, so each product runs over those; every point mass at
    /// r_i (hub and link) and the body the link carries rigidly at its tip (the payload, for
    /// the last link) enter B with the link's distributed mass as one rigid body about r_i.
    pub(crate) fn sweep(&self, ws: &mut Workspace<T>, q: &[T], qd: &[T]) {
        self.sweep_into(&mut ws.cleared(), q, qd, Dynamic);
    }

    /// Runs `job` on buffers for this model: for a chain of up to three links with the same
    /// number of modes each and N ≤ [`FIXED_MAX`] coordinates, on stack arrays of constant size
    /// with the sizes as constants ([`Uniform`]; see the module's docs), otherwise on the
    /// model's own workspace. A trait rather than a closure so that the job is inlined into
    /// every arm (a closure called from a dozen arms is not, and its lengths stop being
    /// constants).
    #[inline(always)]
    pub(crate) fn with_buffers<J: Job<T>>(&self, job: J) -> J::Out {
        const _: () = assert!(FIXED_MAX == 10, "the arms below cover N ≤ 10");
        // L links of M modes each on stack buffers of N = L (M + 1) coordinates.
        macro_rules! fixed {
            ($l:literal, $m:literal) => {
                job.run(
                    self,
                    Fixed::<T, { $l * ($m + 1) }>::new().buffers(),
                    Uniform::<$l, $m>,
                )
            };
        }
        match (self.links.len(), self.uniform_modes) {
            (1, Some(0)) => fixed!(1, 0),
            (1, Some(1)) => fixed!(1, 1),
            (1, Some(2)) => fixed!(1, 2),
            (1, Some(3)) => fixed!(1, 3),
            (1, Some(4)) => fixed!(1, 4),
            (2, Some(0)) => fixed!(2, 0),
            (2, Some(1)) => fixed!(2, 1),
            (2, Some(2)) => fixed!(2, 2),
            (2, Some(3)) => fixed!(2, 3),
            (2, Some(4)) => fixed!(2, 4),
            (3, Some(0)) => fixed!(3, 0),
            (3, Some(1)) => fixed!(3, 1),
            (3, Some(2)) => fixed!(3, 2),
            _ => self.with_scratch(|ws| job.run(self, ws.cleared(), Dynamic)),
        }
    }

    /// q̈ from B (chain order, lower triangle) and h after a sweep: Sτ − h in chain order,
    /// solved there by LDLᵀ and written into `out` in the model's order; false if B is not
    /// positive definite. `b` is overwritten by its factor, `r` by the solution.
    #[inline(always)]
    pub(crate) fn solve_in_chain_order<S: Layout>(
        &self,
        w: Buffers<'_, T>,
        tau: &[T],
        out: &mut [T],
        sizes: S,
    ) -> bool {
        let Buffers { b, h, inv, r, .. } = w;
        for (ri, &hi) in r.iter_mut().zip(h.iter()) {
            *ri = -hi;
        }
        let nj = sizes.links(self.links.len());
        for (i, &t) in tau[..nj].iter().enumerate() {
            r[sizes.position(i, &self.chain_index)] += t;
        }
        let n = r.len();
        if !ldl_in_place(b, n, inv) {
            return false;
        }
        ldl_solve(b, n, inv, r);
        for (j, o) in out[..n].iter_mut().enumerate() {
            *o = r[sizes.position(j, &self.chain_index)];
        }
        true
    }

    /// The sweep on borrowed buffers, whose a, jx, jy, b and h must be zero ([`Fixed::new`],
    /// [`Workspace::cleared`]); inlined into each caller, so that for [`Fixed`] buffers every
    /// length is a constant.
    #[inline(always)]
    pub(crate) fn sweep_into<S: Layout>(
        &self,
        w: &mut Buffers<'_, T>,
        q: &[T],
        qd: &[T],
        sizes: S,
    ) {
        let zero = T::zero();
        let two: T = cast(2.0);
        let g = self.gravity;
        let Buffers {
            a,
            jx,
            jy,
            v,
            u,
            b,
            h,
            ..
        } = w;
        let n = h.len();
        let (mut alpha, mut alpha_dot) = (zero, zero);
        // The part of r̈_i that does not depend on q̈.
        let (mut bx, mut by) = (zero, zero);
        for (i, l) in self.links[..sizes.links(self.links.len())]
            .iter()
            .enumerate()
        {
            let m = sizes.modes(l.tip_value.len());
            let (base, offset) = (sizes.base(i, l.base), sizes.offset(i, l.offset));
            // The link's terms as slices of its m modes (constant lengths for `Uniform`).
            let ModeTerms {
                sigma0,
                row_translation,
                row_turn,
                tip_body,
                stiffness,
                damping,
                tip_value,
                tip_slope,
                row_modes,
            } = ModeTerms::of(&l.sweep_terms, m);
            let (dl, ddl) = (&q[offset..offset + m], &qd[offset..offset + m]);
            // θ_i is the last of the p coordinates link i's base moves with; its own modes
            // follow.
            let p = base + 1;
            a[base] += T::one();
            alpha_dot += qd[i];
            let (sn, cs) = if i == 0 && g == zero {
                // In the horizontal plane B and h do not depend on θ₁: turning the whole
                // chain turns every Jacobian, moment arm and acceleration of the sweep alike,
                // and it uses only their inner products. Link 1's frame is then the reference
                // (α₁ = 0), one sin/cos fewer.
                (zero, T::one())
            } else {
                alpha += q[i];
                alpha.sin_cos()
            };
            let (ex, ey, nx, ny) = (cs, sn, -sn, cs);
            let ad = alpha_dot;
            // The tip, r_{i+1} = r_i + l e + w(l) n: its offset from r_i and the part of its
            // acceleration that does not depend on q̈.
            let d = dot(tip_value, dl);
            let dd = dot(tip_value, ddl);
            let (qx, qy) = (l.length * nx - d * ex, l.length * ny - d * ey);
            let tbx = bx - ad * ad * (l.length * ex + d * nx) - two * ad * dd * ex;
            let tby = by - ad * ad * (l.length * ey + d * ny) - two * ad * dd * ey;
            // Every mass at r_i (the hub's, and the link's as if there) and the body the link
            // carries at its tip (m_t, J_t: the payload on the last link, see `LinkTerms`). On
            // the coordinates r_i moves with, that body moves rigidly with the link's frame at
            // the offset (qx, qy), so it joins the link's as one rigid body about r_i: mass
            // m + m_t, first moment (through the frame's turn) ∂/∂α of ∫ρA(x e + w n) plus
            // m_t (qx, qy), moment of inertia Jh + J₀ + J_t + m_t |(qx, qy)|².
            let (mt, jt) = (l.tip_mass, l.tip_inertia);
            let mass = l.hub_mass + l.mass + mt;
            let w0 = dot(sigma0, dl);
            let w0d = dot(sigma0, ddl);
            // ∫ρA (x n − w e) dx, the link's moment arm about r_i, and with m_t (qx, qy) the
            // body's.
            let (lx, ly) = (l.first * nx - w0 * ex, l.first * ny - w0 * ey);
            let (px, py) = (lx + mt * qx, ly + mt * qy);
            let (jxp, jyp, ap) = (&jx[..p], &jy[..p], &a[..p]);
            // v = J_rᵀ p, u = J_rᵀ n on the leading coordinates.
            for (((vj, uj), &xj), &yj) in v[..p].iter_mut().zip(&mut u[..p]).zip(jxp).zip(jyp) {
                *vj = xj * px + yj * py;
                *uj = xj * nx + yj * ny;
            }
            // m J_rᵀJ_r + (v aᵀ + a vᵀ) + c a aᵀ, the rotor turning with the frame.
            let c = l.hub_inertia + l.second + jt + mt * (qx * qx + qy * qy);
            add_body(b, n, (mass, c), (jxp, jyp, ap), &v[..p]);
            // The link's own modes (`LinkTerms::sweep_terms`): the cross terms
            // J_rᵀ n σ₀ᵀ + a σ₁ᵀ and ∫ρA φφᵀ, with the tip body's (its Jacobian on mode k is
            // φ_k(l) n, turning by φ_k'(l); n·(qx, qy) = l), all constant coefficients.
            for kk in 0..m {
                let row = &mut b[(p + kk) * n..=(p + kk) * n + p + kk];
                let (s0, s1) = (row_translation[kk], row_turn[kk]);
                for ((r, &uj), &aj) in row[..p].iter_mut().zip(&u[..p]).zip(&a[..p]) {
                    *r += uj * s0 + aj * s1;
                }
                for (r, &mk) in row[p..].iter_mut().zip(&row_modes[kk * m..=kk * m + kk]) {
                    *r += mk;
                }
            }
            // Velocity-product terms: the masses at r_i, the distributed part of ∫Jᵀ(J̇q̇) dm
            // (the link's own α̇²∫ρA w² terms cancel against the omitted energy term, see the
            // model's docs), the tip body's m_t (r̈_{i+1} without q̈), and gravity.
            let fx = (l.hub_mass + l.mass) * bx + mt * tbx
                - ad * ad * (l.first * ex + w0 * nx)
                - two * ad * w0d * ex;
            let fy = (l.hub_mass + l.mass) * (by + g) + mt * (tby + g)
                - ad * ad * (l.first * ey + w0 * ny)
                - two * ad * w0d * ey;
            let moment = lx * bx + ly * (by + g) + mt * (qx * tbx + qy * (tby + g));
            let normal = nx * bx + ny * (by + g);
            for (((hj, &xj), &yj), &aj) in h[..p].iter_mut().zip(jxp).zip(jyp).zip(ap) {
                *hj += xj * fx + yj * fy + aj * moment;
            }
            // On mode k the tip body adds m_t φ_k(l) n·(r̈_{i+1} − g) = m_t φ_k(l)(normal − α̇² d).
            let tip_normal = -ad * ad * d;
            for (k, hk) in h[p..p + m].iter_mut().enumerate() {
                *hk += row_translation[k] * normal
                    + tip_body[k] * tip_normal
                    + stiffness[k] * dl[k]
                    + damping[k] * ddl[k];
            }
            // Advance to r_{i+1}.
            for ((xj, yj), &aj) in jx[..p].iter_mut().zip(&mut jy[..p]).zip(&a[..p]) {
                *xj += qx * aj;
                *yj += qy * aj;
            }
            for k in 0..m {
                jx[p + k] += nx * tip_value[k];
                jy[p + k] += ny * tip_value[k];
                // The next frame turns with this link's tip slope.
                a[p + k] += tip_slope[k];
            }
            (bx, by) = (tbx, tby);
            alpha += dot(tip_slope, dl);
            alpha_dot += dot(tip_slope, ddl);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{ldl_in_place, ldl_solve};
    use nalgebra::{DMatrix, DVector};

    /// A deterministic, well-spread sequence in (−1, 1) (no random-number crate needed).
    fn entries(seed: usize, len: usize) -> Vec<f64> {
        (0..len)
            .map(|i| (1.0 + (seed * 131 + i * 17) as f64 * 0.618_033_988_749_895).sin())
            .collect()
    }

    /// The factor against nalgebra's Cholesky decomposition (an independent method): the
    /// solve of random symmetric positive definite systems and the reconstruction L D Lᵀ = B.
    #[test]
    fn ldl_agrees_with_choleskys_solve_and_reconstructs_b() {
        for n in 1..=12 {
            let m = DMatrix::from_vec(n, n, entries(n, n * n));
            let a = m.transpose() * &m + DMatrix::identity(n, n) * 0.1;
            let rhs = DVector::from_vec(entries(n + 100, n));
            let expected = a.clone().cholesky().expect("positive definite").solve(&rhs);
            let mut b: Vec<f64> = (0..n * n).map(|k| a[(k / n, k % n)]).collect();
            // The upper triangle is not read: poison it.
            for i in 0..n {
                for k in i + 1..n {
                    b[i * n + k] = f64::NAN;
                }
            }
            let mut inv = vec![0.0; n];
            assert!(ldl_in_place(&mut b, n, &mut inv), "n = {n}");
            let mut x = rhs.as_slice().to_vec();
            ldl_solve(&b, n, &inv, &mut x);
            let err = (DVector::from_vec(x) - &expected).norm() / expected.norm();
            assert!(err < 1e-12, "n = {n}: relative error {err:e}");
            // L D Lᵀ, L unit lower triangular.
            let l = DMatrix::from_fn(n, n, |i, k| match i.cmp(&k) {
                std::cmp::Ordering::Greater => b[i * n + k],
                std::cmp::Ordering::Equal => 1.0,
                std::cmp::Ordering::Less => 0.0,
            });
            let d = DMatrix::from_diagonal(&DVector::from_iterator(n, inv.iter().map(|v| 1.0 / v)));
            let back = &l * d * l.transpose();
            let err = (back - &a).norm() / a.norm();
            assert!(err < 1e-14, "n = {n}: reconstruction error {err:e}");
        }
    }

    /// Not positive definite (a negative pivot after elimination, a zero, a NaN): false.
    #[test]
    fn ldl_refuses_what_is_not_positive_definite() {
        // [[1, 2], [2, 1]]: the second pivot is 1 − 4 = −3.
        let cases: [(usize, Vec<f64>); 4] = [
            (2, vec![1.0, 0.0, 2.0, 1.0]),
            (2, vec![1.0, 0.0, 1.0, 1.0]),
            (1, vec![f64::NAN]),
            (3, vec![4.0, 0.0, 0.0, 1.0, 2.0, 0.0, 1.0, f64::NAN, 3.0]),
        ];
        for (n, mut b) in cases {
            let mut inv = vec![0.0; n];
            assert!(!ldl_in_place(&mut b, n, &mut inv), "{b:?}");
        }
    }
}
