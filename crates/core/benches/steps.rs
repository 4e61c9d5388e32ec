//! Steps per second of the heuristic (ACTG, T2F, S2C) on the paper's preset.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rdw_core::{Registry, Scenario};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("heuristic_steps");
    const N: u64 = 100_000;
    g.throughput(Throughput::Elements(N));
    for obstacles in [0usize, 3] {
        let mut s = Scenario::default();
        s.obstacles.random = obstacles;
        g.bench_function(format!("{obstacles}_obstacles"), |b| {
            let mut j = Registry::builtin().journey(&s).unwrap();
            b.iter(|| j.run(N, &mut ()).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
