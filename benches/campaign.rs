//! Campaign throughput: 20 randomized 150 s AUV missions of `scenarios/campaigns/auv_random.toml`
//! with every check, on all cores (docs/PERFORMANCE.md gives missions/s and checked steps/s
//! from it, and a timed 10,000-mission campaign).

use cfbs::campaign;
use cfbs::vehicles::auv::campaign::spec::Spec;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn benches(c: &mut Criterion) {
    // as `cfbs` does: freed traces stay with the allocator for the next mission
    campaign::memory::retain_freed_memory();
    let text = std::fs::read_to_string("scenarios/campaigns/auv_random.toml")
        .unwrap()
        .replace("missions = 200", "missions = 20");
    let spec = Spec::parse(&text, cfbs::scenario::Files::Folder(Path::new("scenarios/campaigns"))).unwrap();
    let mut g = c.benchmark_group("campaign");
    g.sample_size(10);
    g.bench_function("auv_random_20_missions_150s", |b| {
        b.iter(|| campaign::run(&spec, &campaign::Options::default()).unwrap().summary.missions)
    });
    g.finish();
}

criterion_group!(campaign_benches, benches);
criterion_main!(campaign_benches);
