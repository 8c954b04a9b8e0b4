//! A catalogue of hostile inputs against the built `flexarm` binary (`run`, `modes --arm`,
//! `stability --arm`, `sweep`): every key of every table of the README with non-finite,
//! negative, zero, huge and tiny numbers and wrong types, plus structural damage (nested
//! headers, unknown and duplicate keys, empty files, binary garbage, directories, missing files,
//! `/dev/null`, deep nesting).
//!
//! For every case: no panic, no crash, done within 30 s, exit code 0 only for a valid input, and
//! on failure a message naming the file and, for a bad key, `table.key`, in one clean format
//! (no doubled `::` separator) and short (a 1 MiB key is not echoed back).
//!
//! Run with `cargo test --release -p flexarm-cli --test cli hostile_inputs -- --nocapture`; set
//! `HOSTILE_FILTER=text` to run only the cases whose name contains `text`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The workspace root: the binary runs there, so that the repository's relative paths
/// (`scenarios/…`, `examples/…`) resolve as they do for a user in a checkout.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

const BIN: &str = env!("CARGO_BIN_EXE_flexarm");
const LIMIT: Duration = Duration::from_secs(30);
const THREADS: usize = 2;
/// The longest error message accepted (the longest legitimate ones list the admissible keys).
const MAX_MESSAGE_BYTES: usize = 2000;

/// Which command reads the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cmd {
    Run,
    Modes,
    Stability,
    Sweep,
}

impl Cmd {
    fn name(self) -> &'static str {
        match self {
            Cmd::Run => "run",
            Cmd::Modes => "modes",
            Cmd::Stability => "stability",
            Cmd::Sweep => "sweep",
        }
    }
}

/// What the outcome must be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Expect {
    /// Exit 0, or 3 naming the file (a valid scenario may diverge).
    Valid,
    /// Exit 1, naming the file and the needle.
    Invalid,
    /// Either exit 0, or a failure (1 naming the file and the needle, or 3 naming the file):
    /// for values whose validity is a policy choice (e.g. 1e300 as a gain).
    Either,
}

/// The input file of a case.
#[derive(Debug, Clone)]
enum Input {
    Text(String),
    Bytes(Vec<u8>),
    /// A directory where the file should be.
    Directory,
    /// A path that does not exist.
    Missing,
    /// A fixed path such as `/dev/null`.
    Fixed(&'static str),
    /// A FIFO (named pipe) with no writer: reading it would wait for ever.
    Fifo,
}

#[derive(Debug, Clone)]
struct Case {
    name: String,
    cmd: Cmd,
    input: Input,
    expect: Expect,
    /// Must appear in stderr on a failure with exit code 1 (besides the file path).
    needle: Option<String>,
}

/// The domain of a key, which decides what each hostile value should do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Domain {
    /// A finite number > 0.
    Positive,
    /// A gain: finite and > 0; whether 0 is refused is a policy choice.
    Gain,
    /// A finite number > 0 that sets the amount of work (so absurd values must be refused).
    PositiveWork,
    /// A finite number >= 0.
    NonNegative,
    /// Any finite number (angles).
    Finite,
    /// η in (0, L].
    Eta,
    /// A sweep bound (η from 0.5 to 1 ft by default, two runs): with one good end the sweep
    /// completes, so any finite value may be accepted; a failure must name the key.
    SweepBound,
    /// An integer in a small range starting at `lo` (`modes`, `smoothness`, `substeps`,
    /// `count`): huge values must be refused.
    SmallInt { lo: i64 },
    /// An unsigned integer of any size (a seed).
    AnyUnsigned,
    /// One of a few strings.
    Enum,
    /// A boolean.
    Bool,
    /// Not allowed at all (`plant.modes`, `plant.mode_basis`).
    Forbidden,
    /// A fraction in the open interval (0, 1) (`trajectory.shaper_vtol`; `estimator.radius`,
    /// in (0, 1]).
    Fraction,
    /// A position on the link, in [0, L) (`measurement.position`).
    Position,
}

use Domain::*;

/// The hostile values: (label, TOML text for a float key, TOML text for an integer key).
const VALUES: &[(&str, &str, &str)] = &[
    ("nan", "nan", "nan"),
    ("inf", "inf", "inf"),
    ("-inf", "-inf", "-inf"),
    ("-1", "-1.0", "-1"),
    ("0", "0.0", "0"),
    ("1e300", "1e300", "1e300"),
    ("-1e300", "-1e300", "-1e300"),
    ("1e-300", "1e-300", "1e-300"),
    ("i64max", "9223372036854775807", "9223372036854775807"),
    ("string", "\"hostile\"", "\"hostile\""),
    ("array", "[1, 2]", "[1, 2]"),
    ("table", "{ a = 1 }", "{ a = 1 }"),
    ("bool", "true", "true"),
];

