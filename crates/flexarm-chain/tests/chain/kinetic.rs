//! B(q) and c(q, q̇) against independent computations: the kinetic energy integrated over the
//! deflected links point by point, and the Christoffel terms of B by dual numbers.

use crate::common::{Lcg, three_links};
use flexarm_chain::{Chain, FlexibleChain};
use flexarm_dynamics::modes::quadrature::integrate;
use num_dual::{Dual64, DualNum};

/// ½q̇ᵀBq̇ as the model defines it, computed from the positions of points alone: each point's
/// velocity is the dual derivative of its position along q̇, the links' masses are integrated
/// by Gauss–Legendre quadrature, and the one omitted term ½α̇²∫ρA w² is subtracted.
fn kinetic_energy_by_points(chain: &Chain, q: &[f64], qd: &[f64]) -> f64 {
    let shapes: Vec<_> = (0..chain.len())
        .map(|i| chain.link_shapes(i).unwrap())
        .collect();
    // q + ε q̇: every position's ε part is its velocity.
    let qe: Vec<Dual64> = q.iter().zip(qd).map(|(&a, &b)| Dual64::new(a, b)).collect();
    let n = chain.len();
    let mut t = 0.0;
    let mut alpha = Dual64::from(0.0);
    let mut r = [Dual64::from(0.0); 2];
    for (i, link) in chain.links().iter().enumerate() {
        let off = chain.delta_offset(i);
        let m = link.modes();
        let d = &qe[off..off + m];
        alpha += qe[i];
        t += 0.5 * link.hub_inertia() * alpha.eps * alpha.eps;
        t += 0.5 * link.hub_mass() * (r[0].eps.powi(2) + r[1].eps.powi(2));
        let (len, rho) = (link.length(), link.mass_per_length());
        let w = |x: f64| -> (Dual64, Dual64) {
            let mut w = Dual64::from(0.0);
            let mut slope = Dual64::from(0.0);
            for (s, &dj) in shapes[i].shapes().iter().zip(d) {
                let v = s.eval(x / len).unwrap();
                w += dj * v.value;
                slope += dj * (v.slope / len);
            }
            (w, slope)
        };
        let (e, nrm) = ([alpha.cos(), alpha.sin()], [-alpha.sin(), alpha.cos()]);
        let point = |x: f64| {
            let wx = w(x).0;
            [r[0] + e[0] * x + nrm[0] * wx, r[1] + e[1] * x + nrm[1] * wx]
        };
        let density = |x: f64| {
            let p = point(x);
            let wx = w(x).0;
            rho * (p[0].eps.powi(2) + p[1].eps.powi(2) - (alpha.eps * wx.re).powi(2))
        };
        t += 0.5 * integrate(density, 0.0, len, 8);
        r = point(len);
        alpha += w(len).1;
        let _ = n;
    }
    let p = chain.payload();
    t += 0.5 * p.mass * (r[0].eps.powi(2) + r[1].eps.powi(2));
    t += 0.5 * p.inertia * alpha.eps * alpha.eps;
    t
}

#[test]
fn the_inertia_matrix_is_the_kinetic_energy_of_the_moving_points() {
    let mut rng = Lcg(11);
    for chain in [Chain::two_link_benchmark().unwrap(), three_links(0.0)] {
        let model = FlexibleChain::<f64>::new(&chain).unwrap();
        let dof = model.dof();
        for _ in 0..10 {
            let mut q = rng.vec(dof, 0.05);
            for th in q.iter_mut().take(chain.len()) {
                *th *= 40.0;
            }
            let qd = rng.vec(dof, 1.0);
            let b = model.inertia(&q).unwrap();
            let v = nalgebra::DVector::from_column_slice(&qd);
            let from_b = 0.5 * v.dot(&(&b * &v));
            let from_points = kinetic_energy_by_points(&chain, &q, &qd);
            assert!(
                (from_b - from_points).abs() < 1e-11 * from_points,
                "½q̇ᵀBq̇ = {from_b}, by points {from_points}"
            );
        }
    }
}

