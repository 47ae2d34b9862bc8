//! A downstream crate's own `cfbs`: `heave-cfbs` runs, campaigns and certifies the heave
//! vehicle (a crate outside cfbs) through cfbs's command line, and catches a planted
//! defect; the vehicle's library links cfbs without its binary, figures or SOS solver.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_heave-cfbs");

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../heave/scenarios")
}

fn heave_cfbs(args: &[&str]) -> (i32, String) {
    let out = Command::new(BIN).args(args).output().expect("the binary runs");
    let text = String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

fn report(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("report.json")).expect("report.json")).expect("JSON")
}

#[test]
fn run_passes_the_dive_and_a_planted_defect_fails_it() {
    let tmp = tempfile::tempdir().unwrap();
    let dive = scenarios().join("heave_dive.toml");
    let (code, text) = heave_cfbs(&["run", dive.to_str().unwrap(), "--out", tmp.path().join("ok").to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    let r = report(&tmp.path().join("ok"));
    assert_eq!(r["verdict"], "passed", "{text}");
    assert_eq!(r["checks"].as_array().unwrap().len(), 17, "{text}");
    let (code, text) = heave_cfbs(&[
        "run",
        dive.to_str().unwrap(),
        "--fault",
        "drop-backstepping",
        "--out",
        tmp.path().join("bad").to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{text}");
    let r = report(&tmp.path().join("bad"));
    let failed: Vec<&str> = r["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["status"] == "failed")
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert!(failed.contains(&"lyapunov_derivative"), "{failed:?}");
    // a fault the vehicle cannot take is refused, naming the field
    let (code, text) = heave_cfbs(&[
        "run",
        dive.to_str().unwrap(),
        "--fault",
        "flip-roll-sign",
        "--out",
        tmp.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("faults") && text.contains("heave"), "{text}");
}

#[test]
fn certify_and_check_prove_the_vehicles_gains() {
    let tmp = tempfile::tempdir().unwrap();
    let cert = tmp.path().join("cert.json");
    let gains = scenarios().join("heave_gains.toml");
    let (code, text) = heave_cfbs(&["certify", gains.to_str().unwrap(), "--output", cert.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("10 of 10 claims proved"), "{text}");
    let (code, text) = heave_cfbs(&["check", cert.to_str().unwrap(), "--gains", gains.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("10 of 10 claims re-verified exactly as proved"), "{text}");
    // the built-in cfbs does not know the heave table, and says so by its name
    let c = cfbs::certify::read(&std::fs::read(&cert).unwrap()).unwrap();
    let built_in = cfbs::Registry::builtin().check(&c, None);
    assert!(
        !built_in.passed() && built_in.problems[0].at == "gains.heave",
        "{:?}",
        built_in.problems
    );
}

#[test]
fn a_campaign_of_the_vehicle_runs_and_catches_a_probed_defect() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = scenarios().join("heave_random.toml");
    let out = tmp.path().join("c");
    let (code, text) = heave_cfbs(&[
        "campaign",
        spec.to_str().unwrap(),
        "--missions",
        "12",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{text}");
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["missions"], 12, "{text}");
    assert_eq!(summary["verdicts"]["passed"], 12, "{text}");
    let out = tmp.path().join("f");
    let (code, text) = heave_cfbs(&[
        "campaign",
        spec.to_str().unwrap(),
        "--missions",
        "6",
        "--fault",
        "drop-backstepping",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "every mission the fault changed failed a check: {text}");
    let caught = text.split("caught in ").nth(1).expect("a detection line");
    let (hit, of) = caught.split_once(" of ").expect("X of Y");
    let of = of.split_whitespace().next().unwrap();
    assert_eq!(hit, of, "every mission the fault changed is caught: {text}");
    assert!(hit.parse::<u32>().unwrap() >= 3, "{text}");
}

#[test]
fn the_vehicles_library_links_no_cli_figures_or_solver() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["tree", "-p", "cfbs-heave", "-e", "normal", "--prefix", "none", "--offline"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let tree = String::from_utf8_lossy(&out.stdout);
    let names: Vec<&str> = tree.lines().filter_map(|l| l.split_whitespace().next()).collect();
    assert!(
        names.contains(&"cfbs") && names.contains(&"cfbs-core") && names.contains(&"cfbs-kernel"),
        "{tree}"
    );
    for heavy in ["clap", "plotters", "clarabel", "openblas-src", "openblas-build", "png"] {
        assert!(!names.contains(&heavy), "{heavy} in the vehicle's tree:\n{tree}");
    }
}
