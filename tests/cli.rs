//! The `cfbs` binary end to end: the paper's mission passes with exactly five switches and
//! readable figures; each fault makes its matching check fail (exit 1); bad input exits 2
//! with a message naming the problem, without a panic and without output files.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cfbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cfbs")).args(args).output().expect("run cfbs")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cfbs-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn report(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("report.json")).expect("report.json")).expect("valid JSON")
}

const PAPER: &str = "scenarios/second_order_paper.toml";

#[test]
fn paper_mission_passes_with_five_switches_and_figures() {
    let dir = out_dir("paper");
    let out = cfbs(&["run", PAPER, "--out", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
    let r = report(&dir);
    let checks = r["checks"].as_array().unwrap();
    assert!(checks.len() >= 7);
    for c in checks {
        assert_eq!(c["passed"], true, "{c}");
    }
    let switches = r["switches"].as_array().unwrap();
    assert_eq!(switches.len(), 5);
    for (k, s) in switches.iter().enumerate() {
        let t = s["t"].as_f64().unwrap();
        assert!((t - 10.0 * (k + 1) as f64).abs() < 1e-9, "switch {k} at {t}");
        assert!(s["v_at_start"].as_f64().unwrap() >= 0.0);
    }
    for f in ["fig2_1_states.png", "fig2_2_errors.png", "fig2_3_lyapunov.png"] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let info = dec.read_info().unwrap().info().clone();
        assert_eq!(info.width, 1000);
        assert!(info.height > 400);
    }
    let csv = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in ["t", "behavior", "x1", "x2", "x1c", "x2c", "x1c_o", "x2c_o", "u", "V_B1", "V_B2"] {
        assert!(header.split(',').any(|h| h == col), "trace.csv lacks {col}: {header}");
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(md.contains("all checks passed"));
}

#[test]
fn each_fault_fails_its_check() {
    for (fault, check) in [
        ("skip-filter-reset", "switching_nonincreasing"),
        ("drop-backstepping", "lyapunov_derivative"),
        ("zero-dwell", "no_zeno"),
    ] {
        let dir = out_dir(fault);
        let out = cfbs(&["run", PAPER, "--out", dir.to_str().unwrap(), "--fault", fault]);
        assert_eq!(out.status.code(), Some(1), "{fault}: {}", String::from_utf8_lossy(&out.stdout));
        let r = report(&dir);
        assert_eq!(r["passed"], false);
        assert_eq!(r["faults"][0], fault);
        let failed: Vec<&str> = r["checks"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["passed"] == false)
            .map(|c| c["name"].as_str().unwrap())
            .collect();
        assert!(failed.contains(&check), "{fault} failed {failed:?}, not {check}");
    }
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let text = std::fs::read_to_string(PAPER).unwrap();
    let cases = [
        ("unknown", text.replacen("k1 = 1.0", "k1 = 1.0\nkx = 2.0", 1), "b1.kx"),
        ("nan", text.replacen("k1 = 1.0", "k1 = nan", 1), "b1.k1"),
        ("negative", text.replacen("ki = 0.1", "ki = -0.1", 1), "b1.ki"),
        ("wn", text.replacen("wn = 100.0", "wn = -3.0", 1), "b1.x2c_filter.wn"),
        ("poly", text.replacen("f2 = \"1\"", "f2 = \"x3\"", 1), "plant.f2"),
        ("type", text.replacen("t_end = 60.0", "t_end = \"long\"", 1), "t_end"),
    ];
    for (name, body, field) in cases {
        let file = std::env::temp_dir().join(format!("cfbs-bad-{}-{name}.toml", std::process::id()));
        std::fs::write(&file, body).unwrap();
        let dir = out_dir(&format!("bad-{name}"));
        let out = cfbs(&["run", file.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(field), "{name}: message does not name {field}: {err}");
        assert!(
            err.contains(file.file_name().unwrap().to_str().unwrap()),
            "{name}: message does not name the file: {err}"
        );
        assert!(!err.contains("panicked"), "{name}: {err}");
        assert!(!dir.exists(), "{name}: output written for bad input");
    }
    let out = cfbs(&["run", "does/not/exist.toml"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("does/not/exist.toml"));
    let out = cfbs(&["run", PAPER, "--fault", "no-such-fault"]);
    assert_eq!(out.status.code(), Some(2));
}

/// A negative or out-of-range number on the command line is answered with what the option
/// takes, never with the parser's advice to quote it; a thread count is 1 to four per core.
#[test]
fn command_line_numbers_are_refused_with_what_they_take() {
    let campaign = "scenarios/campaigns/auv_random.toml";
    for (args, says) in [
        (
            vec!["run", PAPER, "--trace-period", "-1"],
            "--trace-period: must be a finite number of seconds > 0",
        ),
        (vec!["campaign", campaign, "--shard", "-1/2"], "is not a whole number >= 1"),
        (vec!["campaign", campaign, "--shard", "3/2"], "need 1 <= K <= N"),
        (vec!["campaign", campaign, "--jobs", "0"], "0 threads: give 1 to"),
        (vec!["campaign", campaign, "--jobs", "5000"], "5000 threads: give 1 to"),
        (vec!["campaign", campaign, "--jobs", "-3"], "is not a whole number of threads"),
    ] {
        let out = cfbs(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("use '--"), "{args:?}: {err}");
    }
}

#[test]
fn every_command_has_help() {
    for args in [vec!["--help"], vec!["run", "--help"], vec!["demo", "--help"]] {
        let out = cfbs(&args);
        assert_eq!(out.status.code(), Some(0));
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"));
    }
}

#[test]
fn demo_runs_the_embedded_triangle_into_cfbs_out() {
    let dir = out_dir("demo");
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .arg("demo")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stdout));
    let r = report(&dir.join("cfbs-out"));
    assert_eq!(r["passed"], true);
    assert!(r["scenario"].as_str().unwrap().contains("triangle"));
    assert_eq!(r["switches"].as_array().unwrap().len(), 8);
    assert!(dir.join("cfbs-out/auv_track.png").exists());
    // under 10 MB by default (a trace row every 0.2 s), every step one option away
    let size: u64 = std::fs::read_dir(dir.join("cfbs-out"))
        .unwrap()
        .map(|e| e.unwrap().metadata().unwrap().len())
        .sum();
    assert!(size < 10_000_000, "{size} bytes");
    let rows = |d: &Path| std::fs::read_to_string(d.join("trace.csv")).unwrap().lines().count() - 1;
    let thinned = rows(&dir.join("cfbs-out"));
    // 400 s at 0.2 s, both ends, and the rows at each switch
    assert!((2001..2100).contains(&thinned), "{thinned} rows");
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .args(["demo", "--trace-period", "0.01", "--out", "full"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(rows(&dir.join("full")) >= 40001, "every step");
}

/// Outside the theorem's assumptions (an AUV with measurement noise and a current): the
/// attitude legs pitch to the first envelope's 60 deg edge and past it by a hair, so the
/// robust checks judge on the 70 deg envelope, whose bounds are wider than the mission's
/// tolerances: no check fails, but the run is not verified: exit 3, never "passed".
#[test]
fn a_run_outside_the_assumptions_is_not_verified() {
    let dir = out_dir("not-verified");
    let here = std::env::current_dir().unwrap().join("scenarios");
    let text = std::fs::read_to_string("scenarios/auv_attitude_legs.toml")
        .unwrap()
        .replace("\"vehicles/", &format!("\"{}/vehicles/", here.display()))
        .replace("\"gains/", &format!("\"{}/gains/", here.display()))
        + "\n[environment]\ncurrent = { constant = [0.05, 0.0, 0.0] }\nnoise = { position = 0.02, attitude = 0.2, velocity = 0.01, rate = 0.2, seed = 5 }\n";
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("noisy.toml");
    std::fs::write(&file, text).unwrap();
    let out = cfbs(&["run", file.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("NOT VERIFIED") && !stdout.contains("passed ->"), "{stdout}");
    assert!(stdout.contains("on the envelope |roll|, |pitch| <= 70 deg"), "{stdout}");
    assert!(stdout.contains("the guarantee does not imply them"), "{stdout}");
    assert_eq!(report(&dir.join("out"))["verdict"], "not-verified");
}

/// The field-like triangle (thrust limit 80 %, current, noise, model error): the nominal
/// trace and switching checks do not apply, the robust ones judge every behavior (the
/// derivative identity is judged on the nominal loop); exit 0 with a headline that says so
/// and never "all checks passed".
#[test]
fn the_field_triangle_is_judged_by_the_robust_checks() {
    let dir = out_dir("field");
    let out = cfbs(&[
        "run",
        "scenarios/auv_triangle_field.toml",
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    // every stability check passes or is judged, and the certified bounds are far wider
    // than the mission's tolerances: not verified, exit 3
    assert_eq!(out.status.code(), Some(3), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        stdout.contains("NOT VERIFIED") && stdout.contains("mission_outcome") && !stdout.contains("all checks passed"),
        "{stdout}"
    );
    assert!(
        stdout.contains("PASS lyapunov_derivative [B1]") && stdout.contains("on the nominal loop"),
        "{stdout}"
    );
    assert!(stdout.contains("[judged by iss_trace]"), "{stdout}");
    let r = report(&dir.join("out"));
    assert_eq!(r["verdict"], "not-verified");
    for c in r["checks"].as_array().unwrap() {
        let judged = c["status"] == "passed" || c.get("covered_by").is_some();
        assert!(judged || c["name"] == "mission_outcome", "{c}");
    }
    let outcome = r["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "mission_outcome")
        .unwrap();
    assert_eq!(outcome["status"], "outside-assumptions", "{outcome}");
    assert!(
        outcome["certified"]["B1"]["horizontal_m"]["bound_over_tolerance"].as_f64().unwrap() > 1.0,
        "{outcome}"
    );
}

/// `certify -o -` writes the certificate to standard output (the claims' lines go to
/// standard error), and writes no file named `-`; the certificate it prints is the one
/// `check` re-verifies.
#[test]
fn a_certificate_can_go_to_standard_output() {
    let dir = out_dir("certify-stdout");
    std::fs::create_dir_all(&dir).unwrap();
    let gains = std::env::current_dir().unwrap().join("scenarios/gains/paper.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .args(["certify", gains.to_str().unwrap(), "-o", "-"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(!dir.join("-").exists());
    assert!(String::from_utf8_lossy(&out.stderr).contains("claims proved"));
    let cert: Value = serde_json::from_slice(&out.stdout).expect("the certificate on standard output");
    assert_eq!(
        cert["claims"].as_array().unwrap().len(),
        46,
        "36, and two through the code per behavior"
    );
    std::fs::write(dir.join("c.json"), &out.stdout).unwrap();
    let check = cfbs(&["check", dir.join("c.json").to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(0), "{}", String::from_utf8_lossy(&check.stdout));
}

/// `check --json` gives the verdicts to a CI job: on standard output with `-` (the lines for
/// a reader then on standard error), or into a file; a tampered certificate's problems and
/// exit 1 are in it too.
#[test]
fn check_writes_its_verdicts_as_json() {
    let out = cfbs(&["check", "proofs/certificates/paper.json", "--json", "-"]);
    assert_eq!(out.status.code(), Some(0));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON on standard output");
    assert_eq!(v["passed"], true);
    assert_eq!(v["proved"], 46);
    let rate = v["claims"].as_array().unwrap().iter().find(|c| !c["rate"].is_null()).unwrap();
    let exact = rate["rate"]["exact"].as_str().unwrap();
    assert!(exact.contains('/'), "{exact}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("re-verified exactly"));
    let dir = out_dir("check-json");
    std::fs::create_dir_all(&dir).unwrap();
    let mut cert: Value = serde_json::from_slice(&std::fs::read("proofs/certificates/paper.json").unwrap()).unwrap();
    cert["gains_sha256"] = Value::String("0".repeat(64));
    std::fs::write(dir.join("c.json"), serde_json::to_vec(&cert).unwrap()).unwrap();
    let file = dir.join("verdicts.json");
    let out = cfbs(&["check", dir.join("c.json").to_str().unwrap(), "--json", file.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&std::fs::read(&file).unwrap()).unwrap();
    assert_eq!(v["passed"], false);
    assert!(!v["problems"].as_array().unwrap().is_empty(), "{v}");
}

/// `sos --json` gives the result to a CI job: proved or not, `V` with its exact rational
/// coefficients, and what the proof shows; `-` puts it on standard output.
#[test]
fn sos_writes_its_result_as_json() {
    let out = cfbs(&["sos", "scenarios/sos/stable_quadratic.toml", "--json", "-"]);
    assert_eq!(out.status.code(), Some(0));
    let v: Value = serde_json::from_slice(&out.stdout).expect("JSON on standard output");
    assert_eq!(v["proved"], true);
    assert!(
        v["v"].as_str().unwrap().contains("x1^2") && v["v"].as_str().unwrap().contains('/'),
        "{v}"
    );
    assert!(v["conclusion"].as_str().unwrap().contains("asymptotically stable"), "{v}");
    let out = cfbs(&["sos", "scenarios/sos/unstable.toml", "--json", "-"]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["proved"], false);
    assert!(v["conclusion"].is_null());
}