fn expect_for(domain: Domain, value: &str) -> Expect {
    use Expect::*;
    let numeric = !matches!(value, "string" | "array" | "table" | "bool");
    match domain {
        Forbidden => Invalid,
        Bool => {
            if value == "bool" {
                Valid
            } else {
                Invalid
            }
        }
        Enum => Invalid,
        _ if !numeric => Invalid,
        _ if matches!(value, "nan" | "inf" | "-inf") => Invalid,
        Positive => match value {
            "-1" | "0" | "-1e300" => Invalid,
            _ => Either,
        },
        Gain => match value {
            "-1" | "-1e300" => Invalid,
            _ => Either,
        },
        PositiveWork => match value {
            "-1" | "0" | "-1e300" => Invalid,
            _ => Either,
        },
        NonNegative => match value {
            "-1" | "-1e300" => Invalid,
            "0" | "1e-300" => Valid,
            _ => Either,
        },
        Finite => match value {
            "-1" | "0" | "1e-300" => Valid,
            _ => Either,
        },
        Eta => match value {
            "1e-300" => Either,
            _ => Invalid,
        },
        Fraction => match value {
            "1e-300" => Either,
            _ => Invalid,
        },
        Position => match value {
            "0" | "1e-300" => Valid,
            _ => Invalid,
        },
        SweepBound => Either,
        SmallInt { lo } => match value {
            "0" if lo == 0 => Either,
            "-1" | "0" | "i64max" => Invalid,
            // Floats for an integer key.
            _ => Invalid,
        },
        AnyUnsigned => match value {
            "0" | "i64max" => Valid,
            _ => Invalid,
        },
    }
}

/// Whether the domain takes integers (so -1 and 0 are written as integers).
fn integer_key(domain: Domain) -> bool {
    matches!(
        domain,
        SmallInt { .. } | AnyUnsigned | Enum | Bool | Forbidden
    )
}

type Tables = BTreeMap<&'static str, Vec<(&'static str, String)>>;

/// The TOML text of `tables`; a table named `[name]` or `[name]2` is an entry of the array of
/// tables `[[name]]` (the first and the second).
fn render(tables: &Tables) -> String {
    let mut s = String::new();
    for (table, keys) in tables {
        s.push_str(&format!("[{}]\n", table.trim_end_matches('2')));
        for (k, v) in keys {
            s.push_str(&format!("{k} = {v}\n"));
        }
    }
    s
}

fn set(tables: &mut Tables, table: &'static str, key: &'static str, value: String) {
    let keys = tables.entry(table).or_default();
    match keys.iter_mut().find(|(k, _)| *k == key) {
        Some(entry) => entry.1 = value,
        None => keys.push((key, value)),
    }
}

fn t(pairs: &[(&'static str, &'static str, &str)]) -> Tables {
    let mut tables = Tables::new();
    for (table, key, value) in pairs {
        set(&mut tables, table, key, value.to_string());
    }
    tables
}

const ARM_KEYS: &[(&str, Domain)] = &[
    ("length", Positive),
    ("mass_per_length", Positive),
    ("flexural_rigidity", Positive),
    ("payload_mass", NonNegative),
    ("payload_inertia", NonNegative),
    ("hub_inertia", NonNegative),
    ("modes", SmallInt { lo: 0 }),
    ("mode_basis", Enum),
    ("modal_damping", NonNegative),
];

