//! The checks on simulated missions of the toy system (`common`): what `check_mission`
//! returns for a mission inside the assumptions, for each planted fault, and outside the
//! assumptions; and the planner's minimum dwell on random missions whose timed and guarded
//! segments are shorter and longer than the dwell, in every switch direction.
#![allow(clippy::disallowed_methods)] // (the platform's functions are a reference or a test input here)

mod common;

use cfbs_core::checks::switching::{self, reset_defect, starts};
use cfbs_core::checks::{check_mission, CheckResult, Status, MAX_DERIVATIVE_SAMPLES};
use cfbs_core::planner::signal::Signal;
use cfbs_core::planner::{Guard, SegmentEnd};
use common::{crossing, mission, Toy};
use proptest::prelude::*;
use serde_json::Value;

fn named<'a>(results: &'a [CheckResult], name: &str, behavior: Option<&str>) -> &'a CheckResult {
    results
        .iter()
        .find(|r| r.name == name && r.behavior.as_deref() == behavior)
        .unwrap_or_else(|| panic!("no {name} {behavior:?} in {results:#?}"))
}

/// From x = -1: B1 to 0, B2 to 1, B1 to 0, B2 to 1. Each start of a behavior is nearer its
/// target than the one before (from x = +1 the second B2 start would be *farther*, by
/// e^-20: the check is right to fail that mission).
fn back_and_forth(sys: Toy) -> cfbs_core::sim::Mission<Toy> {
    mission(sys, &[(0, 0.0, 5.0), (1, 1.0, 5.0), (0, 0.0, 5.0), (1, 1.0, 5.0)], -1.0, 2.0)
}

#[test]
fn a_mission_inside_the_assumptions_passes_every_check() {
    let m = back_and_forth(Toy::new(2.0));
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    let names: Vec<(&str, Option<&str>)> = results.iter().map(|r| (r.name.as_str(), r.behavior.as_deref())).collect();
    assert_eq!(
        names,
        [
            ("lyapunov_derivative", Some("B1")),
            ("lyapunov_trace", Some("B1")),
            ("switching_nonincreasing", Some("B1")),
            ("identity_proof", Some("B1")),
            ("lyapunov_derivative", Some("B2")),
            ("lyapunov_trace", Some("B2")),
            ("switching_nonincreasing", Some("B2")),
            ("identity_proof", Some("B2")),
            ("no_zeno", None),
        ]
    );
    for r in &results {
        assert_eq!(r.status, Status::Passed, "{}: {}", r.name, r.summary);
        assert!(
            !r.figures.contains_key("saturated_states_left_out"),
            "nothing saturated: {}",
            r.summary
        );
        assert!(!r.summary.contains("left out"), "{}", r.summary);
    }
    // every row sampled, at the row and perturbed around it
    let rows_b1: usize = trace
        .activations
        .iter()
        .filter(|a| a.behavior == 0)
        .map(|a| a.row_end - a.row_start)
        .sum();
    assert_eq!(
        named(&results, "lyapunov_derivative", Some("B1")).figures["samples"],
        Value::from(2 * rows_b1)
    );
    // the starts of B1: V = 1/2 at t = 0 (x = -1, target 0) and ~1/2 at t = 10
    let s = starts(&trace, 0);
    assert_eq!(s.len(), 2);
    assert_eq!(s[0], (0.0, 0.5));
    assert!(s[1].0 == 10.0 && s[1].1 < 0.5, "{s:?}");
    assert_eq!(reset_defect(&m, &trace, 0).0, 0.0, "the reset is idempotent");
}

#[test]
fn a_start_value_that_rises_fails_switching_nonincreasing() {
    // B1 to 0 from x = 0.5 (V = 1/8), B2 to 1, then B1 to -1: V at that start ~ 2
    let m = mission(Toy::new(2.0), &[(0, 0.0, 5.0), (1, 1.0, 5.0), (0, -1.0, 5.0)], 0.5, 2.0);
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    let r = named(&results, "switching_nonincreasing", Some("B1"));
    assert_eq!(r.status, Status::Failed, "{}", r.summary);
    assert_eq!(r.figures["reset_applied"], Value::Bool(true), "a rise, not a skipped reset");
    assert!(r.summary.contains("rose from 1.250000e-1"), "{}", r.summary);
    assert!(r.summary.contains("start at t = 10.000000 s"), "{}", r.summary);
    // everything else still holds
    for other in results.iter().filter(|x| !std::ptr::eq(*x, r)) {
        assert!(other.passed, "{}: {}", other.name, other.summary);
    }
}

