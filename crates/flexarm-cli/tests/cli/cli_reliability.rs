//! Exit codes, the overwrite policy of output directories, interrupts and the panic hook,
//! through the built `flexarm` binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The workspace root: the binary runs there, so that the repository's relative paths
/// (`scenarios/…`, `examples/…`) resolve as they do for a user in a checkout.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

const BIN: &str = env!("CARGO_BIN_EXE_flexarm");

/// A short completed run.
const SHORT: &str = "[simulation]\nduration = 0.05\n";
/// Another short completed run, with different output.
const SHORT_2: &str = "[controller]\nkind = \"pd\"\n[simulation]\nduration = 0.07\n";
/// A short run that diverges (η = 2 ft is beyond η*).
const DIVERGING: &str = "[controller]\nkind = \"point-inversion\"\neta = 2.0\nallow_unstable = true\n[simulation]\nduration = 0.1\n";
/// A run of several seconds.
const LONG: &str =
    "[simulation]\nduration = 200\nsolver = \"rk4\"\nsubsteps = 50\nsample_time = 0.001\n";

struct Output {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
}

fn flexarm(args: &[&str]) -> Output {
    flexarm_env(args, &[])
}

fn flexarm_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let start = Instant::now();
    let out = Command::new(BIN)
        .current_dir(ROOT)
        .args(args)
        .envs(env.iter().copied())
        .stdin(Stdio::null())
        .output()
        .expect("the flexarm binary runs");
    Output {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        elapsed: start.elapsed(),
    }
}

/// A scratch directory of its own for each test, removed on drop.
struct Scratch(crate::common::Scratch);

