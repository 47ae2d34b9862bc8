//! The heave vehicle (its author wrote it outside cfbs, through the public traits only)
//! gets every check and its certificates from the public API: on a perfect model every
//! check passes; under a current the robust checks judge it; a planted defect (the
//! backstepping term dropped) is caught.

use cfbs::checks::{self, robust, Status};
use cfbs::scenario::Files;
use cfbs::sim::Mission;
use cfbs::system::{Behavior, Structured};
use cfbs_heave::closed_loop::{HeaveBehavior, HeaveVehicle};
use cfbs_heave::gains::certificate;
use std::path::Path;

/// The gains file of the vehicle's scenarios.
const GAINS: &str = include_str!("../scenarios/heave_gains.toml");

/// The shipped dive's mission.
fn mission(sys: HeaveVehicle) -> Mission<HeaveVehicle> {
    let text = std::fs::read_to_string("scenarios/heave_dive.toml").unwrap();
    let m = cfbs_heave::scenario::parse(&text, Files::Folder(Path::new("scenarios")))
        .unwrap()
        .mission;
    Mission { system: sys, ..m }
}

/// The shipped vehicle.
fn vehicle() -> HeaveVehicle {
    let text = std::fs::read_to_string("scenarios/heave_dive.toml").unwrap();
    cfbs_heave::scenario::parse(&text, Files::Folder(Path::new("scenarios")))
        .unwrap()
        .mission
        .system
}

/// Every check of `m`, nominal and robust, with the counterparts marked.
fn verify(m: &Mission<HeaveVehicle>) -> Vec<checks::CheckResult> {
    let trace = m.simulate().expect("the mission simulates");
    let mut results = checks::check_mission(m, &trace);
    let certs = cfbs::certify::robust_certificates(&m.system);
    results.extend(robust::check(m, &trace, &certs));
    robust::mark_covered(&mut results);
    results
}

#[test]
fn the_users_vehicle_passes_every_check_and_is_certified() {
    let sys = vehicle();
    for &b in HeaveBehavior::ALL {
        assert!(cfbs::kernel::verify::structure_holds(&sys.structure(b)).is_ok(), "{b:?}");
    }
    let certs = cfbs::certify::robust_certificates(&sys);
    assert!(certs.iter().all(Option::is_some), "both dissipation inequalities proved");
    let r = verify(&mission(vehicle()));
    assert_eq!(r.len(), 17, "{r:#?}");
    for c in &r {
        assert_eq!(c.status, Status::Passed, "{}: {}", c.name, c.summary);
    }
    assert_eq!(cfbs::report::RunVerdict::of(&r), cfbs::report::RunVerdict::Passed);
}

#[test]
fn under_a_current_the_robust_checks_judge_the_users_vehicle() {
    let r = verify(&mission(HeaveVehicle {
        current: 0.05,
        ..vehicle()
    }));
    for c in &r {
        let judged = c.status == Status::Passed || c.covered_by.is_some();
        assert!(judged, "{}: {}", c.name, c.summary);
    }
    assert!(r
        .iter()
        .any(|c| c.name.as_str().starts_with("lyapunov") && c.status == Status::OutsideAssumptions));
    assert_eq!(cfbs::report::RunVerdict::of(&r), cfbs::report::RunVerdict::Passed);
}

#[test]
fn a_defect_in_the_users_controller_is_caught() {
    let r = verify(&mission(HeaveVehicle {
        drop_backstepping: true,
        ..vehicle()
    }));
    let failed: Vec<&str> = r.iter().filter(|c| c.fails()).map(|c| c.name.as_str()).collect();
    // the identity catches it; the loop without the term still decays faster than the
    // certified rate, so the robust checks rightly pass
    assert!(failed.contains(&"lyapunov_derivative"), "{failed:?}");
    assert_eq!(cfbs::report::RunVerdict::of(&r), cfbs::report::RunVerdict::Failed);
}

#[test]
fn the_users_gains_file_gets_a_certificate_that_anyone_can_recheck() {
    use cfbs_heave::gains::HeaveClaims;
    let cert = certificate(GAINS).unwrap();
    cert.assert_proved();
    assert_eq!(
        cert.claims.len(),
        10,
        "per behavior structure, integral rate, error rate, dissipation; switching; zeno"
    );
    assert!(cert.claim("heave/B1/structure").is_some() && cert.claim("heave/zeno").is_some());
    // written, read back and re-checked with the vehicle's derivation: every claim proved
    let bytes = serde_json::to_vec(&cert).unwrap();
    let read = cfbs::certify::read(&bytes).unwrap();
    let report = cfbs::certify::check_with(&read, None, &[&HeaveClaims]);
    assert!(report.passed(), "{:?}", report.problems);
    assert_eq!(report.proved(), 10);
    // a checker that does not know the vehicle says so, by the table's name
    let built_in = cfbs::certify::check(&read, None);
    assert!(!built_in.passed());
    assert!(built_in.problems[0].at == "gains.heave" && built_in.problems[0].reason.contains("no system of this name"));
    // a gain changed in the file, with its hash recomputed: the claims derived from the
    // changed gains are not the ones recorded
    let mut tampered = read.clone();
    tampered.gains["heave"]["k2"] = serde_json::json!("3");
    tampered.gains_sha256 = cfbs::kernel::gains::sha256_hex(&tampered.gains);
    let r = cfbs::certify::check_with(&tampered, None, &[&HeaveClaims]);
    assert!(!r.passed());
    assert!(r.problems.iter().any(|p| p.reason.contains("derived")), "{:?}", r.problems);
    // ... and without the hash recomputed, the hash says so
    let mut altered = read.clone();
    altered.gains["heave"]["k2"] = serde_json::json!("3");
    let r = cfbs::certify::check_with(&altered, None, &[&HeaveClaims]);
    assert!(r.problems.iter().any(|p| p.at == "gains_sha256"));
    // a claim the derivation does not give is refused by id
    let mut extra = read.clone();
    let mut c = extra.claims[0].clone();
    c.id = "heave/B3/structure".into();
    extra.claims.push(c);
    let r = cfbs::certify::check_with(&extra, None, &[&HeaveClaims]);
    assert!(
        r.problems.iter().any(|p| p.reason.contains("not a claim these gains give")),
        "{:?}",
        r.problems
    );
}

#[test]
fn a_bad_heave_gains_file_names_its_field() {
    let e = certificate("[heave]\nk1 = -1\nk2 = 2\nki = 0.5\np2 = 1\n[heave.planner]\nmin_dwell = 2\nhysteresis = 0\n").unwrap_err();
    assert_eq!(e.field, "heave.k1");
    let e = certificate("[heave]\nk1 = 1\nk2 = 2\nki = 0.5\np2 = 1\n[heave.planner]\nmin_dwell = 2\nhysteresis = -1\n").unwrap_err();
    assert_eq!(e.field, "heave.planner.hysteresis");
    let e = certificate("[heave]\nk1 = 1\nk2 = 2\nki = 0.5\np2 = 1\nkd = 3\n[heave.planner]\nmin_dwell = 2\nhysteresis = 0\n").unwrap_err();
    assert!(e.reason.contains("kd"), "{e}");
    let e = certificate("[boat]\nk = 1\n").unwrap_err();
    assert_eq!(e.field, "boat");
}
