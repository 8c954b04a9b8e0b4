//! Sharded sweeps: `flexarm sweep SWEEP.toml --shard I/N` and `flexarm sweep merge DIR...`,
//! and the sweep figure both the whole and the merged sweep draw (so they are identical).

use super::{in_file, AnyResult};
use flexarm::figures::{Figure, Series};
use flexarm::outdir::{OutputDir, Policy};
use std::path::{Path, PathBuf};

/// `I/N` with 1 ≤ I ≤ N.
pub(crate) fn parse_shard(text: &str) -> AnyResult<(usize, usize)> {
    let bad = || format!("invalid value --shard {text}: expected I/N with 1 <= I <= N, e.g. 3/8");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(bad().into());
    }
    Ok((i, n))
}

/// What the sweep figure needs of a row.
pub(crate) struct FigureRow {
    pub(crate) value: f64,
    pub(crate) metric: Option<f64>,
    pub(crate) diverged: bool,
    pub(crate) failed: bool,
}

/// `sweep.svg`: the metric against the parameter over the rows that completed.
pub(crate) fn sweep_svg(
    parameter: &str,
    metric: &str,
    rows: &[FigureRow],
) -> Result<String, String> {
    let mut points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| !r.diverged && !r.failed)
        .filter_map(|r| r.metric.map(|v| (r.value, v)))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let diverged = rows.iter().filter(|r| r.diverged).count();
    let failed = rows.iter().filter(|r| !r.diverged && r.failed).count();
    Figure {
        file: "sweep.svg".into(),
        title: format!(
            "{metric} against {parameter} ({} runs; {diverged} diverged, {failed} refused or failed, not shown)",
            rows.len()
        ),
        x_label: parameter.into(),
        y_label: metric.into(),
        series: vec![Series {
            name: metric.into(),
            points,
        }],
        x_range: None,
    }
    .to_svg()
}

/// `shard.json` of a shard directory.
pub(crate) struct ShardMeta {
    pub(crate) shard: usize,
    pub(crate) of: usize,
    pub(crate) rows: usize,
    pub(crate) parameter: String,
    pub(crate) metric: String,
}

impl ShardMeta {
    pub(crate) fn to_json(&self) -> String {
        let v = serde_json::json!({
            "shard": self.shard,
            "of": self.of,
            "rows": self.rows,
            "parameter": self.parameter,
            "metric": self.metric,
        });
        serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
    }

    fn read(dir: &Path) -> AnyResult<Self> {
        let path = dir.join("shard.json");
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|e| {
            format!(
                "cannot read `{shown}` (is `{}` a shard of `flexarm sweep --shard`?): {e}",
                dir.display()
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| in_file(&shown, e))?;
        let num = |k: &str| {
            v[k].as_u64()
                .map(|x| x as usize)
                .ok_or_else(|| format!("{shown}: `{k}` is missing or not a count"))
        };
        let text_of = |k: &str| {
            v[k].as_str()
                .map(str::to_string)
                .ok_or_else(|| format!("{shown}: `{k}` is missing or not a string"))
        };
        let meta = Self {
            shard: num("shard")?,
            of: num("of")?,
            rows: num("rows")?,
            parameter: text_of("parameter")?,
            metric: text_of("metric")?,
        };
        if meta.of == 0 || meta.shard == 0 || meta.shard > meta.of {
            return Err(format!(
                "{shown}: shard {}/{} is not I/N with 1 <= I <= N",
                meta.shard, meta.of
            )
            .into());
        }
        Ok(meta)
    }
}

/// Splits one CSV line into fields, honouring double quotes (the `error` column).
fn fields(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            (c, _) => field.push(c),
        }
    }
    out.push(field);
    out
}

