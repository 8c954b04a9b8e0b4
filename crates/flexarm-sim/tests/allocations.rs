//! No heap allocation per sample in the simulation loop's steady state (the fixed-step RK4
//! and our Dopri5 stepper; Dop853 allocates inside ode_solvers, counted and reported here).

// A counting global allocator needs `unsafe impl GlobalAlloc`; this test file is the only
// place in the workspace that allows unsafe code (denied everywhere else).
#![allow(unsafe_code)]

use flexarm_control::{
    Controller, Cycloidal, Gains, InversionOptions, JointInversion, Pd, PointInversion,
};
use flexarm_dynamics::{Arm, FlexibleArm};
use flexarm_sim::{Settings, Solver, simulate};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
// Counted per thread: the test harness's own threads allocate now and then (more so on a
// loaded machine), and only the allocations of the thread that runs the simulation count.
// A const-initialized thread-local without destructor never allocates itself.
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: the allocator may be called while the thread's locals are torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocated() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(
    plant: &FlexibleArm<f64>,
    law: &mut dyn Controller<f64>,
    duration: f64,
    solver: Solver,
) -> usize {
    let settings = Settings {
        duration,
        solver,
        ..Settings::default()
    };
    let before = allocated();
    let sim = simulate(
        plant,
        law,
        &Cycloidal::de_luca_siciliano_1989(),
        &vec![0.0; plant.state_dim()],
        0.0,
        &settings,
    )
    .unwrap();
    let after = allocated();
    drop(sim);
    after - before
}

// One test function: the allocations of one run are counted on its thread.
#[test]
fn allocations_do_not_grow_with_the_number_of_samples() {
    let plant = FlexibleArm::<f64>::new(&Arm::de_luca_siciliano_1989().unwrap()).unwrap();
    let gains = Gains::de_luca_siciliano_1989();
    let rk4 = Solver::Rk4 { substeps: 2 };
    let mut laws: Vec<(&str, Box<dyn Controller<f64>>)> = vec![
        ("pd", Box::new(Pd::new(&plant, gains))),
        (
            "joint inversion",
            Box::new(
                JointInversion::closed_loop(&plant, gains, InversionOptions::default()).unwrap(),
            ),
        ),
        (
            "point inversion",
            Box::new(PointInversion::new(&plant, 0.9, gains, InversionOptions::default()).unwrap()),
        ),
    ];
    for (name, law) in laws.iter_mut() {
        let short = allocations(&plant, law.as_mut(), 0.1, rk4);
        let long = allocations(&plant, law.as_mut(), 1.0, rk4);
        assert_eq!(
            short, long,
            "{name}: {short} allocations for 100 samples, {long} for 1000"
        );
    }
    // Our Dopri5 stepper (kept across the periods, workspace allocated once): none per sample
    // either, for every law.
    let dopri = Solver::Dopri5 {
        rtol: 1e-9,
        atol: 1e-12,
    };
    for (name, law) in laws.iter_mut() {
        let short = allocations(&plant, law.as_mut(), 0.1, dopri);
        let long = allocations(&plant, law.as_mut(), 1.0, dopri);
        assert_eq!(
            short, long,
            "{name}, Dopri5: {short} allocations for 100 samples, {long} for 1000"
        );
    }
    // Dop853: ode_solvers allocates its state vectors per call; report how many.
    let mut law = JointInversion::closed_loop(&plant, gains, InversionOptions::default()).unwrap();
    let dop853 = Solver::Dop853 {
        rtol: 1e-9,
        atol: 1e-12,
    };
    let per_sample = (allocations(&plant, &mut law, 1.0, dop853)
        - allocations(&plant, &mut law, 0.1, dop853)) as f64
        / 900.0;
    eprintln!("Dop853: {per_sample:.1} allocations per sample (inside ode_solvers)");
    assert!(per_sample > 0.0 && per_sample < 1000.0);
}
