//! The planner's pieces on their own: command signals and their derivatives, guard values,
//! arming, segment choice, the memoryless (`zero-dwell`) supervision and its mutant.
#![allow(clippy::disallowed_methods)] // (the platform's functions are a reference or a test input here)

mod common;

use cfbs_core::planner::leg::Leg;
use cfbs_core::planner::signal::Signal;
use cfbs_core::planner::{Guard, Planner, PlannerState, Segment, SegmentEnd, Supervision};
use common::{mission, Mode, Toy};

#[test]
fn a_sine_and_its_derivatives() {
    let s = Signal::Sine {
        amplitude: 2.0,
        omega: 3.0,
        phase: 0.5,
        offset: 1.0,
    };
    let t = 0.7f64;
    let arg = 3.0 * t + 0.5;
    assert!((s.eval(t) - (1.0 + 2.0 * arg.sin())).abs() < 1e-14);
    assert!((s.derivative(t, 1) - 2.0 * 3.0 * arg.cos()).abs() < 1e-13);
    assert!((s.derivative(t, 2) + 2.0 * 9.0 * arg.sin()).abs() < 1e-12);
    assert!((s.derivative(t, 3) + 2.0 * 27.0 * arg.cos()).abs() < 1e-11);
    assert!(s.is_smooth());
    // through a dual number: the derivative of the value is the first derivative
    let d = s.eval(num_dual::Dual64::new(t, 1.0));
    assert!((d.eps - s.derivative(t, 1)).abs() < 1e-13);
}

#[test]
fn a_signals_peak_is_its_largest_magnitude() {
    let sine = Signal::Sine {
        amplitude: -2.0,
        omega: 3.0,
        phase: 0.5,
        offset: -1.5,
    };
    assert_eq!(sine.peak(), 3.5);
    // sampled, the sine reaches its peak and never passes it
    let sampled = (0..20_000).map(|k| sine.eval(k as f64 * 1e-4).abs()).fold(0.0, f64::max);
    assert!(sampled <= 3.5 && sampled > 3.5 - 1e-6, "{sampled}");
    let step = Signal::Step {
        time: 1.0,
        before: 0.5,
        after: -4.0,
    };
    assert_eq!(step.peak(), 4.0);
    assert_eq!(Signal::Constant { value: -7.25 }.peak(), 7.25);
}

#[test]
fn a_leg_moves_at_its_speed_and_stops_at_its_end() {
    let leg = Leg {
        from: [1.0, -2.0, 3.0],
        to: [4.0, 2.0, 3.0],
        speed: 0.5,
    };
    // |to - from| = 5: 2 s in, 1 m along the direction (0.6, 0.8, 0)
    assert_eq!(leg.at(0.0), [1.0, -2.0, 3.0]);
    let p = leg.at(2.0);
    for (x, want) in p.iter().zip([1.6, -1.2, 3.0]) {
        assert!((x - want).abs() < 1e-15, "{p:?}");
    }
    assert_eq!(leg.at(10.0), [4.0, 2.0, 3.0], "at the end after 10 s");
    assert_eq!(leg.at(1e9), [4.0, 2.0, 3.0], "and it stays there");
    assert_eq!(leg.at(-1.0), [1.0, -2.0, 3.0], "not before its start");
    let still = Leg {
        from: [2.0, 2.0],
        to: [2.0, 2.0],
        speed: 1.0,
    };
    assert_eq!(still.at(5.0), [2.0, 2.0], "a leg of length 0 stays at its point");
}

#[test]
fn a_step_and_a_constant() {
    let s = Signal::Step {
        time: 2.0,
        before: -1.0,
        after: 4.0,
    };
    assert_eq!(s.eval(1.999), -1.0);
    assert_eq!(s.eval(2.0), 4.0, "the value from the step time on");
    assert_eq!(s.eval(3.0), 4.0);
    assert_eq!(s.derivative(1.0, 1), 0.0);
    assert_eq!(s.derivative(3.0, 2), 0.0);
    assert!(!s.is_smooth());
    let c = Signal::Constant { value: 7.5 };
    assert_eq!((c.eval(9.0), c.derivative(9.0, 1)), (7.5, 0.0));
    assert!(c.is_smooth());
}

