//! Steps per second of every registered preset ((ACTG, T2F, S2C) = `heuristic`, and `none`)
//! on the paper's preset room, without and with 3 random obstacles; of every registered whole
//! redirector and every reset and curvature part (the others the heuristic's) with 3 obstacles
//! (whole redirectors also in the `offices` virtual layout); and the time to build each
//! virtual layout's navigation graph; and the RL environment's step. A controller registered in `Registry::builtin()` is
//! benchmarked without a change here.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rdw_core::scenario::VirtualSpec;
use rdw_core::{ControllerSpec, Registry, Scenario, Slot, World};

const N: u64 = 100_000;

fn run(c: &mut Criterion, group: &str, cases: Vec<(String, Scenario)>) {
    let registry = Registry::builtin();
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(N));
    for (name, s) in cases {
        g.bench_function(name, |b| {
            let mut j = registry.journey(&s).unwrap();
            b.iter(|| j.run(N, &mut ()).unwrap())
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let registry = Registry::builtin();
    let with = |spec: ControllerSpec, obstacles: usize, world: &str| {
        let mut s = Scenario {
            controller: spec,
            virtual_world: VirtualSpec::Preset(world.into()),
            ..Scenario::default()
        };
        s.obstacles.random = obstacles;
        s
    };
    let mut presets = Vec::new();
    for (info, spec) in registry.presets() {
        for obstacles in [0usize, 3] {
            presets.push((
                format!("{}/{obstacles}_obstacles", info.name),
                with(spec.clone(), obstacles, "open"),
            ));
        }
    }
    run(c, "steps", presets);

    let mut methods = Vec::new();
    for info in registry.redirectors() {
        for world in ["open", "offices"] {
            methods.push((
                format!("{}/3_obstacles/{world}", info.name),
                with(ControllerSpec::whole(&info.name), 3, world),
            ));
        }
    }
    for slot in [Slot::Reset, Slot::Curvature] {
        for info in registry.parts(slot) {
            methods.push((
                format!("{slot}:{}/3_obstacles", info.name),
                with(ControllerSpec::default().with(slot, &info.name), 3, "open"),
            ));
        }
    }
    run(c, "methods", methods);

    // The RL environment (what the trainer and the Python package step): one decision of the
    // curvature part per simulation step, observation and reward included.
    let mut g = c.benchmark_group("rl_env");
    g.throughput(Throughput::Elements(N));
    for obstacles in [0usize, 3] {
        g.bench_function(format!("curvature/{obstacles}_obstacles"), |b| {
            let mut s = Scenario::default();
            s.obstacles.random = obstacles;
            let mut env =
                rdw_core::rl::Env::new(s, rdw_core::Component::Curvature, 10_000).unwrap();
            env.reset(1).unwrap();
            let mut k = 0u64;
            b.iter(|| {
                for _ in 0..N {
                    k += 1;
                    let a = ((k * 7919) % 2001) as f32 / 1000.0 - 1.0;
                    if env.step(a).unwrap().truncated {
                        env.reset(k).unwrap();
                    }
                }
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("layout_build");
    for name in rdw_core::scenario::presets::virtual_presets() {
        if let Some(space) = rdw_core::scenario::presets::preset(&name).unwrap() {
            g.bench_function(name, |b| b.iter(|| World::new(space.clone()).unwrap()));
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
