//! User-steps per second of a crowd (issue 25's goal): 4 users in a 10 x 10 m room
//! (`[crowd] count = 4`, no obstacles) with S2C ((ACTG, T2F, S2C) and (none, T2F, S2C); goal
//! 2 M user-steps/s per core) and with the user-aware APF methods (messinger-apf-users,
//! dynamic-apf, thomas-apf-users; goal 500 k), the plain messinger-apf beside them; and, for
//! reference, one user alone in the same room (a journey) with each. Throughput is user-steps:
//! cycles x users. Each case prints its resets per 1,000 user-steps (wall, user) once
//! measured: resets (T2F's scan of headings) are much of a small room's cost.
//! `cargo bench -p rdw-core --bench crowd`.
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rdw_core::{ControllerSpec, Registry, Scenario};

const USERS: u64 = 4;
const CYCLES: u64 = 10_000;

fn scenario(spec: &ControllerSpec, users: u64) -> Scenario {
    let crowd = if users > 1 {
        format!("[crowd]\ncount = {users}\n")
    } else {
        String::new()
    };
    let mut s = Scenario::from_toml(&format!(
        "steps = 1000000000\n[room]\nwidth = 10.0\ndepth = 10.0\n{crowd}"
    ))
    .unwrap();
    s.controller = spec.clone();
    s
}

fn bench(c: &mut Criterion) {
    let registry = Registry::builtin();
    let mut cases: Vec<(String, ControllerSpec)> = vec![
        (
            "actg-t2f-s2c".into(),
            ControllerSpec::parts("actg", "t2f", "s2c"),
        ),
        (
            "none-t2f-s2c".into(),
            ControllerSpec::parts("none", "t2f", "s2c"),
        ),
    ];
    for name in [
        "messinger-apf",
        "messinger-apf-users",
        "dynamic-apf",
        "thomas-apf-users",
    ] {
        cases.push((name.into(), registry.controller_spec(name).unwrap()));
    }
    let mut g = c.benchmark_group("crowd_4_users_10x10");
    g.throughput(Throughput::Elements(CYCLES * USERS));
    for (name, spec) in &cases {
        let mut j = registry.crowd(&scenario(spec, USERS)).unwrap();
        g.bench_function(name.as_str(), |b| {
            b.iter(|| {
                for _ in 0..CYCLES {
                    j.step(&mut ()).unwrap();
                }
            })
        });
        let s = j.crowd.summary();
        let steps = (j.crowd.cycles() * USERS) as f64 / 1000.0;
        if steps == 0.0 {
            continue; // filtered out
        }
        eprintln!(
            "{name}: {:.1} resets per 1,000 user-steps ({:.1} wall, {:.1} user)",
            s.resets as f64 / steps,
            s.by_cause.wall as f64 / steps,
            s.by_cause.user as f64 / steps
        );
    }
    g.finish();

    let mut g = c.benchmark_group("one_user_10x10");
    g.throughput(Throughput::Elements(CYCLES));
    for (name, spec) in &cases {
        let mut j = registry.journey(&scenario(spec, 1)).unwrap();
        g.bench_function(name.as_str(), |b| {
            b.iter(|| j.run(CYCLES, &mut ()).unwrap())
        });
        let steps = j.sim.metrics().steps as f64 / 1000.0;
        if steps == 0.0 {
            continue; // filtered out
        }
        eprintln!(
            "{name}: {:.1} resets per 1,000 steps",
            j.summary().resets as f64 / steps
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
