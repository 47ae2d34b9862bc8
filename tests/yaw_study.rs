//! Section 1.2.1: CFBS approaches conventional backstepping as 1/wn. The study runs
//! through the library exactly as `cfbs run scenarios/yaw_wn_sweep.toml` does.

use cfbs::run::run_scenario;
use cfbs::scenario::{load, parse};
use std::path::Path;

#[test]
fn cfbs_minus_bs_scales_like_one_over_wn() {
    let scn = load(Path::new("scenarios/yaw_wn_sweep.toml")).unwrap();
    let r = run_scenario(&scn, "yaw_wn_sweep.toml", &[], None).unwrap();
    let c = r.checks.iter().find(|c| c.name == "bs_cfbs_distance").unwrap();
    let slope = c.figures["fitted_slope"].as_f64().unwrap();
    assert!((-1.3..=-0.7).contains(&slope), "slope {slope}");
    assert!(r.passed, "{:#?}", r.checks);
}

/// The O(1/wn) claim needs the controllers to start from one consistent state: started
/// with a yaw-rate error only BS sees (r(0) = 0 while psi_c^o'(0) = 0.25), the filtered
/// loop's start-up transient does not shrink with wn and the slope check fails.
#[test]
fn inconsistent_start_breaks_the_scaling() {
    let text = std::fs::read_to_string("scenarios/yaw_wn_sweep.toml").unwrap();
    let text = text
        .lines()
        .map(|l| if l.starts_with("r = ") { "r = 0.0" } else { l })
        .collect::<Vec<_>>()
        .join("\n");
    let scn = parse(&text, "yaw-inconsistent").unwrap();
    let r = run_scenario(&scn, "yaw-inconsistent", &[], None).unwrap();
    let c = r.checks.iter().find(|c| c.name == "bs_cfbs_distance").unwrap();
    assert!(!c.passed, "slope {}", c.figures["fitted_slope"]);
}

/// Mutant: without `r_bs` the identity fails along the trace once the error dynamics are
/// excited (an initial integral error; from a zero error they stay at zero).
#[test]
fn drop_backstepping_fails_the_yaw_identity() {
    let text = std::fs::read_to_string("scenarios/yaw_wn_sweep.toml")
        .unwrap()
        .replace("e_r = 0.0", "e_r = 0.5");
    let scn = parse(&text, "yaw-excited").unwrap();
    let clean = run_scenario(&scn, "yaw-excited", &[], None).unwrap();
    assert!(clean.checks.iter().filter(|c| c.name == "lyapunov_derivative").all(|c| c.passed));
    let r = run_scenario(&scn, "yaw-excited", &[cfbs::fault::Fault::DropBackstepping], None).unwrap();
    let failed = r.checks.iter().filter(|c| c.name == "lyapunov_derivative" && !c.passed).count();
    assert_eq!(failed, 6, "BS and all five CFBS loops must fail: {:#?}", r.checks);
}