const SCENARIO_KEYS: &[(&str, &str, Domain)] = &[
    ("plant", "length", Positive),
    ("plant", "mass_per_length", Positive),
    ("plant", "flexural_rigidity", Positive),
    ("plant", "payload_mass", NonNegative),
    ("plant", "payload_inertia", NonNegative),
    ("plant", "hub_inertia", NonNegative),
    ("plant", "modal_damping", NonNegative),
    ("plant", "payload_scale", NonNegative),
    ("plant", "modes", SmallInt { lo: 2 }),
    ("plant", "mode_basis", Forbidden),
    ("plant", "torque_limit", Positive),
    ("plant", "hub_viscous_friction", NonNegative),
    ("plant", "hub_coulomb_friction", NonNegative),
    ("plant", "hub_friction_velocity", Positive),
    ("plant", "actuator_time_constant", Positive),
    ("plant", "torque_noise_std", NonNegative),
    ("plant", "torque_noise_seed", AnyUnsigned),
    ("[measurement]", "kind", Enum),
    ("[measurement]", "noise_std", NonNegative),
    ("[measurement]", "noise_seed", AnyUnsigned),
    ("[measurement]", "counts_per_rev", SmallInt { lo: 1 }),
    ("[measurement]", "position", Position),
    ("[measurement]", "delay_samples", SmallInt { lo: 0 }),
    ("[measurement]", "every", SmallInt { lo: 1 }),
    ("estimator", "kind", Enum),
    ("estimator", "process_noise", Positive),
    ("estimator", "radius", Fraction),
    ("initial", "theta", Finite),
    ("initial", "theta_dot", Finite),
    ("sensor", "encoder_counts_per_rev", SmallInt { lo: 1 }),
    ("sensor", "noise_std", NonNegative),
    ("sensor", "noise_seed", AnyUnsigned),
    ("sensor", "delay_samples", SmallInt { lo: 0 }),
    ("trajectory", "kind", Enum),
    ("trajectory", "start_deg", Finite),
    ("trajectory", "end_deg", Finite),
    ("trajectory", "duration", Positive),
    ("trajectory", "smoothness", SmallInt { lo: 1 }),
    ("trajectory", "shaper", Enum),
    ("trajectory", "shaper_modes", SmallInt { lo: 1 }),
    ("trajectory", "shaper_vtol", Fraction),
    ("controller", "kind", Enum),
    ("controller", "kp", Gain),
    ("controller", "kv", Gain),
    ("controller", "eta", Eta),
    ("controller", "compensate_damping", Bool),
    ("controller", "allow_unstable", Bool),
    ("controller", "q", Enum),
    ("controller", "r", Positive),
    ("simulation", "duration", PositiveWork),
    ("simulation", "sample_time", PositiveWork),
    ("simulation", "solver", Enum),
    ("simulation", "rtol", PositiveWork),
    ("simulation", "atol", PositiveWork),
    ("simulation", "substeps", SmallInt { lo: 1 }),
    ("simulation", "max_state_norm", Positive),
    ("simulation", "record_every", SmallInt { lo: 1 }),
    ("simulation", "max_rhs_evaluations", SmallInt { lo: 1 }),
];

const SWEEP_KEYS: &[(&str, Domain)] = &[
    ("parameter", Enum),
    ("from", SweepBound),
    ("to", SweepBound),
    ("count", SmallInt { lo: 1 }),
    ("draws", Enum),
    ("seed", AnyUnsigned),
    ("metric", Enum),
];

/// The benchmark beam as an `[arm]` table of a scenario.
fn scenario_arm() -> Vec<(&'static str, &'static str, &'static str)> {
    vec![
        ("arm", "length", "4.0"),
        ("arm", "mass_per_length", "0.005157"),
        ("arm", "flexural_rigidity", "28.75"),
        ("arm", "payload_mass", "0.002485"),
        ("arm", "hub_inertia", "1.0"),
    ]
}

/// A short scenario with what the key under test needs to matter.
fn scenario_base(table: &str, key: &str) -> Tables {
    let mut pairs = vec![("simulation", "duration", "0.01")];
    match (table, key) {
        ("arm", _) => pairs.extend(scenario_arm()),
        ("controller", "eta") => pairs.push(("controller", "kind", "\"point-inversion\"")),
        ("trajectory", "smoothness") => pairs.push(("trajectory", "kind", "\"polynomial\"")),
        ("trajectory", "shaper_modes") => pairs.push(("trajectory", "shaper", "\"zvd\"")),
        ("trajectory", "shaper_vtol") => pairs.push(("trajectory", "shaper", "\"ei\"")),
        ("simulation", "substeps") => pairs.push(("simulation", "solver", "\"rk4\"")),
        ("plant", "hub_friction_velocity") => pairs.push(("plant", "hub_viscous_friction", "0.01")),
        ("sensor", "noise_seed") => pairs.push(("sensor", "noise_std", "1e-6")),
        ("plant", "torque_noise_seed") => pairs.push(("plant", "torque_noise_std", "0.01")),
        ("controller", "q" | "r") => pairs.push(("controller", "kind", "\"lqr\"")),
        _ => {}
    }
    // Output feedback: two readings (the first is the entry under test, measurement[0]) and
    // an estimator.
    if table == "[measurement]" || table == "estimator" {
        let encoder = [("kind", "\"encoder\""), ("counts_per_rev", "4096")];
        let gauge = [
            ("kind", "\"strain\""),
            ("position", "0.1"),
            ("noise_std", "1e-4"),
        ];
        let (first, second) = if key == "position" {
            (&gauge[..], &encoder[..])
        } else {
            (&encoder[..], &gauge[..])
        };
        pairs.extend(first.iter().map(|(k, v)| ("[measurement]", *k, *v)));
        pairs.extend(second.iter().map(|(k, v)| ("[measurement]2", *k, *v)));
        pairs.push((
            "estimator",
            "kind",
            if key == "radius" {
                "\"luenberger\""
            } else {
                "\"kalman\""
            },
        ));
    }
    t(&pairs)
}

