//! `mission_outcome` and the verdict rules that say what happened to the vehicle: a lost
//! vehicle fails, a broken controller under saturation fails, a bound wider than the
//! mission's tolerance is not verified, and each rule fails when it is taken away.

use cfbs::checks::{CheckId, CheckResult, Status};
use cfbs::fault::Fault;
use cfbs::outcome::{self, Arrivals, ErrorStat, Excursions, Extreme, Guarantee, Signal, Tolerances, Unreached};
use cfbs::parse_scenario_with;
use cfbs::report::{RunReport, RunVerdict};
use cfbs::run_scenario;
use cfbs::scenario::Files;
use std::path::Path;

/// The triangle (sec. 5.2.1) with its thrusters limited to `thrust` percent, and `faults`.
fn triangle(thrust: f64, faults: &[Fault]) -> RunReport {
    let text = std::fs::read_to_string("scenarios/auv_triangle.toml").unwrap();
    assert!(text.contains("\nthrust_limit = 100.0\n"));
    let text = text.replacen("\nthrust_limit = 100.0\n", &format!("\nthrust_limit = {thrust:?}\n"), 1);
    let scn = parse_scenario_with(&text, "variant.toml", Files::Folder(Path::new("scenarios"))).unwrap_or_else(|e| panic!("{e}"));
    run_scenario(&scn, "variant.toml", faults, None).unwrap()
}

fn outcome_of(r: &RunReport) -> &CheckResult {
    r.checks
        .iter()
        .find(|c| c.name == CheckId::MissionOutcome)
        .expect("mission_outcome")
}

/// Thrusters at 30 % and a perfect model: the vehicle cannot hold its depth and breaks the
/// surface; before `mission_outcome` every check passed or was judged by its counterpart.
#[test]
fn a_vehicle_that_left_the_water_fails_whatever_the_theorems_say() {
    let r = triangle(30.0, &[]);
    assert_eq!(r.verdict, RunVerdict::Failed, "{:#?}", r.checks);
    let o = outcome_of(&r);
    assert_eq!(o.status, Status::Failed);
    assert!(o.summary.contains("left the water"), "{}", o.summary);
    assert!(o.summary.contains("was not reached"), "{}", o.summary);
    // the stability checks alone would have let it through
    let others: Vec<CheckResult> = r.checks.iter().filter(|c| c.name != CheckId::MissionOutcome).cloned().collect();
    assert_ne!(RunVerdict::of(&others), RunVerdict::Failed, "{others:#?}");
}

/// Every state saturated and the backstepping term dropped: the identity is judged on the
/// nominal loop (no thrust limit) at the states the run visited, so the fault fails there.
#[test]
fn a_control_law_fault_cannot_hide_behind_saturation() {
    let r = triangle(5.0, &[Fault::DropBackstepping]);
    let derivative: Vec<&CheckResult> = r.checks.iter().filter(|c| c.name == CheckId::LyapunovDerivative).collect();
    assert!(!derivative.is_empty());
    for c in derivative {
        assert_eq!(c.status, Status::Failed, "{}", c.summary);
        assert!(c.summary.contains("nominal loop"), "{}", c.summary);
    }
    // fault-free under the same limit, the identity holds on the nominal loop
    let r = triangle(5.0, &[]);
    for c in r.checks.iter().filter(|c| c.name == CheckId::LyapunovDerivative) {
        assert_eq!(c.status, Status::Passed, "{}", c.summary);
    }
}

/// B1's compensated horizontal error at most `max` (at t = 12 s), and a run that stayed in
/// control.
fn measured(max: f64) -> (outcome::Measured, Excursions) {
    let mut e = ErrorStat::default();
    e.add(max, 12.0);
    e.finish();
    let mut m = outcome::Measured::new();
    m.entry("B1".into()).or_default().insert(Signal::Horizontal, e);
    let x = Excursions {
        max_tilt_deg: Extreme { value: 5.0, t: 1.0 },
        min_depth_m: Extreme { value: 1.0, t: 0.0 },
        max_depth_m: Extreme { value: 2.0, t: 3.0 },
        ..Excursions::default()
    };
    (m, x)
}