#[test]
fn a_skipped_reset_fails_switching_with_its_defect() {
    let mut m = back_and_forth(Toy::new(2.0));
    m.planner.reset_on_switch = false;
    let trace = m.simulate().unwrap();
    let r = switching::check(&m, &trace, 1);
    assert!(!r.passed, "{}", r.summary);
    assert_eq!(r.figures["reset_applied"], Value::Bool(false));
    // at each B2 start the filter still holds B1's target 0 where the reset sets it to 1:
    // relative defect 1 / (1 + 0)
    let (defect, at) = reset_defect(&m, &trace, 1);
    assert!((defect - 1.0).abs() < 1e-3 && (at == 5.0 || at == 15.0), "{defect} at {at}");
    assert!(
        r.summary.contains(&format!("reset was not applied at the start at t = {at:.6} s")),
        "{}",
        r.summary
    );
    let parsed = r.figures["reset_defect"].as_f64().unwrap();
    assert_eq!(parsed, defect);
}

#[test]
fn the_reset_defect_is_relative_to_one_plus_the_entry_and_the_first_worst_is_reported() {
    // a hand-made trace: two B2 starts at x = 3 with the filter at 3; B2's reset sets it to
    // 1: the filter entry is off by 2, relative to 1 + |3| (V, 0 before and 4 after, is not
    // what is compared: the state is)
    let m = mission(Toy::new(2.0), &[(0, 0.0, 1.0), (1, 1.0, 1.0), (1, 1.0, 1.0)], 0.0, 0.5);
    let trace = cfbs_core::sim::trace::Trace {
        state_names: vec!["x".into(), "f".into(), "r".into()],
        behavior_names: vec!["B1".into(), "B2".into()],
        t: vec![0.0, 1.0, 2.0],
        segment: vec![0, 1, 2],
        z: vec![0.0, 0.0, 0.0, 3.0, 3.0, 0.0, 3.0, 3.0, 0.0],
        v: vec![0.0, 0.0, 4.5, 9.0, 4.5, 9.0],
        activations: [(0, 0), (1, 1), (1, 2)]
            .into_iter()
            .map(|(behavior, row)| cfbs_core::sim::trace::Activation {
                behavior,
                segment: row,
                t_start: row as f64,
                row_start: row,
                row_end: row + 1,
            })
            .collect(),
        ..Default::default()
    };
    assert_eq!(reset_defect(&m, &trace, 1), (0.5, 1.0));
    assert_eq!(reset_defect(&m, &trace, 0).0, 0.0, "B1's start at the filter's value");
}

#[test]
fn a_reset_that_keeps_the_filter_rates_is_invisible_to_v() {
    // V does not depend on the rate state r, so a reset that skips it changes no check;
    // docs/CHECKS.md says why the theorem does not need it (the rates enter no V_i).
    // (proofs/theorems-ch2.md, "What the reset must set"). Beside the full reset: both pass
    // every check, the runs differ after the first start, and V at each start is the same
    // function of the state before it (the rates enter no V_i)
    let mut sys = Toy::new(2.0);
    sys.reset_rates = false;
    let mut m = back_and_forth(sys);
    m.initial[2] = 3.0;
    let trace = m.simulate().unwrap();
    assert!(check_mission(&m, &trace).iter().all(|r| r.passed));
    let mut full = m.clone();
    full.system.reset_rates = true;
    let full_trace = full.simulate().unwrap();
    assert!(check_mission(&full, &full_trace).iter().all(|r| r.passed));
    assert!(!trace.switches.is_empty());
    let differ = (0..trace.len().min(full_trace.len())).any(|k| trace.state(k) != full_trace.state(k));
    assert!(differ, "keeping the rates changes the run");
    for (a, b) in trace.switches.iter().zip(&full_trace.switches).take(1) {
        // the first start follows the same activation: the same state, the same V
        assert_eq!(a.v_at_start, b.v_at_start);
    }
}

#[test]
fn a_wrong_decrease_fails_the_derivative_check_only() {
    let sys = Toy {
        k_claimed: 2.0 * (1.0 + 1e-4),
        ..Toy::new(2.0)
    };
    let m = back_and_forth(sys);
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    for b in ["B1", "B2"] {
        let r = named(&results, "lyapunov_derivative", Some(b));
        assert_eq!(r.status, Status::Failed, "{}", r.summary);
        assert!(named(&results, "lyapunov_trace", Some(b)).passed);
    }
}

