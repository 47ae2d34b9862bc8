//! The chapter-5 AUV missions: every check passes; the triangle and surface missions meet
//! the figures the issue asks for; each fault is caught by its check.

use cfbs::checks::Status;
use cfbs::fault::Fault;
use cfbs::load_scenario;
use cfbs::report::RunReport;
use cfbs::run_scenario;
use cfbs::scenario::Files;
use std::path::Path;

fn run(name: &str, faults: &[Fault]) -> RunReport {
    let file = format!("scenarios/{name}.toml");
    let scn = load_scenario(Path::new(&file)).unwrap_or_else(|e| panic!("{e}"));
    run_scenario(&scn, &file, faults, None).unwrap()
}

#[test]
fn every_chapter5_mission_passes_every_check() {
    for name in [
        "auv_b2_attitude",
        "auv_triangle",
        "auv_attitude_legs",
        "auv_surface",
        "auv_switching",
    ] {
        let r = run(name, &[]);
        for c in &r.checks {
            // a robust check may not apply (a pitch at the envelope's 60 deg edge); then the
            // nominal check of the same behavior judged the claim
            let judged = c.status == Status::Passed || c.covered_by.is_some();
            assert!(judged, "{name}: {} [{:?}]: {}", c.name, c.behavior, c.summary);
        }
        assert_eq!(r.verdict, cfbs::report::RunVerdict::Passed, "{name}");
        assert!(r
            .checks
            .iter()
            .filter(|c| c.name.as_str().starts_with("lyapunov"))
            .all(|c| c.status == Status::Passed));
    }
}

#[test]
fn triangle_alternates_reaches_corners_without_saturation_and_ends_at_4_m() {
    let r = run("auv_triangle", &[]);
    let seq: Vec<(&str, &str)> = r.switches.iter().map(|s| (s.from.as_str(), s.to.as_str())).collect();
    for (k, (from, to)) in seq.iter().enumerate() {
        let expected = if k % 2 == 0 { ("B2", "B1") } else { ("B1", "B2") };
        assert_eq!((*from, *to), expected, "switch {k}");
    }
    assert_eq!(seq.len(), 8);
    let m = r.mission.as_ref().unwrap();
    assert_eq!(m.arrivals.len(), 4);
    for a in &m.arrivals {
        assert!(a.distance <= 1.0 + 1e-9, "corner reached at {} m", a.distance);
    }
    assert_eq!(m.saturated_seconds, 0.0);
    assert!(m.peak_thrust_pct.iter().all(|p| *p < 100.0), "{:?}", m.peak_thrust_pct);
    assert!((m.final_depth - 4.0).abs() < 0.1, "final depth {}", m.final_depth);
}

#[test]
fn surface_legs_hold_altitude_within_20_cm_after_10_s() {
    let r = run("auv_surface", &[]);
    let m = r.mission.as_ref().unwrap();
    assert_eq!(m.standoff_errors.len(), 3);
    for e in &m.standoff_errors {
        assert!(*e < 0.2, "altitude error {e} m");
    }
}

fn failed(r: &RunReport) -> Vec<&'static str> {
    r.checks.iter().filter(|c| c.fails()).map(|c| c.name.as_str()).collect()
}

#[test]
fn faults_are_caught_by_their_checks() {
    for (fault, check) in [
        (Fault::FlipRollSign, "lyapunov_derivative"),
        (Fault::DropBackstepping, "lyapunov_derivative"),
        (Fault::SkipFilterReset, "switching_nonincreasing"),
        (Fault::ZeroDwell, "no_zeno"),
        (Fault::DropIntegral, "lyapunov_derivative"),
        (Fault::UnderestimatedDrag, "disturbance_budget"),
    ] {
        let r = run("auv_triangle", &[fault]);
        assert!(!r.passed, "{fault} passed");
        assert!(failed(&r).contains(&check), "{fault}: failed {:?}", failed(&r));
    }
}

