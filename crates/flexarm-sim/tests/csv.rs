//! The trajectory CSV of a long record is the record row by row, in order, in shortest
//! round-trip form.

use flexarm_sim::Solver;

mod common;

#[test]
fn long_record_csv_is_every_row_in_order() {
    let sim = common::closed_loop_run(Solver::Rk4 { substeps: 1 }, 4.0);
    let r = &sim.record;
    assert!(r.len() > 4000);
    let csv = flexarm_sim::io::trajectory_csv(&sim);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(flexarm_sim::io::csv_header(r).as_str()));
    for k in 0..r.len() {
        let mut want = format!("{}", r.t[k]);
        let mut values = vec![
            r.theta[k],
            r.theta_dot[k],
            r.theta_ref[k],
            r.output[k],
            r.output_ref[k],
            r.tip_x[k],
            r.tip_x_ref[k],
            r.tip_deflection[k],
            r.torque[k],
        ];
        values.extend_from_slice(r.delta_at(k).unwrap());
        values.extend_from_slice(r.delta_dot_at(k).unwrap());
        for v in values {
            want.push_str(&format!(",{v}"));
        }
        assert_eq!(lines.next(), Some(want.as_str()), "row {k}");
    }
    assert_eq!(lines.next(), None);
    assert!(csv.ends_with('\n'));
}
