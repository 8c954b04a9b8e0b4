//! `flexarm plot RUN_DIR`: SVG figures of any run from its `trajectory.csv`, in the style of the
//! paper's: joint and output error, tip x-error, torque and deflections; for a chain's run
//! (columns `theta_i`), the joint errors, the end-point error and the joint torques.

use crate::figures::{Figure, Series};
use std::path::Path;

/// The columns of a run's `trajectory.csv`.
pub struct Columns {
    names: Vec<String>,
    data: Vec<Vec<f64>>,
}

impl Columns {
    /// Parses the CSV text of `trajectory.csv` (`shown` names it in errors).
    pub fn parse(text: &str, shown: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let names: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{shown}: empty file"))?
            .split(',')
            .map(str::to_string)
            .collect();
        if names.first().map(String::as_str) != Some("t") {
            return Err(format!("{shown}: line 1: the first column must be `t`"));
        }
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(format!(
                    "{shown}: line 1: the column `{}` appears twice",
                    flexarm_sim::scenario::shorten(n, 80)
                ));
            }
        }
        let mut data = vec![Vec::new(); names.len()];
        for (i, line) in lines.enumerate() {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != names.len() {
                return Err(format!(
                    "{shown}: line {}: {} fields, the header has {}",
                    i + 2,
                    fields.len(),
                    names.len()
                ));
            }
            for ((col, f), name) in data.iter_mut().zip(&fields).zip(&names) {
                // A run writes finite values only (a diverged run stops before its first
                // non-finite sample), except NaN in a measurement column `y_i` at a sample
                // where that reading is not taken (`every` > 1): anything else is not a
                // trajectory of `flexarm run`.
                let reading = name.starts_with("y_");
                let v: f64 = f
                    .parse()
                    .ok()
                    .filter(|v: &f64| v.is_finite() || (reading && v.is_nan()))
                    .ok_or_else(|| {
                        format!(
                            "{shown}: line {}, column `{}`: `{}` is not a finite number",
                            i + 2,
                            flexarm_sim::scenario::shorten(name, 80),
                            flexarm_sim::scenario::shorten(f, 80)
                        )
                    })?;
                col.push(v);
            }
            if let [.., before, now] = data[0].as_slice() {
                if now <= before {
                    return Err(format!(
                        "{shown}: line {}: t = {now} does not increase (the line before has t = {before})",
                        i + 2
                    ));
                }
            }
        }
        if data[0].is_empty() {
            return Err(format!(
                "{shown}: a header and no rows: the run recorded no sample, there is nothing to draw"
            ));
        }
        Ok(Self { names, data })
    }

    /// The column `name`, if present.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.data[i].as_slice())
    }

    /// For a chain's columns (`theta_1`), the first column of a one-link run's that the file
    /// also has (`theta`, `torque`, …): no run writes both (and `theta` and `torque` would be
    /// drawn into the chain's `joint_error.svg` and `torque.svg`, one over the other).
    fn one_link_column_of_a_chain(&self) -> Option<&str> {
        const ONE_LINK: [&str; 7] = [
            "theta",
            "theta_ref",
            "output",
            "output_ref",
            "torque",
            "torque_applied",
            "tip_deflection",
        ];
        self.get("theta_1")?;
        ONE_LINK.into_iter().find(|n| self.get(n).is_some())
    }

    /// The columns whose names start with `prefix`, with their names.
    fn starting_with<'a>(&'a self, prefix: &'a str) -> impl Iterator<Item = (&'a str, &'a [f64])> {
        self.names
            .iter()
            .zip(&self.data)
            .filter(move |(n, _)| n.starts_with(prefix))
            .map(|(n, d)| (n.as_str(), d.as_slice()))
    }
}

