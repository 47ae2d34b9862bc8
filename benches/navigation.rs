//! Speed of the navigation system: one filter prediction, one correction per aiding
//! sensor, and the 600 s triangle with navigation in the loop (simulated, and with every
//! check).

use cfbs::navigation::attitude::Attitude;
use cfbs::navigation::dvl::Dvl;
use cfbs::navigation::eskf::{Covariance, Eskf, ImuModel, Nominal};
use cfbs::navigation::lbl::Lbl;
use cfbs::navigation::pressure::Pressure;
use cfbs::navigation::sensor::{Aiding, Reading};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{UnitQuaternion, Vector3};
use std::hint::black_box;

fn filter() -> Eskf {
    let mut p = Covariance::identity() * 1e-4;
    p[(0, 0)] = 0.25;
    Eskf {
        x: Nominal {
            p: Vector3::new(3.0, -2.0, 4.0),
            v: Vector3::new(0.4, 0.1, 0.02),
            q: UnitQuaternion::from_euler_angles(0.05, -0.03, 1.2),
            ba: Vector3::new(0.01, -0.02, 0.005),
            bg: Vector3::new(1e-4, -2e-4, 5e-5),
        },
        p,
        imu: ImuModel {
            accel_noise: 0.01,
            gyro_noise: 1e-4,
            accel_walk: 1e-4,
            gyro_walk: 2e-6,
        },
    }
}

fn benches(c: &mut Criterion) {
    let (f, w) = (Vector3::new(0.1, 0.0, -9.8), Vector3::new(0.0, 0.01, 0.02));
    c.bench_function("navigation/predict", |b| {
        let mut k = filter();
        b.iter(|| k.predict(black_box(&f), black_box(&w), 0.01))
    });
    let lbl = Lbl::new(vec![[40.0, 25.0, 3.0], [-40.0, 25.0, 3.0], [-40.0, -25.0, 3.0], [40.0, -25.0, 3.0]]);
    let sensors: Vec<(&str, Box<dyn Aiding>, usize)> = vec![
        ("pressure", Box::new(Pressure::default()), 1),
        ("attitude", Box::new(Attitude::default()), 3),
        ("dvl", Box::new(Dvl::default()), 4),
        ("lbl", Box::new(lbl), 4),
    ];
    for (name, s, m) in &sensors {
        let k0 = filter();
        let reading = Reading {
            values: vec![0.01; *m],
            parts: (0..*m).collect(),
        };
        c.bench_function(&format!("navigation/correct_{name}"), |b| {
            b.iter(|| {
                let mut k = k0.clone();
                let lin = s.linearize(&k.x, black_box(&reading));
                k.correct(&lin.residual, &lin.jacobian, &lin.noise, f64::INFINITY)
            })
        });
    }
}

fn mission(c: &mut Criterion) {
    let file = "scenarios/auv_triangle_nav.toml";
    let scn = cfbs::load_scenario(std::path::Path::new(file)).expect("the scenario reads");
    let Some(s) = scn.get::<cfbs::vehicles::auv::scenario::AuvScenario>() else {
        unreachable!("an AUV mission")
    };
    let mut g = c.benchmark_group("navigation");
    g.sample_size(10);
    g.bench_function("triangle_600s_simulate", |b| b.iter(|| s.mission.simulate().unwrap().steps));
    g.bench_function("triangle_600s_every_check", |b| {
        b.iter(|| cfbs::run_scenario(&scn, file, &[], None).unwrap().checks.len())
    });
    g.finish();
}

criterion_group!(navigation, benches, mission);
criterion_main!(navigation);