#[test]
fn a_signal_with_a_non_finite_number_is_refused_by_name() {
    assert!(Signal::Constant { value: 1.0 }.validate().is_ok());
    let e = Signal::Sine {
        amplitude: 1.0,
        omega: f64::NAN,
        phase: 0.0,
        offset: 0.0,
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.field, "omega");
    assert!(e.reason.contains("finite"), "{}", e.reason);
    let e = Signal::Step {
        time: 1.0,
        before: 0.0,
        after: f64::INFINITY,
    }
    .validate()
    .unwrap_err();
    assert_eq!(e.field, "after");
    assert_eq!(Signal::Constant { value: f64::NEG_INFINITY }.validate().unwrap_err().field, "value");
}

#[test]
fn guard_values() {
    let arrival = Guard::Arrival {
        states: vec![0, 2],
        target: vec![1.0, -2.0],
        radius: 0.5,
    };
    // distance from (4, 2) to (1, -2) is 5
    assert!((arrival.value(0.0, &[4.0, 99.0, 2.0]) - (0.5 - 5.0)).abs() < 1e-15);
    assert!((arrival.value(0.0, &[1.0, 0.0, -1.75]) - 0.25).abs() < 1e-15);
    let rising = Guard::Threshold {
        state: 1,
        state_name: "f".into(),
        threshold: Signal::Sine {
            amplitude: 1.0,
            omega: 1.0,
            phase: 0.0,
            offset: 0.0,
        },
        rising: true,
    };
    let t = 0.5f64;
    assert!((rising.value(t, &[0.0, 2.0, 0.0]) - (2.0 - t.sin())).abs() < 1e-15);
    let falling = Guard::Threshold {
        state: 1,
        state_name: "f".into(),
        threshold: Signal::Constant { value: 3.0 },
        rising: false,
    };
    assert_eq!(falling.value(0.0, &[0.0, 2.0, 0.0]), 1.0);
}

fn two_segments(supervision: Supervision) -> Planner<Mode> {
    Planner {
        segments: vec![
            Segment {
                mode: Mode { behavior: 0, target: 0.0 },
                end: SegmentEnd::Guard(Guard::Threshold {
                    state: 0,
                    state_name: "x".into(),
                    threshold: Signal::Constant { value: 0.5 },
                    rising: true,
                }),
            },
            Segment {
                mode: Mode { behavior: 1, target: 1.0 },
                end: SegmentEnd::Guard(Guard::Threshold {
                    state: 0,
                    state_name: "x".into(),
                    threshold: Signal::Constant { value: 0.0 },
                    rising: true,
                }),
            },
        ],
        min_dwell: 1.0,
        hysteresis: 0.25,
        reset_on_switch: true,
        supervision,
    }
}

