//! The robust (ISS) checks on the toy system: a run under a departure the certificate
//! covers passes with the measured disturbance; a loop that is not the certified one, a
//! certificate that claims too much, an envelope left, or a reset that leaves more than the
//! integral errors fails; a behavior without a certificate is not verified.
#![allow(clippy::disallowed_methods)] // (the platform's functions are a reference or a test input here)

mod common;

use cfbs_core::checks::robust::{self, reset_gain, RobustCertificate};
use cfbs_core::checks::{CheckId, CheckResult, Status};
use cfbs_core::system::Structured;
use common::{mission, toy_certificate, Toy};
use serde_json::Value;

fn named<'a>(results: &'a [CheckResult], name: &str, behavior: &str) -> &'a CheckResult {
    results
        .iter()
        .find(|r| r.name == name && r.behavior.as_deref() == Some(behavior))
        .unwrap_or_else(|| panic!("no {name} {behavior} in {results:#?}"))
}

fn certs(k: f64, alpha: f64) -> Vec<Option<RobustCertificate>> {
    vec![Some(toy_certificate(0, k, alpha)), Some(toy_certificate(1, k, alpha))]
}

/// From x = -1: B1 to 0, B2 to 1, B1 to 0 (5 s each).
fn legs(sys: Toy) -> cfbs_core::sim::Mission<Toy> {
    mission(sys, &[(0, 0.0, 5.0), (1, 1.0, 5.0), (0, 0.0, 5.0)], -1.0, 2.0)
}

/// [`legs`] under a constant push `d = 0.3` (a departure the nominal loop has not), simulated.
fn pushed() -> (cfbs_core::sim::Mission<Toy>, cfbs_core::sim::trace::Trace) {
    let mut sys = Toy::new(2.0);
    sys.bias = 0.3;
    sys.departures = vec!["a constant push".into()];
    let m = legs(sys);
    let trace = m.simulate().unwrap();
    (m, trace)
}

#[test]
fn a_departure_within_the_certificate_passes_with_its_measured_disturbance() {
    let (m, trace) = pushed();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    assert_eq!(
        r.len(),
        8,
        "per behavior: structure_proof, iss_trace, ultimate_bound, switching_iss"
    );
    for c in r.iter().filter(|c| c.name != "switching_iss") {
        assert_eq!(c.status, Status::Passed, "{}: {}", c.name, c.summary);
    }
    // the toy's reset sets the filter to the new target, not to the state (Theorem 2's
    // reset leaves only the integral errors, and the toy has none): switching_iss says so
    let s = named(&r, "switching_iss", "B2");
    assert_eq!(s.status, Status::Failed);
    assert!(s.summary.contains("the reset left more than the integral errors"), "{}", s.summary);
    let iss = named(&r, "iss_trace", "B1");
    // d = J (F - F_nom) = the bias, exactly, and all of it from the one departure
    let d_max = iss.figures["max_disturbance"].as_f64().unwrap();
    assert!((d_max - 0.3).abs() < 1e-12, "{}", iss.summary);
    let by = &iss.figures["disturbance_by_departure"][0];
    assert_eq!(by["departure"], "push");
    assert!((by["max"].as_f64().unwrap() - 0.3).abs() < 1e-12, "{by}");
    assert_eq!(iss.figures["activations"], Value::from(2));
    // the bound is met with room: the settled error x - f -> 0.3 / 2 against the ultimate
    // bound sqrt(gamma d^2 / (2 alpha) / w) = sqrt(1/2 * 0.09 / 2) = 0.15: tight for a
    // scalar loop, as it must be
    let ub = named(&r, "ultimate_bound", "B1");
    let coords = ub.figures["coordinates"].as_array().unwrap();
    let (settled, bound) = (coords[0]["settled_max"].as_f64().unwrap(), coords[0]["bound"].as_f64().unwrap());
    assert!(settled > 0.14 && settled <= bound * (1.0 + 1e-6), "{settled} vs {bound}");
    assert!(bound < 0.16, "{bound}");
}

