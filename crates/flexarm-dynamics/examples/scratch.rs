//! scratch
use flexarm_dynamics::*;
fn main() {
    let arm = Arm::de_luca_siciliano_1989().unwrap();
    let model = FlexibleArm::<f64>::new(&arm).unwrap();
    println!(
        "b12 {:?} b22 {} g {:?}",
        model.b12(),
        model.b22(),
        model.b22_inv_b12()
    );
    println!("zeros {:?}", model.gamma_zeros().unwrap());
    for eta in [0.0, 0.5, 0.9, 1.5, 2.0, 3.0, 3.8, 4.0] {
        let z = model.zero_dynamics(eta).unwrap();
        let lin = model.linearize(eta).unwrap();
        println!(
            "eta {eta} gamma {} {:?} {:?}\n   tz {:?}",
            z.gamma,
            z.stability,
            z.eigenvalues,
            lin.transmission_zeros().unwrap()
        );
    }
    let free =
        FlexibleArm::<f64>::new(&arm.with_basis(flexarm_modes::ModeBasis::ClampedFree)).unwrap();
    println!("clamped-free zeros {:?}", free.gamma_zeros().unwrap());
    let a3 = FlexibleArm::<f64>::new(&arm.with_modes(3)).unwrap();
    println!("3 modes zeros {:?}", a3.gamma_zeros().unwrap());
    let a10 = FlexibleArm::<f64>::new(&arm.with_modes(10)).unwrap();
    println!("10 modes zeros {:?}", a10.gamma_zeros().unwrap());
}