impl Scratch {
    fn new(tag: &str) -> Self {
        Scratch(crate::common::scratch(&format!("reliability-{tag}")))
    }
    fn file(&self, name: &str, body: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, body).unwrap();
        p
    }
    fn join(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
    /// Fails if a temporary or old sibling directory is left in the scratch directory.
    fn assert_no_leftovers(&self) {
        let left: Vec<String> = names(&self.0)
            .into_iter()
            .filter(|n| n.contains(".tmp-") || n.contains(".old-"))
            .collect();
        assert!(left.is_empty(), "left behind: {left:?}");
    }
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn assert_no_panic(o: &Output) {
    assert!(
        !o.stderr.contains("panicked") && !o.stderr.contains("internal error"),
        "{}",
        o.stderr
    );
}

#[test]
fn usage_errors_exit_2_naming_the_flag() {
    for args in [
        &["frobnicate"][..],
        &["run"],
        &["modes", "--modes", "10000000"],
        &["modes", "--modes", "9223372036854775808"],
        &["modes", "--modes", "100001"],
        &["modes", "--modes=-1"],
        &["sweep", "x.toml", "--out", "d", "--threads", "0"],
        &["sweep", "x.toml", "--out", "d", "--threads", "100000"],
    ] {
        let o = flexarm(args);
        assert_eq!(o.code, Some(2), "{args:?}: {}", o.stderr);
        assert_no_panic(&o);
        if let Some(flag) = args.iter().find(|a| a.starts_with("--") && **a != "--out") {
            let flag = flag.split('=').next().unwrap_or_default();
            assert!(o.stderr.contains(flag), "{args:?}: {}", o.stderr);
        }
        assert!(
            o.elapsed < Duration::from_secs(10),
            "{args:?} took {:?}",
            o.elapsed
        );
    }
    // The bound itself is accepted.
    let o = flexarm(&["modes", "--modes", "0", "--json"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

#[test]
fn run_exit_codes_0_1_and_3() {
    let t = Scratch::new("run-codes");
    let ok = t.file("ok.toml", SHORT);
    let o = flexarm(&["run", s(&ok), "--out", s(&t.join("ok"))]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.contains("51 samples"), "{}", o.stdout);

    let diverging = t.file("diverging.toml", DIVERGING);
    let o = flexarm(&["run", s(&diverging), "--out", s(&t.join("diverged"))]);
    assert_eq!(o.code, Some(3), "{}", o.stderr);
    assert!(o.stderr.contains("diverged"), "{}", o.stderr);
    assert_eq!(
        names(&t.join("diverged")),
        ["scenario.toml", "summary.json", "trajectory.csv"]
    );

    let bad = t.file("bad.toml", "[simulation]\nduration = -1\n");
    let o = flexarm(&["run", s(&bad), "--out", s(&t.join("bad"))]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains(s(&bad)) && o.stderr.contains("simulation.duration"),
        "{}",
        o.stderr
    );
    assert!(!t.join("bad").exists());

    let o = flexarm(&["run", s(&t.join("missing.toml")), "--out", s(&t.join("m"))]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.stderr.contains("missing.toml"), "{}", o.stderr);
    t.assert_no_leftovers();
}

#[test]
fn analysis_errors_name_the_arm_file() {
    let t = Scratch::new("arm-errors");
    // Parsed fine, but the model of so heavy a payload cannot be analysed.
    let arm = t.file(
        "heavy.toml",
        "[arm]\nlength = 2.0\nmass_per_length = 3.0\nflexural_rigidity = 50.0\nhub_inertia = 0.5\npayload_mass = 1e300\n",
    );
    let o = flexarm(&["stability", "--arm", s(&arm)]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.starts_with(&format!("error: {}", s(&arm))),
        "{}",
        o.stderr
    );
    assert!(o.stdout.is_empty(), "{}", o.stdout);
    // The benchmark arm is fine; its errors would say `benchmark arm`.
    assert_eq!(flexarm(&["stability", "--json"]).code, Some(0));
}

#[test]
fn an_empty_scenario_is_the_papers_default_set_up() {
    // Only the duration is shortened; an empty file is also accepted (checked by parsing it
    // with the library, which is what `flexarm run` does, without the 4 s simulation).
    let t = Scratch::new("empty");
    let empty = t.file("empty.toml", "");
    flexarm::sim::Scenario::read(&empty).expect("an empty scenario is valid");
}

const SWEEP_HEAD: &str = "[controller]\nkind = \"point-inversion\"\neta = 0.5\nallow_unstable = true\n[simulation]\nduration = 0.1\nsolver = \"rk4\"\n[sweep]\nparameter = \"eta\"\n";

#[test]
fn sweep_exit_codes_0_1_and_3() {
    let t = Scratch::new("sweep-codes");
    for (name, range, code) in [
        ("mixed", "from = 0.5\nto = 2.0\ncount = 2\n", 0),
        // η beyond L = 4 ft: every run is refused.
        ("refused", "from = 5\nto = 6\ncount = 3\n", 1),
        // η beyond η*: every run diverges.
        ("diverged", "from = 2\nto = 3\ncount = 2\n", 3),
    ] {
        let file = t.file(&format!("{name}.toml"), &format!("{SWEEP_HEAD}{range}"));
        let out = t.join(name);
        let o = flexarm(&["sweep", s(&file), "--out", s(&out), "--threads", "2"]);
        assert_eq!(o.code, Some(code), "{name}: {}", o.stderr);
        if name == "refused" {
            // Ends of the range that no run can use are an input error, found before running.
            assert!(o.stderr.contains("sweep.from"), "{}", o.stderr);
            assert!(!out.exists());
            continue;
        }
        // The files are written otherwise.
        assert_eq!(names(&out), ["sweep.csv", "sweep.svg"], "{name}");
    }
    t.assert_no_leftovers();
}

#[test]
fn exit_code_helpers() {
    assert_eq!(flexarm_cli::exit::paper(0), 0);
    assert_eq!(flexarm_cli::exit::paper(1), 4);
    assert_eq!(flexarm_cli::exit::sweep(&[]), 0);
}

#[test]
fn a_panic_exits_70_with_one_line_and_no_leftovers() {
    let t = Scratch::new("panic");
    let scenario = t.file("s.toml", SHORT);
    let out = t.join("out");
    let o = flexarm_env(
        &["run", s(&scenario), "--out", s(&out)],
        &[("FLEXARM_PANIC_FOR_TESTS", "1")],
    );
    assert_eq!(o.code, Some(70), "{}", o.stderr);
    assert!(
        o.stderr.starts_with("flexarm: internal error: ") && o.stderr.contains("(please report)"),
        "{}",
        o.stderr
    );
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    assert!(!out.exists());
    t.assert_no_leftovers();
}

#[test]
fn out_as_a_regular_file_fails_before_simulating() {
    let t = Scratch::new("out-file");
    let long = t.file("long.toml", LONG);
    let target = t.file("target", "precious\n");
    for cmd in ["run", "sweep"] {
        let input = if cmd == "run" {
            long.clone()
        } else {
            t.file(
                "sweep.toml",
                &format!("{LONG}[sweep]\nparameter = \"kp\"\nfrom = 1000\nto = 2000\ncount = 2\n"),
            )
        };
        for force in [false, true] {
            let mut args = vec![cmd, s(&input), "--out", s(&target)];
            if force {
                args.push("--force");
            }
            let o = flexarm(&args);
            assert_eq!(o.code, Some(1), "{args:?}: {}", o.stderr);
            assert!(
                o.stderr.contains(s(&target)) && o.stderr.contains("not a directory"),
                "{}",
                o.stderr
            );
            assert!(o.elapsed < Duration::from_secs(3), "took {:?}", o.elapsed);
            assert_eq!(read(&target), b"precious\n");
        }
    }
    // A file in the way of the parent is reported before simulating too.
    let o = flexarm(&["run", s(&long), "--out", s(&target.join("sub"))]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.elapsed < Duration::from_secs(3), "took {:?}", o.elapsed);
    t.assert_no_leftovers();
}

#[test]
fn a_second_run_without_force_leaves_the_first_intact() {
    let t = Scratch::new("second");
    let first = t.file("first.toml", SHORT);
    let second = t.file("second.toml", SHORT_2);
    let out = t.join("out");
    assert_eq!(flexarm(&["run", s(&first), "--out", s(&out)]).code, Some(0));
    let csv = read(&out.join("trajectory.csv"));
    let summary = read(&out.join("summary.json"));
    let o = flexarm(&["run", s(&second), "--out", s(&out)]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains("--force") && o.stderr.contains(s(&out)),
        "{}",
        o.stderr
    );
    assert_eq!(
        names(&out),
        ["scenario.toml", "summary.json", "trajectory.csv"]
    );
    assert_eq!(read(&out.join("trajectory.csv")), csv);
    assert_eq!(read(&out.join("summary.json")), summary);
    t.assert_no_leftovers();
}

#[test]
fn force_replaces_the_directory_whole() {
    let t = Scratch::new("force");
    let first = t.file("first.toml", SHORT);
    let second = t.file("second.toml", SHORT_2);
    let out = t.join("out");
    let reference = t.join("reference");
    assert_eq!(flexarm(&["run", s(&first), "--out", s(&out)]).code, Some(0));
    std::fs::write(out.join("stale.txt"), "from before").unwrap();
    assert_eq!(
        flexarm(&["run", s(&second), "--out", s(&reference)]).code,
        Some(0)
    );
    let o = flexarm(&["run", s(&second), "--out", s(&out), "--force"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(
        names(&out),
        ["scenario.toml", "summary.json", "trajectory.csv"]
    );
    for f in ["scenario.toml", "summary.json", "trajectory.csv"] {
        assert_eq!(read(&out.join(f)), read(&reference.join(f)), "{f}");
    }
    // --force into a missing or empty directory is an ordinary run.
    let empty = t.join("empty");
    std::fs::create_dir(&empty).unwrap();
    assert_eq!(
        flexarm(&["run", s(&first), "--out", s(&empty), "--force"]).code,
        Some(0)
    );
    assert_eq!(
        names(&empty),
        ["scenario.toml", "summary.json", "trajectory.csv"]
    );
    t.assert_no_leftovers();
}

#[test]
fn a_directory_in_place_of_summary_json() {
    let t = Scratch::new("summary-dir");
    let scenario = t.file("s.toml", SHORT);
    let out = t.join("out");
    std::fs::create_dir_all(out.join("summary.json").join("inner")).unwrap();
    // Without --force the directory is not empty: refused, untouched.
    let o = flexarm(&["run", s(&scenario), "--out", s(&out)]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(out.join("summary.json/inner").is_dir());
    // With --force the result is one consistent run.
    let o = flexarm(&["run", s(&scenario), "--out", s(&out), "--force"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(
        names(&out),
        ["scenario.toml", "summary.json", "trajectory.csv"]
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&read(&out.join("summary.json"))).unwrap();
    let rows = String::from_utf8(read(&out.join("trajectory.csv")))
        .unwrap()
        .lines()
        .count() as u64;
    assert_eq!(summary["samples"].as_u64(), Some(rows - 1));
    t.assert_no_leftovers();
}

#[test]
fn sweep_refuses_a_non_empty_directory_unless_forced() {
    let t = Scratch::new("sweep-force");
    let file = t.file(
        "sweep.toml",
        &format!("{SWEEP_HEAD}from = 0.5\nto = 1.0\ncount = 2\n"),
    );
    let out = t.join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "mine").unwrap();
    let o = flexarm(&["sweep", s(&file), "--out", s(&out)]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.stderr.contains("--force"), "{}", o.stderr);
    assert_eq!(names(&out), ["keep.txt"]);
    let o = flexarm(&["sweep", s(&file), "--out", s(&out), "--force"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(names(&out), ["sweep.csv", "sweep.svg"]);
    t.assert_no_leftovers();
}

#[test]
fn the_current_directory_is_never_replaced() {
    let t = Scratch::new("cwd");
    let scenario = t.file("s.toml", SHORT);
    let o = Command::new(BIN)
        .current_dir(ROOT)
        .args(["run", s(&scenario), "--out", ".", "--force"])
        .current_dir(&t.0)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(names(&t.0), ["s.toml"]);
}

/// Waits for `child` to exit, killing it after `limit`.
fn wait_with_limit(child: &mut std::process::Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Starts `flexarm ARGS`, waits until its temporary directory exists in `scratch` and one more
/// second, sends `signal` and returns the exit status and stderr.
fn interrupt(args: &[&str], scratch: &Path, signal: &str) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(BIN)
        .current_dir(ROOT)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !names(scratch).iter().any(|n| n.contains(".tmp-")) {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no temporary directory appeared"
        );
        assert!(child.try_wait().unwrap().is_none(), "exited too early");
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(1000));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the long run finished within a second: make it longer"
    );
    let kill = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = wait_with_limit(&mut child, Duration::from_secs(30));
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    (status, err)
}

#[test]
fn sigterm_sigint_sighup_remove_the_temporary_directory_and_exit_130() {
    let t = Scratch::new("sigterm");
    let long = t.file("long.toml", LONG);
    let sweep = t.file(
        "sweep.toml",
        &format!("{LONG}[sweep]\nparameter = \"kp\"\nfrom = 1000\nto = 2000\ncount = 2\n"),
    );
    let out = t.join("out");
    for (cmd, input, signal) in [
        ("run", &long, "TERM"),
        ("run", &long, "INT"),
        ("run", &long, "HUP"),
        ("sweep", &sweep, "TERM"),
    ] {
        let (status, err) = interrupt(&[cmd, s(input), "--out", s(&out)], &t.0, signal);
        assert_eq!(
            status.code(),
            Some(130),
            "{cmd} SIG{signal}: {status:?} {err}"
        );
        assert!(err.contains("interrupted"), "{err}");
        assert!(
            !out.exists(),
            "{cmd} SIG{signal}: the output directory was created"
        );
        t.assert_no_leftovers();
    }
}

#[test]
fn an_interrupted_forced_run_leaves_the_previous_output_intact() {
    let t = Scratch::new("sigterm-force");
    let short = t.file("short.toml", SHORT);
    let long = t.file("long.toml", LONG);
    let out = t.join("out");
    assert_eq!(flexarm(&["run", s(&short), "--out", s(&out)]).code, Some(0));
    let csv = read(&out.join("trajectory.csv"));
    let summary = read(&out.join("summary.json"));
    let (status, err) = interrupt(
        &["run", s(&long), "--out", s(&out), "--force"],
        &t.0,
        "TERM",
    );
    assert_eq!(status.code(), Some(130), "{status:?} {err}");
    assert_eq!(
        names(&out),
        ["scenario.toml", "summary.json", "trajectory.csv"]
    );
    assert_eq!(read(&out.join("trajectory.csv")), csv);
    assert_eq!(read(&out.join("summary.json")), summary);
    t.assert_no_leftovers();
}

#[test]
fn paper_twice_into_the_same_directory() {
    let t = Scratch::new("paper");
    let out = t.join("paper-output");
    let o = flexarm(&["paper", "--out", s(&out)]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // Every figure, the report and its numbers.
    crate::cli::check_paper_output(&out, &o.stdout, &o.stderr);
    let first = names(&out);
    assert!(first.contains(&"REPORT.md".to_string()), "{first:?}");
    std::fs::write(out.join("stale.txt"), "from before").unwrap();
    let o = flexarm(&["paper", "--out", s(&out)]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // Replaced whole: the same files, and nothing else.
    assert_eq!(names(&out), first);
    assert!(out.join("runs/point_inversion_2p0/summary.json").is_file());
    t.assert_no_leftovers();
}

/// A run directory of a short run (its trajectory.csv is a record for `identify`/`record`).
fn short_run(t: &Scratch) -> PathBuf {
    let scenario = t.file("short.toml", SHORT);
    let dir = t.join("short-run");
    let o = flexarm(&["run", s(&scenario), "--out", s(&dir)]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    dir
}

/// The arguments before the flag under test, for each command with numeric flags (`REC` is a
/// record, `OUT` a fresh output path, `SWEEP` a sweep file).
const NUMERIC_FLAGS: &[(&[&str], &str)] = &[
    (&["modes"], "--modes"),
    (&["sweep", "SWEEP", "--out", "OUT"], "--threads"),
    (&["sweep", "SWEEP", "--out", "OUT"], "--shard"),
    (&["stability"], "--eta"),
    (&["stability"], "--sample-time"),
    (&["zeros"], "--eta"),
    (&["zeros", "--eta", "1"], "--modes"),
    (&["zeros", "--eta", "1"], "--max-frequency"),
    (&["zeros", "--eta", "1"], "--kelvin-voigt"),
    (&["bode", "--out", "OUT"], "--eta"),
    (&["bode", "--eta", "1", "--out", "OUT"], "--modes"),
    (&["bode", "--eta", "1", "--out", "OUT"], "--kelvin-voigt"),
    (&["bode", "--eta", "1", "--out", "OUT"], "--min-frequency"),
    (&["bode", "--eta", "1", "--out", "OUT"], "--max-frequency"),
    (&["bode", "--eta", "1", "--out", "OUT"], "--points"),
    (
        &["identify", "REC", "--fit", "payload_mass"],
        "--noise-theta",
    ),
    (&["identify", "REC", "--fit", "payload_mass"], "--noise-tip"),
    (&["identify", "REC", "--fit", "payload_mass"], "--substeps"),
    (&["identify", "REC", "--fit", "payload_mass"], "--starts"),
    (&["record", "REC", "--out", "OUT"], "--noise"),
    (&["record", "REC", "--out", "OUT"], "--seed"),
];

/// The flags that take a value that is not a number.
const OTHER_VALUE_FLAGS: &[&str] = &["--arm", "--out", "--fit", "--wrt"];

#[test]
fn negative_numbers_reach_the_validator_of_every_numeric_flag() {
    let t = Scratch::new("negative-flags");
    let record = short_run(&t).join("trajectory.csv");
    let sweep = t.file(
        "sweep.toml",
        "[controller]\nkind = \"pd\"\n[simulation]\nduration = 0.01\n[sweep]\nparameter = \"kp\"\nfrom = 100\nto = 200\ncount = 2\n",
    );
    for (before, flag) in NUMERIC_FLAGS {
        for value in ["-1", "-2.5", "-1e-3", "-inf"] {
            let out = t.join("out");
            let mut args: Vec<String> = before
                .iter()
                .map(|a| match *a {
                    "REC" => s(&record).to_string(),
                    "OUT" => s(&out).to_string(),
                    "SWEEP" => s(&sweep).to_string(),
                    a => a.to_string(),
                })
                .collect();
            args.extend([flag.to_string(), value.to_string()]);
            let argv: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = flexarm(&argv);
            assert_no_panic(&o);
            assert!(
                matches!(o.code, Some(1 | 2)),
                "{argv:?}: exit {:?}: {}",
                o.code,
                o.stderr
            );
            assert!(
                !o.stderr.contains("unexpected argument"),
                "{argv:?}: the value was taken for a flag: {}",
                o.stderr
            );
            assert!(o.stderr.contains(flag), "{argv:?}: {}", o.stderr);
            // The value as given, or as the validator prints the number.
            let printed = value
                .parse::<f64>()
                .map(|v| v.to_string())
                .unwrap_or_default();
            assert!(
                o.stderr.contains(value) || o.stderr.contains(&printed),
                "{argv:?}: the message does not show the value: {}",
                o.stderr
            );
        }
    }
    // The table above is every option that takes a value: a new numeric flag must join it.
    let commands = [
        "modes",
        "paper",
        "compare",
        "plot",
        "run",
        "animate",
        "sweep",
        "stability",
        "zeros",
        "identify",
        "record",
        "sensitivity",
        "bode",
    ];
    for command in commands {
        let help = flexarm(&[command, "--help"]).stdout;
        for word in help.split_whitespace().filter(|w| w.starts_with("--")) {
            let flag = word.trim_end_matches(|c: char| !c.is_ascii_alphanumeric());
            let takes_value = help.contains(&format!("{flag} <"));
            if takes_value && !OTHER_VALUE_FLAGS.contains(&flag) {
                assert!(
                    NUMERIC_FLAGS
                        .iter()
                        .any(|(b, f)| *f == flag && b[0] == command),
                    "`flexarm {command} {flag}` takes a value but is not in NUMERIC_FLAGS"
                );
            }
        }
    }
}

#[test]
fn files_that_are_not_regular_files_are_refused_at_once() {
    let t = Scratch::new("not-files");
    let run = short_run(&t);
    let fifo = t.join("fifo");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let dir = t.join("a-directory");
    std::fs::create_dir_all(&dir).unwrap();
    for path in [Path::new("/dev/zero"), fifo.as_path(), dir.as_path()] {
        let p = s(path);
        let out = s(&t.join("out")).to_string();
        for args in [
            vec!["run", p, "--out", &out],
            vec!["sweep", p, "--out", &out],
            vec!["modes", "--arm", p],
            vec!["stability", "--arm", p],
            vec!["compare", "--arm", p, "--out", &out],
            vec!["identify", p, "--fit", "payload_mass"],
            vec!["record", p, "--out", &out],
            vec!["sensitivity", p, "--wrt", "payload_mass"],
        ] {
            let o = flexarm(&args);
            assert_no_panic(&o);
            assert_eq!(o.code, Some(1), "{args:?}: {}", o.stderr);
            assert!(o.stderr.contains(p), "{args:?}: {}", o.stderr);
            assert!(
                o.stderr.contains("not a regular file"),
                "{args:?}: {}",
                o.stderr
            );
            assert!(
                o.elapsed < Duration::from_secs(10),
                "{args:?}: {:?}",
                o.elapsed
            );
        }
    }
    // A run directory whose trajectory.csv or scenario.toml is not a file, for plot/animate.
    for (name, target) in [
        ("trajectory.csv", "/dev/zero"),
        ("scenario.toml", "/dev/zero"),
    ] {
        let damaged = t.join(&format!("damaged-{name}"));
        std::fs::create_dir_all(&damaged).unwrap();
        for f in ["trajectory.csv", "scenario.toml", "summary.json"] {
            if f != name {
                std::fs::copy(run.join(f), damaged.join(f)).unwrap();
            }
        }
        std::os::unix::fs::symlink(target, damaged.join(name)).unwrap();
        for cmd in ["plot", "animate"] {
            if cmd == "plot" && name == "scenario.toml" {
                continue;
            }
            let o = flexarm(&[cmd, s(&damaged)]);
            assert_no_panic(&o);
            assert_eq!(o.code, Some(1), "{cmd} {name}: {}", o.stderr);
            assert!(o.stderr.contains(name), "{cmd}: {}", o.stderr);
            assert!(o.stderr.contains("not a regular file"), "{}", o.stderr);
        }
    }
    // /dev/null is an empty file: an empty scenario is the paper's default set-up.
    let o = flexarm(&["run", "/dev/null", "--out", s(&t.join("from-dev-null"))]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

#[test]
fn plot_and_animate_refuse_a_trajectory_without_rows() {
    let t = Scratch::new("no-rows");
    let run = short_run(&t);
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    std::fs::write(run.join("trajectory.csv"), format!("{header}\n")).unwrap();
    for cmd in ["plot", "animate"] {
        let o = flexarm(&[cmd, s(&run)]);
        assert_no_panic(&o);
        assert_eq!(o.code, Some(1), "{cmd}: {}", o.stderr);
        assert!(o.stderr.contains("trajectory.csv"), "{cmd}: {}", o.stderr);
        assert!(o.stderr.contains("no rows"), "{cmd}: {}", o.stderr);
    }
    assert!(!run.join("joint_error.svg").exists() && !run.join("animation.html").exists());
}

#[test]
fn plot_refuses_data_no_run_writes() {
    let t = Scratch::new("plot-bad-data");
    let run = short_run(&t);
    let csv = std::fs::read_to_string(run.join("trajectory.csv")).unwrap();
    let lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let header = lines[0].clone();
    let theta = header.split(',').position(|c| c == "theta").unwrap();
    let set = |line: &str, col: usize, v: &str| {
        let mut f: Vec<&str> = line.split(',').collect();
        f[col] = v;
        f.join(",")
    };
    // (what is changed, the CSV, what the message must say)
    let mut cases: Vec<(&str, String, &str)> = Vec::new();
    for bad in ["NaN", "inf", "-inf"] {
        let mut l = lines.clone();
        l[3] = set(&l[3], theta, bad);
        cases.push((bad, l.join("\n"), "line 4, column `theta`"));
    }
    // Finite, but the joint error in degrees overflows to -inf, or beyond what plotters can
    // lay out an axis for (its tick search did not end near 1e308).
    for bad in ["-1e308", "1e301"] {
        let mut l = lines.clone();
        l[3] = set(&l[3], theta, bad);
        cases.push((
            bad,
            l.join("\n"),
            "joint_error.svg: the series `joint error` has the y value",
        ));
    }
    // A chain's column beside the one-link columns: both would write joint_error.svg.
    let mut l: Vec<String> = lines.iter().map(|r| format!("{r},0")).collect();
    l[0] = format!("{header},theta_1");
    cases.push((
        "mixed columns",
        l.join("\n"),
        "of a chain's run (`theta_1`) and of a one-link run (`theta`)",
    ));
    let mut l = lines.clone();
    l[3] = set(&l[3], 0, "0");
    cases.push(("t backwards", l.join("\n"), "does not increase"));
    let mut l = lines.clone();
    l[0] = header.replacen("theta", "t", 1);
    cases.push(("duplicate column", l.join("\n"), "appears twice"));
    cases.push((
        "no drawable column",
        "t,speed\n0,1\n0.001,2\n".to_string(),
        "none of the columns",
    ));
    for (what, text, needle) in cases {
        std::fs::write(run.join("trajectory.csv"), &text).unwrap();
        let o = flexarm(&["plot", s(&run)]);
        assert_no_panic(&o);
        assert_eq!(o.code, Some(1), "{what}: {}", o.stderr);
        assert!(
            o.stderr.contains("trajectory.csv") && o.stderr.contains(needle),
            "{what}: {}",
            o.stderr
        );
        assert!(!run.join("joint_error.svg").exists(), "{what}");
    }
}

/// Shards of `text` (a sweep file) into `t/<tag>-1` … `t/<tag>-n`.
fn shards(t: &Scratch, tag: &str, text: &str, n: usize) -> Vec<PathBuf> {
    let file = t.file(&format!("{tag}.toml"), text);
    (1..=n)
        .map(|i| {
            let d = t.join(&format!("{tag}-{i}"));
            let o = flexarm(&[
                "sweep",
                s(&file),
                "--shard",
                &format!("{i}/{n}"),
                "--out",
                s(&d),
                "--threads",
                "1",
            ]);
            assert_eq!(o.code, Some(0), "{}", o.stderr);
            d
        })
        .collect()
}

#[test]
fn sweep_merge_refuses_shards_of_different_sweeps() {
    let t = Scratch::new("merge-mixed");
    let base = "[controller]\nkind = \"pd\"\n[simulation]\nduration = 0.01\n[sweep]\nparameter = \"kp\"\nfrom = 100\nto = 2500\ncount = 4\n";
    let a = shards(&t, "a", base, 2);
    // The same sweep written differently (comments, layout, a default spelled out) merges.
    let same = shards(
        &t,
        "same",
        &format!(
            "# the same sweep\n{}\n[trajectory]\nkind = \"cycloidal\"\n",
            base.replace(" = ", "=")
        ),
        2,
    );
    let merged = t.join("merged");
    let o = flexarm(&["sweep", "merge", s(&a[0]), s(&same[1]), "--out", s(&merged)]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let other_range = shards(&t, "range", &base.replace("to = 2500", "to = 2000"), 2);
    let other_base = shards(
        &t,
        "base",
        &base.replace("duration = 0.01", "duration = 0.02"),
        2,
    );
    let other_count = shards(&t, "count", base, 4);
    let other_metric = shards(
        &t,
        "metric",
        &format!("{base}metric = \"max_abs_torque\"\n"),
        2,
    );
    for (other, what) in [
        (&other_range[1], "from 100 to 2000"),
        (&other_base[1], "base scenarios"),
        (&other_count[1], "2 shards and 4"),
        (&other_metric[1], "metric"),
    ] {
        let out = t.join("mixed");
        let o = flexarm(&["sweep", "merge", s(&a[0]), s(other), "--out", s(&out)]);
        assert_no_panic(&o);
        assert_eq!(o.code, Some(1), "{what}: {}", o.stderr);
        assert!(
            o.stderr.contains(s(&a[0])) && o.stderr.contains(s(other)),
            "{}",
            o.stderr
        );
        assert!(o.stderr.contains(what), "{what}: {}", o.stderr);
        assert!(!out.exists(), "a refused merge wrote {}", out.display());
    }
    // A shard.json edited by hand, and a row edited in sweep.csv, are refused too.
    let meta = a[1].join("shard.json");
    let text = std::fs::read_to_string(&meta).unwrap();
    std::fs::write(&meta, text.replace("\"rows\": 4", "\"rows\": 5")).unwrap();
    let o = flexarm(&[
        "sweep",
        "merge",
        s(&a[0]),
        s(&a[1]),
        "--out",
        s(&t.join("m2")),
    ]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(
        o.stderr.contains("shard.json") && o.stderr.contains("edited"),
        "{}",
        o.stderr
    );
    std::fs::write(&meta, text).unwrap();
    let csv_path = a[1].join("sweep.csv");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let edited: String = csv
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 1 {
                let mut f: Vec<&str> = l.split(',').collect();
                f[1] = "123";
                f.join(",") + "\n"
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(&csv_path, edited).unwrap();
    let o = flexarm(&[
        "sweep",
        "merge",
        s(&a[0]),
        s(&a[1]),
        "--out",
        s(&t.join("m3")),
    ]);
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    assert!(o.stderr.contains("parameter values"), "{}", o.stderr);
}

/// `--force` replaces the output directory whole: one that holds an input of the command is
/// refused, naming it, and the input stays (`run d/s.toml --out d --force` deleted `s.toml`).
#[test]
fn an_output_directory_holding_an_input_is_refused() {
    let t = Scratch::new("holds-input");
    let d = t.join("d");
    std::fs::create_dir_all(d.join("inner")).unwrap();
    let scenario = d.join("inner").join("s.toml");
    std::fs::write(&scenario, SHORT).unwrap();
    let sweep = d.join("sweep.toml");
    std::fs::write(
        &sweep,
        format!("{SHORT}[controller]\nkind = \"pd\"\n[sweep]\nparameter = \"kp\"\nfrom = 100.0\nto = 200.0\ncount = 2\n"),
    )
    .unwrap();
    let dir = d.to_str().unwrap();
    for args in [
        vec!["run", scenario.to_str().unwrap(), "--out", dir, "--force"],
        vec!["sweep", sweep.to_str().unwrap(), "--out", dir, "--force"],
    ] {
        let out = flexarm(&args);
        assert_eq!(out.code, Some(1), "{args:?}: {}", out.stderr);
        assert!(
            out.stderr.contains("an input of this command"),
            "{}",
            out.stderr
        );
    }
    assert!(scenario.exists() && sweep.exists());
    // Beside the input, not around it, is fine.
    let out = flexarm(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        t.join("o").to_str().unwrap(),
    ]);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
}