#[test]
fn a_loop_slower_than_its_certificate_fails_iss_trace() {
    // the loop runs k = 2 while its structure claims 3: V~ decays at 4, not at 2 alpha = 5
    let sys = Toy {
        k_claimed: 3.0,
        ..Toy::new(2.0)
    };
    let m = legs(sys);
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(3.0, 2.5));
    let iss = named(&r, "iss_trace", "B1");
    assert_eq!(iss.status, Status::Failed, "{}", iss.summary);
    assert!(iss.summary.contains("exceeds its ISS bound"), "{}", iss.summary);
    assert_eq!(
        iss.figures["max_disturbance"].as_f64().unwrap(),
        0.0,
        "no departure: no disturbance admitted"
    );
    assert_eq!(named(&r, "ultimate_bound", "B1").status, Status::Failed);
    // the proof through the code finds the declaration (K = 3) is not the loop (K = 2)
    let st = named(&r, "structure_proof", "B1");
    assert_eq!(st.status, Status::Failed, "{}", st.summary);
    assert!(st.summary.contains("declared -3.000000, the code's -2.000000"), "{}", st.summary);
    // at a rate it does have, the same run's bounds hold, but the certificate stays refused:
    // it is about the declared loop
    let r = robust::check(&m, &trace, &certs(3.0, 1.9));
    let iss = named(&r, "iss_trace", "B1");
    assert!(
        iss.summary.starts_with("the certificate is refused") && iss.summary.contains("within its ISS bound"),
        "{}",
        iss.summary
    );
    assert_eq!(iss.status, Status::Failed);
}

#[test]
fn a_gain_too_small_for_the_disturbance_fails() {
    let (m, trace) = pushed();
    let mut c = certs(2.0, 1.0);
    for x in c.iter_mut().flatten() {
        x.gamma *= 0.5;
    }
    let r = robust::check(&m, &trace, &c);
    assert_eq!(named(&r, "iss_trace", "B1").status, Status::Failed, "{:#?}", r);
}

#[test]
fn leaving_the_envelope_is_not_judged_and_the_nominal_checks_cover_it() {
    // from x = -1 with the envelope |x| <= 1/2: B1 starts outside it
    let m = legs(Toy::new(2.0));
    let trace = m.simulate().unwrap();
    let mut c = certs(2.0, 1.0);
    c[0].as_mut().unwrap().boxes = vec![(0.0, 0.5)];
    let r = robust::check(&m, &trace, &c);
    for name in ["iss_trace", "ultimate_bound", "switching_iss"] {
        let x = named(&r, name, "B1");
        assert_eq!(x.status, Status::OutsideAssumptions, "{}", x.summary);
        assert!(
            x.summary
                .contains("x = -1.0000 at t = 0.000 s is outside the certified envelope of B1"),
            "{}",
            x.summary
        );
    }
    assert!(named(&r, "iss_trace", "B2").passed, "B2 stays inside");
    // beside the nominal checks (judged: no departures), they are covered; alone, not
    let mut all = cfbs_core::checks::check_mission(&m, &trace);
    all.extend(r.clone());
    robust::mark_covered(&mut all);
    assert_eq!(named(&all, "iss_trace", "B1").covered_by, Some(CheckId::LyapunovTrace));
    assert_eq!(named(&all, "switching_iss", "B1").covered_by, Some(CheckId::SwitchingNonincreasing));
    assert_eq!(named(&all, "lyapunov_trace", "B1").covered_by, None, "judged: nothing to cover");
    let mut alone = r;
    robust::mark_covered(&mut alone);
    assert!(alone.iter().all(|x| x.covered_by.is_none()));
}

#[test]
fn under_departures_the_robust_checks_cover_the_nominal_ones() {
    let (m, trace) = pushed();
    let mut all = cfbs_core::checks::check_mission(&m, &trace);
    all.extend(robust::check(&m, &trace, &certs(2.0, 1.0)));
    robust::mark_covered(&mut all);
    for b in ["B1", "B2"] {
        assert_eq!(named(&all, "lyapunov_derivative", b).covered_by, Some(CheckId::IssTrace));
        assert_eq!(named(&all, "lyapunov_trace", b).covered_by, Some(CheckId::IssTrace));
        assert_eq!(named(&all, "switching_nonincreasing", b).covered_by, Some(CheckId::SwitchingIss));
    }
    assert_eq!(robust::counterparts(CheckId::NoZeno), &[] as &[CheckId]);
}