#[test]
fn arming_and_the_last_segments_guard() {
    let p = two_segments(Supervision::Sequence);
    // the guard x - 0.5 is armed where it is <= -0.25
    assert!(p.enter(0, 0.0, &[0.25, 0.0, 0.0]).armed);
    assert!(!p.enter(0, 0.0, &[0.3, 0.0, 0.0]).armed);
    assert!(!p.enter(0, 0.0, &[0.6, 0.0, 0.0]).armed);
    let mut s = p.enter(0, 0.0, &[0.3, 0.0, 0.0]);
    p.observe(&mut s, 0.1, &[0.26, 0.0, 0.0]);
    assert!(!s.armed);
    p.observe(&mut s, 0.2, &[0.2, 0.0, 0.0]);
    assert!(s.armed);
    p.observe(&mut s, 0.3, &[0.9, 0.0, 0.0]);
    assert!(s.armed, "arming is kept");
    // the last segment runs to the end: no guard, no time event, no decision
    assert!(p.guard(1).is_none());
    assert!(p.guard(0).is_some());
    let last = PlannerState {
        segment: 1,
        t_start: 0.0,
        armed: true,
    };
    assert_eq!(p.next_time_event(&last), None);
    assert_eq!(p.decide(&last, 5.0, &[9.0, 0.0, 0.0], true), None);
    // a guarded segment's time event is the end of its dwell
    let first = PlannerState {
        segment: 0,
        t_start: 2.0,
        armed: true,
    };
    assert_eq!(p.next_time_event(&first), Some(3.0));
    assert_eq!(p.decide(&first, 2.5, &[0.9, 0.0, 0.0], false), None, "within the dwell");
    assert_eq!(p.decide(&first, 3.0, &[0.9, 0.0, 0.0], false), Some(1));
    assert_eq!(p.decide(&first, 2.9, &[0.9, 0.0, 0.0], true), Some(1), "at the time event");
    assert_eq!(p.decide(&first, 3.5, &[0.4, 0.0, 0.0], false), None, "guard below 0");
    let unarmed = PlannerState { armed: false, ..first };
    assert_eq!(p.decide(&unarmed, 3.5, &[0.9, 0.0, 0.0], false), None, "not armed");
    // a timed segment: the later of its duration and the dwell
    let mut timed = two_segments(Supervision::Sequence);
    timed.segments[0].end = SegmentEnd::Duration(0.5);
    assert_eq!(timed.next_time_event(&first), Some(3.0));
    timed.segments[0].end = SegmentEnd::Duration(4.0);
    assert_eq!(timed.next_time_event(&first), Some(6.0));
    assert_eq!(timed.decide(&first, 6.0, &[0.0; 3], true), Some(1));
    assert_eq!(timed.decide(&first, 6.0, &[0.0; 3], false), None);
}

#[test]
fn the_zero_dwell_mutant_is_memoryless() {
    let guard = Guard::Threshold {
        state: 0,
        state_name: "x".into(),
        threshold: Signal::Constant { value: 0.5 },
        rising: true,
    };
    let p = two_segments(Supervision::Sequence).zero_dwell_mutant(guard.clone(), 1, 0);
    assert_eq!(p.min_dwell, 0.0);
    assert_eq!(p.hysteresis, 0.0);
    assert_eq!(
        p.supervision,
        Supervision::Memoryless {
            guard: guard.clone(),
            high: 1,
            low: 0
        }
    );
    assert_eq!(p.segments, two_segments(Supervision::Sequence).segments);
    // it starts in whichever segment the guard says, and switches whenever the side changes
    assert_eq!(p.start(0.0, &[0.7, 0.0, 0.0]).segment, 1);
    assert_eq!(p.start(0.0, &[0.5, 0.0, 0.0]).segment, 1, "at 0 the guard holds");
    assert_eq!(p.start(0.0, &[0.2, 0.0, 0.0]).segment, 0);
    let s = p.start(0.0, &[0.2, 0.0, 0.0]);
    assert_eq!(p.decide(&s, 0.0, &[0.2, 0.0, 0.0], false), None);
    assert_eq!(p.decide(&s, 0.0, &[0.6, 0.0, 0.0], false), Some(1));
    let s = p.start(0.0, &[0.6, 0.0, 0.0]);
    assert_eq!(p.decide(&s, 0.0, &[0.6, 0.0, 0.0], false), None);
    assert_eq!(p.decide(&s, 0.0, &[0.4, 0.0, 0.0], false), Some(0));
    assert_eq!(p.next_time_event(&s), None);
    assert!(p.guard(0).is_some() && p.guard(1).is_some(), "the one guard decides every segment");
    // simulated, it chatters: the run stops at max_switches and the Zeno check fails
    let mut m = mission(Toy::new(3.0), &[(0, 1.0, 1.0), (1, 0.0, 1.0)], 0.0, 1.0);
    m.planner = m.planner.zero_dwell_mutant(guard, 1, 0);
    m.config.max_switches = 50;
    let trace = m.simulate().unwrap();
    assert!(trace.stopped_early.is_some(), "{} switches", trace.switches.len());
    let zeno = cfbs_core::checks::check_mission(&m, &trace).pop().unwrap();
    assert!(!zeno.passed, "{}", zeno.summary);
}