/// The rules one at a time, each at its boundary.
#[test]
fn each_rule_decides_at_its_limit() {
    let tol = Tolerances::default();
    let check = |(m, x): &(outcome::Measured, Excursions), g: &outcome::Guarantees| outcome::check(&tol, m, x, g);
    let ok = measured(1.5);
    assert_eq!(check(&ok, &None).status, Status::Passed);
    // an error past the tolerance fails, naming the signal and the time
    let r = check(&measured(2.5), &None);
    assert_eq!(r.status, Status::Failed);
    assert!(r.summary.contains("horizontal_m") && r.summary.contains("12.000"), "{}", r.summary);
    assert_eq!(check(&measured(2.0), &None).status, Status::Passed);
    // NaN never passes, and a later finite row does not hide it
    assert_eq!(check(&measured(f64::NAN), &None).status, Status::Failed);
    let mut e = ErrorStat::default();
    for (x, t) in [(0.5, 1.0), (f64::NAN, 2.0), (0.7, 3.0)] {
        e.add(x, t);
    }
    assert!(e.max.is_nan() && e.max_t == 2.0, "{e:?}");
    // a tumble
    let mut m = measured(1.0);
    m.1.max_tilt_deg = Extreme { value: 90.5, t: 7.0 };
    let r = check(&m, &None);
    assert_eq!(r.status, Status::Failed);
    assert!(r.summary.contains("tumbled"), "{}", r.summary);
    m.1.max_tilt_deg.value = 89.9;
    assert_eq!(check(&m, &None).status, Status::Passed);
    // above the water, below a floor
    let mut m = measured(1.0);
    m.1.min_depth_m.value = -0.3;
    assert_eq!(check(&m, &None).status, Status::Failed);
    let floor = Tolerances {
        max_depth_m: Some(1.5),
        ..Tolerances::default()
    };
    let m = measured(1.0);
    assert_eq!(outcome::check(&floor, &m.0, &m.1, &None).status, Status::Failed);
    // a state that is not finite
    let mut m = measured(1.0);
    m.1.non_finite_t = Some(3.0);
    assert_eq!(check(&m, &None).status, Status::Failed);
    // a certified bound within the tolerance passes; wider, or none, is not verified
    let g = |b: Guarantee| Some(vec![("B1".to_string(), Signal::Horizontal, b)]);
    assert_eq!(check(&ok, &g(Guarantee::Bound(1.99))).status, Status::Passed);
    let r = check(&ok, &g(Guarantee::Bound(895.0)));
    assert_eq!(r.status, Status::OutsideAssumptions);
    assert!(r.summary.contains("448 x") || r.summary.contains("447.500 x"), "{}", r.summary);
    assert_eq!(RunVerdict::of(&[r]), RunVerdict::NotVerified);
    let r = check(&ok, &g(Guarantee::None("it left the certified envelope at t = 3.000 s".into())));
    assert_eq!(r.status, Status::OutsideAssumptions);
    assert!(r.summary.contains("envelope"), "{}", r.summary);
    // a measured failure outranks a wide bound
    assert_eq!(check(&measured(3.0), &g(Guarantee::Bound(895.0))).status, Status::Failed);
}

/// Waypoints: every one must be reached by default; a campaign's `none` (its missions are
/// cut at a fixed length) lets the one under way at the end and those after it go.
#[test]
fn a_waypoint_never_reached_fails_unless_the_mission_allows_it() {
    let (m, mut x) = measured(1.0);
    let underway = Unreached {
        segment: 3,
        underway: true,
        distance_start: 20.0,
        distance_end: 4.0,
    };
    let later = Unreached {
        segment: 5,
        underway: false,
        distance_start: f64::NAN,
        distance_end: f64::NAN,
    };
    x.unreached = vec![underway, later];
    let every = Tolerances::default();
    let r = outcome::check(&every, &m, &x, &None);
    assert_eq!(r.status, Status::Failed);
    assert!(r.summary.contains("segment 3") && r.summary.contains("segment 5"), "{}", r.summary);
    let campaign = Tolerances::campaign();
    assert_eq!(campaign.arrivals, Arrivals::None);
    assert_eq!(outcome::check(&campaign, &m, &x, &None).status, Status::Passed);
    assert_eq!(
        outcome::check(
            &Tolerances {
                arrivals: Arrivals::None,
                ..every
            },
            &m,
            &x,
            &None
        )
        .status,
        Status::Passed
    );
}