#[test]
fn a_behavior_without_a_certificate_is_not_verified() {
    let m = legs(Toy::new(2.0));
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &[Some(toy_certificate(0, 2.0, 1.0)), None]);
    for name in ["iss_trace", "ultimate_bound", "switching_iss"] {
        let c = named(&r, name, "B2");
        assert_eq!(c.status, Status::OutsideAssumptions, "{}", c.summary);
        assert!(!c.passed && !c.fails());
    }
    // B1's start after B2 follows a behavior without a certificate: not judged as passed
    let s = named(&r, "switching_iss", "B1");
    assert_eq!(s.status, Status::Failed, "{}", s.summary);
    assert!(s.summary.contains("without a certificate"), "{}", s.summary);
}

#[test]
fn a_start_from_rest_passes_switching_iss() {
    // legs whose targets are where the vehicle already is: after each reset nu = 0, within
    // the reset gain (0, no integral errors) times the bound before
    let m = mission(Toy::new(2.0), &[(0, 0.0, 5.0), (1, 0.0, 5.0), (0, 0.0, 5.0)], 0.0, 2.0);
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    assert!(r.iter().all(|c| c.passed), "{r:#?}");
    assert_eq!(named(&r, "switching_iss", "B1").figures["starts"], Value::from(1));
    assert_eq!(named(&r, "switching_iss", "B2").figures["starts"], Value::from(1));
}

#[test]
fn the_reset_gain_is_the_generalized_eigenvalue_on_the_integral_errors() {
    let cert = |p: Vec<Vec<f64>>, names: &[&str]| RobustCertificate {
        alpha: 1.0,
        gamma: 1.0,
        gamma_integral: 1.0,
        p,
        boxes: Vec::new(),
        names: names.iter().map(|s| s.to_string()).collect(),
        sigma_names: Vec::new(),
        envelope_statement: "test".into(),
        decay: None,
    };
    // P_i = [[2, 1], [1, 3]] on (nu, e): Schur complement on e = 3 - 1/2 = 5/2; P_j,ee = 5
    let from = cert(vec![vec![2.0, 1.0], vec![1.0, 3.0]], &["nu", "e"]);
    let to = cert(vec![vec![1.0, 0.0], vec![0.0, 5.0]], &["nu2", "e"]);
    assert!((reset_gain(&from, &to).unwrap() - 2.0).abs() < 1e-12);
    // two integral errors: the largest ratio
    let from = cert(
        vec![vec![1.0, 0.0, 0.0], vec![0.0, 2.0, 0.0], vec![0.0, 0.0, 4.0]],
        &["nu", "e_u", "e_w"],
    );
    let to = cert(vec![vec![3.0, 0.0], vec![0.0, 2.0]], &["e_u", "e_w"]);
    assert!((reset_gain(&from, &to).unwrap() - 1.5).abs() < 1e-12);
    // integral errors that do not correspond: no gain
    let other = cert(vec![vec![1.0]], &["e_q"]);
    assert!(reset_gain(&from, &other).is_none());
    let none = cert(vec![vec![1.0]], &["nu"]);
    assert_eq!(reset_gain(&none, &none), Some(0.0), "no integral errors: nothing is left");
    assert!(reset_gain(&none, &to).is_none());
}

fn figure(c: &CheckResult, key: &str) -> f64 {
    c.figures[key].as_f64().unwrap_or_else(|| panic!("{key}: {:?}", c.figures[key]))
}

