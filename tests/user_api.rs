//! How a user's own test calls cfbs (the README's example): load a scenario, run it with
//! every check, assert; and hold a changed gain set to the same checks.

use cfbs::run_scenario;
use cfbs::{load_scenario, parse_scenario};
use std::path::Path;

#[test]
fn a_users_mission_passes_every_check() {
    let scenario = load_scenario(Path::new("scenarios/second_order_paper.toml")).expect("scenario");
    let report = run_scenario(&scenario, "second_order_paper.toml", &[], None).expect("run");
    assert!(report.passed, "{:#?}", report.checks);
    assert_eq!(report.verdict, cfbs::report::RunVerdict::Passed);
    assert_eq!(report.switches.len(), 5);
}

#[test]
fn a_gain_change_is_held_to_the_same_checks() {
    let text = std::fs::read_to_string("scenarios/second_order_paper.toml").unwrap();
    let retuned = text.replacen("k1 = 1.0", "k1 = 2.5", 1).replacen("wn = 100.0", "wn = 60.0", 1);
    let report = run_scenario(&parse_scenario(&retuned, "retuned").unwrap(), "retuned", &[], None).unwrap();
    assert!(report.passed, "{:#?}", report.checks);
}

/// A user's test that a gain set keeps every certified claim.
#[test]
fn a_users_gain_set_is_certified() {
    let gains = cfbs::gains::parse(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap();
    let cert = cfbs::certify::certify(&gains);
    cert.assert_proved();
    assert!(cfbs::certify::check(&cert, Some(&gains)).passed());
}
