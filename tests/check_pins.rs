//! The planner's minimum dwell on this crate's systems: random second-order missions whose
//! timed and guarded segments are shorter and longer than the dwell, and the AUV's
//! short-holds scenario. (Each check's comparisons are pinned on synthetic inputs in
//! `crates/cfbs-core/tests`.)

mod common;

use cfbs::planner::signal::Signal;
use cfbs::planner::{Guard, SegmentEnd};
use cfbs::vehicles::second_order::closed_loop::SecondOrderMode;
use common::{mission, second_order_loop, sine, Gains};
use proptest::prelude::*;

/// A random second-order mission: alternating behaviors, each segment timed or (for B2)
/// guarded on `x1` crossing a level, durations and the dwell drawn around each other.
fn random_mission() -> impl Strategy<Value = (Vec<(bool, f64, Option<f64>)>, f64)> {
    (
        prop::collection::vec((any::<bool>(), 0.2f64..8.0, prop::option::of(-0.5f64..0.5)), 2..7),
        0.5f64..5.0,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn no_two_switches_are_closer_than_the_dwell((segments, dwell) in random_mission()) {
        let sys = second_order_loop("1", "1", 0.0, &Gains::paper());
        let modes: Vec<(SecondOrderMode, f64)> = segments
            .iter()
            .enumerate()
            .map(|(k, (_, d, _))| {
                let m = if k % 2 == 0 {
                    SecondOrderMode::B1 { x1c: sine(1.0, 1.0) }
                } else {
                    SecondOrderMode::B2 { x2c: Signal::Constant { value: 2.0 } }
                };
                (m, *d)
            })
            .collect();
        let mut m = mission(sys, modes, [0.0, 0.0, 0.5], dwell);
        for (k, (guarded, _, level)) in segments.iter().enumerate() {
            if let (true, Some(level), 1) = (guarded, level, k % 2) {
                m.planner.segments[k].end = SegmentEnd::Guard(Guard::Threshold {
                    state: 0,
                    state_name: "x1".into(),
                    threshold: Signal::Constant { value: *level },
                    rising: true,
                });
            }
        }
        m.config.dt = 1e-2;
        m.config.t_end = segments.iter().map(|s| s.1.max(dwell)).sum::<f64>() + 1.0;
        let trace = m.simulate().unwrap();
        let mut last = 0.0;
        for s in &trace.switches {
            prop_assert!(s.t - last >= dwell - 1e-9, "{} -> {} at {} s, {} s after the previous switch (dwell {dwell})", s.from, s.to, s.t, s.t - last);
            last = s.t;
        }
        // timed segments shorter than the dwell are held for the dwell, longer ones end on time
        let timed_first = matches!(m.planner.segments[0].end, SegmentEnd::Duration(_));
        if timed_first {
            let expected = segments[0].1.max(dwell);
            prop_assert!(trace.switches.first().is_none_or(|s| (s.t - expected).abs() < 1e-9), "first switch at {:?}, expected {expected}", trace.switches.first().map(|s| s.t));
        }
    }
}

/// Scenario coverage of the planner's dwell on the AUV: holds shorter than the dwell, a leg
/// whose waypoint is reached before the dwell ends, a long hold and a long leg, both switch
/// directions (`scenarios/auv_short_holds.toml`): every switch exactly when the dwell or the
/// guard allows, and every check passes.
#[test]
fn short_holds_and_legs_wait_for_the_dwell() {
    let scn = cfbs::load_scenario(std::path::Path::new("scenarios/auv_short_holds.toml")).unwrap();
    let r = cfbs::run_scenario(&scn, "auv_short_holds.toml", &[], None).unwrap();
    assert_eq!(r.verdict, cfbs::report::RunVerdict::Passed, "{:#?}", r.checks);
    let t: Vec<(f64, &str, &str)> = r.switches.iter().map(|s| (s.t, s.from.as_str(), s.to.as_str())).collect();
    assert_eq!(t.len(), 4, "{t:?}");
    // a 2 s hold is held for the 5 s dwell; the 0.25 m leg arrives early and waits for it
    for (k, (at, from, to)) in [(5.0, "B2", "B1"), (10.0, "B1", "B2"), (15.0, "B2", "B1")].into_iter().enumerate() {
        assert!((t[k].0 - at).abs() < 1e-9 && t[k].1 == from && t[k].2 == to, "{k}: {:?}", t[k]);
    }
    // the long leg ends by arrival, after the dwell
    assert!(t[3].0 > 20.0 && t[3].1 == "B1", "{:?}", t[3]);
}
