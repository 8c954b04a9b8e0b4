//! Natural frequencies against an independent model: a finite-element model of the two
//! inextensible Euler–Bernoulli beams (Hermite cubic elements) with the hub masses and
//! inertias and the payload, joints locked or free.

use flexarm_chain::{Chain, Link, natural_frequencies};
use nalgebra::{DMatrix, SymmetricEigen};

/// The element matrices of a Hermite cubic beam element of length h in (v₁, φ₁, v₂, φ₂).
fn element(h: f64, ei: f64, rho: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let k = ei / h.powi(3);
    let stiff = [
        [12.0 * k, 6.0 * h * k, -12.0 * k, 6.0 * h * k],
        [6.0 * h * k, 4.0 * h * h * k, -6.0 * h * k, 2.0 * h * h * k],
        [-12.0 * k, -6.0 * h * k, 12.0 * k, -6.0 * h * k],
        [6.0 * h * k, 2.0 * h * h * k, -6.0 * h * k, 4.0 * h * h * k],
    ];
    let m = rho * h / 420.0;
    let mass = [
        [156.0 * m, 22.0 * h * m, 54.0 * m, -13.0 * h * m],
        [
            22.0 * h * m,
            4.0 * h * h * m,
            13.0 * h * m,
            -3.0 * h * h * m,
        ],
        [54.0 * m, 13.0 * h * m, 156.0 * m, -22.0 * h * m],
        [
            -13.0 * h * m,
            -3.0 * h * h * m,
            -22.0 * h * m,
            4.0 * h * h * m,
        ],
    ];
    (stiff, mass)
}

/// The lowest `count` natural frequencies (Hz) of the two-link chain at elbow angle `theta2`
/// by finite elements (`ne` elements per link), joints locked or free, without gravity.
///
/// Coordinates: link 1's transverse displacements and rotations at its nodes (the base node
/// clamped when joint 1 is locked, pinned with its rotation carrying Jh₁ when free); link 2's
/// at its nodes, its first node's transverse displacement being link 1's tip displacement
/// projected on link 2's normal (cos θ₂ times it) and its whole length translating along its
/// axis by sin θ₂ times it (both links inextensible); link 2's first rotation is link 1's tip
/// rotation when joint 2 is locked and its own (carrying Jh₂) when free.
fn fe_frequencies(chain: &Chain, theta2: f64, ne: usize, locked: bool, count: usize) -> Vec<f64> {
    let [a, b] = [chain.links()[0], chain.links()[1]];
    let p = chain.payload();
    // Reduced coordinates: link 1 nodes 0..=ne (v, φ) minus the clamp; link 2 nodes.
    let mut index = Vec::new(); // (link, node, dof) -> reduced index, built below
    let mut n = 0;
    let mut id1 = vec![[usize::MAX; 2]; ne + 1];
    for (node, ids) in id1.iter_mut().enumerate() {
        if node == 0 {
            if !locked {
                ids[1] = n; // base rotation
                n += 1;
            }
            continue;
        }
        *ids = [n, n + 1];
        n += 2;
    }
    let mut id2 = vec![[usize::MAX; 2]; ne + 1];
    for (node, ids) in id2.iter_mut().enumerate() {
        if node == 0 {
            ids[0] = usize::MAX; // dependent on link 1's tip
            ids[1] = if locked { id1[ne][1] } else { n };
            if !locked {
                n += 1;
            }
            continue;
        }
        *ids = [n, n + 1];
        n += 2;
    }
    index.push(n);
    let tip1 = id1[ne][0];
    let (c2, s2) = (theta2.cos(), theta2.sin());
    let mut kk = DMatrix::<f64>::zeros(n, n);
    let mut mm = DMatrix::<f64>::zeros(n, n);
    // Each local dof of an element as a combination of reduced coordinates.
    let local = |ids: &[[usize; 2]], node: usize, d: usize, second: bool| -> Vec<(usize, f64)> {
        let i = ids[node][d];
        if second && node == 0 && d == 0 {
            vec![(tip1, c2)]
        } else if i == usize::MAX {
            vec![]
        } else {
            vec![(i, 1.0)]
        }
    };
    for (link, ids, second) in [(a, &id1, false), (b, &id2, true)] {
        let h = link.length() / ne as f64;
        let (ke, me) = element(h, link.flexural_rigidity(), link.mass_per_length());
        for e in 0..ne {
            let dofs = [
                local(ids, e, 0, second),
                local(ids, e, 1, second),
                local(ids, e + 1, 0, second),
                local(ids, e + 1, 1, second),
            ];
            for r in 0..4 {
                for c in 0..4 {
                    for &(i, wi) in &dofs[r] {
                        for &(j, wj) in &dofs[c] {
                            kk[(i, j)] += wi * wj * ke[r][c];
                            mm[(i, j)] += wi * wj * me[r][c];
                        }
                    }
                }
            }
        }
    }
    // Lumped bodies: link 2 and the payload translating along link 2's axis, the elbow hub's
    // mass, the rotors, the payload.
    mm[(tip1, tip1)] += b.hub_mass() + s2 * s2 * (b.mass() + p.mass);
    if !locked {
        mm[(id1[0][1], id1[0][1])] += a.hub_inertia();
    }
    mm[(id2[0][1], id2[0][1])] += b.hub_inertia();
    mm[(id2[ne][0], id2[ne][0])] += p.mass;
    mm[(id2[ne][1], id2[ne][1])] += p.inertia;
    // The lowest frequencies of a fine mesh are ill-conditioned in K v = λ M v (the mesh's
    // highest eigenvalue is 1e11 times the lowest), so solve M v = μ (K + M) v instead: the
    // wanted λ = 1/μ − 1 are its largest μ, accurate to rounding.
    let l = (&kk + &mm).cholesky().expect("K + M > 0").l();
    let x = l.solve_lower_triangular(&mm).unwrap();
    let c = l.solve_lower_triangular(&x.transpose()).unwrap();
    let mut ev: Vec<f64> = SymmetricEigen::new((&c + c.transpose()) * 0.5)
        .eigenvalues
        .iter()
        .map(|mu| 1.0 / mu - 1.0)
        .collect();
    ev.sort_by(f64::total_cmp);
    let skip = if locked { 0 } else { 2 };
    ev.iter()
        .skip(skip)
        .take(count)
        .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect()
}

