//! Speed of certification (solver + exact re-check) and of the exact check alone, for the
//! paper's gains (second-order and AUV sections: 31 claims).

use cfbs::certify::{certify, check};
use criterion::{criterion_group, criterion_main, Criterion};

fn benches(c: &mut Criterion) {
    let gains = cfbs::gains::parse(&std::fs::read_to_string("scenarios/gains/paper.toml").unwrap()).unwrap();
    let cert = certify(&gains);
    let mut g = c.benchmark_group("certificates");
    g.sample_size(10);
    g.bench_function("certify_paper_gains", |b| b.iter(|| certify(&gains).claims.len()));
    g.bench_function("check_paper_certificate", |b| b.iter(|| check(&cert, Some(&gains)).proved()));
    g.finish();
}

criterion_group!(group, benches);
criterion_main!(group);
