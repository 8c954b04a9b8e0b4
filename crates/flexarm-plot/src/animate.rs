//! `flexarm animate RUN_DIR`: one self-contained HTML page (inline SVG and JavaScript, the run's
//! data embedded, no network, no external fonts or scripts) that animates the flexible link
//! against the rigid reference.
//!
//! For a chain's run (its `scenario.toml` has `[[link]]` tables) the page draws every link the
//! same way, link i in the frame turned by α_i = Σ_{k≤i} θ_k + κ Σ_{k<i} w_k'(l_k) from the end
//! of the one before (slopes magnified with the deflections), against the rigid chain at θ_d.
//!
//! The link's shape is redrawn from the modal coordinates: at 51 points ξ_j = j/50 along it,
//! w(ξ_j, t) = Σ_i φ_i(ξ_j) δ_i(t) with the plant's mode shapes (rebuilt from the
//! `scenario.toml` that `flexarm run` keeps in the run directory), drawn in the frame rotated by
//! θ(t): (x, y) = R(θ) (ξL, κ w), κ the deflection magnification. The rigid reference is the
//! segment at θ_d(t), the tip's trace the path of the magnified tip.

use crate::plot::Columns;
use flexarm_sim::Scenario;
use std::path::Path;

/// Points along the link.
pub const POINTS: usize = 51;

/// The most frames embedded; longer records are subsampled evenly.
pub const MAX_FRAMES: usize = 20_000;

/// The data the page embeds (see the module docs), as a JSON object; `title` names the run on
/// the page.
pub fn animation_data(dir: &Path, title: &str) -> Result<serde_json::Value, String> {
    let scenario_path = dir.join("scenario.toml");
    let shown = scenario_path.display().to_string();
    let text = flexarm_sim::scenario::read(&scenario_path).map_err(|e| {
        format!(
            "{e}; `flexarm animate` redraws the link from the scenario that `flexarm run` keeps beside its CSV (re-run the scenario with flexarm run)"
        )
    })?;
    if flexarm_sim::scenario::is_chain_text(&text) {
        return chain_animation_data(dir, &text, &shown, title);
    }
    let scenario = Scenario::from_toml(&text, &shown).map_err(|e| e.to_string())?;
    let (_, plant) = scenario.models().map_err(|e| format!("{shown}: {e}"))?;
    let csv_path = dir.join("trajectory.csv");
    let csv_shown = csv_path.display().to_string();
    let csv = crate::plot::read_data(&csv_path)?;
    let columns = Columns::parse(&csv, &csv_shown)?;
    let m = plant.modes();
    let need = |name: String| {
        columns
            .get(&name)
            .map(<[f64]>::to_vec)
            .ok_or_else(|| format!("{csv_shown}: no column `{name}` (the scenario has {m} modes)"))
    };
    let (t, theta, theta_ref) = (
        need("t".into())?,
        need("theta".into())?,
        need("theta_ref".into())?,
    );
    let delta: Vec<Vec<f64>> = (1..=m)
        .map(|i| need(format!("delta_{i}")))
        .collect::<Result<_, _>>()?;
    beyond_the_scenario(&columns, &csv_shown, &[format!("delta_{}", m + 1)], &shown)?;
    let stride = t.len().div_ceil(MAX_FRAMES).max(1);
    let pick = |v: &[f64]| v.iter().step_by(stride).copied().collect::<Vec<f64>>();
    let xi = points();
    let phi: Vec<Vec<f64>> = plant
        .shapes()
        .shapes()
        .iter()
        .map(|s| xi.iter().map(|&x| s.value(x).unwrap_or(0.0)).collect())
        .collect();
    let length = plant.arm().beam().length();
    // A magnification that makes the largest tip deflection a tenth of L (1 to 1e6, rounded
    // to one significant digit).
    let tip: Vec<f64> = (0..t.len())
        .map(|k| {
            (0..m)
                .map(|i| phi[i][POINTS - 1] * delta[i][k])
                .sum::<f64>()
                .abs()
        })
        .collect();
    let magnification = magnification(tip.iter().copied().fold(0.0, f64::max), length);
    Ok(serde_json::json!({
        "length": length,
        "xi": xi,
        "phi": phi,
        "t": pick(&t),
        "theta": pick(&theta),
        "theta_ref": pick(&theta_ref),
        "delta": delta.iter().map(|d| pick(d)).collect::<Vec<_>>(),
        "stride": stride,
        "magnification": magnification,
        "title": title,
    }))
}

