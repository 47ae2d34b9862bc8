//! Speed of the closed loop: one RK4 step, a whole mission, and one exact derivative
//! check, for the second-order example, the AUV and the BlueROV2.

use cfbs::checks::lyapunov_derivative::derivative_at;
use cfbs::parse_scenario;
use cfbs::scenario::SECOND_ORDER_PAPER;
use cfbs::sim::rk4::Rk4;
use cfbs::system::{ClosedLoop, Structured};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn paper() -> cfbs::vehicles::second_order::scenario::SecondOrderScenario {
    let scn = parse_scenario(SECOND_ORDER_PAPER, "paper").expect("the embedded scenario reads");
    scn.get::<cfbs::vehicles::second_order::scenario::SecondOrderScenario>()
        .expect("the embedded scenario is the second-order paper mission")
        .clone()
}

fn benches(c: &mut Criterion) {
    let s = paper();
    let m = &s.mission;
    let mode = &m.planner.segments[0].mode;
    let z = [0.3, -0.2, 0.5, 0.1, 0.4, -0.6, 0.2, 0.05];
    let mut rk = Rk4::new(z.len(), 0);
    let mut out = [0.0; 8];
    c.bench_function("second_order/rk4_step", |b| {
        b.iter(|| rk.step(&m.system, mode, black_box(1.0), black_box(&z), 1e-3, &mut out))
    });
    c.bench_function("second_order/paper_mission_60s", |b| b.iter(|| m.simulate().unwrap().steps));
    c.bench_function("second_order/exact_vdot_check", |b| {
        b.iter(|| derivative_at(&m.system, mode, 1.0, black_box(&z)))
    });
}

fn auv_benches(c: &mut Criterion) {
    let scn_s = cfbs::load_scenario(std::path::Path::new("scenarios/auv_triangle.toml")).expect("the scenario reads");
    let Some(s) = scn_s.get::<cfbs::vehicles::auv::scenario::AuvScenario>() else {
        unreachable!("the triangle scenario is an AUV mission")
    };
    let m = &s.mission;
    let mode = &m.planner.segments[1].mode;
    let trace = m.simulate().unwrap();
    let k = trace.len() / 4;
    let z = trace.state(k).to_vec();
    let mut rk = Rk4::new(z.len(), m.system.readout_names().len());
    let mut out = vec![0.0; z.len()];
    c.bench_function("auv/rk4_step", |b| {
        b.iter(|| rk.step(&m.system, mode, black_box(trace.t[k]), black_box(&z), 0.01, &mut out))
    });
    c.bench_function("auv/exact_vdot_check", |b| {
        b.iter(|| derivative_at(&m.system, mode, trace.t[k], black_box(&z)))
    });
    let mut g = c.benchmark_group("auv");
    g.sample_size(20);
    g.bench_function("triangle_mission_400s", |b| b.iter(|| m.simulate().unwrap().steps));
    g.bench_function("triangle_mission_400s_with_checks", |b| {
        b.iter(|| {
            let t = m.simulate().unwrap();
            cfbs::checks::check_mission(m, &t).len()
        })
    });
    // the robust checks alone on the field-like triangle's trace, with its certificates
    // found once (they depend on the gains only)
    let scn_field = cfbs::load_scenario(std::path::Path::new("scenarios/auv_triangle_field.toml")).expect("the scenario reads");
    let Some(field) = scn_field.get::<cfbs::vehicles::auv::scenario::AuvScenario>() else {
        unreachable!("the field triangle is an AUV mission")
    };
    let fm = &field.mission;
    let ft = fm.simulate().unwrap();
    let certs = cfbs::certify::robust_certificates(&fm.system);
    g.bench_function("field_triangle_robust_checks", |b| {
        b.iter(|| cfbs::checks::robust::check(fm, &ft, &certs).len())
    });
    g.bench_function("robust_certificates_of_the_auv", |b| {
        b.iter(|| cfbs::certify::robust_certificates(&fm.system).len())
    });
    g.finish();
}