#[test]
fn the_bound_is_the_certified_exponential_on_a_perfect_model() {
    // k = 2 against alpha = 1: V~ = e^-4t, B = e^-2t; after the first row the largest
    // V~ / B is at the second row, e^-(2 dt)
    let m = legs(Toy::new(2.0));
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    let iss = named(&r, "iss_trace", "B1");
    let expected = (-2.0f64 * 0.01).exp() / (1.0 + robust::ROBUST_REL_TOLERANCE);
    assert!((figure(iss, "max_v_over_bound") - expected).abs() < 1e-6, "{}", iss.summary);
    assert_eq!(figure(iss, "max_v_over_bound_t"), 0.01);
    // slower than certified (k = 2, alpha = 2.5): V~ = V0 e^-4t against B = V0 e^-5t, with
    // the absolute slack ROBUST_ABS_TOLERANCE (1 + V0): the ratio grows like e^t until the
    // slack takes over, and its largest value over the first activation's rows is the figure
    let sys = Toy {
        k_claimed: 3.0,
        ..Toy::new(2.0)
    };
    let m = legs(sys);
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(3.0, 2.5));
    let iss = named(&r, "iss_trace", "B1");
    let ratio = figure(iss, "max_v_over_bound");
    let a = &trace.activations[0];
    let v0 = trace.state(a.row_start)[0].powi(2);
    let (expected, at) = (a.row_start + 1..a.row_end)
        .map(|k| {
            let t = trace.t[k];
            let v = v0 * (-4.0 * t).exp();
            let allowed = v0 * (-5.0 * t).exp() * (1.0 + robust::ROBUST_REL_TOLERANCE) + robust::ROBUST_ABS_TOLERANCE * (1.0 + v0);
            (v / allowed, t)
        })
        .fold((0.0, 0.0), |w, x| if x.0 > w.0 { x } else { w });
    assert!(expected > 1.0, "the slower loop must fail: {expected}");
    assert!((ratio / expected - 1.0).abs() < 1e-3, "{ratio} vs {expected}");
    assert!(
        (figure(iss, "max_v_over_bound_t") - at).abs() < 0.05,
        "{} vs {at}",
        figure(iss, "max_v_over_bound_t")
    );
    assert!(iss.summary.contains(&format!("{ratio:.3} x")), "{}", iss.summary);
}

#[test]
fn the_ultimate_bound_is_sqrt_gamma_d2_over_two_alpha_w() {
    let (m, trace) = pushed();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    for (b, w) in [("B1", 1.0), ("B2", 2.0)] {
        let ub = named(&r, "ultimate_bound", b);
        let c = &ub.figures["coordinates"][0];
        // gamma = w / (2 (k - alpha)) = w / 2; V~ <= gamma d^2 / (2 alpha) = w 0.09 / 4;
        // |nu| <= sqrt(0.0225): 0.15 whatever w
        let bound = c["bound"].as_f64().unwrap();
        assert!((bound - 0.15).abs() < 1e-3, "{b}: {bound} (w {w})");
        // the error settles at d / k = 0.15: the scalar bound is tight
        let settled = c["settled_max"].as_f64().unwrap();
        assert!((settled - 0.15).abs() < 1e-3, "{b}: {settled}");
        assert!(c["bound_over_measured"].as_f64().unwrap() >= 1.0);
        assert!(figure(ub, "max_error_over_bound") <= 1.0 && figure(ub, "max_error_over_bound") > 0.99);
    }
    // without a departure nothing settles: no figure after a transient
    let m = legs(Toy::new(2.0));
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    let c = &named(&r, "ultimate_bound", "B1").figures["coordinates"][0];
    assert!(c["settled_max"].is_null() && c["bound"].is_null(), "{c}");
}