/// A disturbed run whose certified bound is far wider than the mission's tolerance is not
/// verified, and says by how much; a tolerance the bound meets lets it pass.
#[test]
fn a_bound_wider_than_the_tolerance_is_not_verified() {
    let text = std::fs::read_to_string("scenarios/bluerov2_survey_current.toml").unwrap();
    let run = |t: &str| {
        let scn = parse_scenario_with(t, "rov.toml", Files::Folder(Path::new("scenarios"))).unwrap_or_else(|e| panic!("{e}"));
        run_scenario(&scn, "rov.toml", &[], None).unwrap()
    };
    let r = run(&text);
    let o = outcome_of(&r);
    assert_eq!(o.status, Status::OutsideAssumptions, "{}", o.summary);
    assert!(
        o.summary.contains("certified bound") && o.summary.contains("x the tolerance"),
        "{}",
        o.summary
    );
    assert_eq!(r.verdict, RunVerdict::NotVerified);
    let loose = text + "\n[tolerances]\nhorizontal_m = 1000.0\ndepth_m = 1000.0\nroll_deg = 1000.0\npitch_deg = 1000.0\nyaw_deg = 1000.0\n";
    let r = run(&loose);
    assert_eq!(outcome_of(&r).status, Status::Passed, "{}", outcome_of(&r).summary);
}

/// `[tolerances]` is read with every field checked.
#[test]
fn tolerances_are_checked_by_name() {
    let text = std::fs::read_to_string("scenarios/auv_triangle.toml").unwrap();
    let parse = |extra: &str| {
        parse_scenario_with(
            &format!("{text}\n[tolerances]\n{extra}\n"),
            "t.toml",
            Files::Folder(Path::new("scenarios")),
        )
    };
    assert!(parse("horizontal_m = 3.0").is_ok());
    let e = parse("horizontal_m = -1.0").unwrap_err();
    assert_eq!(e.field, "tolerances.horizontal_m", "{e}");
    let e = parse("tilt_limit_deg = 400.0").unwrap_err();
    assert_eq!(e.field, "tolerances.tilt_limit_deg", "{e}");
    let e = parse("min_depth_m = 2.0\nmax_depth_m = 1.0").unwrap_err();
    assert_eq!(e.field, "tolerances.max_depth_m", "{e}");
    let e = parse("horizontal = 3.0").unwrap_err();
    assert!(e.to_string().contains("horizontal"), "{e}");
    let e = parse("arrivals = \"some\"").unwrap_err();
    assert!(e.to_string().contains("arrivals"), "{e}");
}

/// The report's vertex rate is the best rate the envelope allows for the certificate's own
/// `P~`: never below the certified rate (a certified rate above it would be a false claim),
/// and on the AUV the figures the field triangle's report gives.
#[test]
fn the_certified_rates_stand_beside_the_best_their_vertices_allow() {
    use cfbs::system::{Behavior, ClosedLoop, Structured};
    use cfbs::vehicles::auv::scenario::AuvScenario;
    let scn = cfbs::load_scenario(Path::new("scenarios/auv_triangle_field.toml")).unwrap();
    let sys = &scn.get::<AuvScenario>().unwrap().mission.system;
    let certs = cfbs::certify::robust_certificates(sys);
    let mut rates = Vec::new();
    for (&b, c) in <cfbs::vehicles::auv::closed_loop::AuvLoop as ClosedLoop>::Behavior::ALL
        .iter()
        .zip(&certs)
    {
        let c = c.as_ref().expect("a certificate");
        let best = cfbs::certify::vertex_rate(&sys.structure(b), &c.p, &c.boxes).expect("a vertex rate");
        let d = c.decay.as_ref().expect("a decay rate");
        let decay_best = cfbs::certify::vertex_rate(&sys.structure(b), &d.p, &c.boxes).expect("a vertex rate");
        // the decay rate's own P~ is searched per loop: within 0.9 of what its vertices allow
        assert!(
            d.alpha <= decay_best && d.alpha >= 0.9 * decay_best,
            "{b:?}: decay {} beside {decay_best}",
            d.alpha
        );
        assert!(c.alpha <= best, "{b:?}: certified {} above the vertex best {best}", c.alpha);
        rates.push(best);
    }
    // B1 and B3 share their structure but for the depth gain; B2 has its own
    assert!((rates[0] - 0.03688).abs() < 1e-4, "{rates:?}");
    // the figure reads the certificate's own P~: another P~ gives another best rate
    let c = certs[0].clone().unwrap();
    let mut skewed = c.clone();
    skewed.p[0][0] *= 100.0;
    let worse = cfbs::certify::vertex_rate(
        &sys.structure(<cfbs::vehicles::auv::closed_loop::AuvLoop as ClosedLoop>::Behavior::ALL[0]),
        &skewed.p,
        &skewed.boxes,
    )
    .unwrap();
    assert!((worse - rates[0]).abs() > 1e-6, "{worse} vs {}", rates[0]);
}

