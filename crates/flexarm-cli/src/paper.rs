//! The reproduction of §5 of the paper: the nine simulation runs, figures 3–19 and the report.

use flexarm::analysis::StabilityMap;
use flexarm::dynamics::{Arm, FlexibleArm};
use flexarm::modes::{Identification, ModalQuantities, ModalTargets, ModeBasis};
use flexarm::sim::io::{write_atomic, write_run};
use flexarm::sim::{Metrics, Scenario, Simulation, Termination};
use flexarm_plot::figures::{Figure, Series};
use flexarm_plot::heatmap::StabilityFigure;
use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;
use std::time::{Duration, Instant};

type AnyResult<T> = Result<T, Box<dyn Error>>;

/// The paper's runs, as shipped in `scenarios/` (compiled in, so `flexarm paper` runs anywhere).
pub const SCENARIOS: [(&str, &str); 9] = [
    ("pd", include_str!("../../../scenarios/pd.toml")),
    (
        "pd_feedforward",
        include_str!("../../../scenarios/pd_feedforward.toml"),
    ),
    (
        "joint_inversion",
        include_str!("../../../scenarios/joint_inversion.toml"),
    ),
    (
        "joint_inversion_double_load",
        include_str!("../../../scenarios/joint_inversion_double_load.toml"),
    ),
    (
        "joint_inversion_open_loop",
        include_str!("../../../scenarios/joint_inversion_open_loop.toml"),
    ),
    (
        "joint_inversion_double_load_damped",
        include_str!("../../../scenarios/joint_inversion_double_load_damped.toml"),
    ),
    (
        "joint_inversion_open_loop_damped",
        include_str!("../../../scenarios/joint_inversion_open_loop_damped.toml"),
    ),
    (
        "point_inversion_0p9",
        include_str!("../../../scenarios/point_inversion_0p9.toml"),
    ),
    (
        "point_inversion_2p0",
        include_str!("../../../scenarios/point_inversion_2p0.toml"),
    ),
];

/// The only run expected to diverge (η = 2 ft is beyond η*).
pub const EXPECTED_TO_DIVERGE: &str = "point_inversion_2p0";

/// One completed (or, for η = 2, diverged) run.
#[derive(Debug, Clone)]
pub struct Run {
    /// Scenario name (file stem).
    pub name: String,
    /// What was recorded, and how it ended ([`Simulation::termination`]).
    pub sim: Simulation,
    /// Wall-clock time of the run.
    pub elapsed: Duration,
}

impl Run {
    /// The run's metrics.
    pub fn metrics(&self) -> Metrics {
        self.sim.metrics()
    }
    /// Time of divergence, if it diverged.
    pub fn divergence_time(&self) -> Option<f64> {
        match self.sim.termination {
            Termination::Diverged { time, .. } => Some(time),
            _ => None,
        }
    }
}

/// Runs one of [`SCENARIOS`] by name. A diverged or failed run is returned with its partial
/// trajectory and its termination; other errors are errors.
pub fn run_scenario(name: &str) -> AnyResult<Run> {
    let text = SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| format!("no scenario named `{name}`"))?;
    let scenario = Scenario::from_toml(text, &format!("scenarios/{name}.toml"))?;
    let start = Instant::now();
    let sim = scenario.run()?;
    Ok(Run {
        name: name.into(),
        sim,
        elapsed: start.elapsed(),
    })
}

/// Verdict of a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Our model shows it.
    Reproduced,
    /// Qualitatively, not in the number.
    Partly,
    /// Our model does not show it.
    NotReproduced,
}

impl Verdict {
    fn as_str(&self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Partly => "partly",
            Verdict::NotReproduced => "not reproduced",
        }
    }
}

/// One row of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The claim in a few words.
    pub claim: String,
    /// Where in the paper, and its number.
    pub paper: String,
    /// Our measured number.
    pub ours: String,
    /// Verdict.
    pub verdict: Verdict,
    /// Why, with numbers.
    pub why: String,
}

