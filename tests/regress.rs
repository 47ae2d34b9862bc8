//! `cfbs regress`: a copy of the paper's gains where only B2's Kiu differs loses the
//! switching claim (exit 1, named); a copy with Kne = 0.25 in every behavior keeps every
//! claim, and no metric of the perfect-model scenarios regresses, but under field conditions
//! (thrust limit 80 %) it saturates the thrusters longer, which regress reports (exit 1).

use std::process::Command;

fn variant(name: &str, edit: impl Fn(&str) -> String) -> String {
    let text = std::fs::read_to_string("scenarios/gains/paper.toml").unwrap();
    let path = std::env::temp_dir().join(format!("cfbs-regress-{}-{name}.toml", std::process::id()));
    std::fs::write(&path, edit(&text)).unwrap();
    path.display().to_string()
}

fn regress(candidate: &str) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .args(["regress", "--baseline", "scenarios/gains/paper.toml", "--candidate", candidate])
        .output()
        .unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).to_string())
}

#[test]
fn b2_kiu_change_loses_the_switching_claim() {
    let c = variant("kiu", |t| {
        t.replace("[auv.planner]", "[auv.b2]\nki = [12.0, 9.0, 1.0, 1.0, 16.0]\n\n[auv.planner]")
    });
    let (code, text) = regress(&c);
    assert_eq!(code, 1, "{text}");
    let lost: Vec<&str> = text.lines().filter(|l| l.contains("**LOST**")).collect();
    assert!(lost.iter().any(|l| l.contains("auv/switching")), "{text}");
}

/// A stiffer horizontal position gain keeps every certified claim, but in the field it
/// saturates the thrusters longer (19.1 s against 21.4 s) and under the hull, where the
/// navigation has LBL gaps, it rolls the vehicle further (16.8 deg against 22.1 deg).
#[test]
fn kne_025_everywhere_keeps_every_claim_but_saturates_longer_in_the_field() {
    let c = variant("kne", |t| t.replace("k_ne = 0.2\n", "k_ne = 0.25\n"));
    let (code, text) = regress(&c);
    assert_eq!(code, 1, "{text}");
    assert!(!text.contains("**LOST**"), "{text}");
    let regressed: Vec<&str> = text.lines().filter(|l| l.ends_with("**REGRESSED** |")).collect();
    assert_eq!(regressed.len(), 2, "{text}");
    assert!(
        regressed
            .iter()
            .any(|l| l.starts_with("| auv_triangle_field.toml | saturated seconds")),
        "{text}"
    );
    assert!(
        regressed.iter().any(|l| l.starts_with("| auv_hull_stl.toml | max roll_deg")),
        "{text}"
    );
}

/// A scenario that cannot be run is listed with its error and the rest are still compared
/// (exit 2: not everything could be); each scenario is announced on standard error before
/// it runs; every row shows its change, and a changed row is marked.
#[test]
fn a_bad_scenario_is_listed_and_the_rest_compared() {
    let dir = std::env::temp_dir().join(format!("cfbs-regress-{}-folder", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("vehicles")).unwrap();
    std::fs::copy("scenarios/vehicles/cetus2.toml", dir.join("vehicles/cetus2.toml")).unwrap();
    let here = std::env::current_dir().unwrap().join("scenarios/gains/paper.toml");
    let good = std::fs::read_to_string("scenarios/auv_short_holds.toml").unwrap();
    std::fs::write(dir.join("a_good.toml"), &good).unwrap();
    std::fs::write(dir.join("b_bad.toml"), good.replacen("dt = 0.01", "dt = 10.0", 1)).unwrap();
    // a key given twice: the error names its line in the file as written
    let dup = good.replacen("dt = 0.01", "dt = 0.01\ndt = 0.02", 1);
    let line = dup.lines().position(|l| l == "dt = 0.02").unwrap() + 1;
    std::fs::write(dir.join("c_dup.toml"), &dup).unwrap();
    let c = variant("kne-folder", |t| t.replace("k_ne = 0.2\n", "k_ne = 0.25\n"));
    let out = Command::new(env!("CARGO_BIN_EXE_cfbs"))
        .args(["regress", "--baseline", here.to_str().unwrap(), "--candidate", &c, "--scenarios"])
        .arg(&dir)
        .output()
        .unwrap();
    let (text, err) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(2), "{text}{err}");
    assert!(
        err.contains("regress: scenario 1/3: a_good.toml") && err.contains("scenario 2/3: b_bad.toml"),
        "{err}"
    );
    assert!(
        text.contains("**NOT COMPARED** c_dup.toml") && text.contains(&format!("duplicate key at `dt` (line {line})")),
        "{text}"
    );
    assert!(text.contains("| a_good.toml | max horizontal_m |"), "{text}");
    assert!(
        text.contains("**NOT COMPARED** b_bad.toml: with the baseline gains:") && text.contains("dt"),
        "{text}"
    );
    // the rates that change are marked, with their change
    let changed: Vec<&str> = text.lines().filter(|l| l.starts_with("| auv/B1/error-rate")).collect();
    assert!(changed[0].ends_with("| changed |") && changed[0].contains(" %)"), "{changed:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