/// What the Lyapunov figures draw: on the demo's triangle and the BlueROV2 survey, whose
/// `iss_trace` passes, `V~` is nowhere above the drawn limit (the bound with the check's
/// allowance), while the bare bound alone is crossed where `V~` sits at the rounding level.
#[test]
fn no_passing_v_tilde_is_drawn_above_its_limit() {
    fn case<L: cfbs::system::Structured>(m: &cfbs::sim::Mission<L>) -> (usize, usize) {
        let trace = m.simulate().unwrap();
        let certs = cfbs::certify::robust_certificates(&m.system);
        let e = cfbs::checks::robust::evaluate(m, &trace, &certs);
        for c in e.checks(&trace, &certs).iter().filter(|c| c.name == CheckId::IssTrace) {
            assert_eq!(c.status, Status::Passed, "{}", c.summary);
        }
        let (v, limit) = e.limit_series(&trace);
        let (_, bound) = e.series(&trace);
        let drawn = v.iter().zip(&limit).filter(|(v, l)| v.is_finite() && l.is_finite()).count();
        let above = v.iter().zip(&limit).filter(|(v, l)| v > l).count();
        let above_bare = v.iter().zip(&bound).filter(|(v, b)| v > b).count();
        assert!(drawn > 1000);
        (above, above_bare)
    }
    let scn = cfbs::load_scenario(Path::new("scenarios/auv_triangle.toml")).unwrap();
    let auv = &scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>().unwrap().mission;
    let (above, above_bare) = case(auv);
    assert_eq!(above, 0);
    assert!(
        above_bare > 0,
        "the bare bound is crossed at the rounding level (the allowance decides)"
    );
    let scn = cfbs::load_scenario(Path::new("scenarios/bluerov2_survey.toml")).unwrap();
    let rov = &scn.get::<cfbs::vehicles::bluerov2::scenario::RovScenario>().unwrap().mission;
    assert_eq!(case(rov).0, 0);
}

/// The saturation defect carried through the certified error dynamics as a known input
/// (`zeta`, docs/CHECKS.md): at 60 % thrust the triangle saturates and passes with bounds a
/// user can use; at 40 % the vehicle is lost and the bounds still bound its errors; a
/// control-law fault under the same saturation is not carried away with the defect
/// (`iss_trace` fails on it, not only the identity).
#[test]
fn a_saturation_defect_is_carried_as_a_known_input() {
    fn bounds_hold(r: &RunReport) -> usize {
        let m = r.mission.as_ref().expect("mission metrics");
        let mut held = 0;
        for g in &m.guarantees {
            if let Some(b) = g.bound {
                assert!(
                    g.measured <= b,
                    "{} {:?}: measured {} above its certified bound {b}",
                    g.behavior,
                    g.signal,
                    g.measured
                );
                held += 1;
            }
        }
        held
    }
    let r = triangle(60.0, &[]);
    let m = r.mission.as_ref().unwrap();
    assert!(m.saturated_seconds > 0.5, "{}", m.saturated_seconds);
    assert_eq!(r.verdict, RunVerdict::Passed, "{:#?}", r.checks);
    assert!(bounds_hold(&r) >= 6);
    let b1 = m
        .guarantees
        .iter()
        .find(|g| g.behavior == "B1" && g.signal == Signal::Horizontal)
        .and_then(|g| g.bound)
        .unwrap();
    assert!(b1 < 0.01, "B1's horizontal bound {b1} m: the defect widened it");

    let r = triangle(40.0, &[]);
    assert_eq!(outcome_of(&r).status, Status::Failed);
    assert!(bounds_hold(&r) >= 6);
    // the vehicle is lost in B1 and its bound follows it (155 m against 98 m); the defect
    // admitted as disturbance as well would widen it many times
    let g = r
        .mission
        .as_ref()
        .unwrap()
        .guarantees
        .iter()
        .find(|g| g.behavior == "B1" && g.signal == Signal::Horizontal)
        .unwrap();
    assert!(g.bound.unwrap() < 3.0 * g.measured, "{g:?}");
    for c in r.checks.iter().filter(|c| c.name == CheckId::IssTrace) {
        assert_eq!(c.status, Status::Passed, "{}", c.summary);
    }

    let r = triangle(60.0, &[Fault::DropIntegral]);
    let iss: Vec<&CheckResult> = r.checks.iter().filter(|c| c.name == CheckId::IssTrace).collect();
    assert!(!iss.is_empty());
    for c in iss {
        assert_eq!(c.status, Status::Failed, "{}", c.summary);
    }
}