/// `flexarm sweep merge DIR... --out DIR`.
pub(crate) fn run_merge(dirs: &[PathBuf], out: &Path, policy: Policy) -> AnyResult<u8> {
    let mut header: Option<String> = None;
    let mut meta: Option<ShardMeta> = None;
    let mut seen = Vec::new();
    let mut lines: Vec<(usize, String)> = Vec::new();
    for dir in dirs {
        let m = ShardMeta::read(dir)?;
        let csv_path = dir.join("sweep.csv");
        let shown = csv_path.display().to_string();
        let text = std::fs::read_to_string(&csv_path)
            .map_err(|e| format!("cannot read `{shown}`: {e}"))?;
        let mut it = text.lines();
        let head = it
            .next()
            .ok_or_else(|| format!("{shown}: empty"))?
            .to_string();
        match (&header, &meta) {
            (Some(h), Some(first)) => {
                if *h != head
                    || first.of != m.of
                    || first.rows != m.rows
                    || first.parameter != m.parameter
                    || first.metric != m.metric
                {
                    return Err(format!(
                        "{}: not a shard of the same sweep as {}",
                        dir.display(),
                        dirs[0].display()
                    )
                    .into());
                }
            }
            _ => header = Some(head),
        }
        if seen.contains(&m.shard) {
            return Err(
                format!("{}: shard {}/{} given twice", dir.display(), m.shard, m.of).into(),
            );
        }
        seen.push(m.shard);
        for (k, line) in it.enumerate() {
            let index: usize = fields(line)
                .first()
                .and_then(|f| f.parse().ok())
                .ok_or_else(|| format!("{shown}: line {}: no row index", k + 2))?;
            if index % m.of != m.shard - 1 {
                return Err(format!(
                    "{shown}: line {}: row {index} does not belong to shard {}/{}",
                    k + 2,
                    m.shard,
                    m.of
                )
                .into());
            }
            lines.push((index, line.to_string()));
        }
        meta = Some(m);
    }
    let (Some(header), Some(meta)) = (header, meta) else {
        return Err("sweep merge: no shard directory given".into());
    };
    let missing: Vec<usize> = (1..=meta.of).filter(|s| !seen.contains(s)).collect();
    if !missing.is_empty() {
        return Err(format!("sweep merge: shards {missing:?} of {} are missing", meta.of).into());
    }
    lines.sort_by_key(|l| l.0);
    if lines.len() != meta.rows || lines.iter().enumerate().any(|(k, l)| l.0 != k) {
        return Err(format!(
            "sweep merge: the shards hold {} rows, the sweep has {}",
            lines.len(),
            meta.rows
        )
        .into());
    }
    let columns: Vec<String> = fields(&header);
    let col = |name: &str| columns.iter().position(|c| c == name);
    let (value_col, metric_col, diverged_col, error_col) = (
        1,
        col(&meta.metric).ok_or_else(|| format!("sweep merge: no column `{}`", meta.metric))?,
        col("diverged").ok_or("sweep merge: no column `diverged`")?,
        col("error").ok_or("sweep merge: no column `error`")?,
    );
    let mut figure_rows = Vec::with_capacity(lines.len());
    let mut csv = header.clone();
    csv.push('\n');
    for (_, line) in &lines {
        let f = fields(line);
        let number = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok());
        figure_rows.push(FigureRow {
            value: number(value_col).unwrap_or(f64::NAN),
            metric: number(metric_col),
            diverged: f.get(diverged_col).map(String::as_str) == Some("true"),
            failed: f.get(error_col).is_some_and(|e| !e.is_empty()),
        });
        csv.push_str(line);
        csv.push('\n');
    }
    let svg = sweep_svg(&meta.parameter, &meta.metric, &figure_rows)?;
    let dir = OutputDir::prepare(out, policy)?;
    let write = |name: &str, text: &str| {
        dir.write(name, text)
            .map_err(|e| format!("cannot write into `{}`: {e}", out.display()))
    };
    write("sweep.csv", &csv)?;
    write("sweep.svg", &svg)?;
    dir.publish()?;
    say!(
        "{}: merged {} shards, {} rows; wrote sweep.csv and sweep.svg",
        out.display(),
        meta.of,
        lines.len()
    );
    Ok(flexarm::exit::OK)
}
