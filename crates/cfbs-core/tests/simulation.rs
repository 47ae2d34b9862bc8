//! The simulator on the toy system (`common`): RK4's stage times, the readout it records at
//! each row, a state that stops being a number, the configurations it refuses, the last
//! step cut to the end time, the field evaluations a step costs, and the state a loop's
//! discrete part sees at each step's start.
#![allow(clippy::disallowed_methods)] // (the platform's functions are a reference or a test input here)

mod common;

use cfbs_core::real::Real;
use cfbs_core::sim::rk4::Rk4;
use cfbs_core::sim::{SimConfig, SimError};
use cfbs_core::system::{ClosedLoop, Structured};
use common::{mission, Mode, Toy, ToyBehavior};
use std::sync::atomic::Ordering;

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
    // the toy's readout is (x - f, x); two behaviors, so one switch
    let m = mission(Toy::new(2.0), &[(0, 1.0, 1.0), (1, -1.0, 1.0)], 0.0, 0.5);
    let trace = m.simulate().unwrap();
    assert_eq!(trace.readout_names, m.system.readout_names());
    assert_eq!(trace.readout_names, vec!["error".to_string(), "x".to_string()]);
    let mut recorded = 0;
    for a in &trace.activations {
        let mode = &m.planner.segments[a.segment].mode;
        for k in a.row_start..a.row_end {
            let z = trace.state(k);
            let fresh = m.system.readout(mode, trace.t[k], z);
            assert_eq!(fresh, vec![z[0] - z[1], z[0]]);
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

/// The toy without its readout: every provided method of the loop at its default.
struct Plain(Toy);

impl ClosedLoop for Plain {
    type Mode = Mode;
    type Behavior = ToyBehavior;

    fn state_names(&self) -> Vec<String> {
        self.0.state_names()
    }

    fn behavior_of(&self, mode: &Mode) -> ToyBehavior {
        self.0.behavior_of(mode)
    }

    fn field<T: Real>(&self, mode: &Mode, t: f64, z: &[T], dz: &mut [T]) {
        self.0.field(mode, t, z, dz)
    }

    fn reset(&self, mode: &Mode, t: f64, z: &mut [f64]) {
        self.0.reset(mode, t, z)
    }

    fn lyapunov<T: Real>(&self, behavior: ToyBehavior, z: &[T]) -> T {
        self.0.lyapunov(behavior, z)
    }

    fn decrease<T: Real>(&self, behavior: ToyBehavior, z: &[T]) -> T {
        self.0.decrease(behavior, z)
    }

    fn outputs(&self, mode: &Mode, t: f64, z: &[f64]) -> Vec<f64> {
        self.0.outputs(mode, t, z)
    }

    fn output_names(&self) -> Vec<String> {
        self.0.output_names()
    }
}

#[test]
fn a_loop_without_a_readout_runs_as_before_and_is_inside_its_assumptions() {
    let toy = mission(Toy::new(2.0), &[(0, 1.0, 1.0), (1, -1.0, 1.0)], 0.0, 0.5);
    let plain = cfbs_core::sim::Mission {
        system: Plain(toy.system.clone()),
        planner: toy.planner.clone(),
        initial: toy.initial.clone(),
        config: toy.config,
        required_dwell: toy.required_dwell,
        zeno_window: toy.zeno_window,
    };
    let (a, b) = (toy.simulate().unwrap(), plain.simulate().unwrap());
    assert!(a.t == b.t && a.z == b.z && a.v == b.v, "the runs differ");
    // (bit for bit: the fields are NaN at an activation's last row)
    let bits = |f: &[f64]| f.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert!(bits(&a.fields) == bits(&b.fields), "the recorded fields differ");
    assert!(b.readout_names.is_empty() && b.readouts.is_empty());
    let mode = &plain.planner.segments[0].mode;
    for k in 0..b.len() {
        assert_eq!(b.readout_at(k), None);
        assert_eq!(plain.system.readout(mode, b.t[k], b.state(k)), Vec::<f64>::new());
        assert_eq!(plain.system.outside_assumptions_at(mode, b.t[k], b.state(k)), None);
    }
}

/// The toy's structure, with the default field from a recorded row.
impl Structured for Plain {
    fn structure(&self, behavior: ToyBehavior) -> cfbs_kernel::structure::ErrorStructure {
        self.0.structure(behavior)
    }

    fn errors<T: Real>(&self, behavior: ToyBehavior, z: &[T]) -> Vec<T> {
        self.0.errors(behavior, z)
    }

    fn sigma<T: Real>(&self, behavior: ToyBehavior, z: &[T]) -> Vec<T> {
        self.0.sigma(behavior, z)
    }

    fn nominal(&self) -> Self {
        Plain(self.0.nominal())
    }
}

#[test]
fn a_loop_evaluates_its_own_field_where_it_takes_nothing_from_a_recorded_row() {
    // the default of `field_after_readout`: the loop's field, whatever the row says
    let plain = Plain(Toy::new(2.0));
    assert!(!plain.shares_control(&plain.nominal()));
    let mode = Mode { behavior: 0, target: 1.0 };
    for z in [[0.5, 1.0, 0.0], [-3.0, 2.0, 0.25]] {
        let mut own = [f64::NAN; 3];
        plain.field(&mode, 0.5, &z, &mut own);
        let mut from_row = [f64::NAN; 3];
        plain.field_after_readout(&mode, 0.5, &z, &[7.0; 3], &[9.0, 9.0], &mut from_row);
        assert_eq!(from_row, own);
    }
}

#[test]
fn the_trace_has_room_for_every_row_of_a_run_with_switches_and_no_more_than_a_margin() {
    // 101 segments of 0.055 s at dt = 0.01: every segment end cuts a step short (a time
    // event) and adds the reset's row, so the run has a quarter more rows than t_end / dt.
    // (The room reserved is then an odd number of rows, 875, so that a vector reserved for
    // half of them and doubled twice does not land on the same room by chance.)
    let segments: Vec<(usize, f64, f64)> = (0..101).map(|i| (i % 2, (i % 7) as f64 * 0.1, 0.055)).collect();
    let m = mission(Toy::new(2.0), &segments, 0.0, 0.05);
    let trace = m.simulate().unwrap();
    let rows = trace.len();
    let steps = (m.config.t_end / m.config.dt).ceil() as usize;
    assert!(rows >= steps + segments.len(), "{rows} rows for {steps} steps");
    let (n, nb, nr) = (trace.state_names.len(), trace.behavior_names.len(), trace.readout_names.len());
    for (what, len, cap, width) in [
        ("t", trace.t.len(), trace.t.capacity(), 1),
        ("segment", trace.segment.len(), trace.segment.capacity(), 1),
        ("z", trace.z.len(), trace.z.capacity(), n),
        ("fields", trace.fields.len(), trace.fields.capacity(), n),
        ("readouts", trace.readouts.len(), trace.readouts.capacity(), nr),
        ("v", trace.v.len(), trace.v.capacity(), nb),
    ] {
        assert!(len <= rows * width, "{what}");
        // reserved once: room for every row, and at most a margin of a quarter and 64 rows
        assert!(cap >= rows * width, "{what}: {cap} for {rows} rows of {width}");
        assert!(cap <= (rows + rows / 4 + 64) * width, "{what}: {cap} for {rows} rows of {width}");
    }
    // and every vector has room for the same number of rows: none was reserved for fewer
    // and grew on its own (std's `reserve` on an empty vector allocates the room asked,
    // exactly, for any element size; a growth doubles it instead)
    let room = trace.t.capacity();
    for (what, cap, width) in [
        ("segment", trace.segment.capacity(), 1),
        ("z", trace.z.capacity(), n),
        ("fields", trace.fields.capacity(), n),
        ("readouts", trace.readouts.capacity(), nr),
        ("v", trace.v.capacity(), nb),
    ] {
        assert_eq!(cap, room * width, "{what}: room for {} rows, t for {room}", cap / width);
    }
    assert!(!trace.is_empty());
    assert!(cfbs_core::sim::trace::Trace::default().is_empty());
}

#[test]
fn a_configuration_the_run_cannot_use_is_refused_by_its_field() {
    let good = mission(Toy::new(2.0), &[(0, 1.0, 1.0)], 0.0, 0.5);
    assert!(good.simulate().is_ok());
    let field = |m: &cfbs_core::sim::Mission<Toy>| match m.simulate() {
        Err(SimError::Config { field, .. }) => field,
        other => panic!("expected a configuration error, got {other:?}"),
    };
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        let mut m = good.clone();
        m.config.dt = dt;
        assert_eq!(field(&m), "dt", "dt = {dt}");
    }
    for t_end in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut m = good.clone();
        m.config.t_end = t_end;
        assert_eq!(field(&m), "t_end", "t_end = {t_end}");
    }
    let mut m = good.clone();
    m.planner.segments.clear();
    assert_eq!(field(&m), "segments");
    for initial in [
        vec![0.0, 0.0],
        vec![0.0; 4],
        vec![0.0, f64::NAN, 0.0],
        vec![f64::NEG_INFINITY, 0.0, 0.0],
    ] {
        let mut m = good.clone();
        m.initial = initial.clone();
        assert_eq!(field(&m), "initial", "{initial:?}");
    }
    // the smallest positive values are usable
    let mut m = good.clone();
    m.config = SimConfig {
        dt: 0.25,
        t_end: f64::MIN_POSITIVE,
        ..m.config
    };
    assert!(m.simulate().is_ok());
}

