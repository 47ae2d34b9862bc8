//! Speed of the closed loop: one RK4 step, the paper's whole 60 s mission, and one exact
//! derivative check, for the second-order example.

use cfbs::checks::lyapunov_derivative::derivative_at;
use cfbs::scenario::{parse, Scenario, SECOND_ORDER_PAPER};
use cfbs::sim::rk4::Rk4;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn paper() -> cfbs::scenario::second_order::SecondOrderScenario {
    match parse(SECOND_ORDER_PAPER, "paper") {
        Ok(Scenario::SecondOrder(s)) => s,
        _ => unreachable!("the embedded scenario is the second-order paper mission"),
    }
}

fn benches(c: &mut Criterion) {
    let s = paper();
    let m = &s.mission;
    let mode = &m.planner.segments[0].mode;
    let z = [0.3, -0.2, 0.5, 0.1, 0.4, -0.6, 0.2, 0.05];
    let mut rk = Rk4::new(z.len());
    let mut out = [0.0; 8];
    c.bench_function("second_order/rk4_step", |b| {
        b.iter(|| rk.step(&m.system, mode, black_box(1.0), black_box(&z), 1e-3, &mut out))
    });
    c.bench_function("second_order/paper_mission_60s", |b| b.iter(|| m.simulate().unwrap().steps));
    c.bench_function("second_order/exact_vdot_check", |b| {
        b.iter(|| derivative_at(&m.system, mode, 1.0, black_box(&z)))
    });
}

criterion_group!(group, benches);
criterion_main!(group);
