//! `report.html` renders in a real browser: headless Chromium (Debian's `chromium`, which
//! `.ci/setup` installs) loads a run's page under its own Content-Security-Policy with no
//! console error, and every figure decodes at the size of its PNG. The same probe is shown
//! to catch a page that breaks the policy and a figure that does not decode.

use std::path::{Path, PathBuf};
use std::process::Command;

fn cfbs(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cfbs")).args(args).output().expect("run cfbs")
}

/// Debian's Chromium (or `CFBS_CHROMIUM`).
fn chromium() -> PathBuf {
    let path = std::env::var_os("CFBS_CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from);
    assert!(
        path.is_file(),
        "{} not found: the browser test needs headless Chromium (`bash .ci/setup` installs Debian's chromium)",
        path.display()
    );
    path
}

/// What Chromium made of `page`: the DOM after load and its console messages.
fn render(page: &Path, profile: &Path) -> (String, Vec<String>) {
    let out = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    assert!(out.status.success(), "chromium: {}", String::from_utf8_lossy(&out.stderr));
    let console = String::from_utf8_lossy(&out.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (String::from_utf8_lossy(&out.stdout).into_owned(), console)
}

/// The probe: the page with a script (allowed by a nonce, the rest of its policy kept) that
/// writes, once the page has loaded, how many of its images decoded and their sizes.
fn probed(html: &str) -> String {
    const SCRIPT: &str = "<script nonce=\"probe\">window.addEventListener('load', () => { \
        const i = [...document.images]; \
        document.body.setAttribute('data-probe', i.filter(x => x.complete && x.naturalWidth > 0).length + '/' + i.length + ' ' + \
        i.map(x => x.naturalWidth + 'x' + x.naturalHeight).join(',')); });</script>";
    let policy = "default-src 'none'; img-src data:; style-src 'unsafe-inline'";
    assert!(html.contains(policy), "the page's policy");
    html.replacen(policy, &format!("{policy}; script-src 'nonce-probe'"), 1)
        .replacen("</body>", &format!("{SCRIPT}</body>"), 1)
}

/// `(decoded, images, sizes)` from the probe's attribute.
fn probe_result(dom: &str) -> (usize, usize, Vec<(u32, u32)>) {
    let at = dom.find("data-probe=\"").expect("the probe ran") + "data-probe=\"".len();
    let text = &dom[at..at + dom[at..].find('"').unwrap()];
    let (counts, sizes) = text.split_once(' ').unwrap_or((text, ""));
    let (decoded, images) = counts.split_once('/').unwrap();
    let sizes = sizes
        .split(',')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let (w, h) = s.split_once('x').unwrap();
            (w.parse().unwrap(), h.parse().unwrap())
        })
        .collect();
    (decoded.parse().unwrap(), images.parse().unwrap(), sizes)
}

/// Width and height from a PNG's header.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn the_html_report_renders_in_headless_chromium_with_its_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let run = cfbs(&["run", "scenarios/second_order_paper.toml", "--out", out.to_str().unwrap()]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    let figures: Vec<String> = report["files"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f.as_str())
        .filter(|f| f.ends_with(".png"))
        .map(str::to_string)
        .collect();
    assert_eq!(figures.len(), 3, "{figures:?}");
    assert!(report["files"].as_array().unwrap().iter().any(|f| f == "report.html"));

    // the page as written: no console message (no policy violation, nothing missing), the
    // verdict and every check in it, each figure embedded
    let (dom, console) = render(&out.join("report.html"), &dir.path().join("profile"));
    assert!(console.is_empty(), "console: {console:#?}");
    assert!(dom.contains("all checks passed"), "{dom}");
    for check in report["checks"].as_array().unwrap() {
        assert!(dom.contains(check["name"].as_str().unwrap()));
    }
    assert_eq!(dom.matches("<img src=\"data:image/png;base64,").count(), figures.len());

    // every figure decodes at its PNG's size
    let probe = dir.path().join("probe.html");
    std::fs::write(&probe, probed(&html)).unwrap();
    let (dom, console) = render(&probe, &dir.path().join("profile"));
    assert!(console.is_empty(), "console: {console:#?}");
    let (decoded, images, sizes) = probe_result(&dom);
    assert_eq!((decoded, images), (figures.len(), figures.len()), "{dom}");
    let expected: Vec<(u32, u32)> = figures.iter().map(|f| png_size(&std::fs::read(out.join(f)).unwrap())).collect();
    assert_eq!(sizes, expected);

    // the probe catches what it is for: an image from outside (the policy refuses it, and
    // the console says so) and a figure that does not decode
    let broken = html.replacen(
        "<body>",
        "<body><img src=\"https://127.0.0.1:9/x.png\"><img src=\"data:image/png;base64,AAAA\">",
        1,
    );
    let bad = dir.path().join("bad.html");
    std::fs::write(&bad, probed(&broken)).unwrap();
    let (dom, console) = render(&bad, &dir.path().join("profile"));
    assert!(
        console.iter().any(|l| l.contains("Content Security Policy")),
        "console: {console:#?}"
    );
    let (decoded, images, _) = probe_result(&dom);
    assert_eq!((decoded, images), (figures.len(), figures.len() + 2), "{dom}");
}