fn sweep_base(key: &str) -> Tables {
    let mut pairs = vec![
        ("controller", "kind", "\"point-inversion\""),
        ("controller", "eta", "0.5"),
        ("simulation", "duration", "0.01"),
        ("simulation", "solver", "\"rk4\""),
        ("sweep", "parameter", "\"eta\""),
        ("sweep", "from", "0.5"),
        ("sweep", "to", "1.0"),
        ("sweep", "count", "2"),
    ];
    if key == "seed" {
        pairs.push(("sweep", "draws", "\"random\""));
    }
    t(&pairs)
}

fn arm_base() -> Tables {
    t(&[
        ("arm", "length", "2.0"),
        ("arm", "mass_per_length", "3.0"),
        ("arm", "flexural_rigidity", "50.0"),
        ("arm", "hub_inertia", "0.5"),
    ])
}

fn value_cases(
    cases: &mut Vec<Case>,
    cmd: Cmd,
    base: Tables,
    table: &'static str,
    key: &'static str,
    domain: Domain,
) {
    for (label, float_text, int_text) in VALUES {
        let text = if integer_key(domain) {
            int_text
        } else {
            float_text
        };
        let mut tables = base.clone();
        set(&mut tables, table, key, text.to_string());
        cases.push(Case {
            name: format!("{}:{table}.{key}={label}", cmd.name()),
            cmd,
            input: Input::Text(render(&tables)),
            expect: expect_for(domain, label),
            needle: Some(match table.strip_prefix('[') {
                // An entry of an array of tables is named with its index (`[name]2`: the second).
                Some(array) => match array.strip_suffix("]2") {
                    Some(name) => format!("{name}[1].{key}"),
                    None => format!("{}[0].{key}", array.trim_end_matches(']')),
                },
                None => format!("{table}.{key}"),
            }),
        });
    }
}

