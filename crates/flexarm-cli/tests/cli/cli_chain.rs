//! `flexarm modes --arm CHAIN.toml`: each link's clamped-mass problem and the linearized chain's
//! frequencies, against the exact beam of `flexarm zeros --exact`, the one-link `[arm]` files
//! and loads computed by hand; input errors naming the key.

use crate::common::{flexarm, scratch};
use serde_json::Value;

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = flexarm(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("one JSON object")
}

#[test]
fn the_two_link_benchmarks_links_carry_everything_beyond_them() {
    let v = json(&["modes", "--arm", "scenarios/two_link.toml", "--json"]);
    let links = v["links"].as_array().unwrap();
    assert_eq!(links.len(), 2);
    // Link 1 carries the elbow hub (1 kg, 0.1 kg m²), link 2 (0.1 kg; 0.2·0.5³/3 about the
    // elbow) and the payload (0.1 kg at 0.5 m; 0.0005 kg m²).
    let m1 = links[0]["tip_mass"].as_f64().unwrap();
    let j1 = links[0]["tip_inertia"].as_f64().unwrap();
    assert!((m1 - 1.2).abs() < 1e-12, "{m1}");
    assert!(
        (j1 - (0.1 + 0.2 * 0.125 / 3.0 + 0.1 * 0.25 + 0.0005)).abs() < 1e-12,
        "{j1}"
    );
    // Each link's problem is the one-link arm's with that load: the `[arm]` file's modes.
    let root = scratch("chain-modes");
    for (i, (m, j)) in [(m1, j1), (0.1, 0.0005)].into_iter().enumerate() {
        let arm = root.join(format!("link{i}.toml"));
        std::fs::write(
            &arm,
            format!("[arm]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\npayload_mass = {m:e}\npayload_inertia = {j:e}\n"),
        )
        .unwrap();
        let one = json(&["modes", "--arm", arm.to_str().unwrap(), "--json"]);
        assert_eq!(floats(&one["beta"]), floats(&links[i]["beta"]));
        assert_eq!(
            floats(&one["frequency_hz"]),
            floats(&links[i]["frequencies_hz"])
        );
    }
    let chain = &v["chain"];
    assert_eq!(floats(&chain["theta"]), vec![0.0, 0.0]);
    let (locked, free) = (
        floats(&chain["locked_frequencies_hz"]),
        floats(&chain["free_frequencies_hz"]),
    );
    assert_eq!((locked.len(), free.len()), (4, 4));
    // Interlacing of a constrained system: freeing the two joints (two constraints) moves the
    // k-th frequency up, but not beyond the locked (k + 2)-th.
    for k in 0..4 {
        assert!(free[k] >= locked[k], "free {free:?} locked {locked:?}");
        if k + 2 < 4 {
            assert!(
                free[k] <= locked[k + 2] * (1.0 + 1e-12),
                "free {free:?} locked {locked:?}"
            );
        }
    }
    // The human-readable table prints the same numbers.
    let (code, out, _) = flexarm(&["modes", "--arm", "scenarios/two_link.toml"]);
    assert_eq!(code, 0);
    assert!(
        out.contains(&format!("{:.6}", locked[0])) && out.contains(&format!("{:.6}", free[3])),
        "{out}"
    );
}

#[test]
fn a_one_link_chain_converges_to_the_exact_beams_poles_and_zeros() {
    // The torque-free frequencies of a one-link chain are the poles of the hub torque → θ
    // transfer function of the exact beam, and the locked ones its zeros (the clamped beam).
    let root = scratch("chain-exact");
    let arm = root.join("arm.toml");
    std::fs::write(&arm, "[arm]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\npayload_mass = 0.1\npayload_inertia = 0.0005\nhub_inertia = 0.1\n").unwrap();
    let chain = root.join("chain.toml");
    std::fs::write(&chain, "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\nhub_inertia = 0.1\n[payload]\nmass = 0.1\ninertia = 0.0005\n").unwrap();
    let exact = json(&[
        "zeros",
        "--arm",
        arm.to_str().unwrap(),
        "--eta",
        "0",
        "--exact",
        "--max-frequency",
        "300",
        "--json",
    ]);
    let positive = |key: &str| -> Vec<f64> {
        exact[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[1].as_f64().unwrap() / (2.0 * std::f64::consts::PI))
            .filter(|&f| f > 1e-9)
            .collect()
    };
    let (poles, zeros) = (positive("poles"), positive("zeros"));
    assert_eq!((poles.len(), zeros.len()), (3, 3), "{exact}");
    let c = json(&[
        "modes",
        "--arm",
        chain.to_str().unwrap(),
        "--modes",
        "10",
        "--json",
    ]);
    let locked = floats(&c["chain"]["locked_frequencies_hz"]);
    let free = floats(&c["chain"]["free_frequencies_hz"]);
    // The clamped problem's modes are exact (the link's own eigenfunctions); the pinned beam
    // in ten clamped-mass modes is a Rayleigh–Ritz approximation, measured within 4e-12 of the
    // exact poles for the first three (its deformation relative to the hub frame is clamped at
    // the base, so the basis fits it closely).
    for (a, b) in locked.iter().zip(&zeros) {
        assert!((a / b - 1.0).abs() < 1e-9, "locked {a} vs exact zero {b}");
    }
    for (a, b) in free.iter().zip(&poles) {
        assert!(
            a / b - 1.0 > -1e-9 && a / b - 1.0 < 1e-4,
            "free {a} vs exact pole {b}"
        );
    }
}

#[test]
fn bad_chain_files_name_the_key() {
    let link = "[[link]]\nlength = 0.5\nmass_per_length = 0.2\nflexural_rigidity = 1.0\n";
    let cases: Vec<(String, &[&str])> = vec![
        (
            format!("{link}hub_mass = 1.0\n"),
            &["link[0].hub_mass", "fixed base"],
        ),
        (
            format!("{link}{link}flexural_rigidity2 = 3\n"),
            &["flexural_rigidity2"],
        ),
        (
            link.replace("0.2", "-0.2"),
            &["link[0].mass_per_length", "-0.2"],
        ),
        (format!("{link}modes = 51\n"), &["link[0].modes", "51"]),
        (
            format!("{link}mode_basis = \"free\"\n"),
            &["link[0].mode_basis", "free"],
        ),
        (
            format!("{link}[payload]\nmass = -1.0\n"),
            &["payload.mass", "-1"],
        ),
        (
            format!("{link}[initial]\ntheta = [0.0, 1.0]\n"),
            &["initial.theta", "one entry per link"],
        ),
        (
            format!("{link}[trajectory]\nstart_deg = [inf]\n"),
            &["trajectory.start_deg"],
        ),
        (format!("gravity = nan\n{link}"), &["gravity", "NaN"]),
        (
            format!("{link}[controller]\nkind = \"pd\"\n"),
            &["controller"],
        ),
        ("link = []\n".to_string(), &["link", "at least one"]),
    ];
    let root = scratch("chain-bad");
    for (i, (body, needles)) in cases.iter().enumerate() {
        let file = root.join(format!("bad{i}.toml"));
        std::fs::write(&file, body).unwrap();
        let (code, out, err) = flexarm(&["modes", "--arm", file.to_str().unwrap()]);
        assert_eq!(code, 1, "accepted or wrong code:\n{body}\n{err}");
        assert!(out.is_empty(), "printed output for a bad file: {out}");
        for n in *needles {
            assert!(
                err.contains(n),
                "error for\n{body}\ndoes not name `{n}`: {err}"
            );
        }
        assert!(
            err.contains(file.to_str().unwrap()),
            "names the file: {err}"
        );
    }
}
