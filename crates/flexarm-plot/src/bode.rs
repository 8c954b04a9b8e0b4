//! `flexarm bode`: the frequency response of the link-point output y(η) (θ at η = 0) to the hub
//! torque, for m-mode linearizations (flexarm-dynamics) and the exact beam (flexarm-analysis),
//! as CSV and SVG.

use flexarm_analysis::response::{ResponsePoint, frequency_response, modal_transfer};
use flexarm_analysis::{ExactArm, Output};
use flexarm_dynamics::{Arm, FlexibleArm};
use plotters::prelude::*;

/// One model's response: its column prefix (`exact`, `m2`, …) and the points.
pub struct BodeModel {
    /// Column prefix.
    pub name: String,
    /// The response on the grid.
    pub points: Vec<ResponsePoint>,
}

/// The responses of y(η) for each number of modes in `modes` (the m-mode linearization at rest
/// with the arm's damping) and, if `exact`, of the exact Euler–Bernoulli model, on `grid`
/// (rad/s). A Kelvin–Voigt coefficient `kelvin_voigt` > 0 (s) damps the exact beam and adds
/// its assumed-mode equivalent F = cK to each m-mode model: the velocity block of A gains c
/// times its stiffness block, A₂₂ += c A₂₁.
pub fn bode(
    arm: &Arm,
    eta: f64,
    modes: &[usize],
    exact: bool,
    kelvin_voigt: f64,
    grid: &[f64],
) -> Result<Vec<BodeModel>, Box<dyn std::error::Error>> {
    let mut out = Vec::new();
    for &m in modes {
        let mut model = FlexibleArm::<f64>::new(&arm.with_modes(m))?.linearize(eta)?;
        let n = model.a.nrows() / 2;
        for i in n..2 * n {
            for j in n..2 * n {
                model.a[(i, j)] += kelvin_voigt * model.a[(i, j - n)];
            }
        }
        out.push(BodeModel {
            name: format!("m{m}"),
            points: frequency_response(grid, |s| modal_transfer(&model, s))?,
        });
    }
    if exact {
        let e = ExactArm::new(*arm.beam(), arm.hub_inertia())?.with_kelvin_voigt(kelvin_voigt)?;
        out.push(BodeModel {
            name: "exact".into(),
            points: frequency_response(grid, |s| e.transfer(Output::link_point(eta), s))?,
        });
    }
    Ok(out)
}

/// `omega,<model>_magnitude_db,<model>_phase_deg,…`, one row per frequency.
pub fn bode_csv(models: &[BodeModel]) -> String {
    let mut s = String::from("omega");
    for m in models {
        s.push_str(&format!(",{0}_magnitude_db,{0}_phase_deg", m.name));
    }
    s.push('\n');
    let rows = models.first().map_or(0, |m| m.points.len());
    for k in 0..rows {
        s.push_str(&format!("{}", models[0].points[k].omega));
        for m in models {
            s.push_str(&format!(
                ",{},{}",
                m.points[k].magnitude_db, m.points[k].phase_deg
            ));
        }
        s.push('\n');
    }
    s
}

const COLORS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(0, 0, 0),
];

/// Magnitude (dB) and phase (deg) against log ω, two stacked charts (760 × 720 SVG).
pub fn bode_svg(models: &[BodeModel], title: &str) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, 720)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let panels = root.split_evenly((2, 1));
        let all = || models.iter().flat_map(|m| m.points.iter());
        let (w0, w1) = all().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
            (a.min(p.omega), b.max(p.omega))
        });
        for (k, panel) in panels.iter().enumerate() {
            let value = |p: &ResponsePoint| if k == 0 { p.magnitude_db } else { p.phase_deg };
            // Undamped poles and zeros reach ±∞ dB: clip the magnitude axis to the 2nd–98th
            // percentile range, padded.
            let mut v: Vec<f64> = all().map(value).filter(|x| x.is_finite()).collect();
            v.sort_by(f64::total_cmp);
            if v.is_empty() {
                return Err("no finite values to plot".into());
            }
            let (lo, hi) = (v[v.len() / 50], v[v.len() - 1 - v.len() / 50]);
            let pad = 0.1 * (hi - lo).max(1.0);
            let mut chart = ChartBuilder::on(panel)
                .caption(
                    if k == 0 {
                        title.to_string()
                    } else {
                        String::new()
                    },
                    ("sans-serif", 17),
                )
                .margin(14)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d((w0..w1).log_scale(), (lo - pad)..(hi + pad))
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("omega (rad/s)")
                .y_desc(if k == 0 {
                    "magnitude (dB)"
                } else {
                    "phase (deg)"
                })
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| e.to_string())?;
            for (i, m) in models.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                let (ylo, yhi) = (lo - pad, hi + pad);
                let line = chart
                    .draw_series(LineSeries::new(
                        m.points
                            .iter()
                            .map(|p| (p.omega, value(p).clamp(ylo, yhi)))
                            .filter(|p| p.1.is_finite()),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| e.to_string())?;
                line.label(m.name.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            }
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}
