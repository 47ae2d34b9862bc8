//! `disturbance_budget` on the toy system: a push within its stated bound passes (to the
//! comparison's tolerance, from both sides), one beyond it fails, a loop that states no
//! bound gets no check, and the stated ultimate bound is `gamma dbar^2 / (2 alpha)`.

mod common;

use cfbs_core::checks::budget::{self, BUDGET_REL_TOLERANCE};
use cfbs_core::checks::Status;
use common::{mission, toy_certificate, Toy};

fn run(push: f64, stated: Option<f64>) -> Vec<cfbs_core::checks::CheckResult> {
    let mut sys = Toy::new(2.0);
    sys.bias = push;
    sys.budget = stated;
    sys.departures = vec!["a constant push".into()];
    let m = mission(sys, &[(0, 0.0, 5.0), (1, 1.0, 5.0)], -1.0, 2.0);
    let trace = m.simulate().unwrap();
    let certs = vec![Some(toy_certificate(0, 2.0, 1.0)), Some(toy_certificate(1, 2.0, 1.0))];
    budget::check(&m, &trace, &certs)
}

#[test]
fn a_push_within_its_stated_bound_passes_and_one_beyond_fails() {
    let r = run(0.3, Some(0.3));
    assert_eq!(r.len(), 2, "one per behavior");
    for c in &r {
        assert_eq!(c.status, Status::Passed, "{}", c.summary);
        let b = &c.figures["budgets"][0];
        assert!((b["max_measured"].as_f64().unwrap() - 0.3).abs() < 1e-12, "{b}");
        assert!((b["max_budget"].as_f64().unwrap() - 0.3).abs() < 1e-12, "{b}");
    }
    // just inside and just outside the relative tolerance
    let inside = run(0.3, Some(0.3 * (1.0 - 0.5 * BUDGET_REL_TOLERANCE)));
    assert!(inside.iter().all(|c| c.status == Status::Passed), "{inside:#?}");
    let outside = run(0.3, Some(0.3 * (1.0 - 2.0 * BUDGET_REL_TOLERANCE)));
    assert!(outside.iter().all(|c| c.status == Status::Failed), "{outside:#?}");
    let beyond = run(0.3, Some(0.1));
    let c = &beyond[0];
    assert_eq!(c.status, Status::Failed);
    assert!(
        (c.figures["max_measured_over_budget"].as_f64().unwrap() - 3.0).abs() < 1e-5,
        "{}",
        c.summary
    );
    assert!(c.summary.contains("push adds 3.000 x its stated budget"), "{}", c.summary);
    let t = c.figures["max_measured_over_budget_t"].as_f64().unwrap();
    assert!((0.0..=5.0).contains(&t), "B1 ran from 0 to 5 s: {t}");
    // a stated bound of 0: the absolute floor 1e-12 decides
    let tiny = run(0.5 * budget::BUDGET_ABS_TOLERANCE, Some(0.0));
    assert!(tiny.iter().all(|c| c.status == Status::Passed), "{tiny:#?}");
    let small = run(2.0 * budget::BUDGET_ABS_TOLERANCE, Some(0.0));
    assert!(small.iter().all(|c| c.status == Status::Failed), "{small:#?}");
    // a push the other way is within a symmetric bound too
    assert!(run(-0.3, Some(0.3)).iter().all(|c| c.status == Status::Passed));
}

#[test]
fn no_stated_bound_no_check() {
    assert!(run(0.3, None).is_empty());
}

#[test]
fn the_stated_ultimate_bound_follows_from_the_budget() {
    // toy certificate: V~ = w nu^2, alpha 1, gamma = w / (2 (k - alpha)) = w / 2
    let r = run(0.1, Some(0.3));
    for (b, c) in r.iter().enumerate() {
        let w = common::WEIGHTS[b];
        let gamma = w / 2.0;
        let v = gamma * 0.09 / 2.0;
        assert!(
            (c.figures["stated_v_bound"].as_f64().unwrap() - v).abs() < 1e-12,
            "{}",
            c.figures["stated_v_bound"]
        );
        let e = c.figures["stated_error_bounds"][0]["bound"].as_f64().unwrap();
        assert!((e - (v / w).sqrt()).abs() < 1e-12, "{e}");
    }
}

