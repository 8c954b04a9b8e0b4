//! The animation page in a real browser (headless Chromium): it loads without a JavaScript
//! error, and screenshots at two times differ where the link is. Skipped, with a message, when
//! no `chromium` is on PATH (`.ci/run` installs it from the distribution's packages); run
//! locally with `apt-get install chromium` and `cargo test -p flexarm-cli --test cli browser`.

use crate::common::{run_scenario, scratch, two_link_text};
use std::path::Path;
use std::process::Command;

fn chromium() -> Option<String> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .map(str::to_string)
}

fn headless(browser: &str, args: &[&str]) -> Vec<u8> {
    let out = Command::new(browser)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
        ])
        .args(args)
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// RGBA pixels of a PNG.
fn pixels(path: &Path) -> (usize, usize, Vec<[u8; 4]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let px = buf[..info.buffer_size()]
        .chunks(channels)
        .map(|c| match channels {
            4 => [c[0], c[1], c[2], c[3]],
            3 => [c[0], c[1], c[2], 255],
            _ => [c[0], c[0], c[0], 255],
        })
        .collect();
    (info.width as usize, info.height as usize, px)
}

/// The link is drawn in #1f77b4.
fn is_link(p: [u8; 4]) -> bool {
    (p[0] as i32 - 31).abs() < 30
        && (p[1] as i32 - 119).abs() < 30
        && (p[2] as i32 - 180).abs() < 30
}

#[test]
fn animation_page_renders_in_headless_chromium() {
    check_page(
        "browser",
        "[simulation]\nduration = 2.0\nsolver = \"rk4\"\n",
    );
}

#[test]
fn a_chains_animation_page_renders_in_headless_chromium() {
    let two_link = two_link_text().replace("duration = 4.0", "duration = 2.0");
    check_page("browser-chain", &two_link);
}

/// Runs `scenario` with --animate and checks its page in the browser: no JavaScript error, and
/// the links move between t = 0.4 s and 1.6 s.
fn check_page(name: &str, scenario: &str) {
    let Some(browser) = chromium() else {
        eprintln!(
            "SKIPPED: no chromium on PATH (.ci/run installs it; locally: apt-get install chromium)"
        );
        return;
    };
    let root = scratch(name);
    let run = run_scenario(&root, scenario, &["--animate"]);
    let page = format!("file://{}", run.join("animation.html").display());
    // No JavaScript error: the page sets its title when it is ready, window.onerror otherwise.
    let dom = String::from_utf8(headless(
        &browser,
        &[
            "--virtual-time-budget=2000",
            "--dump-dom",
            &format!("{page}#t=1.0"),
        ],
    ))
    .unwrap();
    assert!(
        dom.contains("<title>flexarm animation ready</title>"),
        "{}",
        &dom[..dom.len().min(400)]
    );
    let shot = |t: &str, name: &str| {
        let file = root.join(name);
        headless(
            &browser,
            &[
                "--window-size=700,760",
                &format!("--screenshot={}", file.display()),
                &format!("{page}#t={t}"),
            ],
        );
        pixels(&file)
    };
    let (w, h, a) = shot("0.4", "a.png");
    let (w2, h2, b) = shot("1.6", "b.png");
    assert_eq!((w, h), (w2, h2));
    let link = |v: &[[u8; 4]]| {
        v.iter()
            .enumerate()
            .filter(|&(_, &p)| is_link(p))
            .map(|(i, _)| i)
            .collect::<std::collections::HashSet<usize>>()
    };
    let (la, lb) = (link(&a), link(&b));
    assert!(
        la.len() > 500 && lb.len() > 500,
        "link pixels {} and {}",
        la.len(),
        lb.len()
    );
    // The link moved: most of its pixels at one time are not link pixels at the other.
    let moved = la.symmetric_difference(&lb).count();
    eprintln!("link pixels {} and {}, {moved} differ", la.len(), lb.len());
    assert!(moved > la.len().min(lb.len()), "{moved}");
}