fn bluerov2_benches(c: &mut Criterion) {
    let scn = cfbs::load_scenario(std::path::Path::new("scenarios/bluerov2_survey.toml")).expect("the scenario reads");
    let Some(s) = scn.get::<cfbs::vehicles::bluerov2::scenario::RovScenario>() else {
        unreachable!("the survey is a BlueROV2 mission")
    };
    let m = &s.mission;
    let mode = &m.planner.segments[1].mode;
    let trace = m.simulate().unwrap();
    let z = trace.state(trace.len() / 3).to_vec();
    let mut rk = Rk4::new(z.len(), m.system.readout_names().len());
    let mut out = vec![0.0; z.len()];
    c.bench_function("bluerov2/rk4_step", |b| {
        b.iter(|| rk.step(&m.system, mode, black_box(1.0), black_box(&z), 1e-2, &mut out))
    });
    // (on the nominal loop, as the check evaluates it: the thrusters' lag breaks V' = -W)
    let nominal = m.system.nominal();
    c.bench_function("bluerov2/exact_vdot_check", |b| {
        b.iter(|| derivative_at(&nominal, mode, 1.0, black_box(&z)))
    });
    c.bench_function("bluerov2/survey_260s_every_check", |b| {
        b.iter(|| cfbs::run_scenario(&scn, "bluerov2_survey.toml", &[], None).unwrap().checks.len())
    });
}

/// The REMUS 100's plant: one Euler step at the peer's 0.02 s (one rate
/// evaluation) and one RK4 step (four), from a state of the peer's recorded set.
fn remus100_benches(c: &mut Criterion) {
    use cfbs::vehicles::remus100::plant::RemusPlant;
    let text = std::fs::read_to_string("scenarios/vehicles/remus100.toml").expect("the vehicle file reads");
    let p = RemusPlant::new(toml::from_str(&text).expect("the vehicle file parses")).expect("M is invertible");
    let x = [
        3.0, -2.0, 10.0, 0.05, -0.1, 1.2, 1.5, 0.05, -0.03, 0.02, -0.01, 0.04, 0.05, -0.03, 1200.0,
    ];
    let command = [0.1, -0.05, 1300.0];
    let current = (0.3, 2.0);
    let h = 0.02;
    let euler = |x: &[f64; 15]| {
        let mut d = [0.0; 15];
        p.derivative(x, command, current, &mut d);
        std::array::from_fn::<f64, 15, _>(|i| x[i] + h * d[i])
    };
    let rk4 = |x: &[f64; 15]| {
        let f = |y: &[f64; 15]| {
            let mut d = [0.0; 15];
            p.derivative(y, command, current, &mut d);
            d
        };
        let add = |y: &[f64; 15], k: &[f64; 15], c: f64| std::array::from_fn::<f64, 15, _>(|i| y[i] + c * k[i]);
        let k1 = f(x);
        let k2 = f(&add(x, &k1, h / 2.0));
        let k3 = f(&add(x, &k2, h / 2.0));
        let k4 = f(&add(x, &k3, h));
        std::array::from_fn::<f64, 15, _>(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    };
    c.bench_function("remus100/euler_step", |b| b.iter(|| euler(black_box(&x))));
    c.bench_function("remus100/rk4_step", |b| b.iter(|| rk4(black_box(&x))));
    // the closed loop: one RK4 step, one exact V' check, the survey with every check
    let scn = cfbs::load_scenario(std::path::Path::new("scenarios/remus100_survey.toml")).expect("the scenario reads");
    let Some(s) = scn.get::<cfbs::vehicles::remus100::scenario::RemusScenario>() else {
        unreachable!("the survey is a REMUS 100 mission")
    };
    let m = &s.mission;
    let mode = &m.planner.segments[0].mode;
    let trace = m.simulate().unwrap();
    let z = trace.state(trace.len() / 10).to_vec();
    let mut rk = Rk4::new(z.len(), m.system.readout_names().len());
    let mut out = vec![0.0; z.len()];
    c.bench_function("remus100/closed_loop_rk4_step", |b| {
        b.iter(|| rk.step(&m.system, mode, black_box(1.0), black_box(&z), 2e-2, &mut out))
    });
    let nominal = m.system.nominal();
    c.bench_function("remus100/exact_vdot_check", |b| {
        b.iter(|| derivative_at(&nominal, mode, 1.0, black_box(&z)))
    });
    c.bench_function("remus100/survey_480s_every_check", |b| {
        b.iter(|| cfbs::run_scenario(&scn, "remus100_survey.toml", &[], None).unwrap().checks.len())
    });
}

criterion_group!(group, benches, auv_benches, bluerov2_benches, remus100_benches);
criterion_main!(group);