/// The data of a chain's page: per link its length, its mode shapes at the [`POINTS`] points and
/// their tip slopes (per length), per frame the joint angles, their references and every
/// link's modal coordinates (columns `theta_i`, `theta_ref_i`, `delta_i_j`), and the
/// magnification that makes the largest link-tip deflection a tenth of the shortest link.
fn chain_animation_data(
    dir: &Path,
    text: &str,
    shown: &str,
    title: &str,
) -> Result<serde_json::Value, String> {
    let scenario = flexarm_sim::scenario::parse_chain(text, shown).map_err(|e| e.to_string())?;
    let chain = &scenario.chain;
    let csv_path = dir.join("trajectory.csv");
    let csv_shown = csv_path.display().to_string();
    let csv = crate::plot::read_data(&csv_path)?;
    let columns = Columns::parse(&csv, &csv_shown)?;
    let need = |name: String| {
        columns
            .get(&name)
            .map(<[f64]>::to_vec)
            .ok_or_else(|| format!("{csv_shown}: no column `{name}` (the chain of {shown})"))
    };
    let t = need("t".into())?;
    // A column of a joint or mode the scenario does not have: the two files are not of one run.
    let n = chain.len();
    let extra: Vec<String> = std::iter::once(format!("theta_{}", n + 1))
        .chain(std::iter::once(format!("delta_{}_1", n + 1)))
        .chain(
            chain
                .links()
                .iter()
                .enumerate()
                .map(|(i, l)| format!("delta_{}_{}", i + 1, l.modes() + 1)),
        )
        .collect();
    beyond_the_scenario(&columns, &csv_shown, &extra, shown)?;
    let stride = t.len().div_ceil(MAX_FRAMES).max(1);
    let pick = |v: &[f64]| v.iter().step_by(stride).copied().collect::<Vec<f64>>();
    let xi = points();
    let mut links = Vec::new();
    let mut w_max = 0.0f64;
    for (i, l) in chain.links().iter().enumerate() {
        let shapes = chain.link_shapes(i).map_err(|e| format!("{shown}: {e}"))?;
        let phi: Vec<Vec<f64>> = shapes
            .shapes()
            .iter()
            .map(|s| xi.iter().map(|&x| s.value(x).unwrap_or(0.0)).collect())
            .collect();
        let delta: Vec<Vec<f64>> = (1..=l.modes())
            .map(|j| need(format!("delta_{}_{j}", i + 1)))
            .collect::<Result<_, _>>()?;
        for k in 0..t.len() {
            let w: f64 = phi
                .iter()
                .zip(&delta)
                .map(|(p, d)| p[POINTS - 1] * d[k])
                .sum();
            w_max = w_max.max(w.abs());
        }
        links.push(serde_json::json!({
            "length": l.length(),
            "phi": phi,
            "slope": shapes.tip_slopes().iter().map(|s| s / l.length()).collect::<Vec<_>>(),
            "theta": pick(&need(format!("theta_{}", i + 1))?),
            "theta_ref": pick(&need(format!("theta_ref_{}", i + 1))?),
            "delta": delta.iter().map(|d| pick(d)).collect::<Vec<_>>(),
        }));
    }
    let shortest = chain
        .links()
        .iter()
        .map(|l| l.length())
        .fold(f64::INFINITY, f64::min);
    let magnification = magnification(w_max, shortest);
    let reach: f64 = chain.links().iter().map(|l| l.length()).sum();
    Ok(serde_json::json!({
        "chain": true,
        "reach": reach,
        "xi": xi,
        "links": links,
        "t": pick(&t),
        "stride": stride,
        "magnification": magnification,
        "title": title,
    }))
}