fn structural_cases(cases: &mut Vec<Case>, cmd: Cmd, base: &Tables) {
    let body = render(base);
    let named = |name: &str, text: String, expect: Expect, needle: Option<&str>| Case {
        name: format!("{}:{name}", cmd.name()),
        cmd,
        input: Input::Text(text),
        expect,
        needle: needle.map(str::to_string),
    };
    let tables: &[&str] = match cmd {
        Cmd::Modes | Cmd::Stability => &["arm"],
        Cmd::Run => &[
            "arm",
            "plant",
            "trajectory",
            "controller",
            "simulation",
            "initial",
            "sensor",
        ],
        Cmd::Sweep => &["sweep", "controller", "simulation"],
    };
    for table in tables {
        let first_key = match *table {
            "arm" => "length",
            "plant" => "length",
            "trajectory" => "kind",
            "controller" => "kind",
            "simulation" => "duration",
            _ => "parameter",
        };
        // `[table.key]` makes the key a table.
        let mut text = body.clone();
        text.push_str(&format!("[{table}.{first_key}]\nx = 1\n"));
        cases.push(named(
            &format!("nested-header-[{table}.{first_key}]"),
            text,
            Expect::Invalid,
            Some(first_key),
        ));
        // An unknown key in the table.
        let mut tables = base.clone();
        set(
            &mut tables,
            table_static(table),
            "no_such_key",
            "1.0".into(),
        );
        if *table == "arm" && cmd == Cmd::Run {
            for (t, k, v) in scenario_arm() {
                set(&mut tables, t, k, v.into());
            }
        }
        cases.push(named(
            &format!("unknown-key-{table}"),
            render(&tables),
            Expect::Invalid,
            Some("no_such_key"),
        ));
    }
    // Unknown tables, duplicate keys and tables.
    cases.push(named(
        "unknown-table",
        format!("{body}[no_such_table]\nx = 1\n"),
        Expect::Invalid,
        Some("no_such_table"),
    ));
    let (dup_table, dup_key, dup_value) = match cmd {
        Cmd::Modes | Cmd::Stability => ("arm", "length", "2.0"),
        Cmd::Run | Cmd::Sweep => ("simulation", "duration", "0.01"),
    };
    cases.push(named(
        "duplicate-key",
        body.replace(
            &format!("{dup_key} = {dup_value}\n"),
            &format!("{dup_key} = {dup_value}\n{dup_key} = {dup_value}\n"),
        ),
        Expect::Invalid,
        Some(dup_key),
    ));
    cases.push(named(
        "duplicate-table",
        format!("{body}[{dup_table}]\n"),
        Expect::Invalid,
        Some(dup_table),
    ));
    cases.push(named(
        "dotted-key-into-scalar",
        format!("{body}[{dup_table}]\n{dup_key}.x = 1\n"),
        Expect::Invalid,
        None,
    ));
    // Deep nesting, a long key and a long string. The parser's own errors (the nesting
    // limit, an integer beyond i64) come before any key is decoded: the message still names
    // the key its line assigns. The offending table comes first: the parser stops at the
    // first error, before the body's own table of the same name.
    let x_key = format!("{dup_table}.x");
    cases.push(named(
        "deep-array",
        format!(
            "[{dup_table}]\nx = {}1{}\n{body}",
            "[".repeat(100_000),
            "]".repeat(100_000)
        ),
        Expect::Invalid,
        Some(&x_key),
    ));
    let int_key = match cmd {
        Cmd::Modes | Cmd::Stability => "modes",
        Cmd::Run | Cmd::Sweep => "substeps",
    };
    cases.push(named(
        "integer-beyond-i64",
        format!("[{dup_table}]\n{int_key} = 9223372036854775808\n{body}"),
        Expect::Invalid,
        Some(&format!("{dup_table}.{int_key}")),
    ));
    cases.push(named(
        "deep-inline-table",
        format!(
            "{body}[{dup_table}]\nx = {}{}\n",
            "{ a = ".repeat(50_000),
            " }".repeat(50_000)
        ),
        Expect::Invalid,
        None,
    ));
    cases.push(named(
        "long-key",
        format!("{body}[{dup_table}]\n{} = 1\n", "k".repeat(1_000_000)),
        Expect::Invalid,
        None,
    ));
    cases.push(named(
        "long-unknown-table",
        format!("{body}[{}]\nx = 1\n", "t".repeat(1_000_000)),
        Expect::Invalid,
        None,
    ));
    cases.push(named(
        "unterminated-string",
        format!("{body}[{dup_table}]\nx = \"abc\n"),
        Expect::Invalid,
        None,
    ));
    cases.push(named(
        "crlf-line-endings",
        body.replace('\n', "\r\n"),
        Expect::Valid,
        None,
    ));
    // Files that are not TOML or not files.
    let empty_ok = if cmd == Cmd::Run {
        Expect::Valid
    } else {
        Expect::Invalid
    };
    cases.push(named("empty-file", String::new(), empty_ok, None));
    cases.push(Case {
        name: format!("{}:binary-garbage", cmd.name()),
        cmd,
        input: Input::Bytes((0..4096u32).map(|i| (i * 7919 % 251) as u8).collect()),
        expect: Expect::Invalid,
        needle: None,
    });
    cases.push(Case {
        name: format!("{}:invalid-utf8", cmd.name()),
        cmd,
        input: Input::Bytes([body.as_bytes(), b"# \xff\xfe\n"].concat()),
        expect: Expect::Invalid,
        needle: None,
    });
    for (name, input) in [
        ("a-directory", Input::Directory),
        ("missing-file", Input::Missing),
    ] {
        cases.push(Case {
            name: format!("{}:{name}", cmd.name()),
            cmd,
            input,
            expect: Expect::Invalid,
            needle: None,
        });
    }
    cases.push(Case {
        name: format!("{}:/dev/null", cmd.name()),
        cmd,
        input: Input::Fixed("/dev/null"),
        expect: empty_ok,
        needle: None,
    });
    // Paths that are not regular files: refused before reading (never a hang, never 4 MiB of
    // zeros read first).
    for (name, input) in [
        ("dev-zero", Input::Fixed("/dev/zero")),
        ("fifo", Input::Fifo),
    ] {
        cases.push(Case {
            name: format!("{}:{name}", cmd.name()),
            cmd,
            input,
            expect: Expect::Invalid,
            needle: Some("not a regular file".into()),
        });
    }
}

fn table_static(table: &str) -> &'static str {
    match table {
        "arm" => "arm",
        "plant" => "plant",
        "trajectory" => "trajectory",
        "controller" => "controller",
        "simulation" => "simulation",
        _ => "sweep",
    }
}

/// A two-link chain file for `modes --arm` and a short `run`.
fn chain_base() -> Tables {
    t(&[
        ("[link]", "length", "0.5"),
        ("[link]", "mass_per_length", "0.2"),
        ("[link]", "flexural_rigidity", "1.0"),
        ("[link]2", "length", "0.5"),
        ("[link]2", "mass_per_length", "0.2"),
        ("[link]2", "flexural_rigidity", "1.0"),
        ("[link]2", "hub_mass", "1.0"),
        ("payload", "mass", "0.1"),
        ("simulation", "duration", "0.05"),
    ])
}