#[test]
fn the_envelope_is_a_closed_box_with_a_rounding_slack() {
    // one B1 leg from x = -1 toward 0: x in [-1, 0)
    let m = mission(Toy::new(2.0), &[(0, 0.0, 5.0)], -1.0, 1.0);
    let trace = m.simulate().unwrap();
    let with_box = |c: f64, r: f64| {
        let mut cs = certs(2.0, 1.0);
        cs[0].as_mut().unwrap().boxes = vec![(c, r)];
        named(&robust::check(&m, &trace, &cs), "iss_trace", "B1").status
    };
    assert_eq!(with_box(-0.5, 0.5), Status::Passed, "the boundary is inside");
    assert_eq!(
        with_box(-0.5, 0.5 - 1.5e-12),
        Status::Passed,
        "within the slack 1e-12 (1 + |c| + |r|)"
    );
    assert_eq!(with_box(-0.5, 0.5 - 1e-9), Status::OutsideAssumptions);
    assert_eq!(with_box(-0.5, 0.5 - 1e-6), Status::OutsideAssumptions);
    assert_eq!(with_box(0.5, 0.5), Status::OutsideAssumptions, "the box [0, 1] misses x = -1");
    assert_eq!(with_box(-1.0, f64::INFINITY), Status::Passed, "an unbounded coefficient");
}

#[test]
fn behaviors_that_never_ran_get_no_robust_checks() {
    let m = mission(Toy::new(2.0), &[(0, 0.0, 5.0)], -1.0, 1.0);
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    let names: Vec<(&str, Option<&str>)> = r.iter().map(|c| (c.name.as_str(), c.behavior.as_deref())).collect();
    assert_eq!(
        names,
        [
            ("structure_proof", Some("B1")),
            ("iss_trace", Some("B1")),
            ("ultimate_bound", Some("B1")),
            ("switching_iss", Some("B1"))
        ]
    );
}

#[test]
fn coverage_is_per_behavior() {
    let na =
        |name: &'static str, b: &str| CheckResult::new(name.parse().unwrap(), Some(b.into()), false, "x".into(), Vec::new()).outside("why");
    let ok = |name: &'static str, b: &str| CheckResult::new(name.parse().unwrap(), Some(b.into()), true, "x".into(), Vec::new());
    let mut v = vec![
        na("lyapunov_trace", "B1"),
        ok("iss_trace", "B2"),
        na("switching_nonincreasing", "B2"),
        na("iss_trace", "B1"),
    ];
    robust::mark_covered(&mut v);
    assert_eq!(v[0].covered_by, None, "B2's iss_trace does not judge B1, and B1's is not judged");
    assert_eq!(v[2].covered_by, None, "no switching_iss of B2");
    assert_eq!(v[3].covered_by, None, "B1's lyapunov_trace is itself not judged");
    let mut v = vec![
        na("lyapunov_derivative", "B1"),
        ok("iss_trace", "B1"),
        na("ultimate_bound", "B2"),
        ok("lyapunov_trace", "B2"),
    ];
    robust::mark_covered(&mut v);
    assert_eq!(v[0].covered_by, Some(CheckId::IssTrace));
    assert_eq!(v[2].covered_by, Some(CheckId::LyapunovTrace));
    assert_eq!(v[1].covered_by, None, "judged checks are not covered");
}

#[test]
fn a_start_carrying_only_integral_errors_is_within_the_reset_gain() {
    // treat the toy's coordinate as an integral error (kept by the reset): with every target
    // 0 the reset leaves nu unchanged, and V~_2(start) = w2 nu^2 <= (w2 / w1) B1(end)
    let m = mission(Toy::new(2.0), &[(0, 0.0, 5.0), (1, 0.0, 5.0), (0, 0.0, 5.0)], -1.0, 2.0);
    let trace = m.simulate().unwrap();
    let mut c = certs(2.0, 1.0);
    for x in c.iter_mut().flatten() {
        x.names = vec!["e".into()];
    }
    assert_eq!(reset_gain(c[0].as_ref().unwrap(), c[1].as_ref().unwrap()), Some(2.0));
    let r = robust::check(&m, &trace, &c);
    let s = named(&r, "switching_iss", "B2");
    assert!(s.passed, "{}", s.summary);
    assert_eq!(figure(s, "starts"), 1.0);
    // V~2(start) / (gain B1(end) (1 + 1e-6) + 1e-12 (1 + V~1(t0))), B1(end) = e^-10 at t = 5
    // (and V~1(end) ~ e^-20: the ratio is ~ e^-10)
    let ratio = figure(s, "max_start_over_allowed");
    let row = trace.activations[1].row_start;
    let v2 = 2.0 * trace.state(row)[0].powi(2);
    let allowed = 2.0 * (-10f64).exp() * (1.0 + robust::ROBUST_REL_TOLERANCE) + robust::ROBUST_ABS_TOLERANCE * 2.0;
    assert!((ratio / (v2 / allowed) - 1.0).abs() < 1e-12, "{ratio} vs {}", v2 / allowed);
    assert!((ratio / (-10f64).exp() - 1.0).abs() < 1e-3, "{ratio}");
    assert_eq!(figure(s, "max_start_over_allowed_t"), 5.0);
    let s1 = named(&r, "switching_iss", "B1");
    assert!(s1.passed && figure(s1, "max_start_over_allowed_t") == 10.0, "{}", s1.summary);
}

