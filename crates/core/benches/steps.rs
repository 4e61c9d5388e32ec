//! Steps per second of every registered preset ((ACTG, T2F, S2C) = `heuristic`, and `none`)
//! on the paper's preset room, without and with 3 random obstacles: a controller registered
//! in `Registry::builtin()` is benchmarked without a change here.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rdw_core::{Registry, Scenario};

fn bench(c: &mut Criterion) {
    let registry = Registry::builtin();
    let mut g = c.benchmark_group("steps");
    const N: u64 = 100_000;
    g.throughput(Throughput::Elements(N));
    for (info, spec) in registry.presets() {
        for obstacles in [0usize, 3] {
            let mut s = Scenario {
                controller: spec.clone(),
                ..Scenario::default()
            };
            s.obstacles.random = obstacles;
            g.bench_function(format!("{}/{obstacles}_obstacles", info.name), |b| {
                let mut j = registry.journey(&s).unwrap();
                b.iter(|| j.run(N, &mut ()).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