#[test]
fn the_last_step_is_cut_to_land_on_the_end_time() {
    // x' = -k (x - 1) from 0: x(t) = 1 - exp(-k t); the segment outlasts the run, so the end
    // time alone cuts the last step (1.005 s at dt = 0.01: 100 steps and one of 0.005 s)
    let k = 2.0;
    let mut m = mission(Toy::new(k), &[(0, 1.0, 10.0)], 0.0, 0.5);
    m.config.t_end = 1.005;
    let trace = m.simulate().unwrap();
    assert_eq!(*trace.t.last().unwrap(), 1.005);
    assert_eq!(trace.steps, 101);
    assert_eq!(trace.len(), 102, "the start's row and one per step");
    let x = trace.state(trace.len() - 1)[0];
    let exact = 1.0 - (-k * 1.005f64).exp();
    assert!((x - exact).abs() < 1e-9, "x(t_end) = {x}, exactly {exact}");
    let names: Vec<Option<usize>> = ["x", "f", "r", "y"].iter().map(|n| trace.state_index(n)).collect();
    assert_eq!(names, [Some(0), Some(1), Some(2), None]);
    let last_step = trace.t[101] - trace.t[100];
    assert!((last_step - 0.005).abs() < 1e-12, "{last_step}");
}

#[test]
fn a_step_evaluates_the_field_four_times_and_a_switch_adds_a_row() {
    // time events only (no guard): RK4's four stages per step, nothing re-integrated
    let m = mission(Toy::new(2.0), &[(0, 1.0, 0.503), (1, -1.0, 0.5), (0, 0.5, 0.752)], 0.0, 0.25);
    let before = m.system.evaluations.load(Ordering::Relaxed);
    let trace = m.simulate().unwrap();
    let evaluations = m.system.evaluations.load(Ordering::Relaxed) - before;
    assert_eq!(trace.switches.len(), 2);
    assert_eq!(evaluations, 4 * trace.steps, "{} steps", trace.steps);
    // the start's row, one per step and the reset's row at each switch
    assert_eq!(trace.len(), 1 + trace.steps + trace.switches.len());
    // 0.503 s, 0.5 s and 0.752 s at dt = 0.01: 51 + 50 + 76 steps, each segment's last cut
    assert_eq!(trace.steps, 51 + 50 + 76);
}