#[test]
fn the_bound_accumulates_the_disturbance_at_the_certified_rate() {
    // a constant d = 0.3 from t0 = 0 with V~(0) = 1, at alpha = 1/2 (gamma = 1/3):
    // B(t) = e^-t + gamma d^2 (1 - e^-t)
    let (m, trace) = pushed();
    let (v, bound) = robust::series(&m, &trace, &certs(2.0, 0.5));
    assert_eq!((v.len(), bound.len()), (trace.len(), trace.len()));
    for want in [0.0, 0.5, 1.0, 2.5, 5.0] {
        let k = trace.t.iter().position(|t| (t - want).abs() < 1e-9).unwrap();
        let decay = (-want).exp();
        let expected = decay + 0.09 / 3.0 * (1.0 - decay);
        assert!((bound[k] - expected).abs() < 1e-12, "t = {want}: {} vs {expected}", bound[k]);
        let e = trace.state(k)[0] - trace.state(k)[1];
        assert!((v[k] - e * e).abs() < 1e-15, "V~ = w nu^2 with w = 1");
    }
    // without a certificate: NaN
    let (v, bound) = robust::series(&m, &trace, &[None, None]);
    assert!(v.iter().chain(&bound).all(|x| x.is_nan()));
}

#[test]
fn the_coordinate_figure_is_the_largest_error_over_its_bound_at_any_row() {
    // P~ = [[w]]: |nu| / sqrt((P~^-1) allowed) = sqrt(V~ / allowed), at every row of each
    // activation, with allowed = B (1 + rel) + abs (1 + V~(t0))
    let (m, trace) = pushed();
    coordinate_figures_are_the_largest_ratios(&m, &trace, &certs(2.0, 1.0));
    // slower than certified: the ratio grows row by row past 1, each row a new worst
    let slower = legs(Toy {
        k_claimed: 3.0,
        ..Toy::new(2.0)
    });
    let trace = slower.simulate().unwrap();
    coordinate_figures_are_the_largest_ratios(&slower, &trace, &certs(3.0, 2.5));
    // barely slower: the ratio rises from its first row's 1 to its largest below sqrt(2)
    // (where comparing the squared ratio against twice the worst, not its square, misses it)
    let worst = coordinate_figures_are_the_largest_ratios(&slower, &trace, &certs(3.0, 2.05));
    assert!(worst > 1.05 && worst < 2f64.sqrt(), "{worst}");
}

fn coordinate_figures_are_the_largest_ratios(
    m: &cfbs_core::sim::Mission<Toy>,
    trace: &cfbs_core::sim::trace::Trace,
    c: &[Option<RobustCertificate>],
) -> f64 {
    let (v, bound) = robust::series(m, trace, c);
    let r = robust::check(m, trace, c);
    let mut worst = 0.0f64;
    for (b, name) in [(0, "B1"), (1, "B2")] {
        let expected = trace
            .activations
            .iter()
            .filter(|a| a.behavior == b)
            .flat_map(|a| {
                let v0 = v[a.row_start];
                (a.row_start..a.row_end).map(move |k| (k, v0))
            })
            .map(|(k, v0)| {
                let allowed = bound[k] * (1.0 + robust::ROBUST_REL_TOLERANCE) + robust::ROBUST_ABS_TOLERANCE * (1.0 + v0);
                (v[k] / allowed).sqrt()
            })
            .fold(0.0, f64::max);
        let got = figure(named(&r, "ultimate_bound", name), "max_error_over_bound");
        assert!((got / expected - 1.0).abs() < 1e-12, "{name}: {got} vs {expected}");
        worst = worst.max(got);
    }
    worst
}