#[test]
fn a_rising_v_fails_the_trace_check() {
    // x' = -k (x - f) with k < 0: V grows during every activation
    let m = back_and_forth(Toy::new(-0.1));
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    let r = named(&results, "lyapunov_trace", Some("B1"));
    assert_eq!(r.status, Status::Failed, "{}", r.summary);
    assert_eq!(r.figures["activations"], Value::from(2));
    // the derivative identity still holds (W = k e^2 is negative, as claimed): the trace
    // check is what catches it, and V' <= bound fails in the derivative check too
    assert_eq!(named(&results, "lyapunov_derivative", Some("B1")).status, Status::Failed);
}

#[test]
fn departures_put_every_lyapunov_check_outside_the_assumptions() {
    let mut sys = Toy::new(2.0);
    sys.departures = vec!["current 0.1 m/s".into(), "noise".into()];
    sys.bias = 0.1;
    let m = back_and_forth(sys);
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    for r in &results[..8] {
        assert_eq!(r.status, Status::OutsideAssumptions, "{}: {}", r.name, r.summary);
        assert!(!r.passed && !r.fails());
        assert!(
            r.summary
                .starts_with("outside the theorem's assumptions (current 0.1 m/s, noise): "),
            "{}",
            r.summary
        );
    }
    assert_eq!(results[8].status, Status::Passed, "Zeno is a planner property");
    // so is the reset: skipped, it fails whatever the conditions
    let mut m = m;
    m.planner.reset_on_switch = false;
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    let s = named(&results, "switching_nonincreasing", Some("B2"));
    assert_eq!(s.status, Status::Failed, "{}", s.summary);
    assert_eq!(named(&results, "lyapunov_trace", Some("B2")).status, Status::OutsideAssumptions);
}

#[test]
fn saturated_states_are_left_out_and_their_activations_not_judged() {
    // saturation beyond |x - f| = 0.5: the start of each activation (|e| = 1) saturates
    let sys = Toy {
        saturation: 0.5,
        ..Toy::new(2.0)
    };
    let m = back_and_forth(sys);
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    let d = named(&results, "lyapunov_derivative", Some("B1"));
    assert!(d.passed, "{}", d.summary);
    let left_out = d.figures["saturated_states_left_out"].as_u64().unwrap();
    assert!(
        left_out > 0 && d.summary.contains(&format!("({left_out} saturated states left out)")),
        "{}",
        d.summary
    );
    let rows: usize = trace
        .activations
        .iter()
        .filter(|a| a.behavior == 0)
        .map(|a| a.row_end - a.row_start)
        .sum();
    assert_eq!(d.figures["samples"].as_u64().unwrap() + left_out, 2 * rows as u64);
    let t = named(&results, "lyapunov_trace", Some("B1"));
    assert_eq!(t.status, Status::OutsideAssumptions, "{}", t.summary);
    assert!(
        t.summary
            .contains("the actuator saturates during this behavior, first at t = 0.000 s"),
        "{}",
        t.summary
    );
    let s = named(&results, "switching_nonincreasing", Some("B2"));
    assert_eq!(s.status, Status::OutsideAssumptions, "{}", s.summary);
    assert!(s.summary.contains("during the run, first at t = 0.000 s"), "{}", s.summary);
    // a skipped reset is still judged, saturation or not
    let mut m = m;
    m.planner.reset_on_switch = false;
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    assert_eq!(named(&results, "switching_nonincreasing", Some("B2")).status, Status::Failed);
}

#[test]
fn every_sampled_state_saturated_is_not_a_pass() {
    let sys = Toy {
        saturation: 0.0,
        ..Toy::new(2.0)
    };
    let m = back_and_forth(sys);
    let trace = m.simulate().unwrap();
    let results = check_mission(&m, &trace);
    let d = named(&results, "lyapunov_derivative", Some("B1"));
    assert_eq!(d.status, Status::OutsideAssumptions, "{}", d.summary);
    assert!(d.summary.contains("every sampled state saturated"), "{}", d.summary);
}