#[test]
fn the_finite_element_model_converges() {
    // The reference itself: 40 and 80 elements agree to 1e-7 on the lowest four (measured 6e-8
    // at most, the fourth free frequency); the Hermite element's eigenvalues converge as h⁴, so
    // the 80-element error is about 1/15 of that difference, 4e-9 or less.
    let chain = Chain::two_link_benchmark().unwrap();
    for locked in [true, false] {
        let coarse = fe_frequencies(&chain, 0.7, 40, locked, 4);
        let fine = fe_frequencies(&chain, 0.7, 80, locked, 4);
        for (c, f) in coarse.iter().zip(&fine) {
            assert!((c / f - 1.0).abs() < 1e-7, "locked = {locked}: {c} vs {f}");
        }
    }
}

#[test]
fn locked_and_free_frequencies_converge_to_the_finite_element_models_at_every_elbow_angle() {
    // The assumed-mode model is a Rayleigh–Ritz approximation: from above (to the reference's
    // 4e-9), and converging as modes are added. Measured relative errors on the lowest four
    // against 80 elements, over the four elbow angles: two modes per link, locked within 7.2e-5,
    // free within 1.1e-4 for the first three but 0.324 for the fourth (two clamped-mass modes
    // per link cannot represent the fourth free mode); four modes, 7.5e-7 locked and 8.8e-5
    // free; eight modes, 1.2e-8 locked and 2.8e-7 free.
    let benchmark = Chain::two_link_benchmark().unwrap();
    for theta2 in [0.0, 0.7, std::f64::consts::FRAC_PI_2, 2.5] {
        for locked in [true, false] {
            let fe = fe_frequencies(&benchmark, theta2, 80, locked, 4);
            let mut previous = f64::INFINITY;
            for m in [2, 4, 8] {
                let f =
                    natural_frequencies(&benchmark.with_modes(m).unwrap(), &[0.3, theta2]).unwrap();
                let ours = if locked { &f.locked_hz } else { &f.free_hz };
                let mut worst = 0.0f64;
                for (o, e) in ours.iter().zip(&fe) {
                    assert!(o / e > 1.0 - 1e-8, "Rayleigh–Ritz bound: {o} below {e}");
                    worst = worst.max(o / e - 1.0);
                }
                assert!(
                    worst <= previous,
                    "θ₂ = {theta2}, locked = {locked}, m = {m}: error {worst:e} grew from {previous:e}"
                );
                previous = worst;
                let bound = match (m, locked) {
                    (2, true) => 1e-4,
                    (2, false) => 0.4,
                    (4, true) => 1e-6,
                    (4, false) => 1e-4,
                    _ => {
                        if locked {
                            2e-8
                        } else {
                            5e-7
                        }
                    }
                };
                assert!(
                    worst < bound,
                    "θ₂ = {theta2}, locked = {locked}, m = {m}: {ours:?} vs {fe:?}"
                );
            }
        }
    }
}