#[test]
fn the_bound_takes_in_a_disturbance_only_from_the_rows_around_each_step() {
    // a push d = 0.3 only during [2, 2.5) s of the first activation (B1, 0-5 s): the bound
    // is the bare decay V~(0) e^(-2 alpha t) until a step's window of three rows (the row
    // before, its own, the next) reaches the push, and only the push's rows feed it
    let mut sys = Toy::new(2.0);
    sys.bias = 0.3;
    sys.pulse = Some((2.0, 2.5));
    sys.departures = vec!["a push".into()];
    let m = legs(sys);
    let trace = m.simulate().unwrap();
    let (alpha, c) = (1.0, certs(2.0, 1.0));
    let (v, bound) = robust::series(&m, &trace, &c);
    let a = &trace.activations[0];
    let v0 = v[a.row_start];
    let rows = a.row_start..a.row_end;
    // the rows whose own field has the push: p..=q
    let p = rows.clone().find(|&k| trace.t[k] >= 2.0).unwrap();
    let q = rows.clone().rfind(|&k| trace.t[k] < 2.5).unwrap();
    let forced = |k: usize| bound[k] - v0 * (-2.0 * alpha * trace.t[k]).exp();
    for (k, b) in bound.iter().enumerate().take(p - 1).skip(a.row_start) {
        assert!(forced(k).abs() <= 1e-15 * b, "row {k} (t = {}): forced {}", trace.t[k], forced(k));
    }
    assert!(forced(p - 1) > 1e-6, "row p - 1: the next row's push is in its step");
    // after the push: from the second row on whose window misses row q, the forced part
    // only decays at the certified rate
    for k in q + 2..a.row_end {
        let step = (-2.0 * alpha * (trace.t[k] - trace.t[k - 1])).exp();
        assert!(
            (forced(k) - forced(k - 1) * step).abs() <= 1e-12 * forced(k),
            "row {k} (t = {}): {} against {}",
            trace.t[k],
            forced(k),
            forced(k - 1) * step
        );
    }
    let grown = forced(q + 1) - forced(q) * (-2.0 * alpha * (trace.t[q + 1] - trace.t[q])).exp();
    assert!(grown > 1e-9, "row q + 1: its step still reaches row q");
}

#[test]
fn a_v_tilde_that_is_not_finite_fails_every_robust_check() {
    // from x = 1e200, V~ overflows to inf: a ratio inf / inf is NaN, never above the worst
    // so far, and the checks of B2 (whose bound is inf too) passed
    let m = common::mission(Toy::new(2.0), &[(0, 0.0, 5.0), (1, 1.0, 5.0), (0, 0.0, 5.0)], 1e200, 2.0);
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    assert_eq!(r.len(), 8);
    for c in r.iter().filter(|c| c.name != "structure_proof") {
        assert_eq!(c.status, Status::Failed, "{}: {}", c.name, c.summary);
        assert!(c.summary.contains("not a finite number"), "{}", c.summary);
    }
}