/// Under field conditions (thrust limit 80 %, current, noise, model error) every fault is
/// caught: the derivative identity is judged on the nominal loop at the states the field
/// run visited (a defect of the control law is in that loop too); a control law without
/// integral action against the current also leaves its ISS bound; a skipped reset and a
/// chattering planner are planner defects, judged whatever the conditions; a controller
/// model with half the drag makes a model error larger than the scenario's stated 10 %,
/// which `disturbance_budget` catches (`iss_trace` admits whatever the run had). (Before the
/// identity was judged on the nominal loop, a dropped backstepping term passed the robust
/// checks here and a flipped roll sign was only "not verified": docs/CHECKS.md.)
#[test]
fn field_faults_are_caught_by_the_checks_that_apply() {
    for (fault, check) in [
        (Fault::DropIntegral, "iss_trace"),
        (Fault::DropIntegral, "lyapunov_derivative"),
        (Fault::DropBackstepping, "lyapunov_derivative"),
        (Fault::FlipRollSign, "lyapunov_derivative"),
        (Fault::SkipFilterReset, "switching_nonincreasing"),
        (Fault::ZeroDwell, "no_zeno"),
        (Fault::UnderestimatedDrag, "disturbance_budget"),
    ] {
        let r = run("auv_triangle_field", &[fault]);
        assert_eq!(r.verdict, cfbs::report::RunVerdict::Failed, "{fault}");
        assert!(failed(&r).contains(&check), "{fault}: failed {:?}", failed(&r));
    }
    // fault-free: every stability claim holds or is judged by its counterpart, and the
    // certified bounds are far wider than the mission's tolerances: not verified
    let r = run("auv_triangle_field", &[]);
    assert_eq!(r.verdict, cfbs::report::RunVerdict::NotVerified, "{:#?}", r.checks);
    assert_eq!(stability(&r), cfbs::report::RunVerdict::Passed, "{:#?}", r.checks);
}

/// The verdict of the stability checks alone (every check but `mission_outcome`).
fn stability(r: &RunReport) -> cfbs::report::RunVerdict {
    let others: Vec<_> = r.checks.iter().filter(|c| c.name != "mission_outcome").cloned().collect();
    cfbs::report::RunVerdict::of(&others)
}

#[test]
fn a_pitch_command_at_the_singularity_is_rejected_by_name() {
    let text = std::fs::read_to_string("scenarios/auv_attitude_legs.toml").unwrap().replacen(
        "attitude_deg = [0.0, -60.0]",
        "attitude_deg = [0.0, -90.0]",
        1,
    );
    let parse = |t: &str| cfbs::parse_scenario_with(t, "singular.toml", Files::Folder(Path::new("scenarios")));
    let err = parse(&text).unwrap_err();
    assert_eq!(err.field, "segment[1].attitude_deg[1]");
    assert!(err.reason.contains("singularity"), "{}", err.reason);
    let ok = std::fs::read_to_string("scenarios/auv_attitude_legs.toml").unwrap();
    let err = parse(&ok.replacen("speed = 0.3", "speed = -0.3", 1)).unwrap_err();
    assert_eq!(err.field, "segment[1].speed", "{err}");
    let err = parse(&ok.replacen("gains = \"gains/paper.toml\"", "gains = \"gains/missing.toml\"", 1)).unwrap_err();
    assert_eq!(err.field, "gains", "{err}");
}