/// An error if the CSV has one of the columns `beyond` (the first joint or mode past the
/// scenario's): a CSV of a longer chain or more modes than `scenario.toml` says would be drawn
/// as the scenario's arm, silently, without them.
fn beyond_the_scenario(
    columns: &Columns,
    csv_shown: &str,
    beyond: &[String],
    scenario_shown: &str,
) -> Result<(), String> {
    match beyond.iter().find(|name| columns.get(name).is_some()) {
        Some(name) => Err(format!(
            "{csv_shown}: line 1: the column `{name}` is beyond the joints and modes of {scenario_shown}: the two files are not of one run"
        )),
        None => Ok(()),
    }
}

/// ξ_j = j/(POINTS − 1), the points along a link where its shape is drawn.
fn points() -> Vec<f64> {
    (0..POINTS)
        .map(|j| j as f64 / (POINTS - 1) as f64)
        .collect()
}

/// The magnification that draws the largest deflection `w_max` as a tenth of `length`: between
/// 1 and 1e6, rounded to one significant digit (1 without deflection).
fn magnification(w_max: f64, length: f64) -> f64 {
    if w_max > 0.0 {
        let raw = (0.1 * length / w_max).clamp(1.0, 1e6);
        let p = 10f64.powf(raw.log10().floor());
        (raw / p).round() * p
    } else {
        1.0
    }
}

/// The page for the run in `dir`, titled `title`.
///
/// ```no_run
/// // After `flexarm run scenario.toml --out run`:
/// let html = flexarm_plot::animate::animation_html(std::path::Path::new("run"), "my run")?;
/// std::fs::write("run/animation.html", html).map_err(|e| e.to_string())?;
/// # Ok::<(), String>(())
/// ```
pub fn animation_html(dir: &Path, title: &str) -> Result<String, String> {
    let data = animation_data(dir, title)?;
    let json = serde_json::to_string(&data).map_err(|e| e.to_string())?;
    // `</` cannot appear in the embedded JSON (numbers and the run's name only), but guard it.
    let json = json.replace("</", "<\\/");
    let (view, script) = if data.get("chain").is_some() {
        (CHAIN_VIEW, CHAIN_SCRIPT)
    } else {
        (ONE_LINK_VIEW, ONE_LINK_SCRIPT)
    };
    // The data replaces `__DATA__` in the drawing script.
    let page = [PAGE_HEAD, view, PAGE_CONTROLS, script, PAGE_TAIL].concat();
    Ok(page.replace("__DATA__", &json))
}