#[test]
fn the_nominal_claim_gives_the_checks_the_nominal_loop_gives() {
    // a toy without push or drift says it is its nominal form but for its readout: the
    // robust checks then take the recorded field for the nominal one where the readout
    // shows no saturation; the checks must be those of evaluating the nominal loop at
    // every row, on perfect and slower-than-certified loops, with and without saturation
    for (k, k_claimed, alpha, saturation) in [(2.0, 2.0, 1.0, f64::INFINITY), (2.0, 3.0, 2.5, 0.5), (2.0, 2.0, 1.0, 0.3)] {
        let results = [true, false].map(|claims_nominal| {
            let sys = Toy {
                k_claimed,
                saturation,
                claims_nominal,
                ..Toy::new(k)
            };
            assert_eq!(sys.nominal_but_for_readout(), claims_nominal);
            let m = legs(sys);
            let trace = m.simulate().unwrap();
            robust::check(&m, &trace, &certs(k_claimed, alpha))
        });
        assert!(!results[0].is_empty());
        for (a, b) in results[0].iter().zip(&results[1]) {
            assert_eq!(
                (a.name, &a.behavior, a.status, &a.summary),
                (b.name, &b.behavior, b.status, &b.summary)
            );
            assert_eq!(a.figures, b.figures, "{} {:?}", a.name, a.behavior);
        }
    }
}

/// Of nested envelopes the checks take, per behavior, the narrowest that holds every row of
/// its activations, and the narrowest when none does (so the checks say where it left).
#[test]
fn the_narrowest_envelope_that_holds_a_run_is_the_one_judged() {
    let (m, trace) = pushed();
    // x runs from -1 to about 1.15 under the push (B1's first leg starts at -1)
    let with_radius = |b: usize, r: f64| RobustCertificate {
        boxes: vec![(0.0, r)],
        ..toy_certificate(b, 2.0, 1.0)
    };
    let sets: Vec<Vec<RobustCertificate>> = (0..2)
        .map(|b| vec![with_radius(b, 0.5), with_radius(b, 5.0), with_radius(b, 50.0)])
        .collect();
    let chosen = robust::narrowest_holding(&m, &trace, &sets);
    for (b, c) in chosen.iter().enumerate() {
        assert_eq!(c.as_ref().unwrap().boxes[0].1, 5.0, "B{}", b + 1);
    }
    // none holds: the narrowest, whose checks report the exit
    let tight: Vec<Vec<RobustCertificate>> = (0..2).map(|b| vec![with_radius(b, 0.5), with_radius(b, 0.6)]).collect();
    let chosen = robust::narrowest_holding(&m, &trace, &tight);
    assert_eq!(chosen[0].as_ref().unwrap().boxes[0].1, 0.5);
    let r = robust::check(&m, &trace, &chosen);
    assert_eq!(named(&r, "iss_trace", "B1").status, Status::OutsideAssumptions);
    // a behavior with no certificate has none
    assert!(robust::narrowest_holding(&m, &trace, &[Vec::new(), sets[1].clone()])[0].is_none());
}

/// The errors at the start carried through the declared dynamics (docs/CHECKS.md): under a
/// push the bound on what is left is the push's alone, and a loop that is not the declared
/// one fails that comparison even where it is faster than declared (its `V~` stays within
/// the certified decay, so the bound of the start alone would let it pass).
#[test]
fn a_loop_faster_than_its_declaration_fails_once_the_start_is_carried() {
    let (m, trace) = pushed();
    let r = robust::check(&m, &trace, &certs(2.0, 1.0));
    let iss = named(&r, "iss_trace", "B1");
    assert_eq!(iss.status, Status::Passed, "{}", iss.summary);
    // nu - e^(-2 t) nu(0) obeys w' = -2 w + 0.3 from 0: the bound gamma d^2 (1 - e^(-2t)) / 2
    // is met with room only for the integration's slack
    let carried = figure(iss, "max_carried_over_bound");
    assert!(carried > 0.5 && carried <= 1.0, "{carried}");

    let mut sys = Toy {
        k_claimed: 1.5,
        ..Toy::new(2.0)
    };
    sys.bias = 0.3;
    sys.departures = vec!["a constant push".into()];
    let m = legs(sys);
    let trace = m.simulate().unwrap();
    let r = robust::check(&m, &trace, &certs(1.5, 0.5));
    let iss = named(&r, "iss_trace", "B1");
    assert!(figure(iss, "max_v_over_bound") <= 1.0, "{}", iss.summary);
    assert_eq!(iss.status, Status::Failed, "{}", iss.summary);
    assert!(iss.summary.contains("known response"), "{}", iss.summary);
}
