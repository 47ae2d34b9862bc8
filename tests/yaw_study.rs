//! Section 1.2.1: CFBS approaches conventional backstepping as 1/wn. The study runs
//! through the library exactly as `cfbs run scenarios/yaw_wn_sweep.toml` does.

use cfbs::run_scenario;
use cfbs::{load_scenario, parse_scenario};
use std::path::Path;

#[test]
fn cfbs_minus_bs_scales_like_one_over_wn() {
    let scn = load_scenario(Path::new("scenarios/yaw_wn_sweep.toml")).unwrap();
    let r = run_scenario(&scn, "yaw_wn_sweep.toml", &[], None).unwrap();
    let c = r.checks.iter().find(|c| c.name == "bs_cfbs_distance").unwrap();
    let slope = c.figures["fitted_slope"].as_f64().unwrap();
    assert!((-1.3..=-0.7).contains(&slope), "slope {slope}");
    assert!(r.passed, "{:#?}", r.checks);
}

/// The shipped study with each `(from, to)` of `edits` made, run.
fn study_with(edits: &[(&str, &str)]) -> cfbs::report::RunReport {
    let mut text = std::fs::read_to_string("scenarios/yaw_wn_sweep.toml").unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    let scn = parse_scenario(&text, "yaw-edited").unwrap();
    run_scenario(&scn, "yaw-edited", &[], None).unwrap()
}

fn distance(r: &cfbs::report::RunReport) -> &cfbs::checks::CheckResult {
    r.checks.iter().find(|c| c.name == "bs_cfbs_distance").unwrap()
}

/// The O(1/wn) claim is for runs that start where both controllers agree: the reset starts
/// the CFBS heading filter at the plant's `(psi, r)`, so a start away from the raw
/// command's `(psi_c^o(0), psi_c^o'(0))` is outside the claim, reported as such (the run
/// not verified), not as a failure, although the slope is off (-0.32 for `r(0) = 0`). Other
/// commands whose start agrees pass.
#[test]
fn an_inconsistent_start_is_outside_the_claim_not_a_failure() {
    for edits in [
        vec![("r = 0.25", "r = 0.0")],
        vec![("amplitude = 0.5", "amplitude = 1.0")],
        vec![("psi = 0.0", "psi = 0.1")],
    ] {
        let r = study_with(&edits);
        let c = distance(&r);
        assert_eq!(c.status, cfbs::checks::Status::OutsideAssumptions, "{edits:?}: {}", c.summary);
        assert!(c.summary.contains("start where both controllers agree"), "{}", c.summary);
        assert_eq!(r.verdict, cfbs::report::RunVerdict::NotVerified, "{edits:?}");
    }
    for edits in [
        [("amplitude = 0.5", "amplitude = 1.0"), ("r = 0.25", "r = 0.5")],
        [("amplitude = 0.5", "amplitude = -0.5"), ("r = 0.25", "r = -0.25")],
    ] {
        let r = study_with(&edits);
        assert_eq!(
            distance(&r).status,
            cfbs::checks::Status::Passed,
            "{edits:?}: {}",
            distance(&r).summary
        );
    }
}

/// Mutant: CFBS loops whose model of the damping `f(r)` is not BS's (the linear term
/// doubled) command another torque at every state, do not approach BS as `wn` grows, and
/// from the consistent start the distance check fails. (A gain of its own, `K_psi` 1.5
/// times BS's, does not: from a start without error both track with errors of O(1/wn).)
#[test]
fn cfbs_with_another_model_than_bs_fails_the_scaling() {
    use cfbs::vehicle::VehicleScenario;
    let scn = load_scenario(Path::new("scenarios/yaw_wn_sweep.toml")).unwrap();
    let mut study = scn.get::<cfbs::vehicles::yaw::scenario::YawScenario>().unwrap().clone();
    let other = cfbs::poly::Poly::parse("-1.0*r - 0.1*r^3", &["r"]).unwrap();
    for (_, m) in &mut study.cfbs {
        m.system.controller.f = other.clone();
    }
    let r = study
        .run(
            &[],
            None,
            &cfbs::run::RunOptions {
                trace_period: 0.1,
                table: false,
            },
        )
        .unwrap();
    let c = distance(&r);
    assert_eq!(c.status, cfbs::checks::Status::Failed, "{}", c.summary);
}

/// Mutant: without `r_bs` the identity fails along the trace once the error dynamics are
/// excited (an initial integral error; from a zero error they stay at zero).
#[test]
fn drop_backstepping_fails_the_yaw_identity() {
    let text = std::fs::read_to_string("scenarios/yaw_wn_sweep.toml")
        .unwrap()
        .replace("e_r = 0.0", "e_r = 0.5");
    let scn = parse_scenario(&text, "yaw-excited").unwrap();
    let clean = run_scenario(&scn, "yaw-excited", &[], None).unwrap();
    assert!(clean.checks.iter().filter(|c| c.name == "lyapunov_derivative").all(|c| c.passed));
    let r = run_scenario(&scn, "yaw-excited", &[cfbs::fault::Fault::DropBackstepping], None).unwrap();
    let failed = r.checks.iter().filter(|c| c.name == "lyapunov_derivative" && !c.passed).count();
    assert_eq!(failed, 6, "BS and all five CFBS loops must fail: {:#?}", r.checks);
}