/// The pages' head, styles and heading (both pages).
const PAGE_HEAD: &str = r##"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>flexarm animation</title>
<style>
body { font-family: sans-serif; margin: 12px; color: #222; }
#controls { display: flex; gap: 12px; align-items: center; flex-wrap: wrap; margin: 8px 0; }
#scrub { width: 420px; }
svg { border: 1px solid #ccc; background: #fff; }
</style>
</head>
<body>
<h3 id="heading">flexarm</h3>
"##;

/// The pages' controls: play, scrub, speed, magnification, time.
const PAGE_CONTROLS: &str = r##"<div id="controls">
  <button id="play" type="button">pause</button>
  <input id="scrub" type="range" min="0" value="0" step="1">
  <label>speed <select id="speed">
    <option value="0.1">0.1×</option><option value="0.25">0.25×</option>
    <option value="0.5">0.5×</option><option value="1" selected>1×</option>
    <option value="2">2×</option></select></label>
  <label>deflection × <input id="mag" type="number" min="0" step="any" style="width: 7em"></label>
  <span id="time">t = 0 s</span>
</div>
"##;

/// The pages' playback script (seek, frames, controls, `#t=` in the address) and end.
const PAGE_TAIL: &str = r##"function seek(t) {
  let lo = 0, hi = n - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (D.t[mid] <= t) lo = mid; else hi = mid - 1; }
  k = lo; clock = D.t[k]; draw();
}
function frame(now) {
  if (playing && last !== null) {
    clock += (now - last) / 1000 * Number(el("speed").value);
    if (clock > D.t[n - 1]) clock = D.t[0];
    seek(clock);
  }
  last = now;
  requestAnimationFrame(frame);
}
el("play").onclick = () => { playing = !playing; el("play").textContent = playing ? "pause" : "play"; };
el("scrub").oninput = (e) => { k = Number(e.target.value); clock = D.t[k]; draw(); };
el("mag").onchange = (e) => { const v = Number(e.target.value); if (v >= 0) { mag = v; draw(); } };
// #t=1.5 (optionally &pause) opens the page paused at that time (for screenshots and links).
const hash = new URLSearchParams(location.hash.slice(1));
if (hash.has("t")) { playing = false; el("play").textContent = "play"; seek(Number(hash.get("t"))); }
else { seek(D.t[0]); }
requestAnimationFrame(frame);
document.title = "flexarm animation ready";
</script>
</body>
</html>
"##;

/// The one-link page's drawing.
const ONE_LINK_VIEW: &str = r##"<svg id="view" width="640" height="640" viewBox="-1 -1 2 2" xmlns="http://www.w3.org/2000/svg">
  <line id="reference" stroke="#999" stroke-dasharray="0.03 0.02" />
  <polyline id="trace" fill="none" stroke="#d62728" />
  <polyline id="link" fill="none" stroke="#1f77b4" stroke-linejoin="round" />
  <circle id="hub" r="0.03" fill="#222" />
</svg>
"##;

/// The one-link page's legend and drawing script (before the playback script).
const ONE_LINK_SCRIPT: &str = r##"<p id="legend">blue: the link (deflection magnified), grey dashes: the rigid reference at θ_d, red: the tip's trace.</p>
<script>
"use strict";
window.onerror = function (msg) { document.title = "error: " + msg; };
const D = __DATA__;
const n = D.t.length, L = D.length, m = D.delta.length;
const s = 1 / (1.15 * L);
const el = (id) => document.getElementById(id);
let k = 0, playing = true, clock = 0, last = null;
let mag = D.magnification;
el("heading").textContent = "flexarm: " + D.title;
el("scrub").max = String(n - 1);
el("mag").value = String(mag);
function tipOf(i) {
  const th = D.theta[i];
  let w = 0;
  for (let q = 0; q < m; q++) w += D.phi[q][D.xi.length - 1] * D.delta[q][i];
  const x = L, y = mag * w;
  return [s * (x * Math.cos(th) - y * Math.sin(th)), -s * (x * Math.sin(th) + y * Math.cos(th))];
}
function draw() {
  const th = D.theta[k], tr = D.theta_ref[k];
  const pts = [];
  for (let j = 0; j < D.xi.length; j++) {
    let w = 0;
    for (let q = 0; q < m; q++) w += D.phi[q][j] * D.delta[q][k];
    const x = D.xi[j] * L, y = mag * w;
    pts.push((s * (x * Math.cos(th) - y * Math.sin(th))).toFixed(5) + "," +
             (-s * (x * Math.sin(th) + y * Math.cos(th))).toFixed(5));
  }
  el("link").setAttribute("points", pts.join(" "));
  el("link").setAttribute("stroke-width", "0.02");
  const r = el("reference");
  r.setAttribute("x1", "0"); r.setAttribute("y1", "0");
  r.setAttribute("x2", String(Math.cos(tr) / 1.15)); r.setAttribute("y2", String(-Math.sin(tr) / 1.15));
  r.setAttribute("stroke-width", "0.01");
  const trace = [];
  const step = Math.max(1, Math.floor(n / 1500));
  for (let i = 0; i <= k; i += step) { const p = tipOf(i); trace.push(p[0].toFixed(5) + "," + p[1].toFixed(5)); }
  el("trace").setAttribute("points", trace.join(" "));
  el("trace").setAttribute("stroke-width", "0.006");
  el("scrub").value = String(k);
  el("time").textContent = "t = " + D.t[k].toFixed(3) + " s, deflection ×" + mag;
}
"##;