/// Structural damage to a chain file: unknown tables and keys, duplicates, a `[link]` table
/// instead of an array, a one-link table beside the chain, deep nesting.
fn chain_structural_cases(cases: &mut Vec<Case>, cmd: Cmd) {
    let body = render(&chain_base());
    let named = |name: &str, text: String, needle: &str| Case {
        name: format!("{}:chain-{name}", cmd.name()),
        cmd,
        input: Input::Text(text),
        expect: Expect::Invalid,
        needle: Some(needle.to_string()),
    };
    let mut add = |name: &str, text: String, needle: &str| cases.push(named(name, text, needle));
    add(
        "unknown-table",
        format!("{body}[no_such_table]\nx = 1\n"),
        "no_such_table",
    );
    add(
        "unknown-link-key",
        body.replacen("length = 0.5\n", "length = 0.5\nno_such_key = 1\n", 1),
        "no_such_key",
    );
    add(
        "unknown-payload-key",
        body.replace("[payload]\n", "[payload]\nweight = 1\n"),
        "weight",
    );
    add(
        "duplicate-link-key",
        body.replacen("length = 0.5\n", "length = 0.5\nlength = 0.5\n", 1),
        "length",
    );
    add(
        "duplicate-payload",
        format!("{body}[payload]\nmass = 1.0\n"),
        "payload",
    );
    add(
        "one-link-table-beside",
        format!("{body}[arm]\nlength = 1.0\n"),
        "arm",
    );
    add(
        "plant-table-beside",
        format!("{body}[plant]\npayload_scale = 2.0\n"),
        "plant",
    );
    add(
        "link-as-table",
        "[link]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n".into(),
        "link",
    );
    add(
        "missing-length",
        body.replacen("length = 0.5\n", "", 1),
        "length",
    );
    add(
        "deep-array",
        format!(
            "[payload]\nx = {}1{}\n{body}",
            "[".repeat(100_000),
            "]".repeat(100_000)
        ),
        "payload.x",
    );
    add("empty-links", "link = []\n".into(), "link");
}

/// The keys of a chain file's first `[[link]]`, its payload and its controller.
const CHAIN_KEYS: &[(&str, &str, Domain)] = &[
    ("[link]", "length", Positive),
    ("[link]", "mass_per_length", Positive),
    ("[link]", "flexural_rigidity", Positive),
    ("[link]", "modes", SmallInt { lo: 0 }),
    ("[link]", "mode_basis", Enum),
    ("[link]", "modal_damping", NonNegative),
    ("[link]", "hub_inertia", NonNegative),
    ("[link]", "hub_mass", Forbidden),
    ("[link]2", "length", Positive),
    ("[link]2", "mass_per_length", Positive),
    ("[link]2", "flexural_rigidity", Positive),
    ("[link]2", "modes", SmallInt { lo: 0 }),
    ("[link]2", "modal_damping", NonNegative),
    ("[link]2", "hub_inertia", NonNegative),
    ("[link]2", "hub_mass", NonNegative),
    ("payload", "mass", NonNegative),
    ("payload", "inertia", NonNegative),
    ("controller", "kp", Gain),
    ("controller", "kv", Gain),
    ("controller", "kind", Enum),
    ("trajectory", "duration", Positive),
];

fn catalogue() -> Vec<Case> {
    let mut cases = Vec::new();
    // Chain files for `modes --arm` and `run`.
    for cmd in [Cmd::Modes, Cmd::Run] {
        for (table, key, domain) in CHAIN_KEYS {
            let table: &'static str = match *table {
                "[link]" => "[link]",
                "[link]2" => "[link]2",
                "payload" => "payload",
                "controller" => "controller",
                _ => "trajectory",
            };
            value_cases(&mut cases, cmd, chain_base(), table, key, *domain);
        }
        chain_structural_cases(&mut cases, cmd);
    }
    // Arm files for `modes --arm` and `stability --arm`.
    for cmd in [Cmd::Modes, Cmd::Stability] {
        for (key, domain) in ARM_KEYS {
            value_cases(&mut cases, cmd, arm_base(), "arm", key, *domain);
        }
        structural_cases(&mut cases, cmd, &arm_base());
    }
    // Scenario files for `run`: the [arm] table, then the others.
    for (key, domain) in ARM_KEYS {
        value_cases(
            &mut cases,
            Cmd::Run,
            scenario_base("arm", key),
            "arm",
            key,
            *domain,
        );
    }
    for (table, key, domain) in SCENARIO_KEYS {
        value_cases(
            &mut cases,
            Cmd::Run,
            scenario_base(table, key),
            table,
            key,
            *domain,
        );
    }
    structural_cases(&mut cases, Cmd::Run, &scenario_base("simulation", "x"));
    // Sweep files.
    for (key, domain) in SWEEP_KEYS {
        value_cases(
            &mut cases,
            Cmd::Sweep,
            sweep_base(key),
            "sweep",
            key,
            *domain,
        );
    }
    structural_cases(&mut cases, Cmd::Sweep, &sweep_base("x"));
    model_based_law_cases(&mut cases);
    cases
}