#[test]
fn the_velocity_terms_are_the_christoffel_terms_of_the_inertia_matrix() {
    // c(q, q̇) = Ḃq̇ − ½∇_q(q̇ᵀBq̇), with Ḃ and ∇_q B by dual numbers through B alone, and the
    // velocity-free part h(q, 0) = Kδ + ∇U by dual numbers through the energy.
    let mut rng = Lcg(5);
    for g in [0.0, 9.81] {
        let chain = three_links(g);
        let model = FlexibleChain::<f64>::new(&chain).unwrap();
        let dual = FlexibleChain::<Dual64>::new(&chain).unwrap();
        let dof = model.dof();
        for _ in 0..10 {
            let mut q = rng.vec(dof, 0.05);
            for th in q.iter_mut().take(chain.len()) {
                *th *= 40.0;
            }
            let qd = rng.vec(dof, 1.5);
            let h = model.terms(&q, &qd).unwrap().bias;
            let h0 = model.terms(&q, &vec![0.0; dof]).unwrap().bias;
            let b_along = |dir: &[f64]| {
                let qe: Vec<Dual64> = q
                    .iter()
                    .zip(dir)
                    .map(|(&a, &b)| Dual64::new(a, b))
                    .collect();
                dual.inertia(&qe).unwrap().map(|v| v.eps)
            };
            let v = nalgebra::DVector::from_column_slice(&qd);
            let bdot_qd = b_along(&qd) * &v;
            let zero_qd = vec![Dual64::from(0.0); dof];
            for j in 0..dof {
                let mut e = vec![0.0; dof];
                e[j] = 1.0;
                let grad_j = v.dot(&(b_along(&e) * &v));
                let c_j = bdot_qd[j] - 0.5 * grad_j;
                let scale = bdot_qd.amax().max(1e-3);
                // Damping: the three-link chain has none, so h − h(q, 0) is c alone.
                assert!(
                    ((h[j] - h0[j]) - c_j).abs() < 1e-11 * scale,
                    "g = {g}, c[{j}] = {} vs Christoffel {c_j}",
                    h[j] - h0[j]
                );
                // ∂E/∂q_j at q̇ = 0: ½δᵀKδ + U.
                let mut x: Vec<Dual64> = q.iter().map(|&a| Dual64::from(a)).collect();
                x[j].eps = 1.0;
                x.extend(zero_qd.iter().copied());
                let de = dual.energy(&x).unwrap().eps;
                assert!(
                    (h0[j] - de).abs() < 1e-11 * h0.amax().max(1.0),
                    "g = {g}, h(q, 0)[{j}] = {} vs ∂E/∂q = {de}",
                    h0[j]
                );
            }
        }
    }
}

/// The joints, the tip and the link-tip deflections of `ChainKinematics` (the allocating
/// methods and the allocation-free ones the simulator calls) against the kinematics of
/// points: each frame turned by the joint angles and the tip slopes evaluated from the mode
/// shapes, r_{i+1} = r_i + l e + w(l) n.
#[test]
fn the_tip_and_the_deflections_are_those_of_the_points() {
    use flexarm_dynamics::ChainKinematics;
    let mut rng = Lcg(5);
    for chain in [Chain::two_link_benchmark().unwrap(), three_links(0.0)] {
        let model = FlexibleChain::<f64>::new(&chain).unwrap();
        let n = model.dof();
        for _ in 0..5 {
            let mut x = rng.vec(2 * n, 0.05);
            for th in &mut x[..chain.len()] {
                *th *= 30.0;
            }
            let (mut alpha, mut r) = (0.0_f64, [0.0_f64; 2]);
            let (mut points, mut tips) = (vec![r], Vec::new());
            for (i, link) in chain.links().iter().enumerate() {
                let shapes = chain.link_shapes(i).unwrap();
                let off = chain.delta_offset(i);
                let d = &x[off..off + link.modes()];
                let (mut w, mut slope) = (0.0, 0.0);
                for (s, &dj) in shapes.shapes().iter().zip(d) {
                    let v = s.eval(1.0).unwrap();
                    w += dj * v.value;
                    slope += dj * v.slope / link.length();
                }
                alpha += x[i];
                let (sn, cs) = alpha.sin_cos();
                r = [
                    r[0] + link.length() * cs - w * sn,
                    r[1] + link.length() * sn + w * cs,
                ];
                points.push(r);
                tips.push(w);
                alpha += slope;
            }
            let got = ChainKinematics::joint_positions(&model, &x);
            assert_eq!(got, model.joint_positions(&x[..n]).unwrap());
            assert_eq!(got.len(), chain.len() + 1);
            for (p, q) in got.iter().zip(&points) {
                assert!((p[0] - q[0]).abs() < 1e-13 && (p[1] - q[1]).abs() < 1e-13);
            }
            assert_eq!(
                ChainKinematics::tip_position(&model, &x),
                *got.last().unwrap()
            );
            assert_eq!(model.tip_position(&x[..n]).unwrap(), *got.last().unwrap());
            let mut into = vec![f64::NAN; chain.len()];
            model.tip_deflections_into(&x, &mut into);
            assert_eq!(into, ChainKinematics::tip_deflections(&model, &x));
            for (a, b) in into.iter().zip(&tips) {
                assert!((a - b).abs() < 1e-14, "{a} vs {b}");
            }
        }
    }
}