#[test]
fn a_departure_without_a_stated_bound_enters_the_stated_bound_measured() {
    let mut sys = Toy::new(2.0);
    sys.bias = 0.1;
    sys.drift = 0.2;
    sys.budget = Some(0.3);
    sys.departures = vec!["a constant push and a drift".into()];
    let m = mission(sys, &[(0, 0.0, 5.0), (1, 1.0, 5.0)], -1.0, 2.0);
    let trace = m.simulate().unwrap();
    // alpha 1/2: gamma = w / (2 (k - alpha)) = w / 3
    let certs = vec![Some(toy_certificate(0, 2.0, 0.5)), Some(toy_certificate(1, 2.0, 0.5))];
    let r = budget::check(&m, &trace, &certs);
    for (b, c) in r.iter().enumerate() {
        assert_eq!(c.status, Status::Passed, "{}", c.summary);
        assert_eq!(c.figures["measured_not_budgeted"], serde_json::json!(["drift"]));
        // V~ <= gamma dbar^2 / (2 alpha), dbar^2 = 0.3^2 (the push's budget) + 0.2^2 (the
        // drift as measured)
        let w = common::WEIGHTS[b];
        let v = (w / 3.0) * (0.09 + 0.04) / (2.0 * 0.5);
        assert!(
            (c.figures["stated_v_bound"].as_f64().unwrap() - v).abs() < 1e-12,
            "{}",
            c.figures["stated_v_bound"]
        );
    }
}

#[test]
fn only_the_behaviors_that_ran_are_judged_on_their_own_activations() {
    let mut sys = Toy::new(2.0);
    sys.bias = 0.3;
    sys.budget = Some(0.1);
    sys.departures = vec!["a constant push".into()];
    // B1 alone, twice: one result, for B1, over its two activations
    let m = mission(sys, &[(0, 0.0, 5.0), (0, 1.0, 5.0)], -1.0, 2.0);
    let trace = m.simulate().unwrap();
    let certs = vec![Some(toy_certificate(0, 2.0, 1.0)), Some(toy_certificate(1, 2.0, 1.0))];
    let r = budget::check(&m, &trace, &certs);
    assert_eq!(r.len(), 1, "{r:#?}");
    assert_eq!(r[0].behavior.as_deref(), Some("B1"));
    assert_eq!(r[0].status, Status::Failed);
}

#[test]
fn a_budget_that_is_not_finite_fails() {
    // an infinite stated bound: every ratio measured / inf is 0, and the check passed on a
    // budget that bounds nothing (its stated ultimate bound is infinite too)
    let r = run(0.3, Some(f64::INFINITY));
    assert_eq!(r.len(), 2);
    for c in &r {
        assert_eq!(c.status, Status::Failed, "{}", c.summary);
        assert!(c.summary.contains("not a finite number"), "{}", c.summary);
    }
}

#[test]
fn variants_sharing_the_control_give_the_same_checks_from_the_recorded_rows() {
    // a push with a stated bound and a drift without: the nominal loop, both channels and
    // the budget's extremes are variants; with `shares` their fields come from the rows
    let run = |shares: bool| {
        let mut sys = Toy::new(2.0);
        (sys.bias, sys.drift, sys.budget, sys.shares) = (0.3, -0.1, Some(0.4), shares);
        sys.departures = vec!["a constant push".into(), "a drift".into()];
        let calls = sys.after_readout.clone();
        let m = mission(sys, &[(0, 0.0, 5.0), (1, 1.0, 5.0)], -1.0, 2.0);
        let trace = m.simulate().unwrap();
        let certs = vec![Some(toy_certificate(0, 2.0, 1.0)), Some(toy_certificate(1, 2.0, 1.0))];
        let mut checks = budget::check(&m, &trace, &certs);
        checks.extend(cfbs_core::checks::robust::check(&m, &trace, &certs));
        (checks, calls.load(std::sync::atomic::Ordering::Relaxed), trace.len())
    };
    let (evaluated, none, _) = run(false);
    let (from_rows, calls, rows) = run(true);
    assert_eq!(none, 0);
    // the nominal field at every row; the budget's rows: nominal, 2 channels, 2 extremes
    assert!(
        calls >= rows + 5 * (rows / budget::BUDGET_STRIDE),
        "{calls} fields from {rows} rows"
    );
    assert_eq!(
        evaluated.len(),
        10,
        "per behavior: structure_proof, iss_trace, ultimate_bound, switching_iss; and the budget"
    );
    assert_eq!(from_rows, evaluated);
}
