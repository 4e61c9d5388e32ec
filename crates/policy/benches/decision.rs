//! One RL decision as the RL parts make it: the observation (60 rays) and one forward pass
//! of a 64-128-128-1 policy, in our own loops (`rdw_policy::mlp`, what `rl:` runs) and in tract.

use criterion::{Criterion, criterion_group, criterion_main};
use rdw_core::Scenario;
use rdw_policy::onnx::{Dense, MlpPolicy};
use rdw_policy::{Engine, Policy};
use std::hint::black_box;

fn layer(inputs: usize, outputs: usize, seed: &mut u32) -> Dense {
    let mut r = || {
        *seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        ((*seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5) / (inputs as f32).sqrt()
    };
    Dense {
        inputs,
        outputs,
        w: (0..inputs * outputs).map(|_| r()).collect(),
        b: (0..outputs).map(|_| r()).collect(),
    }
}

fn bench(c: &mut Criterion) {
    let mut seed = 7;
    let p = MlpPolicy {
        obs_size: 64,
        obs_mean: vec![0.0; 64],
        obs_inv_std: vec![1.0; 64],
        clip_obs: 5.0,
        hidden: vec![layer(64, 128, &mut seed), layer(128, 128, &mut seed)],
        head: layer(128, 1, &mut seed),
    };
    let bytes = p.to_onnx().unwrap();
    let policy = Policy::from_bytes(&bytes, 1).unwrap();
    assert_eq!(policy.engine(), "mlp");
    let tract = Policy::from_bytes_with(&bytes, 1, Engine::Tract).unwrap();
    let mut sc = Scenario::default();
    sc.obstacles.random = 3;
    let mut j = rdw_core::Registry::builtin().journey(&sc).unwrap();
    j.run(500, &mut ()).unwrap();
    let sim = &j.sim;
    c.bench_function("decision (observe 60 rays + forward)", |b| {
        b.iter(|| {
            let obs = rdw_core::rl::observe(sim.space(), sim.user(), black_box(0.1));
            black_box(policy.act(&obs).unwrap())
        })
    });
    let obs = rdw_core::rl::observe(sim.space(), sim.user(), 0.1);
    c.bench_function("observe (60 rays)", |b| {
        b.iter(|| {
            black_box(rdw_core::rl::observe(
                sim.space(),
                sim.user(),
                black_box(0.1),
            ))
        })
    });
    c.bench_function("forward (ours)", |b| {
        b.iter(|| black_box(policy.act(black_box(&obs)).unwrap()))
    });
    c.bench_function("forward (tract)", |b| {
        b.iter(|| black_box(tract.act(black_box(&obs)).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