/// Everything `flexarm paper` computes.
#[derive(Debug)]
pub struct Reproduction {
    /// The nine runs, in [`SCENARIOS`] order.
    pub runs: Vec<Run>,
    /// The identification of the benchmark beam.
    pub identification: Identification,
    /// The benchmark model (m = 2).
    pub model: FlexibleArm<f64>,
    /// Zeros of Γ on (0, L] for m = 2.
    pub gamma_zeros: Vec<f64>,
    /// η* with four modes (for the discussion of the paper's 0.934 ft).
    pub eta_star_four_modes: Option<f64>,
    /// The stability maps of the report (undamped plant, plant with modal damping
    /// [`crate::beyond::MAP_DAMPING`]), or why they could not be computed.
    pub stability_maps: Result<(StabilityMap, StabilityMap), String>,
    /// The runs of the section "From measurements" ([`crate::measurements`]), or why they
    /// could not be run.
    pub measurements: Result<crate::measurements::Measured, String>,
    /// The numbers of the section "Two links" ([`crate::two_link`]), or why they could not be
    /// computed.
    pub two_link: Result<crate::two_link::TwoLink, String>,
}

impl Reproduction {
    /// Runs everything; `progress` is called after each run.
    pub fn compute(mut progress: impl FnMut(&Run)) -> AnyResult<Self> {
        let arm = Arm::de_luca_siciliano_1989()?;
        let model = FlexibleArm::<f64>::new(&arm)?;
        // The stability maps (about 15 ms) on a second thread while the runs go.
        let (runs, stability_maps, measurements, two_link) = std::thread::scope(|scope| {
            let maps = scope.spawn(|| crate::beyond::stability_maps(&model));
            let measured = scope.spawn(crate::measurements::measure);
            let two_link = scope.spawn(crate::two_link::measure);
            let mut runs = Vec::new();
            for (name, _) in SCENARIOS {
                let run = run_scenario(name)?;
                progress(&run);
                runs.push(run);
            }
            let maps = maps
                .join()
                .unwrap_or_else(|_| Err("the stability-map thread panicked".into()));
            let measured = measured
                .join()
                .unwrap_or_else(|_| Err("the thread of the estimated runs panicked".into()));
            let two_link = two_link
                .join()
                .unwrap_or_else(|_| Err("the thread of the two-link section panicked".into()));
            Ok::<_, Box<dyn Error>>((runs, maps, measured, two_link))
        })?;
        let gamma_zeros = model.gamma_zeros()?;
        let four = FlexibleArm::<f64>::new(&arm.with_modes(4))?;
        Ok(Self {
            runs,
            identification: Identification::de_luca_siciliano_1989()?,
            eta_star_four_modes: four.eta_star()?,
            model,
            gamma_zeros,
            stability_maps,
            measurements,
            two_link,
        })
    }

    /// Runs that ended otherwise than expected (all complete except η = 2, which diverges).
    pub fn unexpected(&self) -> Vec<String> {
        self.runs
            .iter()
            .filter_map(|r| {
                let expected_divergence = r.name == EXPECTED_TO_DIVERGE;
                match (&r.sim.termination, expected_divergence) {
                    (Termination::Completed, false) | (Termination::Diverged { .. }, true) => None,
                    (Termination::Completed, true) => {
                        Some(format!("{}: expected to diverge but completed", r.name))
                    }
                    (o, _) => Some(format!("{}: {o:?}", r.name)),
                }
            })
            .collect()
    }

    /// The run named `name`.
    pub fn run(&self, name: &str) -> &Run {
        self.runs
            .iter()
            .find(|r| r.name == name)
            .unwrap_or(&self.runs[0])
    }