#[test]
fn each_links_modes_carry_everything_beyond_it() {
    // Link 1 carries hub 2 (1 kg, 0.1 kg m²), link 2 (0.1 kg, 0.2·0.5³/3 about the elbow) and
    // the payload (0.1 kg at 0.5 m, 0.0005 kg m²); link 2 the payload alone.
    let chain = Chain::two_link_benchmark().unwrap();
    let (m1, j1) = chain.tip_load(0);
    assert!((m1 - 1.2).abs() < 1e-15);
    assert!((j1 - (0.1 + 0.2 * 0.125 / 3.0 + 0.1 * 0.25 + 0.0005)).abs() < 1e-15);
    assert_eq!(chain.tip_load(1), (0.1, 0.0005));
    // Link 2's clamped-mass frequencies (the frequency equation's roots) are the locked
    // frequencies of a one-link chain of that link and payload (the eigenvalues of its
    // assumed-mode K and B_δδ): two computations of the same clamped problem.
    let link2 = Chain::builder()
        .link(Link::new(0.5, 0.2, 1.0).with_modes(2))
        .payload(chain.payload())
        .build()
        .unwrap();
    let q = chain.link_modes(1).unwrap();
    let ours = natural_frequencies(&link2, &[0.0]).unwrap().locked_hz;
    for (a, b) in q.frequency_hz.iter().zip(&ours) {
        assert!((a / b - 1.0).abs() < 1e-12, "{a} vs {b}");
    }
}

/// λ = ω² of the pencil K v = λ M v nearest to `sigma` by a second method: inverse iteration
/// on the unreduced pencil, (K − σM) v ← M v, then the Rayleigh quotient vᵀKv / vᵀMv, whose
/// error is quadratic in the vector's (so about ε relative to λ itself, at either end of the
/// spectrum, unlike a reduction to a standard symmetric problem).
fn rayleigh_refined(k: &DMatrix<f64>, m: &DMatrix<f64>, sigma: f64) -> f64 {
    let lu = (k - m * sigma).lu();
    let mut v = nalgebra::DVector::from_fn(k.nrows(), |i, _| 1.0 + 0.1 * (i as f64).sin());
    for _ in 0..4 {
        v = lu
            .solve(&(m * &v))
            .expect("K − σM is invertible near a simple root");
        v /= v.norm();
    }
    (v.transpose() * k * &v)[(0, 0)] / (v.transpose() * m * &v)[(0, 0)]
}

