//! Sharded sweeps: `flexarm sweep SWEEP.toml --shard I/N` and `flexarm sweep merge DIR...`,
//! and the sweep figure both the whole and the merged sweep draw (so they are identical).

use super::{AnyResult, in_file};
use flexarm_cli::outdir::{OutputDir, Policy};
use flexarm_plot::figures::{Figure, Series};
use std::path::{Path, PathBuf};

/// `--shard`'s value `I/N` with 1 ≤ I ≤ N (clap's value parser: a bad one is a usage error, exit 2).
pub(crate) fn shard_arg(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("expected I/N with 1 <= I <= N, e.g. 3/8 (got `{text}`)");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(bad());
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

/// `sweep.svg`: the metric against the parameter over the rows that completed (with a finite
/// metric: a run that completed has one; a diverged run's may be inf or NaN, and it is not
/// drawn).
pub(crate) fn sweep_svg(
    parameter: &str,
    metric: &str,
    rows: &[FigureRow],
) -> Result<String, String> {
    let mut points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| !r.diverged && !r.failed)
        .filter_map(|r| r.metric.filter(|v| v.is_finite()).map(|v| (r.value, v)))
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

/// `shard.json` of a shard directory: where the shard sits in its sweep, and the sweep's
/// fingerprint (the program version, the shard count, the parameter, the metric, the values
/// and the validated base scenario), so that `sweep merge` joins only shards of one sweep.
pub(crate) struct ShardMeta {
    pub(crate) shard: usize,
    pub(crate) of: usize,
    pub(crate) rows: usize,
    pub(crate) parameter: String,
    pub(crate) metric: String,
    /// The program version that wrote the shard.
    pub(crate) version: String,
    /// The first and last parameter values (for messages).
    pub(crate) first_value: f64,
    pub(crate) last_value: f64,
    /// [`flexarm::sim::sweep::SweepFingerprint`] of the sweep.
    pub(crate) scenario_fingerprint: u64,
    pub(crate) values_fingerprint: u64,
}

/// A fingerprint as JSON holds it: 16 hexadecimal digits (JSON numbers lose bits past 2^53).
fn hex(v: u64) -> String {
    format!("{v:016x}")
}

impl ShardMeta {
    /// The metadata of shard `shard` (1-based) of `of` of `sweep`.
    pub(crate) fn new(sweep: &flexarm::sim::Sweep, shard: usize, of: usize) -> Self {
        let fp = sweep.fingerprint();
        Self {
            shard,
            of,
            rows: sweep.values.len(),
            parameter: sweep.parameter.as_str().to_string(),
            metric: sweep.metric.clone(),
            version: env!("CARGO_PKG_VERSION").to_string(),
            first_value: sweep.values.first().copied().unwrap_or(f64::NAN),
            last_value: sweep.values.last().copied().unwrap_or(f64::NAN),
            scenario_fingerprint: fp.scenario,
            values_fingerprint: fp.values,
        }
    }

    /// The hash of every field but `shard`: what all the shards of one sweep share, and a
    /// check that shard.json was not edited by hand.
    fn fingerprint(&self) -> u64 {
        flexarm::sim::sweep::fnv1a64(
            format!(
                "flexarm {}\nof {}\nrows {}\nparameter {}\nmetric {}\nvalues {} {} {}\nscenario {}\n",
                self.version,
                self.of,
                self.rows,
                self.parameter,
                self.metric,
                self.first_value,
                self.last_value,
                hex(self.values_fingerprint),
                hex(self.scenario_fingerprint)
            )
            .as_bytes(),
        )
    }

    pub(crate) fn to_json(&self) -> String {
        let v = serde_json::json!({
            "shard": self.shard,
            "of": self.of,
            "rows": self.rows,
            "parameter": self.parameter,
            "metric": self.metric,
            "version": self.version,
            "first_value": self.first_value,
            "last_value": self.last_value,
            "scenario_fingerprint": hex(self.scenario_fingerprint),
            "values_fingerprint": hex(self.values_fingerprint),
            "fingerprint": hex(self.fingerprint()),
        });
        serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
    }

    fn read(dir: &Path) -> AnyResult<Self> {
        let path = dir.join("shard.json");
        let shown = path.display().to_string();
        let text = flexarm::sim::scenario::read(&path).map_err(|e| {
            format!(
                "{e} (is `{}` a shard of `flexarm sweep --shard`?)",
                dir.display()
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| in_file(&shown, e))?;
        let num = |k: &str| {
            v[k].as_u64()
                .and_then(|x| usize::try_from(x).ok())
                .ok_or_else(|| format!("{shown}: `{k}` is missing or not a count"))
        };
        let text_of = |k: &str| {
            v[k].as_str()
                .map(|s| flexarm::sim::scenario::shorten(s, 80))
                .ok_or_else(|| format!("{shown}: `{k}` is missing or not a string"))
        };
        let real = |k: &str| {
            v[k].as_f64()
                .ok_or_else(|| format!("{shown}: `{k}` is missing or not a number"))
        };
        let hash = |k: &str| {
            v[k].as_str()
                .filter(|s| s.len() == 16)
                .and_then(|s| u64::from_str_radix(s, 16).ok())
                .ok_or_else(|| format!("{shown}: `{k}` is missing or not 16 hexadecimal digits"))
        };
        let meta = Self {
            shard: num("shard")?,
            of: num("of")?,
            rows: num("rows")?,
            parameter: text_of("parameter")?,
            metric: text_of("metric")?,
            version: text_of("version")?,
            first_value: real("first_value")?,
            last_value: real("last_value")?,
            scenario_fingerprint: hash("scenario_fingerprint")?,
            values_fingerprint: hash("values_fingerprint")?,
        };
        if meta.of == 0 || meta.shard == 0 || meta.shard > meta.of {
            return Err(format!(
                "{shown}: shard {}/{} is not I/N with 1 <= I <= N",
                meta.shard, meta.of
            )
            .into());
        }
        if hash("fingerprint")? != meta.fingerprint() {
            return Err(format!(
                "{shown}: its `fingerprint` does not match its other fields: the file was edited (write the shard again with `flexarm sweep --shard`)"
            )
            .into());
        }
        Ok(meta)
    }

    /// How the sweep of `other` differs from this one's, `None` if it is the same sweep.
    fn difference(&self, other: &Self) -> Option<String> {
        let mut d = Vec::new();
        if self.version != other.version {
            d.push(format!(
                "written by flexarm {} and {}",
                self.version, other.version
            ));
        }
        if self.of != other.of {
            d.push(format!("{} shards and {}", self.of, other.of));
        }
        if self.parameter != other.parameter {
            d.push(format!(
                "parameter `{}` and `{}`",
                self.parameter, other.parameter
            ));
        }
        if self.rows != other.rows
            || self.first_value != other.first_value
            || self.last_value != other.last_value
            || self.values_fingerprint != other.values_fingerprint
        {
            d.push(format!(
                "values {} from {} to {} and {} from {} to {}{}",
                self.rows,
                self.first_value,
                self.last_value,
                other.rows,
                other.first_value,
                other.last_value,
                if self.rows == other.rows
                    && self.first_value == other.first_value
                    && self.last_value == other.last_value
                {
                    " (drawn differently)"
                } else {
                    ""
                }
            ));
        }
        if self.metric != other.metric {
            d.push(format!("metric `{}` and `{}`", self.metric, other.metric));
        }
        if self.scenario_fingerprint != other.scenario_fingerprint {
            d.push(format!(
                "base scenarios with fingerprints {} and {} (a key outside [sweep] differs)",
                hex(self.scenario_fingerprint),
                hex(other.scenario_fingerprint)
            ));
        }
        (!d.is_empty()).then(|| d.join("; "))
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

/// Whether `line` is quoted as `flexarm sweep` writes its rows: a quote only opens a field (at
/// its start) and closes it (before a comma or the end), with inner quotes doubled, and every
/// quoted field is closed (an opening quote never closed swallowed the rows after it in a CSV
/// reader).
fn well_quoted(line: &str) -> bool {
    let mut chars = line.chars().peekable();
    let mut at_start = true;
    while let Some(c) = chars.next() {
        match c {
            '"' if at_start => loop {
                match chars.next() {
                    None => return false,
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                    }
                    Some('"') => {
                        if !matches!(chars.peek(), None | Some(',')) {
                            return false;
                        }
                        at_start = false;
                        break;
                    }
                    Some(_) => {}
                }
            },
            '"' => return false,
            ',' => at_start = true,
            _ => at_start = false,
        }
    }
    true
}

/// The cells of one row of a shard's `sweep.csv` are what `flexarm sweep` writes
/// ([`flexarm::sim::sweep::sweep_csv`]): as many as the header's columns, `diverged` true or
/// false, `samples` and `rhs_evaluations` counts, `stop_time` empty (a refused run) or a
/// finite number, every metric empty (not computed) or a finite number (a diverged row's may be
/// `inf` or `NaN`). The error starts with the column where there is one (", column `x`: …").
fn check_cells(columns: &[String], cells: &[String]) -> Result<(), String> {
    if cells.len() != columns.len() {
        return Err(format!(
            ": {} fields, the header has {}",
            cells.len(),
            columns.len()
        ));
    }
    let cut = |s: &str| s.chars().take(80).collect::<String>();
    let diverged = columns
        .iter()
        .zip(cells)
        .any(|(name, cell)| name == "diverged" && cell == "true");
    for (name, cell) in columns.iter().zip(cells) {
        let ok = match name.as_str() {
            "diverged" => cell == "true" || cell == "false",
            "samples" | "rhs_evaluations" => cell.parse::<u64>().is_ok(),
            "stop_time" => cell.is_empty() || cell.parse::<f64>().is_ok_and(f64::is_finite),
            n if flexarm::sim::sweep::METRICS.contains(&n) => {
                cell.is_empty() || cell.parse::<f64>().is_ok_and(|v| v.is_finite() || diverged)
            }
            _ => true,
        };
        if !ok {
            let expected = match name.as_str() {
                "diverged" => "true or false",
                "samples" | "rhs_evaluations" => "a count (an integer >= 0)",
                "stop_time" => "empty or a finite number",
                _ if diverged => "empty or a number",
                _ => "empty or a finite number (the row did not diverge)",
            };
            return Err(format!(
                ", column `{}`: `{}` is not {expected}",
                cut(name),
                cut(cell)
            ));
        }
    }
    Ok(())
}

/// `flexarm sweep merge DIR... --out DIR`.
pub(crate) fn run_merge(dirs: &[PathBuf], out: &Path, policy: Policy) -> AnyResult<u8> {
    // The merged sweep beside its shards, never in place of one (with --force it replaced the
    // shard, whose shard.json was then gone and the merge could not be run again); a directory
    // that holds one is refused by `OutputDir::prepare_keeping` below, as for every command.
    if let Some(d) = dirs.iter().find(|d| super::same_file(out, d)) {
        return Err(format!(
            "invalid value for `--out` = {}: it is the shard `{}` being merged; write the merged sweep into a directory of its own",
            out.display(),
            d.display()
        )
        .into());
    }
    let mut header: Option<String> = None;
    let mut meta: Option<ShardMeta> = None;
    let mut seen = Vec::new();
    let mut lines: Vec<(usize, String)> = Vec::new();
    // Where each row index was first read: (file, line).
    let mut first_seen: std::collections::HashMap<usize, (String, usize)> =
        std::collections::HashMap::new();
    for dir in dirs {
        let m = ShardMeta::read(dir)?;
        let csv_path = dir.join("sweep.csv");
        let shown = csv_path.display().to_string();
        let text =
            flexarm::sim::scenario::read_text(&csv_path, flexarm::sim::scenario::MAX_DATA_BYTES)?;
        let mut it = text.lines();
        let head = it
            .next()
            .ok_or_else(|| format!("{shown}: empty"))?
            .to_string();
        match (&header, &meta) {
            (Some(h), Some(first)) => {
                if let Some(what) = first.difference(&m) {
                    return Err(format!(
                        "`{}` and `{}` are shards of different sweeps: {what}",
                        dirs[0].display(),
                        dir.display()
                    )
                    .into());
                }
                if *h != head {
                    return Err(format!(
                        "{shown}: line 1: the header differs from that of `{}`",
                        dirs[0].join("sweep.csv").display()
                    )
                    .into());
                }
            }
            _ => header = Some(head.clone()),
        }
        let columns = fields(&head);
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
            if index >= m.rows {
                return Err(format!(
                    "{shown}: line {}: row index {index} is beyond the sweep's {} rows (0 to {})",
                    k + 2,
                    m.rows,
                    m.rows.saturating_sub(1)
                )
                .into());
            }
            if !well_quoted(line) {
                return Err(format!(
                    "{shown}: line {}: a quote that does not open or close a field, or one never closed (flexarm sweep quotes only the `error` column)",
                    k + 2
                )
                .into());
            }
            check_cells(&columns, &fields(line))
                .map_err(|e| format!("{shown}: line {}{e}", k + 2))?;
            if let Some((other, other_line)) = first_seen.insert(index, (shown.clone(), k + 2)) {
                return Err(format!(
                    "{shown}: line {}: row {index} is also at line {other_line} of `{other}`: a row given twice (so another is missing)",
                    k + 2
                )
                .into());
            }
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
    // The rows' own values must be the sweep's: a row edited or copied from another sweep
    // with the same shard.json is refused.
    let values: Option<Vec<f64>> = lines
        .iter()
        .map(|(_, l)| fields(l).get(1).and_then(|v| v.parse::<f64>().ok()))
        .collect();
    if values
        .as_deref()
        .map(flexarm::sim::sweep::values_fingerprint)
        != Some(meta.values_fingerprint)
    {
        return Err(format!(
            "sweep merge: the parameter values in the shards' sweep.csv are not those of the sweep their shard.json describe ({} from {} to {}): a sweep.csv was edited or comes from another sweep",
            meta.rows, meta.first_value, meta.last_value
        )
        .into());
    }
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
    let inputs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    let dir = OutputDir::prepare_keeping(out, policy, &inputs)?;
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
    Ok(flexarm_cli::exit::OK)
}