/// The discrete part sees the state every step integrates from: after its own sample and
/// after the reset of each switch (the rows a step starts from), never the state before
/// either (a sample here writes `r`, and each reset sets it to 0).
#[test]
fn the_sampler_sees_each_step_start_after_its_sample_and_the_reset() {
    let log = common::StepLog::default();
    let sys = Toy {
        step_starts: Some(log.clone()),
        ..Toy::new(2.0)
    };
    let m = mission(sys, &[(0, 1.0, 0.503), (1, -1.0, 0.5), (0, 0.5, 0.752)], 0.0, 0.25);
    let trace = m.simulate().unwrap();
    assert_eq!(trace.switches.len(), 2);
    let calls = log.lock().unwrap().clone();
    let bits = |t: f64, z: &[f64]| (t.to_bits(), z.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    let starts: Vec<_> = (0..trace.len())
        .filter(|&k| trace.field_at(k).is_some())
        .map(|k| bits(trace.t[k], trace.state(k)))
        .collect();
    assert_eq!(starts.len(), trace.steps);
    let seen: Vec<_> = calls.iter().map(|(t, z)| bits(*t, z)).collect();
    let first = seen.iter().zip(&starts).position(|(a, b)| a != b);
    assert!(
        seen == starts,
        "one call per step, with the state it starts from: {} calls, {} steps, first differing at {first:?}",
        seen.len(),
        starts.len()
    );
    // the first step and the first after each switch start after a reset (r = 0 there, the
    // sample count elsewhere)
    assert_eq!(calls.iter().filter(|(_, z)| z[2] == 0.0).count(), 1 + trace.switches.len());
}

#[test]
fn a_guard_that_holds_at_a_steps_start_switches_there_without_a_step() {
    // memoryless on the filtered command f: segment 0 (target 0) where f >= 0.5, segment 1
    // (target 1) below. Each reset sets f to the other side, so the planner switches again
    // at once, at t = 0, until max_switches: a Zeno run that takes no step at all
    use cfbs_core::planner::{Guard, Supervision};
    let mut m = mission(Toy::new(2.0), &[(0, 0.0, 1.0), (1, 1.0, 1.0)], 0.0, 0.0);
    m.planner.supervision = Supervision::Memoryless {
        guard: Guard::Threshold {
            state: 1,
            state_name: "f".into(),
            threshold: cfbs_core::planner::signal::Signal::Constant { value: 0.5 },
            rising: true,
        },
        high: 0,
        low: 1,
    };
    m.config.max_switches = 7;
    let trace = m.simulate().unwrap();
    assert!(trace.stopped_early.is_some());
    assert_eq!(trace.switches.len(), 7);
    assert_eq!(trace.steps, 0, "a step of length 0 was taken");
    assert!(trace.t.iter().all(|&t| t == 0.0), "{:?}", trace.t);
    assert_eq!(trace.len(), 1 + trace.switches.len());
}