/// The frequencies stay exact across a spectrum spread over many decades: a three-link chain
/// carrying a 1000-tonne payload (its lowest locked and free modes some 10⁵ times slower than
/// its highest), every frequency against the Rayleigh quotient of inverse iteration on the
/// unreduced pencils (locked: K and B_δδ; free: diag(0, K) and the whole B). Solving through
/// B's Cholesky factor alone, as an earlier version did, put the lowest ones off by 3e-8
/// relative here at two modes per link (1e-5 at more modes).
#[test]
fn frequencies_are_the_pencils_roots_across_a_wide_spectrum() {
    let chain = Chain::builder()
        .link(
            Link::new(0.6, 0.3, 2.0)
                .with_modes(3)
                .with_hub_inertia(0.05),
        )
        .link(
            Link::new(0.4, 0.2, 0.8)
                .with_modes(2)
                .with_hub_inertia(0.02)
                .with_hub_mass(0.5),
        )
        .link(
            Link::new(0.3, 0.15, 0.5)
                .with_modes(4)
                .with_hub_inertia(0.01)
                .with_hub_mass(0.3),
        )
        .payload(flexarm_chain::Payload {
            mass: 1.0e6,
            inertia: 1.0e3,
        })
        .build()
        .expect("valid chain");
    let theta = [0.0, 0.5, 0.5];
    let f = natural_frequencies(&chain, &theta).expect("frequencies");
    let model = flexarm_chain::FlexibleChain::<f64>::new(&chain).expect("model");
    let (n, dof) = (chain.len(), chain.dof());
    let mut q = vec![0.0; dof];
    q[..n].copy_from_slice(&theta);
    let b = model.inertia(&q).expect("B");
    let mut k = DMatrix::zeros(dof, dof);
    let mut at = n;
    for i in 0..n {
        for &kj in model.stiffness(i) {
            k[(at, at)] = kj;
            at += 1;
        }
    }
    let flex = dof - n;
    let (k_dd, b_dd) = (
        k.view((n, n), (flex, flex)).into_owned(),
        b.view((n, n), (flex, flex)).into_owned(),
    );
    let omega2 = |hz: f64| (2.0 * std::f64::consts::PI * hz).powi(2);
    let spread = omega2(f.locked_hz[flex - 1]) / omega2(f.locked_hz[0]);
    assert!(spread > 1e9, "the spectrum is not wide: {spread:e}");
    // The three payload-dominated locked modes (below 0.02 Hz, the rest above 4 Hz) to about ε
    // (the quotient's own accuracy); every root to 1e-5 (in the middle of this spectrum the
    // quotient of a vector with payload-sized components is itself good to 1e-9–1e-6 only).
    for (what, list, kk, mm, exact) in [
        ("locked", &f.locked_hz, &k_dd, &b_dd, 3),
        ("free", &f.free_hz, &k, &b, 0),
    ] {
        assert_eq!(list.len(), flex, "{what}");
        for (i, &hz) in list.iter().enumerate() {
            let lambda = omega2(hz);
            let err = (lambda / rayleigh_refined(kk, mm, lambda) - 1.0).abs();
            let tolerance = if i < exact { 1e-13 } else { 1e-5 };
            assert!(
                err < tolerance,
                "{what} {i}: {hz} Hz, relative error {err:e} in ω²"
            );
        }
    }
}

/// A link much stiffer than the rest keeps its own modes in the list where the softer link's
/// higher modes belong: the list holds the model's Σm_i frequencies, not the chain's lowest
/// Σm_i (README, section "Chains"). The benchmark's links with link 1's EI 10⁶ times link 2's
/// and a 0.5 kg elbow hub, bent at 45°, against the finite-element model: with two modes each
/// the third and fourth locked frequencies are link 1's own (592 and 2318 Hz, measured), where
/// the beams' are link 2's (40.1 and 92.6 Hz); with one mode on link 1 and four on link 2 the
/// first four agree (measured within 1.0e-6, the fourth, against 40 elements per link).
#[test]
fn a_much_stiffer_links_modes_stand_where_the_softer_links_higher_ones_belong() {
    let soft = Link::new(0.5, 0.2, 1.0).with_hub_inertia(0.1);
    let stiff = Link::new(0.5, 0.2, 1e6).with_hub_inertia(0.1);
    let chain = |m1: usize, m2: usize| {
        Chain::builder()
            .link(stiff.with_modes(m1))
            .link(soft.with_hub_mass(0.5).with_modes(m2))
            .payload(Chain::two_link_benchmark().unwrap().payload())
            .build()
            .unwrap()
    };
    let theta2 = std::f64::consts::FRAC_PI_4;
    let fe = fe_frequencies(&chain(2, 2), theta2, 40, true, 4);
    // The beams' third and fourth: link 2's, below 100 Hz.
    assert!(fe[2] < 45.0 && fe[3] < 100.0, "{fe:?}");
    let even = natural_frequencies(&chain(2, 2), &[0.0, theta2])
        .unwrap()
        .locked_hz;
    for k in 0..2 {
        assert!((even[k] / fe[k] - 1.0).abs() < 1e-5, "{even:?} vs {fe:?}");
    }
    for k in 2..4 {
        assert!(even[k] > 5.0 * fe[k], "{even:?} vs {fe:?}");
    }
    let given = natural_frequencies(&chain(1, 4), &[0.0, theta2])
        .unwrap()
        .locked_hz;
    assert_eq!(given.len(), 5);
    for k in 0..4 {
        assert!((given[k] / fe[k] - 1.0).abs() < 1e-5, "{given:?} vs {fe:?}");
    }
    // Link 1's one mode last, far above.
    assert!(given[4] > 500.0, "{given:?}");
}
