//! The trajectory CSV of a long record is the record row by row, in order, in shortest
//! round-trip form.

use flexarm_sim::Solver;

#[test]
fn long_record_csv_is_every_row_in_order() {
    let sim = crate::common::closed_loop_run(Solver::Rk4 { substeps: 1 }, 4.0);
    let r = &sim.record;
    assert!(r.len() > 4000);
    let csv = flexarm_sim::io::trajectory_csv(&sim);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some(flexarm_sim::io::csv_header(r).as_str()));
    for k in 0..r.len() {
        let mut values = vec![
            r.t[k],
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
        let line = lines.next().unwrap_or_else(|| panic!("row {k} missing"));
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), values.len(), "row {k}");
        for (field, v) in fields.iter().zip(values) {
            // Each field parses back to the recorded number and is as short as std's `{}` (which
            // it equals except at exact rounding ties, see tests/sim/decimal.rs).
            let back: f64 = field.parse().unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "row {k}: {field}");
            assert!(field.len() <= format!("{v}").len(), "row {k}: {field}");
        }
    }
    assert_eq!(lines.next(), None);
    assert!(csv.ends_with('\n'));
}