#[test]
fn long_traces_are_sampled_at_a_stride() {
    let mut m = mission(Toy::new(0.01), &[(0, 0.0, 150.0)], 1.0, 1.0);
    m.config.dt = 0.001;
    let trace = m.simulate().unwrap();
    assert!(trace.len() > MAX_DERIVATIVE_SAMPLES);
    let results = check_mission(&m, &trace);
    let samples = results[0].figures["samples"].as_u64().unwrap() as usize;
    let stride = trace.len().div_ceil(MAX_DERIVATIVE_SAMPLES / 2);
    assert_eq!(samples, 2 * trace.len().div_ceil(stride));
    assert!(samples <= MAX_DERIVATIVE_SAMPLES, "{samples}");
    assert_eq!(results.len(), 5, "one behavior active (four checks), and Zeno");
}

#[test]
fn a_small_bias_in_the_field_is_caught() {
    // x' = -k e + 1e-3: V' = e x' differs from -W = -k e^2 by 1e-3 e, relative 1e-3 / (k e)
    let sys = Toy {
        bias: 1e-3,
        ..Toy::new(2.0)
    };
    let mut m = mission(sys, &[(0, 0.0, 5.0)], 0.0, 1.0);
    m.initial[0] = 0.0;
    let trace = m.simulate().unwrap();
    let r = &check_mission(&m, &trace)[0];
    assert_eq!(r.status, Status::Failed, "{}", r.summary);
}

/// A random toy mission: alternating behaviors and targets, each segment timed or guarded
/// on `x` crossing the middle between its target and the previous one, durations and the
/// dwell drawn around each other.
fn random_mission() -> impl Strategy<Value = (Vec<(bool, f64)>, f64, f64)> {
    (prop::collection::vec((any::<bool>(), 0.2f64..8.0), 2..8), 0.5f64..5.0, 0.0f64..0.3)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn no_two_switches_are_closer_than_the_dwell((segments, dwell, hysteresis) in random_mission()) {
        let legs: Vec<(usize, f64, f64)> = segments.iter().enumerate().map(|(k, &(_, d))| (k % 2, (k % 2) as f64, d)).collect();
        let mut m = mission(Toy::new(3.0), &legs, 0.0, dwell);
        m.planner.hysteresis = hysteresis;
        for (k, &(guarded, _)) in segments.iter().enumerate() {
            // a B1 leg (target 0) ends when x falls below 0.5, a B2 leg when it rises above
            if guarded {
                m.planner.segments[k].end = crossing(0.5, k % 2 == 1);
            }
        }
        m.config.t_end = segments.iter().map(|s| s.1.max(dwell)).sum::<f64>() + 2.0 * dwell;
        let trace = m.simulate().unwrap();
        let mut last = 0.0;
        for s in &trace.switches {
            prop_assert!(s.t - last >= dwell - 1e-9, "{} -> {} at {} s, {} s after the previous switch (dwell {dwell})", s.from, s.to, s.t, s.t - last);
            last = s.t;
        }
        prop_assert!(check_mission(&m, &trace).last().unwrap().passed);
        // a timed segment ends at max(duration, dwell) after its start
        for (k, a) in trace.activations.iter().enumerate().take(trace.activations.len() - 1) {
            if let SegmentEnd::Duration(d) = m.planner.segments[a.segment].end {
                let end = trace.activations[k + 1].t_start;
                prop_assert!((end - a.t_start - d.max(dwell)).abs() < 1e-9, "segment {} from {} to {end}, duration {d}, dwell {dwell}", a.segment, a.t_start);
            }
        }
    }
}

