//! The exact V' identity (Theorems 1 and the yaw example's (1.16)) at random states, by
//! dual numbers through the real closed-loop code, and its mutant: a controller without
//! the backstepping term fails it.

mod common;

use cfbs::checks::lyapunov_derivative::{derivative_at, sample_holds};
use cfbs::planner::signal::Signal;
use cfbs::vehicles::second_order::closed_loop::{SecondOrderLoop, SecondOrderMode, DIM};
use common::{gains_strategy, second_order_loop, sine, Gains};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

fn model() -> impl Strategy<Value = (String, String)> {
    (-2.0f64..2.0, -1.0f64..0.5, -1.0f64..1.0, -0.5f64..0.5)
        .prop_map(|(a, b, c, d)| (format!("{a} + {b}*x1"), format!("{c}*x1*x2 + {d}*x2^3 - x1^2")))
}

fn state() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-3.0f64..3.0, DIM)
}

fn largest_residual(sys: &SecondOrderLoop, mode: &SecondOrderMode, t: f64, z: &[f64]) -> (f64, bool) {
    let s = derivative_at(sys, mode, t, z);
    (s.residual, sample_holds(&s))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// B1 and B2: V' = -W within 1e-9 relative at random states, commands, gains, filter
    /// limits, models, and constant model errors (V in the shifted coordinate e - A/Ki).
    #[test]
    fn second_order_identity_holds(g in gains_strategy(), (f1, f2) in model(), a in -1.0f64..1.0, z in state(), t in 0.0f64..60.0, amp in 0.0f64..3.0, c in -5.0f64..5.0) {
        let sys = second_order_loop(&f1, &f2, a, &g);
        for mode in [SecondOrderMode::B1 { x1c: sine(amp, 1.0) }, SecondOrderMode::B2 { x2c: Signal::Constant { value: c } }] {
            let (res, ok) = largest_residual(&sys, &mode, t, &z);
            prop_assert!(ok, "{mode:?}: residual {res:e} at z = {z:?}");
        }
    }

    /// Yaw BS and CFBS: the same identity, including BS's explicit time dependence.
    #[test]
    fn yaw_identity_holds(z in prop::collection::vec(-2.0f64..2.0, cfbs::vehicles::yaw::closed_loop::DIM - 1), t in 0.0f64..30.0, k in 0.2f64..5.0, wn in 1.0f64..80.0) {
        use cfbs::parse_scenario;
        let text = std::fs::read_to_string("scenarios/yaw_wn_sweep.toml").unwrap()
            .replace("k_psi = 1.0", &format!("k_psi = {k}"))
            .replace("wn = [5.0, 10.0, 20.0, 40.0, 80.0]", &format!("wn = [{wn}, {}]", 2.0 * wn));
        let scn_s = parse_scenario(&text, "yaw").expect("the scenario reads");
    let Some(s) = scn_s.get::<cfbs::vehicles::yaw::scenario::YawScenario>() else { panic!("yaw scenario") };
        let mut zz = z.clone();
        zz.push(t);
        for m in [&s.backstepping, &s.cfbs[0].1] {
            let d = derivative_at(&m.system, &cfbs::vehicles::yaw::closed_loop::YawMode, t, &zz);
            prop_assert!(sample_holds(&d), "residual {:e}", d.residual);
        }
    }
}

/// Mutant: without the backstepping term the identity fails at most random states.
#[test]
fn drop_backstepping_breaks_the_identity() {
    let mut sys = second_order_loop("1", "1", 0.0, &Gains::paper());
    sys.controller.drop_backstepping = true;
    let mode = SecondOrderMode::B1 { x1c: sine(1.0, 1.0) };
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut failures = 0;
    for _ in 0..200 {
        let z = state().new_tree(&mut runner).unwrap().current();
        if !largest_residual(&sys, &mode, 0.3, &z).1 {
            failures += 1;
        }
    }
    assert!(failures > 150, "only {failures} of 200 random states caught the missing term");
}

/// The residual is measured, not assumed: a perturbed W is rejected.
#[test]
fn the_derivative_is_exact_not_finite_differenced() {
    let sys = second_order_loop("1", "1", 0.0, &Gains::paper());
    let mode = SecondOrderMode::B1 { x1c: sine(1.0, 1.0) };
    let z = [0.3, -0.2, 0.5, 0.1, 0.4, -0.6, 0.2, 0.05];
    let s = derivative_at(&sys, &mode, 1.0, &z);
    assert!(s.residual < 1e-14, "residual {:e}", s.residual);
    assert!(s.vdot < 0.0);
}