/// Outside the theorem: with measurement noise, a Gauss-Markov current and model error the
/// run completes, nothing is NaN, the nominal Lyapunov checks are labeled outside the
/// assumptions with their figures, and the robust checks judge the run in their place.
#[test]
fn noise_current_and_model_error_are_judged_by_the_robust_checks() {
    let text = std::fs::read_to_string("scenarios/auv_switching.toml").unwrap()
        + "\n[environment]\nmodel_error = 1.2\ncurrent = { constant = [0.03, -0.02, 0.0], tau = 20.0, sigma = 0.02, seed = 3 }\nnoise = { position = 0.02, attitude = 0.2, velocity = 0.01, rate = 0.2, seed = 5 }\n";
    let scn = cfbs::parse_scenario_with(&text, "noisy.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    let r = run_scenario(&scn, "noisy.toml", &[], None).unwrap();
    // the stability claims hold; the certified bounds are wider than the default
    // tolerances, so the mission is not verified (exit 3), never passed
    assert_eq!(stability(&r), cfbs::report::RunVerdict::Passed, "{:#?}", r.checks);
    assert_eq!(r.verdict, cfbs::report::RunVerdict::NotVerified, "{:#?}", r.checks);
    assert_eq!(r.verdict.exit_code(), 3);
    let headline = r.verdict.headline(&r.checks);
    assert!(
        headline.starts_with("NOT VERIFIED") && !headline.contains("all checks passed"),
        "{headline}"
    );
    // the derivative identity is the controller's claim about its nominal loop: judged
    // there, at the states this run visited
    for c in r.checks.iter().filter(|c| c.name == "lyapunov_derivative") {
        assert_eq!(c.status, Status::Passed, "{}: {}", c.name, c.summary);
        assert!(c.summary.contains("nominal loop"), "{}", c.summary);
    }
    for c in r
        .checks
        .iter()
        .filter(|c| c.name == "lyapunov_trace" || c.name == "switching_nonincreasing")
    {
        assert_eq!(c.status, Status::OutsideAssumptions, "{}: {}", c.name, c.summary);
        assert!(
            c.summary.contains("measurement noise") && c.summary.contains("model error"),
            "{}",
            c.summary
        );
        assert!(c.covered_by.is_some(), "{}", c.name);
    }
    for name in ["iss_trace", "ultimate_bound", "switching_iss"] {
        let n = r.checks.iter().filter(|c| c.name == name && c.status == Status::Passed).count();
        assert_eq!(n, 2, "{name} judged for both behaviors: {:#?}", r.checks);
    }
    let iss = r.checks.iter().find(|c| c.name == "iss_trace").unwrap();
    assert!(iss.figures["max_disturbance"].as_f64().unwrap() > 0.0, "{}", iss.summary);
    let trace_check = r.checks.iter().find(|c| c.name == "lyapunov_trace").unwrap();
    assert!(trace_check.figures["max_rise"].as_f64().unwrap().is_finite());
    assert!(r.mission.as_ref().unwrap().final_depth.is_finite());
}

/// B3 under a ship hull (a Wigley hull, 40 m x 8 m x 4 m): a leg along the hull off its
/// centreline at 1.5 m standoff; every check passes and the standoff holds within 0.2 m
/// after the first 10 s.
#[test]
fn surface_following_under_a_wigley_hull() {
    let text = r#"
example = "auv"
vehicle = "vehicles/cetus2.toml"
gains = "gains/paper.toml"
t_end = 140.0
dt = 0.01
[initial]
position = [10.0, 1.5, 4.33]
integral_errors = [0.01, 0.01, 0.002, 0.002, 0.002]
[planner]
min_dwell = 5.0
hysteresis = 0.2
[surfaces.hull]
kind = "wigley-hull"
centre = [20.0, 0.0]
length = 40.0
beam = 8.0
draft = 4.0
[[segment]]
behavior = "B2"
duration = 20.0
depth = 4.33
attitude = [0.0, 0.0, 0.0]
[[segment]]
behavior = "B3"
to = [30.0, 1.5]
speed = 0.2
standoff = 1.5
surface = "hull"
[[segment]]
behavior = "B2"
duration = 10.0
depth = 4.33
attitude = [0.0, 0.0, 0.0]
"#;
    let scn = cfbs::parse_scenario_with(text, "hull.toml", Files::Folder(Path::new("scenarios"))).unwrap();
    let r = run_scenario(&scn, "hull.toml", &[], None).unwrap();
    for c in &r.checks {
        assert_eq!(c.status, Status::Passed, "{} [{:?}]: {}", c.name, c.behavior, c.summary);
    }
    let m = r.mission.unwrap();
    assert_eq!(m.standoff_errors.len(), 1);
    assert!(m.standoff_errors[0] < 0.2, "standoff error {}", m.standoff_errors[0]);
}
