//! Stability maps as SVG heat maps (plotters, no font dependencies): the growth rate σ of a
//! sampled loop over (η, T_s), binned by sign and decade, with the continuous-time boundary and
//! marked points overlaid.

use flexarm_analysis::StabilityMap;
use plotters::prelude::*;

/// The bins of σ (1/s): upper bounds, colour and legend text. Blues decay, reds grow.
const BINS: [(f64, RGBColor, &str); 8] = [
    (-10.0, RGBColor(8, 48, 107), "σ < −10"),
    (-1.0, RGBColor(33, 113, 181), "−10 ≤ σ < −1"),
    (-0.1, RGBColor(107, 174, 214), "−1 ≤ σ < −0.1"),
    (0.0, RGBColor(198, 219, 239), "−0.1 ≤ σ < 0"),
    (0.1, RGBColor(254, 224, 210), "0 ≤ σ < 0.1"),
    (1.0, RGBColor(252, 146, 114), "0.1 ≤ σ < 1"),
    (10.0, RGBColor(222, 45, 38), "1 ≤ σ < 10"),
    (f64::INFINITY, RGBColor(103, 0, 13), "σ ≥ 10"),
];

fn colour(sigma: f64) -> RGBColor {
    BINS.iter()
        .find(|(upper, _, _)| sigma < *upper)
        .map_or(RGBColor(128, 128, 128), |(_, c, _)| *c)
}

/// A stability map figure: σ(η, T_s) of a [`StabilityMap`], T_s on a logarithmic axis.
#[derive(Debug, Clone)]
pub struct StabilityFigure<'a> {
    /// File name, e.g. `stability_map.svg`.
    pub file: String,
    /// Title.
    pub title: String,
    /// The map.
    pub map: &'a StabilityMap,
    /// Marked points (η in ft, T_s in s, label), e.g. the paper's run.
    pub marks: Vec<(f64, f64, String)>,
}

impl StabilityFigure<'_> {
    /// Renders the figure as SVG text (820 × 480): one cell per grid point, the continuous-time
    /// boundary (the first η whose continuous loop grows) as a vertical dashed line.
    pub fn to_svg(&self) -> Result<String, String> {
        let etas = self.map.etas();
        let times = self.map.sample_times();
        if etas.is_empty() || times.is_empty() {
            return Err("empty stability map".into());
        }
        // Cell edges: midpoints between grid values (η linear, T_s in log10).
        let edges = |v: &[f64]| -> Vec<f64> {
            let mut e = Vec::with_capacity(v.len() + 1);
            let half = |i: usize| {
                if v.len() > 1 {
                    0.5 * (v[i.min(v.len() - 1)] - v[i.saturating_sub(1)])
                } else {
                    0.5
                }
            };
            e.push(v[0] - half(1));
            for i in 1..v.len() {
                e.push(0.5 * (v[i - 1] + v[i]));
            }
            e.push(v[v.len() - 1] + half(v.len() - 1));
            e
        };
        let log_times: Vec<f64> = times.iter().map(|t| (t * 1e3).log10()).collect();
        let (xe, ye) = (edges(etas), edges(&log_times));
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (820, 480)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            let (plot, legend) = root.split_horizontally(640);
            let mut chart = ChartBuilder::on(&plot)
                .caption(&self.title, ("sans-serif", 16))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(xe[0]..xe[xe.len() - 1], ye[0]..ye[ye.len() - 1])
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("output point eta [ft] (0: joint inversion)")
                .y_desc("sample time T_s [ms]")
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 14))
                .y_label_formatter(&|v| {
                    let t = 10f64.powf(*v);
                    if t >= 1.0 {
                        format!("{t:.0}")
                    } else {
                        format!("{t:.2}")
                    }
                })
                .draw()
                .map_err(|e| e.to_string())?;
            let cells = (0..times.len()).flat_map(|t| {
                let (xe, ye) = (&xe, &ye);
                (0..etas.len()).map(move |e| {
                    let sigma = self.map.growth_rate(t, e);
                    Rectangle::new(
                        [(xe[e], ye[t]), (xe[e + 1], ye[t + 1])],
                        colour(sigma).filled(),
                    )
                })
            });
            chart.draw_series(cells).map_err(|e| e.to_string())?;
            if let Some(boundary) = self.map.continuous_boundary() {
                // The boundary lies between the last marginal grid point and this one.
                let x = boundary - 0.5 * (xe[1] - xe[0]);
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(x, ye[0]), (x, ye[ye.len() - 1])],
                        6,
                        4,
                        BLACK.stroke_width(2),
                    ))
                    .map_err(|e| e.to_string())?
                    .label("continuous-time boundary")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
            }
            for (eta, ts, label) in &self.marks {
                let p = (*eta, (ts * 1e3).log10());
                chart
                    .draw_series(std::iter::once(Circle::new(p, 5, BLACK.filled())))
                    .map_err(|e| e.to_string())?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        label.clone(),
                        (p.0 + 0.05, p.1),
                        ("sans-serif", 13),
                    )))
                    .map_err(|e| e.to_string())?;
            }
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(|e| e.to_string())?;
            // The colour legend: one swatch per bin.
            legend
                .draw(&Text::new(
                    "growth rate σ [1/s]",
                    (8, 40),
                    ("sans-serif", 14),
                ))
                .map_err(|e| e.to_string())?;
            for (i, (_, c, text)) in BINS.iter().rev().enumerate() {
                let y = 64 + 28 * i as i32;
                legend
                    .draw(&Rectangle::new([(8, y), (30, y + 20)], c.filled()))
                    .map_err(|e| e.to_string())?;
                legend
                    .draw(&Text::new(*text, (38, y + 4), ("sans-serif", 13)))
                    .map_err(|e| e.to_string())?;
            }
        }
        Ok(svg)
    }
}
