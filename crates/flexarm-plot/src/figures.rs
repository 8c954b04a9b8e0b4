//! Line charts as SVG (plotters, no font dependencies).

use plotters::prelude::*;

/// One curve of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// (x, y) points, in plotting units.
    pub points: Vec<(f64, f64)>,
}

/// A line chart: the paper's caption as title, the paper's quantities and units on the axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name, e.g. `fig03.svg`.
    pub file: String,
    /// Title (the paper's caption).
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Fixed x range (default: the data's).
    pub x_range: Option<(f64, f64)>,
}

/// A tick label: at most four decimals, trailing zeros trimmed, never "-0".
fn tick(v: f64) -> String {
    if v.abs() < 1e-9 {
        return "0".into();
    }
    let s = if v.abs() >= 1e4 || v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else {
        format!("{v:.4}")
    };
    if s.contains('e') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The largest magnitude a figure draws: plotters' tick search loops without end on axis
/// ranges near f64's overflow (about 9e307), so larger values are refused, not drawn.
pub const MAX_DRAWN: f64 = 1e300;

/// The axis range of the series' x (`axis` 0) or y (1) values (NaN points are gaps and do not
/// count), padded by 5 %; an error naming the series for an infinite value or one beyond
/// [`MAX_DRAWN`] in magnitude.
fn range(series: &[Series], axis: usize) -> Result<(f64, f64), String> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for p in &s.points {
            let v = if axis == 0 { p.0 } else { p.1 };
            if v.is_nan() {
                continue;
            }
            if v.abs() > MAX_DRAWN {
                return Err(format!(
                    "the series `{}` has the {} value {} (at x = {}): beyond what a figure draws (at most {MAX_DRAWN:e} in magnitude)",
                    s.name,
                    ["x", "y"][axis],
                    flexarm_dynamics::modes::shown(v),
                    flexarm_dynamics::modes::shown(p.0)
                ));
            }
            (lo, hi) = (lo.min(v), hi.max(v));
        }
    }
    Ok(padded(lo, hi))
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo <= 1e-300 {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

impl Figure {
    /// Renders the figure as SVG text (760 × 460); a point with a NaN coordinate is a gap in its
    /// curve.
    ///
    /// # Errors
    /// A point with an infinite coordinate or one beyond [`MAX_DRAWN`] in magnitude (naming
    /// its series), or plotters' drawing error.
    pub fn to_svg(&self) -> Result<String, String> {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (760, 460)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| e.to_string())?;
            // The x values are checked with a fixed range too.
            let data_x = range(&self.series, 0)?;
            let (x0, x1) = self.x_range.unwrap_or(data_x);
            let (y0, y1) = range(&self.series, 1)?;
            let mut chart = ChartBuilder::on(&root)
                .caption(&self.title, ("sans-serif", 17))
                .margin(14)
                .x_label_area_size(46)
                .y_label_area_size(78)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 15))
                .light_line_style(RGBColor(235, 235, 235))
                .x_label_formatter(&|v| tick(*v))
                .y_label_formatter(&|v| tick(*v))
                .draw()
                .map_err(|e| e.to_string())?;
            for (i, s) in self.series.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                let line = chart
                    .draw_series(LineSeries::new(
                        s.points
                            .iter()
                            .copied()
                            .filter(|p| p.0.is_finite() && p.1.is_finite()),
                        color.stroke_width(2),
                    ))
                    .map_err(|e| e.to_string())?;
                line.label(s.name.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
            }
            if self.series.len() > 1 {
                chart
                    .configure_series_labels()
                    .label_font(("sans-serif", 14))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
            root.present().map_err(|e| e.to_string())?;
        }
        Ok(svg)
    }
}