#[test]
fn a_guard_waits_for_the_dwell_and_for_its_hysteresis() {
    // B1 toward 0 from x = 1; ends when x < 0.5, which happens at t = ln 2 / 3 ~ 0.23 s
    let mut m = mission(Toy::new(3.0), &[(0, 0.0, 1.0), (1, 1.0, 5.0)], 1.0, 2.0);
    m.planner.segments[0].end = crossing(0.5, false);
    let trace = m.simulate().unwrap();
    assert_eq!(trace.switches.len(), 1);
    assert_eq!(
        trace.switches[0].t, 2.0,
        "held for the dwell, to the time event: {:?}",
        trace.switches
    );
    // with no dwell, the crossing itself, located to the event tolerance
    m.planner.min_dwell = 0.0;
    m.required_dwell = 0.0;
    let trace = m.simulate().unwrap();
    let expected = (2.0f64).ln() / 3.0;
    assert!(
        (trace.switches[0].t - expected).abs() < 1e-6,
        "{} vs {expected}",
        trace.switches[0].t
    );
    // a guard that starts on the firing side is not armed until the hysteresis is crossed
    // (x falls toward 0 from 0.45; it fires below 0.5 but is armed only above 0.6)
    let mut m = mission(Toy::new(3.0), &[(0, 0.0, 1.0), (1, 1.0, 5.0)], 0.45, 0.0);
    m.planner.segments[0].end = crossing(0.5, false);
    m.planner.hysteresis = 0.1;
    let trace = m.simulate().unwrap();
    assert!(trace.switches.is_empty(), "never armed: {:?}", trace.switches);
    // from 0.65 it is armed at the start and fires at the crossing
    m.initial[0] = 0.65;
    let trace = m.simulate().unwrap();
    let expected = (0.65f64 / 0.5).ln() / 3.0;
    assert!((trace.switches[0].t - expected).abs() < 1e-9, "{:?} vs {expected}", trace.switches);
}

#[test]
fn a_guard_armed_during_its_segment_fires_after_it() {
    // x stays at 1; the threshold 1 + 3/2 sin t: the guard x - threshold starts at 0 (not
    // armed, hysteresis 0.1), falls below -0.1 (armed as the steps are observed), and
    // fires when it is back at 0, at t = pi
    let mut m = mission(Toy::new(3.0), &[(0, 1.0, 1.0), (1, 0.0, 5.0)], 1.0, 0.0);
    m.planner.segments[0].end = SegmentEnd::Guard(Guard::Threshold {
        state: 0,
        state_name: "x".into(),
        threshold: Signal::Sine {
            amplitude: 1.5,
            omega: 1.0,
            phase: 0.0,
            offset: 1.0,
        },
        rising: true,
    });
    m.planner.hysteresis = 0.1;
    m.config.t_end = 6.0;
    let trace = m.simulate().unwrap();
    assert_eq!(trace.switches.len(), 1, "{:?}", trace.switches);
    assert!((trace.switches[0].t - std::f64::consts::PI).abs() < 1e-9, "{:?}", trace.switches);
}

#[test]
fn the_last_segment_has_no_time_event() {
    // a last segment of 0.5 s in a 1 s run with dt 0.3: rows on the grid and the end only
    let mut m = mission(Toy::new(3.0), &[(0, 0.0, 0.5)], 1.0, 0.2);
    m.config.dt = 0.3;
    m.config.t_end = 1.0;
    let trace = m.simulate().unwrap();
    let t: Vec<f64> = trace.t.iter().map(|t| (t * 1e9).round() / 1e9).collect();
    assert_eq!(t, [0.0, 0.3, 0.6, 0.9, 1.0]);
    // a timed segment that is not the last ends exactly at its time event
    let mut m = mission(Toy::new(3.0), &[(0, 0.0, 0.5), (1, 1.0, 0.5)], 1.0, 0.2);
    m.config.dt = 0.3;
    let trace = m.simulate().unwrap();
    assert_eq!(trace.switches[0].t, 0.5);
}

/// The trace's applied field (what the robust checks read instead of evaluating the field
/// again) is the loop's field at every row a step started from, bit for bit, in the row's
/// own mode; and absent exactly where no step started: each activation's last row before a
/// switch and the run's last row.
#[test]
fn the_recorded_field_is_the_field_each_step_started_with() {
    use cfbs_core::system::ClosedLoop;
    let m = back_and_forth(Toy::new(2.0));
    let trace = m.simulate().unwrap();
    assert!(trace.switches.len() >= 3, "{:?}", trace.switches);
    let mut f = vec![0.0; trace.state_names.len()];
    for (ia, a) in trace.activations.iter().enumerate() {
        let mode = &m.planner.segments[a.segment].mode;
        for k in a.row_start..a.row_end {
            let last = k + 1 == a.row_end;
            match trace.field_at(k) {
                Some(applied) => {
                    assert!(!last, "row {k} ends activation {ia}: no step starts there");
                    m.system.field(mode, trace.t[k], trace.state(k), &mut f);
                    assert_eq!(applied, &f[..], "row {k} at t = {}", trace.t[k]);
                }
                None => assert!(
                    last,
                    "row {k} of activation {ia} (rows {}..{}) has no field",
                    a.row_start, a.row_end
                ),
            }
        }
    }
}