/// The chain page's drawing.
const CHAIN_VIEW: &str = r##"<svg id="view" width="640" height="640" viewBox="-1 -1 2 2" xmlns="http://www.w3.org/2000/svg">
  <polyline id="reference" fill="none" stroke="#999" stroke-dasharray="0.03 0.02" />
  <polyline id="trace" fill="none" stroke="#d62728" />
  <g id="links"></g>
  <circle id="hub" r="0.03" fill="#222" />
</svg>
"##;

/// The chain page's legend and drawing script (before the playback script).
const CHAIN_SCRIPT: &str = r##"<p id="legend">blue: the links (deflections and tip slopes magnified), grey dashes: the rigid chain at the reference angles, red: the tip's trace.</p>
<script>
"use strict";
window.onerror = function (msg) { document.title = "error: " + msg; };
const D = __DATA__;
const n = D.t.length, P = D.xi.length;
const s = 1 / (1.15 * D.reach);
const el = (id) => document.getElementById(id);
let k = 0, playing = true, clock = 0, last = null;
let mag = D.magnification;
el("heading").textContent = "flexarm: " + D.title;
el("scrub").max = String(n - 1);
el("mag").value = String(mag);
const svgNS = "http://www.w3.org/2000/svg";
const lines = D.links.map(() => {
  const p = document.createElementNS(svgNS, "polyline");
  p.setAttribute("fill", "none"); p.setAttribute("stroke", "#1f77b4");
  p.setAttribute("stroke-linejoin", "round"); p.setAttribute("stroke-width", "0.02");
  el("links").appendChild(p);
  return p;
});
// Every link's points at frame i (base-frame coordinates), and the tip.
function shape(i) {
  let x0 = 0, y0 = 0, a = 0;
  const out = [];
  for (const l of D.links) {
    a += l.theta[i];
    const c = Math.cos(a), sn = Math.sin(a), m = l.delta.length;
    const pts = [];
    for (let j = 0; j < P; j++) {
      let w = 0;
      for (let q = 0; q < m; q++) w += l.phi[q][j] * l.delta[q][i];
      const x = D.xi[j] * l.length, y = mag * w;
      pts.push([x0 + x * c - y * sn, y0 + x * sn + y * c]);
    }
    out.push(pts);
    [x0, y0] = pts[P - 1];
    let slope = 0;
    for (let q = 0; q < m; q++) slope += l.slope[q] * l.delta[q][i];
    a += mag * slope;
  }
  return out;
}
const fmt = (p) => (s * p[0]).toFixed(5) + "," + (-s * p[1]).toFixed(5);
function draw() {
  const sh = shape(k);
  sh.forEach((pts, i) => lines[i].setAttribute("points", pts.map(fmt).join(" ")));
  let x = 0, y = 0, a = 0;
  const ref = ["0,0"];
  for (const l of D.links) { a += l.theta_ref[k]; x += l.length * Math.cos(a); y += l.length * Math.sin(a); ref.push(fmt([x, y])); }
  const r = el("reference");
  r.setAttribute("points", ref.join(" ")); r.setAttribute("stroke-width", "0.01");
  const trace = [];
  const step = Math.max(1, Math.floor(n / 1500));
  for (let i = 0; i <= k; i += step) { const t = shape(i); trace.push(fmt(t[t.length - 1][P - 1])); }
  el("trace").setAttribute("points", trace.join(" "));
  el("trace").setAttribute("stroke-width", "0.006");
  el("scrub").value = String(k);
  el("time").textContent = "t = " + D.t[k].toFixed(3) + " s, deflection ×" + mag;
}
"##;
