//! Mutants beyond the CLI faults: each property the suite checks fails on a controller or
//! planner broken in the way that property guards against.

mod common;

use cfbs::checks::{check_mission, trace_monotone, zeno};
use cfbs::planner::signal::Signal;
use cfbs::vehicles::second_order::closed_loop::SecondOrderMode;
use common::{mission, second_order_loop, sine, Gains};

fn b1() -> SecondOrderMode {
    SecondOrderMode::B1 { x1c: sine(1.0, 1.0) }
}

fn b2() -> SecondOrderMode {
    SecondOrderMode::B2 {
        x2c: Signal::Constant { value: 2.0 },
    }
}

/// `lyapunov_trace`: without the backstepping term and with weak gains
/// (K1 K2 p2 < 1/4, so the cross term nu1 nu2 can dominate), V rises during B1.
#[test]
fn trace_check_catches_a_rising_v() {
    let g = Gains {
        k1: 0.2,
        k2_b1: 0.2,
        ..Gains::paper()
    };
    let mut sys = second_order_loop("1", "1", 0.0, &g);
    sys.controller.drop_backstepping = true;
    let m = mission(sys.clone(), vec![(b1(), 20.0)], [0.0, 0.0, 3.0], 1.0);
    let trace = m.simulate().unwrap();
    let c = trace_monotone::check(&trace, 0);
    assert!(!c.passed, "{}", c.summary);
    // and the same mission with the controller intact passes
    sys.controller.drop_backstepping = false;
    let m = mission(sys, vec![(b1(), 20.0)], [0.0, 0.0, 3.0], 1.0);
    let trace = m.simulate().unwrap();
    assert!(trace_monotone::check(&trace, 0).passed);
}

/// `switching_nonincreasing`: without the Theorem-2 reset the starts of both behaviors
/// carry filter and xi transients, and V at a later start exceeds an earlier one.
#[test]
fn switching_check_catches_a_skipped_reset() {
    let sys = second_order_loop("1", "1", 0.0, &Gains::paper());
    let mut m = mission(sys, vec![(b1(), 5.0), (b2(), 5.0), (b1(), 5.0), (b2(), 5.0)], [0.0, 0.0, 1.0], 1.0);
    assert!(check_mission(&m, &m.simulate().unwrap()).iter().all(|c| c.passed));
    m.planner.reset_on_switch = false;
    let checks = check_mission(&m, &m.simulate().unwrap());
    let failed: Vec<_> = checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect();
    assert!(failed.contains(&"switching_nonincreasing"), "{failed:?}");
}

/// With a single shared integrator the starts' values are `1/2 Ki_i p2_i e^2`, and each
/// behavior keeps `|e|` non-increasing (`V_i >= 1/2 Ki_i p2_i e^2` and `V_i' <= 0`), so the
/// condition holds even when the integral weights differ between B1 and B2. (With several
/// integrators, as on the AUV, differing weights can break it.)
#[test]
fn one_integrator_tolerates_mismatched_integral_weights() {
    let mut sys = second_order_loop("1", "1", 0.0, &Gains::paper());
    sys.controller.b2.ki = 1.0;
    sys.controller.b2.p2 = 3.0;
    let m = mission(
        sys,
        vec![(b2(), 5.0), (b1(), 5.0), (b2(), 5.0), (b1(), 5.0), (b2(), 5.0)],
        [0.0, 0.0, 1.0],
        1.0,
    );
    let checks = check_mission(&m, &m.simulate().unwrap());
    assert!(checks.iter().all(|c| c.passed), "{checks:#?}");
}

/// `no_zeno`: a planner whose segments are shorter than the dwell it promises.
#[test]
fn zeno_check_catches_a_dwell_violation() {
    let sys = second_order_loop("1", "1", 0.0, &Gains::paper());
    let m = mission(sys, vec![(b1(), 0.2), (b2(), 0.2), (b1(), 5.0)], [0.0, 0.0, 1.0], 1.0);
    let mut plan = m.planner.clone();
    plan.min_dwell = 0.0; // the broken planner does not enforce what the mission requires
    let broken = cfbs::sim::Mission { planner: plan, ..m };
    let trace = broken.simulate().unwrap();
    let c = zeno::check(&trace, 1.0, 10.0);
    assert!(!c.passed, "{}", c.summary);
}

/// Every mutant of the project's own list (`.ci/mutants.toml`) applies to the code as it is:
/// its `from` text occurs exactly once in its file, so no mutant silently stops mutating.
#[test]
fn the_mutant_list_applies_to_the_code() {
    let list: toml::Table = toml::from_str(&std::fs::read_to_string(".ci/mutants.toml").unwrap()).unwrap();
    let mutants = list["mutant"].as_array().unwrap();
    assert!(mutants.len() >= 40, "{} mutants", mutants.len());
    for m in mutants {
        let (name, file, from) = (
            m["name"].as_str().unwrap(),
            m["file"].as_str().unwrap(),
            m["from"].as_str().unwrap(),
        );
        let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{name}: {file}: {e}"));
        assert_eq!(text.matches(from).count(), 1, "{name}: `from` in {file}");
        assert_ne!(from, m["to"].as_str().unwrap(), "{name}: changes nothing");
    }
}