/// The figures of a run: those whose columns the CSV has.
///
/// ```
/// use flexarm_plot::plot::{figures, Columns};
/// let csv = "t,output,output_ref,torque\n0,0,0,0\n0.001,0.1,0.1,2\n";
/// let f = figures(&Columns::parse(csv, "run.csv")?, "my run");
/// // A plant without the arm's columns: output error and torque only.
/// assert_eq!(f.iter().map(|f| f.file.as_str()).collect::<Vec<_>>(), ["output_error.svg", "torque.svg"]);
/// # Ok::<(), String>(())
/// ```
pub fn figures(c: &Columns, title: &str) -> Vec<Figure> {
    let t = c.get("t").unwrap_or(&[]);
    let series = |name: &str, v: Vec<f64>| Series {
        name: name.into(),
        points: t.iter().copied().zip(v).collect(),
    };
    let diff = |a: &str, b: &str, scale: f64| {
        c.get(a).zip(c.get(b)).map(|(x, y)| {
            x.iter()
                .zip(y)
                .map(|(x, y)| (x - y) * scale)
                .collect::<Vec<f64>>()
        })
    };
    let fig = |file: &str, what: &str, y: &str, s: Vec<Series>| Figure {
        file: file.into(),
        title: format!("{title}: {what}"),
        x_label: "time [s]".into(),
        y_label: y.into(),
        series: s,
        x_range: None,
    };
    let deg = 180.0 / std::f64::consts::PI;
    let mut out = Vec::new();
    // A chain's columns (`theta_i`, `theta_ref_i`, `torque_i`, `tip_x/y` and references).
    let joints = (1..)
        .take_while(|i| c.get(&format!("theta_{i}")).is_some())
        .count();
    if joints > 0 {
        let errors: Vec<Series> = (1..=joints)
            .filter_map(|i| {
                diff(&format!("theta_{i}"), &format!("theta_ref_{i}"), deg)
                    .map(|e| series(&format!("joint {i}"), e))
            })
            .collect();
        if !errors.is_empty() {
            out.push(fig(
                "joint_error.svg",
                "joint errors",
                "theta_i - theta_d,i [deg]",
                errors,
            ));
        }
        if let (Some(ex), Some(ey)) = (
            diff("tip_x", "tip_x_ref", 1.0),
            diff("tip_y", "tip_y_ref", 1.0),
        ) {
            let distance = ex.iter().zip(&ey).map(|(x, y)| x.hypot(*y)).collect();
            out.push(fig(
                "tip_error.svg",
                "end-point error (distance to the rigid chain's tip at the reference)",
                "|r_tip - r_tip,d| [length]",
                vec![
                    series("tip error", distance),
                    series("x", ex),
                    series("y", ey),
                ],
            ));
        }
        let torques: Vec<Series> = (1..=joints)
            .filter_map(|i| {
                c.get(&format!("torque_{i}"))
                    .map(|u| series(&format!("joint {i}"), u.to_vec()))
            })
            .collect();
        if !torques.is_empty() {
            out.push(fig(
                "torque.svg",
                "joint torques",
                "torque [force x length]",
                torques,
            ));
        }
    }
    if let Some(e) = diff("theta", "theta_ref", deg) {
        out.push(fig(
            "joint_error.svg",
            "joint error",
            "theta - theta_d [deg]",
            vec![series("joint error", e)],
        ));
    }
    if let Some(e) = diff("output", "output_ref", deg) {
        out.push(fig(
            "output_error.svg",
            "output error",
            "y - y_d [deg]",
            vec![series("output error", e)],
        ));
    }
    if let Some(e) = diff("tip_x", "tip_x_ref", 1.0).filter(|_| joints == 0) {
        out.push(fig(
            "tip_error.svg",
            "x-component of the end-point error",
            "x - x_d [length]",
            vec![series("tip x-error", e)],
        ));
    }
    if let Some(u) = c.get("torque") {
        let mut s = vec![series("commanded", u.to_vec())];
        if let Some(a) = c.get("torque_applied") {
            s.push(series("applied", a.to_vec()));
        }
        out.push(fig(
            "torque.svg",
            "input torque",
            "torque [force x length]",
            s,
        ));
    }
    let modal: Vec<Series> = c
        .starting_with("delta_")
        .filter(|(n, _)| !n.starts_with("delta_dot_"))
        .map(|(n, d)| series(n, d.to_vec()))
        .collect();
    if !modal.is_empty() {
        out.push(fig(
            "deflections.svg",
            "modal deflections",
            "delta_i",
            modal,
        ));
    }
    if let Some(w) = c.get("tip_deflection") {
        out.push(fig(
            "tip_deflection.svg",
            "tip deflection w(L)",
            "w(L) [length]",
            vec![series("w(L)", w.to_vec())],
        ));
    }
    out
}

/// The text of a CSV data file (a run's `trajectory.csv`), refused beyond
/// [`flexarm_sim::scenario::MAX_DATA_BYTES`] or when it is not a regular file; the error
/// names the file.
pub fn read_data(path: &Path) -> Result<String, String> {
    flexarm_sim::scenario::read_text(path, flexarm_sim::scenario::MAX_DATA_BYTES)
        .map_err(|e| e.to_string())
}

/// Reads `dir/trajectory.csv` and renders its figures (file name, SVG text).
pub fn plot(dir: &Path) -> Result<Vec<(String, String)>, String> {
    let path = dir.join("trajectory.csv");
    let shown = path.display().to_string();
    let text = read_data(&path).map_err(|e| {
        format!(
            "{e} (is `{}` a run directory of `flexarm run`?)",
            dir.display()
        )
    })?;
    let columns = Columns::parse(&text, &shown)?;
    if let Some(mixed) = columns.one_link_column_of_a_chain() {
        return Err(format!(
            "{shown}: line 1: the columns of a chain's run (`theta_1`) and of a one-link run (`{mixed}`) in one file: not a trajectory of `flexarm run`"
        ));
    }
    let title = dir.file_name().map_or_else(
        || dir.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let figures = figures(&columns, &title);
    if figures.is_empty() {
        return Err(format!(
            "{shown}: none of the columns a figure is drawn from (theta and theta_ref, output and output_ref, tip_x and tip_x_ref, torque, delta_*, tip_deflection)"
        ));
    }
    figures
        .into_iter()
        .map(|f| {
            f.to_svg()
                .map(|svg| (f.file.clone(), svg))
                .map_err(|e| format!("{shown}: {}: {e}", f.file))
        })
        .collect()
}
