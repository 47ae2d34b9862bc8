//! Speed of certification (solver + exact re-check) and of the exact check alone, for the
//! paper's gains (second-order and AUV sections), and of the proofs through the code that
//! `cfbs certify` adds and `cfbs check` runs again, per vehicle.

use cfbs::certify::{certify, check};
use cfbs::vehicle::Vehicle;
use criterion::{criterion_group, criterion_main, Criterion};

fn benches(c: &mut Criterion) {
    let text = std::fs::read_to_string("scenarios/gains/paper.toml").unwrap();
    let rov = std::fs::read_to_string("scenarios/gains/bluerov2.toml").unwrap();
    let gains = cfbs::gains::parse(&text).unwrap();
    let cert = certify(&gains);
    let mut g = c.benchmark_group("certificates");
    g.sample_size(10);
    g.bench_function("certify_paper_gains", |b| b.iter(|| certify(&gains).claims.len()));
    g.bench_function("check_paper_certificate", |b| b.iter(|| check(&cert, Some(&gains)).proved()));
    g.bench_function("code_proofs_second_order", |b| {
        b.iter(|| cfbs::vehicles::second_order::SecondOrder.code_proofs(&text).len())
    });
    g.bench_function("code_proofs_auv", |b| b.iter(|| cfbs::vehicles::auv::Auv.code_proofs(&text).len()));
    g.bench_function("code_proofs_bluerov2", |b| {
        b.iter(|| cfbs::vehicles::bluerov2::BlueRov2.code_proofs(&rov).len())
    });
    g.finish();
}

criterion_group!(group, benches);
criterion_main!(group);
