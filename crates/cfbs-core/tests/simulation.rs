//! The simulator on the toy system (`common`): RK4's stage times, the readout it records at
//! each row, and a state that stops being a number.

mod common;

use cfbs_core::sim::rk4::Rk4;
use cfbs_core::sim::SimError;
use cfbs_core::system::ClosedLoop;
use common::{mission, Mode, Toy};

#[test]
fn rk4_takes_its_stages_at_the_start_the_midpoint_and_the_end() {
    // x' = t^3 alone: RK4 is then Simpson's rule, exact for a cubic, so one step from t0
    // gains (t1^4 - t0^4) / 4 to rounding, and any other stage time misses it
    let sys = Toy {
        ramp: 1.0,
        ..Toy::new(0.0)
    };
    let mode = Mode { behavior: 0, target: 0.0 };
    let mut rk = Rk4::new(3, sys.readout_names().len());
    let mut out = [0.0; 3];
    for (t0, h) in [(1.0, 0.5), (0.0, 2.0), (3.0, 0.25)] {
        rk.step(&sys, &mode, t0, &[0.0, 0.0, 0.0], h, &mut out);
        let exact = ((t0 + h).powi(4) - f64::powi(t0, 4)) / 4.0;
        assert!((out[0] - exact).abs() <= 1e-12 * exact, "from {t0} by {h}: {} vs {exact}", out[0]);
        assert_eq!(rk.first_stage()[0], f64::powi(t0, 3));
    }
}

#[test]
fn the_trace_records_the_readout_of_the_evaluation_each_step_started_with() {
    // the toy's readout is x - f; two behaviors, so one switch
    let m = mission(Toy::new(2.0), &[(0, 1.0, 1.0), (1, -1.0, 1.0)], 0.0, 0.5);
    let trace = m.simulate().unwrap();
    assert_eq!(trace.readout_names, m.system.readout_names());
    assert_eq!(trace.readout_names, vec!["error".to_string()]);
    let mut recorded = 0;
    for a in &trace.activations {
        let mode = &m.planner.segments[a.segment].mode;
        for k in a.row_start..a.row_end {
            let z = trace.state(k);
            let fresh = m.system.readout(mode, trace.t[k], z);
            assert_eq!(fresh, vec![z[0] - z[1]]);
            match trace.readout_at(k) {
                Some(r) => {
                    assert_eq!(r, &fresh[..], "row {k}");
                    recorded += 1;
                }
                None => assert_eq!(k + 1, a.row_end, "row {k} has no readout"),
            }
        }
    }
    // every row but the last of each activation
    assert_eq!(recorded, trace.len() - trace.activations.len());
}

#[test]
fn a_state_that_stops_being_a_number_stops_the_run_by_name() {
    // x' = 1e200 (x - f): x overflows within a few steps
    let m = mission(Toy::new(-1e200), &[(0, 1.0, 1.0)], 0.0, 0.5);
    match m.simulate() {
        Err(SimError::NonFinite { t, state, value }) => {
            assert_eq!(state, "x");
            assert!(!value.is_finite() && t > 0.0 && t < 0.1, "{value} at {t}");
        }
        other => panic!("expected a non-finite state, got {other:?}"),
    }
}