/// Extreme arms under every law designed from the model's matrices (eigenvalues of the zero
/// dynamics or of the closed loop, a Riccati equation, the open-loop generator): nalgebra's
/// unbounded QR iterations never returned on some of them (EI, ρA or the modal damping near
/// 1e300 under stable inversion or a ZVD shaper ran forever). Each must end within the limit,
/// with a run, a refusal naming the file or a divergence.
fn model_based_law_cases(cases: &mut Vec<Case>) {
    let laws: [(&str, &str); 7] = [
        (
            "stable-inversion",
            "[controller]\nkind = \"stable-inversion\"\neta = 4.0\n",
        ),
        (
            "zvd-pd-feedforward",
            "[controller]\nkind = \"pd-feedforward\"\n[trajectory]\nshaper = \"zvd\"\n",
        ),
        (
            "zvd-joint-inversion",
            "[controller]\nkind = \"joint-inversion\"\n[trajectory]\nshaper = \"zvd\"\n",
        ),
        ("lqr", "[controller]\nkind = \"lqr\"\n"),
        (
            "kalman",
            "[[measurement]]\nkind = \"encoder\"\ncounts_per_rev = 4096\n\
             [[measurement]]\nkind = \"strain\"\nposition = 0.1\nnoise_std = 1e-4\n\
             [estimator]\nkind = \"kalman\"\n",
        ),
        (
            "open-loop",
            "[controller]\nkind = \"joint-inversion-open-loop\"\n",
        ),
        (
            "point-inversion",
            "[controller]\nkind = \"point-inversion\"\neta = 2.0\n",
        ),
    ];
    let extremes = [
        ("flexural_rigidity", "1e300"),
        ("flexural_rigidity", "1e-300"),
        ("mass_per_length", "1e300"),
        ("mass_per_length", "1e-300"),
        ("modal_damping", "1e300"),
        ("payload_mass", "1e300"),
        ("hub_inertia", "1e300"),
        ("length", "1e300"),
        ("length", "1e-300"),
    ];
    for (law, text) in laws {
        for (key, value) in extremes {
            let mut arm = String::from("[arm]\n");
            for (_, k, v) in scenario_arm() {
                if k != key {
                    arm.push_str(&format!("{k} = {v}\n"));
                }
            }
            arm.push_str(&format!("{key} = {value}\n"));
            cases.push(Case {
                name: format!("run {law} with arm.{key} = {value}"),
                cmd: Cmd::Run,
                input: Input::Text(format!("{arm}[simulation]\nduration = 0.01\n{text}")),
                expect: Expect::Either,
                needle: None,
            });
        }
    }
}