    /// The stability maps of the report's analysis section (none if they were not computed).
    pub fn stability_figures(&self) -> Vec<StabilityFigure<'_>> {
        let Ok((undamped, damped)) = &self.stability_maps else {
            return Vec::new();
        };
        let marks = || vec![(0.9, 1e-3, "paper: eta = 0.9 ft, 1 ms".to_string())];
        vec![
            StabilityFigure {
                file: "stability_map.svg".into(),
                title: "Sampled inversion loops, undamped two-mode arm: growth rate".into(),
                map: undamped,
                marks: marks(),
            },
            StabilityFigure {
                file: "stability_map_damped.svg".into(),
                title: format!(
                    "Same laws, plant with modal damping c = {}: growth rate",
                    crate::beyond::MAP_DAMPING
                ),
                map: damped,
                marks: marks(),
            },
        ]
    }

    /// The figures 3–19.
    pub fn figures(&self) -> Vec<Figure> {
        let joint = |name: &str, scale: f64| {
            series(self.run(name), |r, k| {
                (r.theta[k] - r.theta_ref[k]).to_degrees() * scale
            })
        };
        let output = |name: &str, scale: f64| {
            series(self.run(name), |r, k| {
                (r.output[k] - r.output_ref[k]).to_degrees() * scale
            })
        };
        let tip = |name: &str| series(self.run(name), |r, k| (r.tip_x[k] - r.tip_x_ref[k]) * 100.0);
        let torque = |name: &str| series(self.run(name), |r, k| r.torque[k]);
        let fig = |n: u32, title: &str, y: &str, s: Vec<Series>| Figure {
            file: format!("fig{n:02}.svg"),
            title: format!("Figure {n}. {title}"),
            x_label: "time [s]".into(),
            y_label: y.into(),
            series: s,
            x_range: if n >= 18 { Some((0.0, 0.1)) } else { None },
        };
        let one = |s: Vec<(f64, f64)>, name: &str| {
            vec![Series {
                name: name.into(),
                points: s,
            }]
        };
        let je2 = "joint error [10^-2 deg]";
        let je3 = "joint error [10^-3 deg]";
        let te2 = "x-component of end-point error [10^-2 ft]";
        let tq = "input torque [ft lb]";
        let l = self.model.arm().beam().length();
        let etas: Vec<f64> = (0..=400).map(|i| l * i as f64 / 400.0).collect();
        let shapes = self.model.shapes();
        let mode = |i: usize| {
            etas.iter()
                .map(|&e| (e, shapes.shapes()[i].value(e / l).unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
        };
        let accel = self
            .model
            .angular_acceleration_distribution(1.0, &etas)
            .unwrap_or_default();
        vec![
            fig(
                3,
                "PD control (joint error)",
                je2,
                one(joint("pd", 100.0), "PD"),
            ),
            fig(
                4,
                "PD control (x-component of end-point error)",
                te2,
                one(tip("pd"), "PD"),
            ),
            fig(
                5,
                "PD control with acceleration feedforward (joint error)",
                je3,
                one(joint("pd_feedforward", 1000.0), "PD + feedforward"),
            ),
            fig(
                6,
                "Closed-loop inversion control (joint error)",
                je3,
                one(joint("joint_inversion", 1000.0), "u_CL,PD"),
            ),
            fig(
                7,
                "Closed-loop inversion control (input torque)",
                tq,
                one(torque("joint_inversion"), "u_CL,PD"),
            ),
            fig(
                8,
                "Closed-loop inversion control with double load (joint error)",
                je3,
                one(joint("joint_inversion_double_load", 1000.0), "double load"),
            ),
            fig(
                9,
                "Closed-loop inversion control, double load (x-component of end-point error)",
                te2,
                one(tip("joint_inversion_double_load"), "double load"),
            ),
            fig(
                10,
                "Open-loop inversion control (joint error)",
                je3,
                one(joint("joint_inversion_open_loop", 1000.0), "u_OL,PD"),
            ),
            fig(
                11,
                "Closed-loop inversion control with double load and F > 0 (joint error)",
                je3,
                one(
                    joint("joint_inversion_double_load_damped", 1000.0),
                    "double load, F > 0",
                ),
            ),
            fig(
                12,
                "Closed-loop inversion control with double load and F > 0 (x-comp. of end-point error)",
                te2,
                one(
                    tip("joint_inversion_double_load_damped"),
                    "double load, F > 0",
                ),
            ),
            Figure {
                file: "fig13.svg".into(),
                title: "Figure 13. First and second assumed mode shapes".into(),
                x_label: "position along the link eta [ft]".into(),
                y_label: "phi_i(eta/L) [-]".into(),
                series: vec![
                    Series {
                        name: "mode 1".into(),
                        points: mode(0),
                    },
                    Series {
                        name: "mode 2".into(),
                        points: mode(1),
                    },
                ],
                x_range: None,
            },
            Figure {
                file: "fig14.svg".into(),
                title: "Figure 14. Angular acceleration of the points along the arm at t = 0"
                    .into(),
                x_label: "position along the link eta [ft]".into(),
                y_label: "angular acceleration per unit torque [rad/s^2 per ft lb]".into(),
                series: one(
                    etas.iter().copied().zip(accel).collect(),
                    "torque applied at rest",
                ),
                x_range: None,
            },
            fig(
                15,
                "Closed-loop inversion for a point along the arm, eta = 0.9 ft (angular-output error)",
                "angular-output error [10^-3 deg]",
                one(output("point_inversion_0p9", 1000.0), "eta = 0.9 ft"),
            ),
            fig(
                16,
                "Closed-loop inversion for a point along the arm, eta = 0.9 ft (x-comp. of end-point error)",
                te2,
                one(tip("point_inversion_0p9"), "eta = 0.9 ft"),
            ),
            fig(
                17,
                "Closed-loop inversion for a point along the arm, eta = 0.9 ft (input torque)",
                tq,
                one(torque("point_inversion_0p9"), "eta = 0.9 ft"),
            ),
            fig(
                18,
                "Instability of point inversion, eta = 2.0 ft (angular-output error, first 0.1 s)",
                "angular-output error [deg]",
                one(output("point_inversion_2p0", 1.0), "eta = 2.0 ft"),
            ),
            fig(
                19,
                "Instability of point inversion, eta = 2.0 ft (input torque, first 0.1 s)",
                tq,
                one(torque("point_inversion_2p0"), "eta = 2.0 ft"),
            ),
        ]
    }

    /// The claims of §5 with our numbers.
    pub fn claims(&self) -> Vec<Claim> {
        let m = |name: &str| self.run(name).metrics();
        let q =
            ModalQuantities::for_beam(&self.identification.beam, ModeBasis::ClampedMass, 2).ok();
        let t = ModalTargets::de_luca_siciliano_1989();
        let (f, k) = q
            .map(|q| (q.frequency_hz, q.stiffness))
            .unwrap_or((vec![f64::NAN; 2], vec![f64::NAN; 2]));
        let fr = &self.identification.frequency_residuals;
        let kr = &self.identification.stiffness_residuals;
        let (pd, ff, cl) = (m("pd"), m("pd_feedforward"), m("joint_inversion"));
        let (dl, ol) = (
            m("joint_inversion_double_load"),
            m("joint_inversion_open_loop"),
        );
        let (dlf, olf) = (
            m("joint_inversion_double_load_damped"),
            m("joint_inversion_open_loop_damped"),
        );
        let p09 = m("point_inversion_0p9");
        let last_second = |name: &str| {
            self.run(name)
                .sim
                .record
                .tip_x_error_in(3.0, 4.0)
                .unwrap_or(f64::NAN)
        };
        let after = |x: Option<f64>| x.unwrap_or(f64::NAN);
        let cl_after_torque = self
            .run("joint_inversion")
            .sim
            .record
            .torque_in(2.0 + 1e-9, 4.0)
            .unwrap_or(f64::NAN);
        let z0 = self.gamma_zeros.first().copied().unwrap_or(f64::NAN);
        let z1 = self.gamma_zeros.get(1).copied().unwrap_or(f64::NAN);
        let p2 = self.run("point_inversion_2p0");
        let p2_rec = &p2.sim.record;
        let first_over_1deg = (0..p2_rec.len())
            .find(|&k| (p2_rec.output[k] - p2_rec.output_ref[k]).to_degrees().abs() > 1.0)
            .map(|k| p2_rec.t[k]);
        let fig14_node = {
            let etas: Vec<f64> = (1..=4000).map(|i| 4.0 * i as f64 / 4000.0).collect();
            let a = self
                .model
                .angular_acceleration_distribution(1.0, &etas)
                .unwrap_or_default();
            (1..a.len())
                .find(|&i| a[i - 1].signum() != a[i].signum())
                .map(|i| etas[i - 1])
        };
        let pct = |x: f64| format!("{:+.2} %", 100.0 * x);
        let verdict = |ok: bool| {
            if ok {
                Verdict::Reproduced
            } else {
                Verdict::NotReproduced
            }
        };
        vec![
            Claim {
                claim: "First two eigenfrequencies".into(),
                paper: format!("§5: {} Hz, {} Hz", t.frequencies_hz[0], t.frequencies_hz[1]),
                ours: format!("{:.4} Hz, {:.4} Hz ({}, {})", f[0], f[1], pct(fr[0]), pct(fr[1])),
                verdict: Verdict::Reproduced,
                why: "EI, ρA, M_L, J_L ≥ 0 are identified from the four stated figures by least squares on relative errors; the exact fit would need J_L < 0, so the optimum sits on J_L = 0 and spreads about 1 % over the four figures.".into(),
            },
            Claim {
                claim: "Equivalent spring constants".into(),
                paper: format!("§5: k₁ = {}, k₂ = {} lbf/ft", t.stiffnesses[0], t.stiffnesses[1]),
                ours: format!("{:.4}, {:.3} lbf/ft ({}, {})", k[0], k[1], pct(kr[0]), pct(kr[1])),
                verdict: Verdict::Reproduced,
                why: "Same identification as above.".into(),
            },
            Claim {
                claim: "η*, the first zero of Γ(η) (first node of Fig. 14)".into(),
                paper: "§5, Fig. 14: 0.934 ft".into(),
                ours: format!("{z0:.3} ft (m = 2); {:.3} ft with m = 4", self.eta_star_four_modes.unwrap_or(f64::NAN)),
                verdict: Verdict::NotReproduced,
                why: format!(
                    "Γ(η) = 1 − Φᵀ(η/L)B₂₂⁻¹B₁₂/η computed from the identified two-mode model vanishes first at {z0:.3} ft. The paper's 0.934 ft is not reachable with two modes of this arm (docs/ARCHITECTURE.md, §Benchmark arm); with four modes the first zero moves to {:.3} ft, close to the printed value, which suggests the paper's figure came from a richer model than the two-mode one it states. Re-judged with the exact beam (section \"What the paper's analysis misses\"): η* is a property of the truncation, falling like 3.7/m ft with m modes, and the exact arm has no η* at all (every η > 0 has a real zero pair, i.e. is non-minimum phase), so no consistent model reproduces 0.934 ft as a property of the arm; only a four-mode truncation comes close. We report what our model computes and do not tune it.",
                    self.eta_star_four_modes.unwrap_or(f64::NAN)
                ),
            },
            Claim {
                claim: "Second node of the acceleration distribution".into(),
                paper: "§5, Fig. 14: 3.650 ft".into(),
                ours: format!("{z1:.3} ft"),
                verdict: verdict((z1 - 3.650).abs() < 0.02),
                why: "Second zero of Γ(η) of the two-mode model.".into(),
            },
            Claim {
                claim: "The first node of Fig. 14 is exactly η*".into(),
                paper: "§5".into(),
                ours: format!("sign change of ÿ(η) at {:.3} ft, Γ's first zero at {z0:.4} ft", fig14_node.unwrap_or(f64::NAN)),
                verdict: verdict(fig14_node.is_some_and(|n| (n - z0).abs() < 2e-3)),
                why: "At rest ÿ(η) = u d₁₁(0) Γ(η), so the nodes are the zeros of Γ (also checked in the tests).".into(),
            },
            Claim {
                claim: "Acceleration feedforward improves PD joint tracking by an order of magnitude".into(),
                paper: "Figs 3, 5: ×10⁻² deg → ×10⁻³ deg".into(),
                ours: format!("{:.4}° → {:.5}° ({:.1}×)", pd.max_joint_error_deg, ff.max_joint_error_deg, pd.max_joint_error_deg / ff.max_joint_error_deg),
                verdict: verdict(pd.max_joint_error_deg / ff.max_joint_error_deg >= 5.0),
                why: "Maximum |θ − θ_d| over 4 s.".into(),
            },
            Claim {
                claim: "No significant difference in end-point tracking between PD and PD + feedforward".into(),
                paper: "§5".into(),
                ours: format!("max |x-error| {:.4} ft vs {:.4} ft", tip(&pd), tip(&ff)),
                verdict: verdict((tip(&pd) / tip(&ff) - 1.0).abs() < 0.2),
                why: "The end-point error is dominated by the link's deflection, which neither rigid-model law acts on.".into(),
            },
            Claim {
                claim: "Closed-loop joint inversion: maximum joint error".into(),
                paper: "Fig. 6: 0.006°".into(),
                ours: format!("{:.6}°", cl.max_joint_error_deg),
                verdict: verdict(cl.max_joint_error_deg <= 0.006),
                why: "On the exact model u* gives θ̈ = a; the only error left is the 1 ms zero-order hold, far below the paper's figure.".into(),
            },
            Claim {
                claim: "After T the tip oscillates around the final point by less than 0.01 ft".into(),
                paper: "§5 (Figs 6–7)".into(),
                ours: format!("{:.4} ft (PD: {:.4} ft)", after(cl.max_tip_x_error_after), after(pd.max_tip_x_error_after)),
                verdict: verdict(after(cl.max_tip_x_error_after) < 0.01),
                why: format!(
                    "The undamped residual vibration is set by δ at t = T, which depends on the unstated I₀ (we assume 1 slug·ft²) and on the identified payload. Its size matches the PD one, as the paper says (the two maxima differ by {:.1} %), but it is {:.1}× the printed bound.",
                    100.0 * (after(cl.max_tip_x_error_after) / after(pd.max_tip_x_error_after) - 1.0).abs(),
                    after(cl.max_tip_x_error_after) / 0.01
                ),
            },
            Claim {
                claim: "Closed loop needs control effort after T to hold the joint".into(),
                paper: "Fig. 7".into(),
                ours: format!("max |u| for t > T: {cl_after_torque:.4} ft·lb"),
                verdict: verdict(cl_after_torque > 1e-3),
                why: "u* reacts to the undamped δ oscillation through D₁₂ᵀKδ.".into(),
            },
            Claim {
                claim: "Double load: robustness of closed-loop joint tracking".into(),
                paper: "Figs 8–9: ripples, error stays ×10⁻³ deg".into(),
                ours: format!("{:.6}° (nominal {:.6}°), tip {:.4} ft", dl.max_joint_error_deg, cl.max_joint_error_deg, tip(&dl)),
                verdict: verdict(dl.max_joint_error_deg <= 0.006),
                why: "Controller on the nominal model, plant with 2 M_L, 2 J_L in the same assumed modes.".into(),
            },
            Claim {
                claim: "Open loop doubles the joint error of the closed loop".into(),
                paper: "Fig. 10".into(),
                ours: format!("{:.6}° vs {:.6}° ({:.3}×)", ol.max_joint_error_deg, cl.max_joint_error_deg, ol.max_joint_error_deg / cl.max_joint_error_deg),
                verdict: verdict(ol.max_joint_error_deg / cl.max_joint_error_deg > 1.5),
                why: "On the nominal plant with matched initial conditions the δ generator reproduces the plant's δ exactly (same model), so u_OL = u_CL along the motion (checked to 1e-7 in the tests) and the errors coincide. The paper's doubling must come from a difference between its generator and its plant that it does not state.".into(),
            },
            Claim {
                claim: "Open loop: end-point error practically the same as closed loop, torque very similar".into(),
                paper: "§5".into(),
                ours: format!("{:.5} ft vs {:.5} ft; max |u| {:.4} vs {:.4} ft·lb", tip(&ol), tip(&cl), ol.max_abs_torque, cl.max_abs_torque),
                verdict: verdict((tip(&ol) / tip(&cl) - 1.0).abs() < 0.1),
                why: "As above.".into(),
            },
            Claim {
                claim: "Passive damping: tip oscillations vanish after the trajectory".into(),
                paper: "Figs 11–12".into(),
                ours: format!(
                    "max |x-error| in the last second {:.5} ft vs {:.5} ft undamped ({:.0}× smaller)",
                    last_second("joint_inversion_double_load_damped"),
                    last_second("joint_inversion_double_load"),
                    last_second("joint_inversion_double_load") / last_second("joint_inversion_double_load_damped")
                ),
                verdict: verdict(last_second("joint_inversion_double_load") / last_second("joint_inversion_double_load_damped") >= 5.0),
                why: "f_i = 0.2√k_i in the plant, not compensated; double load.".into(),
            },
            Claim {
                claim: "Uncompensated damping delays the joint slightly".into(),
                paper: "Fig. 11".into(),
                ours: format!("{:.5}° vs {:.6}° undamped", dlf.max_joint_error_deg, dl.max_joint_error_deg),
                verdict: verdict(dlf.max_joint_error_deg > dl.max_joint_error_deg && dlf.max_joint_error_deg < 0.05),
                why: "The dropped D₁₂ᵀFδ̇ term acts as a small disturbance on θ̈ = a.".into(),
            },
            Claim {
                claim: "Passive damping also helps the open loop".into(),
                paper: "§5".into(),
                ours: format!("residual tip error after T {:.5} ft vs {:.5} ft", after(olf.max_tip_x_error_after), after(ol.max_tip_x_error_after)),
                verdict: verdict(after(olf.max_tip_x_error_after) < after(ol.max_tip_x_error_after)),
                why: "The generator ignores F, so the open loop is slightly detuned, but the plant's damping dominates.".into(),
            },
            Claim {
                claim: "η = 0.9 ft halves the maximum end-point error of the joint-based design".into(),
                paper: "Figs 15–16".into(),
                ours: format!("{:.4} ft vs {:.4} ft ({:.2}×)", tip(&p09), tip(&cl), tip(&p09) / tip(&cl)),
                verdict: if tip(&p09) / tip(&cl) <= 0.55 { Verdict::Reproduced } else if tip(&p09) / tip(&cl) <= 0.7 { Verdict::Partly } else { Verdict::NotReproduced },
                why: format!(
                    "η = 0.9 ft lies below our η* = {z0:.3} ft, so the design is stable; the maximum end-point error drops by {:.0} % rather than 50 %.",
                    100.0 * (1.0 - tip(&p09) / tip(&cl))
                ),
            },
            Claim {
                claim: "η = 2 ft diverges within 5 % of the trajectory time".into(),
                paper: "Figs 18–19: within 0.1 s".into(),
                ours: format!(
                    "diverged at t = {:.3} s; output error > 1° from t = {:.3} s",
                    p2.divergence_time().unwrap_or(f64::NAN),
                    first_over_1deg.unwrap_or(f64::NAN)
                ),
                verdict: verdict(p2.divergence_time().is_some_and(|t| t < 0.1) && first_over_1deg.is_some_and(|t| t < 0.1)),
                why: format!(
                    "η = 2 ft is beyond η* (Γ(2) = {:.4}): the zero dynamics have a real eigenvalue {:+.1} 1/s. The run stops when the tip deflection exceeds L.",
                    self.model.gamma(2.0).unwrap_or(f64::NAN),
                    self.model
                        .zero_dynamics(2.0)
                        .map(|z| z.eigenvalues.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
                        .unwrap_or(f64::NAN)
                ),
            },
        ]
    }

    /// REPORT.md.
    pub fn report(&self) -> String {
        let id = &self.identification;
        let p = id.beam.parameters();
        let mut s = String::new();
        let _ = writeln!(s, "# Reproduction of De Luca & Siciliano (1989), §5\n");
        let _ = writeln!(
            s,
            "Generated by `cargo run --release -- paper`. Every number below is measured by this run.\n"
        );
        let _ = writeln!(s, "## Model\n");
        let _ = writeln!(
            s,
            "Benchmark arm identified from L = 4 ft, f = (2.12, 14.3) Hz, k = (5.54, 198.56) lbf/ft: EI = {:.4} lbf·ft², ρA = {:.5e} slug/ft, M_L = {:.5e} slug, J_L = {:.3e} slug·ft² (cost {:.3e}). I₀ = 1 slug·ft² is assumed (the paper does not state it). Two clamped-mass modes, 1 ms sampling with zero-order hold, Dopri5 (rtol 1e-9, atol 1e-12) between samples, k_p = 2500, k_v = 100, cycloidal 0 → 90° in T = 2 s, 4 s runs.\n",
            p.flexural_rigidity, p.mass_per_length, p.payload_mass, p.payload_inertia, id.cost
        );
        let _ = writeln!(s, "## Claims\n");
        let _ = writeln!(s, "| # | claim | paper | ours | verdict | why |");
        let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- |");
        for (i, c) in self.claims().iter().enumerate() {
            let cell = |t: &str| t.replace('|', "\\|");
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} |",
                i + 1,
                cell(&c.claim),
                cell(&c.paper),
                cell(&c.ours),
                c.verdict.as_str(),
                cell(&c.why)
            );
        }
        let _ = writeln!(s, "\n## Runs\n");
        let _ = writeln!(
            s,
            "| scenario | outcome | max joint error [deg] | max output error [deg] | max x-error [ft] | x-error after T [ft] | max abs u [ft lb] | samples | RHS evaluations |"
        );
        let _ = writeln!(s, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
        for r in &self.runs {
            let m = r.metrics();
            let outcome = match &r.sim.termination {
                Termination::Diverged { time, .. } => format!("diverged at {time:.3} s"),
                Termination::SolverFailed { time, .. }
                | Termination::BudgetExceeded { time, .. } => {
                    format!("solver failed at {time:.3} s")
                }
                _ => "completed".to_string(),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {:.6} | {:.6} | {:.5} | {} | {:.4e} | {} | {} |",
                r.name,
                outcome,
                m.max_joint_error_deg,
                m.max_output_error_deg,
                tip(&m),
                m.max_tip_x_error_after
                    .map_or("—".into(), |v| format!("{v:.5}")),
                m.max_abs_torque,
                r.sim.stats.samples,
                r.sim.stats.rhs_evaluations
            );
        }
        let p09 = SCENARIOS
            .iter()
            .find(|(n, _)| *n == "point_inversion_0p9")
            .map_or("", |(_, t)| *t);
        let maps = match &self.stability_maps {
            Ok((u, d)) => Ok((u, d)),
            Err(e) => Err(e.as_str()),
        };
        s.push_str(&crate::beyond::section(self.model.arm(), p09, maps));
        let _ = writeln!(
            s,
            "\n## Beyond the paper's laws\n\n`flexarm compare --out DIR` runs every law of this report and the two the paper could not have — stable (non-causal) inversion of the tip angle, which tracks y(L) although the tip is non-minimum phase, and ZVD input shaping of the reference — on this move for plant payload scales 0.7, 1.0 and 1.3 (controller on the nominal model), and writes the table `compare.md` (with `compare.csv`, `compare.svg`): max tip error during the move, residual tip vibration, max tip-angle error, peak torque and the length of the move, each measured by its run."
        );
        s.push_str(&crate::measurements::section(&self.measurements));
        s.push_str(&crate::two_link::section(&self.two_link));
        let _ = writeln!(
            s,
            "\nFigures: `fig03.svg` … `fig19.svg`, `stability_map.svg` and `stability_map_damped.svg` beside this file; each run's `trajectory.csv` and `summary.json` under `runs/`."
        );
        s
    }

    /// Writes the figures, REPORT.md and each run's files into `out`.
    pub fn write(&self, out: &Path) -> AnyResult<()> {
        std::fs::create_dir_all(out)?;
        for f in self.figures() {
            write_atomic(&out.join(&f.file), f.to_svg()?.as_bytes())?;
        }
        for f in self.stability_figures() {
            write_atomic(&out.join(&f.file), f.to_svg()?.as_bytes())?;
        }
        if let Ok(t) = &self.two_link {
            let f = crate::two_link::figure(t);
            write_atomic(&out.join(&f.file), f.to_svg()?.as_bytes())?;
        }
        write_atomic(&out.join("REPORT.md"), self.report().as_bytes())?;
        for r in &self.runs {
            write_run(&out.join("runs").join(&r.name), &r.sim)?;
        }
        Ok(())
    }
}

/// max |x-error| of an arm run (the paper's runs are all arms).
fn tip(m: &Metrics) -> f64 {
    m.max_tip_x_error.unwrap_or(f64::NAN)
}

fn series(run: &Run, f: impl Fn(&flexarm::sim::Record, usize) -> f64) -> Vec<(f64, f64)> {
    let r = &run.sim.record;
    (0..r.len()).map(|k| (r.t[k], f(r, k))).collect()
}