/// What one case did, or why it failed.
fn check(case: &Case, index: usize, scratch: &Path) -> Result<(), String> {
    let dir = scratch.join(format!("case-{index}"));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let file: PathBuf = match &case.input {
        Input::Text(text) => {
            let p = dir.join("input.toml");
            std::fs::write(&p, text).map_err(|e| e.to_string())?;
            p
        }
        Input::Bytes(bytes) => {
            let p = dir.join("input.toml");
            std::fs::write(&p, bytes).map_err(|e| e.to_string())?;
            p
        }
        Input::Directory => {
            let p = dir.join("input.toml");
            std::fs::create_dir_all(&p).map_err(|e| e.to_string())?;
            p
        }
        Input::Missing => dir.join("no-such-input.toml"),
        Input::Fixed(p) => PathBuf::from(p),
        Input::Fifo => {
            let p = dir.join("input.toml");
            let made = Command::new("mkfifo")
                .arg(&p)
                .status()
                .map_err(|e| format!("mkfifo: {e}"))?;
            if !made.success() {
                return Err(format!("mkfifo {}: {made}", p.display()));
            }
            p
        }
    };
    let file_text = file.to_str().unwrap().to_string();
    let out = dir.join("out");
    let out_text = out.to_str().unwrap().to_string();
    let mut args: Vec<&str> = vec![case.cmd.name()];
    match case.cmd {
        Cmd::Run => args.extend([file_text.as_str(), "--out", out_text.as_str()]),
        Cmd::Sweep => args.extend([
            file_text.as_str(),
            "--out",
            out_text.as_str(),
            "--threads",
            "1",
        ]),
        Cmd::Modes | Cmd::Stability => args.extend(["--arm", file_text.as_str()]),
    }
    let stdout_path = dir.join("stdout");
    let stderr_path = dir.join("stderr");
    let start = Instant::now();
    let mut child = Command::new(BIN)
        .current_dir(ROOT)
        .args(&args)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout_path).map_err(|e| e.to_string())?)
        .stderr(std::fs::File::create(&stderr_path).map_err(|e| e.to_string())?)
        .spawn()
        .map_err(|e| e.to_string())?;
    let status = loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            break status;
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("still running after {LIMIT:?} (killed)"));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let elapsed = start.elapsed();
    let stderr = std::fs::read_to_string(&stderr_path).unwrap_or_else(|_| {
        String::from_utf8_lossy(&std::fs::read(&stderr_path).unwrap_or_default()).into_owned()
    });
    let short = |s: &str| {
        let one_line = s.trim().replace('\n', " | ");
        if one_line.chars().count() > 300 {
            format!("{}…", one_line.chars().take(300).collect::<String>())
        } else {
            one_line
        }
    };
    let code = status.code();
    let fail = |why: String| {
        Err(format!(
            "{why} [exit {}, {:.1} s] stderr: {}",
            code.map_or_else(|| format!("{status}"), |c| c.to_string()),
            elapsed.as_secs_f64(),
            short(&stderr)
        ))
    };
    if stderr.contains("panicked") || stderr.contains("internal error") {
        return fail("panicked".into());
    }
    let Some(code) = code else {
        return fail("killed by a signal".into());
    };
    if matches!(code, 101 | 70 | 134 | 139) {
        return fail("crashed".into());
    }
    // One clean format: `file: line N: `key`: message`, never an empty or doubled separator.
    if stderr.contains("::") {
        return fail("the message has a doubled `::` separator".into());
    }
    // Keys and values are cut: nothing of the input is echoed back at length.
    if stderr.len() > MAX_MESSAGE_BYTES {
        return fail(format!(
            "the message is {} bytes long (at most {MAX_MESSAGE_BYTES})",
            stderr.len()
        ));
    }
    let names_file = stderr.contains(&file_text);
    let names_needle = case.needle.as_ref().is_none_or(|n| stderr.contains(n));
    let result = match (case.expect, code) {
        (Expect::Valid, 0) | (Expect::Either, 0) => Ok(()),
        (Expect::Valid, 1) => fail("rejected a valid input".into()),
        (Expect::Invalid, 0) => fail("accepted an invalid input".into()),
        (Expect::Invalid, 1) | (Expect::Either, 1) => {
            if !names_file {
                fail("the error does not name the file".into())
            } else if !names_needle {
                fail(format!(
                    "the error does not name `{}`",
                    case.needle.as_deref().unwrap_or_default()
                ))
            } else {
                Ok(())
            }
        }
        (Expect::Either, 3) | (Expect::Valid, 3)
            if case.cmd == Cmd::Run || case.cmd == Cmd::Sweep =>
        {
            if names_file {
                Ok(())
            } else {
                fail("the divergence message does not name the file".into())
            }
        }
        (Expect::Invalid, 3) => fail("an invalid input was simulated (exit 3)".into()),
        (_, _) => fail("unexpected exit code".into()),
    };
    if result.is_ok() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    result
}

#[test]
fn hostile_inputs_are_refused_cleanly() {
    let filter = std::env::var("HOSTILE_FILTER").unwrap_or_default();
    let cases: Vec<Case> = catalogue()
        .into_iter()
        .filter(|c| c.name.contains(&filter))
        .collect();
    assert!(cases.len() >= 300 || !filter.is_empty(), "{}", cases.len());
    let scratch = std::env::temp_dir().join(format!("flexarm-hostile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).unwrap();
    let next = AtomicUsize::new(0);
    let failures: Mutex<Vec<(usize, String)>> = Mutex::new(Vec::new());
    let start = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..THREADS {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(case) = cases.get(i) else { break };
                    if let Err(why) = check(case, i, &scratch) {
                        failures
                            .lock()
                            .unwrap_or_else(|e| e.into_inner())
                            .push((i, format!("{}: {why}", case.name)));
                    }
                }
            });
        }
    });
    let mut failures = failures.into_inner().unwrap_or_else(|e| e.into_inner());
    failures.sort();
    let _ = std::fs::remove_dir_all(&scratch);
    eprintln!(
        "hostile inputs: {} cases, {} failed, in {:.1} s",
        cases.len(),
        failures.len(),
        start.elapsed().as_secs_f64()
    );
    for (_, f) in &failures {
        eprintln!("FAIL {f}");
    }
    assert!(
        failures.is_empty(),
        "{} of {} hostile cases failed (listed above)",
        failures.len(),
        cases.len()
    );
}
