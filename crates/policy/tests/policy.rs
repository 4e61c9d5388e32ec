//! Loading, checking and running ONNX policies, alone and as controller parts in a `Sim`.

use prost::Message;
use rdw_core::{Controller, ControllerSpec, Parts, Registry, Scenario};
use rdw_policy::onnx::{DETERMINISTIC, Dense, MlpPolicy};
use rdw_policy::{Engine, Error, Policy, RlPart};
use std::sync::Arc;
use tract_onnx::pb;

/// Deterministic pseudo-random numbers in [-s, s] (xorshift), no dependency needed.
fn values(seed: &mut u64, n: usize, s: f32) -> Vec<f32> {
    (0..n)
        .map(|_| {
            *seed ^= *seed << 13;
            *seed ^= *seed >> 7;
            *seed ^= *seed << 17;
            ((*seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * s
        })
        .collect()
}

fn dense(seed: &mut u64, inputs: usize, outputs: usize) -> Dense {
    let s = 1.0 / (inputs as f32).sqrt();
    Dense {
        inputs,
        outputs,
        w: values(seed, inputs * outputs, s),
        b: values(seed, outputs, 0.1),
    }
}

fn tiny(obs: usize, k: usize, seed: u64) -> MlpPolicy {
    let mut s = seed | 1;
    MlpPolicy {
        obs_size: obs,
        obs_mean: values(&mut s, obs, 0.2),
        obs_inv_std: values(&mut s, obs, 0.5)
            .into_iter()
            .map(|v| 1.0 + v)
            .collect(),
        clip_obs: 5.0,
        hidden: vec![dense(&mut s, obs, 16), dense(&mut s, 16, 16)],
        head: dense(&mut s, 16, k),
    }
}

/// A model whose action is NaN: NaN head weights and no clip after the head.
fn nan_model() -> Vec<u8> {
    let mut p = tiny(64, 1, 9);
    p.head.w[0] = f32::NAN;
    let mut proto = pb::ModelProto::decode(&*p.to_onnx().unwrap()).unwrap();
    let g = proto.graph.as_mut().unwrap();
    g.node
        .retain(|n| n.name != "action_clip" && n.name != "continuous_actions_identity");
    for n in &mut g.node {
        if n.name == "mu" {
            n.output = vec![DETERMINISTIC.into()];
        }
    }
    g.output.retain(|o| o.name != "continuous_actions");
    proto.encode_to_vec()
}

fn err(r: Result<Controller, rdw_core::Error>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

fn obs(seed: u64) -> [f32; 64] {
    let mut s = seed | 1;
    values(&mut s, 64, 1.0).try_into().unwrap()
}

#[test]
fn tiny_model_loads_and_acts_like_the_reference() {
    let p = tiny(64, 1, 1);
    let policy = Policy::from_bytes(&p.to_onnx().unwrap(), 1).unwrap();
    assert_eq!(policy.actions(), 1);
    for i in 0..20 {
        let o = obs(i + 5);
        let a = policy.act(&o).unwrap();
        let r = p.forward(&o);
        assert_eq!(a.len(), 1);
        assert!(
            (a[0] - r[0]).abs() <= 1e-5,
            "tract {} vs reference {}",
            a[0],
            r[0]
        );
        assert!((-1.0..=1.0).contains(&a[0]));
    }
}

/// Our own exports run in `rdw_policy::mlp`, bit for bit `MlpPolicy::forward`, and within
/// 1e-5 of tract on the same file.
#[test]
fn own_exports_run_in_the_mlp_engine_and_agree_with_tract() {
    for k in [1, 3] {
        let p = tiny(64, k, 11 + k as u64);
        let bytes = p.to_onnx_for(Some("joint")).unwrap();
        let own = Policy::from_bytes(&bytes, k).unwrap();
        let tract = Policy::from_bytes_with(&bytes, k, Engine::Tract).unwrap();
        assert_eq!((own.engine(), tract.engine()), ("mlp", "tract"));
        for i in 0..50 {
            let o = obs(i + 100);
            let (a, t) = (own.act(&o).unwrap(), tract.act(&o).unwrap());
            assert_eq!(a, p.forward(&o));
            for (x, y) in a.iter().zip(&t) {
                assert!((x - y).abs() <= 1e-5, "ours {x} vs tract {y}");
            }
        }
    }
}

/// Every committed model is recognised as our export (so `rl:` runs it in the same bits
/// natively and in the page), and its actions are within 1e-4 of tract's.
#[test]
fn committed_models_run_in_the_mlp_engine() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().and_then(|x| x.to_str()) != Some("onnx") {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        let k = if Policy::from_bytes(&bytes, 1).is_ok() {
            1
        } else {
            3
        };
        let own = Policy::from_bytes(&bytes, k).unwrap();
        assert_eq!(own.engine(), "mlp", "{}", path.display());
        let tract = Policy::from_bytes_with(&bytes, k, Engine::Tract).unwrap();
        for i in 0..20 {
            let o = obs(i + 7);
            let (a, t) = (own.act(&o).unwrap(), tract.act(&o).unwrap());
            for (x, y) in a.iter().zip(&t) {
                assert!((x - y).abs() <= 1e-4, "{}: {x} vs {y}", path.display());
            }
        }
        n += 1;
    }
    assert!(n >= 8, "{n} models in {}", dir.display());
}

/// A graph that is not exactly our writer's (here one more node) runs in tract, unchanged.
#[test]
fn other_graphs_run_in_tract() {
    let p = tiny(64, 1, 21);
    let mut proto = pb::ModelProto::decode(&*p.to_onnx().unwrap()).unwrap();
    let g = proto.graph.as_mut().unwrap();
    let mut extra = g
        .node
        .iter()
        .find(|n| n.name == "continuous_actions_identity")
        .unwrap()
        .clone();
    extra.name = "spare".into();
    extra.output = vec!["spare_out".into()];
    g.node.push(extra);
    let bytes = proto.encode_to_vec();
    let pol = Policy::from_bytes(&bytes, 1).unwrap();
    assert_eq!(pol.engine(), "tract");
    let o = obs(3);
    assert!((pol.act(&o).unwrap()[0] - p.forward(&o)[0]).abs() <= 1e-5);
    // A NaN clip bound is not ours to run either (a clamp would have no bound).
    let mut q = tiny(64, 1, 22);
    q.clip_obs = f32::NAN;
    assert_eq!(
        MlpPolicy::from_proto(&pb::ModelProto::decode(&*q.to_onnx().unwrap()).unwrap()),
        None
    );
}

#[test]
fn thirty_inputs_is_an_error_with_both_numbers() {
    let bytes = tiny(30, 1, 2).to_onnx().unwrap();
    let err = Policy::from_bytes(&bytes, 1).unwrap_err().to_string();
    assert_eq!(err, "model input obs_0 has 30 values, 64 expected");
}

#[test]
fn wrong_action_count_is_an_error_with_both_numbers() {
    let bytes = tiny(64, 1, 3).to_onnx().unwrap();
    let err = Policy::from_bytes(&bytes, 3).unwrap_err().to_string();
    assert_eq!(
        err,
        "model output deterministic_continuous_actions has 1 columns, 3 expected"
    );
}

#[test]
fn garbage_and_truncated_bytes_are_errors_not_panics() {
    for bad in [
        &b""[..],
        b"not an onnx model at all \xff\xfe\x00\x01",
        &[0x0a, 0xff, 0xff, 0xff, 0x0f],
    ] {
        let e = Policy::from_bytes(bad, 1).unwrap_err();
        assert!(matches!(e, Error::Corrupt(_)), "{e}");
    }
    let good = tiny(64, 1, 4).to_onnx().unwrap();
    for cut in [good.len() / 3, good.len() / 2, good.len() - 7] {
        assert!(Policy::from_bytes(&good[..cut], 1).is_err());
    }
    // A graph output produced by no node (tract would index a missing name).
    let mut proto = pb::ModelProto::decode(&*good).unwrap();
    proto
        .graph
        .as_mut()
        .unwrap()
        .node
        .retain(|n| n.name != "action_clip");
    let e = Policy::from_bytes(&proto.encode_to_vec(), 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("produced by no node"), "{e}");
}

#[test]
fn nan_action_stops_the_sim_with_the_step() {
    let policy = Arc::new(
        Policy::from_bytes(&nan_model(), 1)
            .unwrap()
            .with_label("nan.onnx"),
    );
    assert!(matches!(
        policy.act(&obs(1)),
        Err(Error::NonFinite { index: 0, .. })
    ));
    let reg = Registry::builtin();
    let mut sim = reg.sim(&Scenario::default()).unwrap();
    let mut c = Parts {
        translation: Box::new(rdw_core::controllers::translation::Actg),
        reset: Box::new(rdw_core::controllers::turns::TurnToFurthest),
        curvature: Box::new(RlPart::new(policy)),
    };
    let err = sim.run(10, &mut c, &mut ()).unwrap_err();
    match &err {
        rdw_core::Error::Part {
            part,
            step,
            message,
        } => {
            assert_eq!((part.as_str(), *step), ("curvature", 0));
            assert!(
                message.contains("nan.onnx") && message.contains("NaN"),
                "{message}"
            );
        }
        e => panic!("unexpected {e}"),
    }
    assert!(err.to_string().starts_with("curvature at step 0:"), "{err}");
}

#[test]
fn rl_prefix_loads_rl_parts_and_heuristics() {
    let single = tiny(64, 1, 5).to_onnx().unwrap();
    let joint = tiny(64, 3, 6).to_onnx().unwrap();
    let curv = tiny(64, 1, 7).to_onnx_for(Some("curvature")).unwrap();
    let mut reg = Registry::builtin();
    rdw_policy::register(&mut reg, move |name: &str| match name {
        "single.onnx" => Ok(single.clone()),
        "joint.onnx" => Ok(joint.clone()),
        "curv.onnx" => Ok(curv.clone()),
        _ => Err(Error::Io {
            path: name.into(),
            message: "No such file".into(),
        }),
    });
    let controller_with_policies =
        |t: &str, r: &str, c: &str, _: ()| reg.controller(&ControllerSpec::parts(t, r, c));
    let load = ();
    let scenario = Scenario {
        steps: 2000,
        ..Scenario::default()
    };
    let run = |mut c: Controller| {
        let mut sim = reg.sim(&scenario).unwrap();
        sim.run(scenario.steps, c.redirector(), &mut ()).unwrap();
        sim.summary()
    };
    for (t, r, c) in [
        ("actg", "t2f", "rl:single.onnx"),
        ("rl:single.onnx", "t2f", "s2c"),
        ("actg", "rl:single.onnx", "s2c"),
        ("rl:joint.onnx", "rl:joint.onnx", "rl:joint.onnx"),
    ] {
        let a = run(controller_with_policies(t, r, c, load).unwrap());
        let b = run(controller_with_policies(t, r, c, load).unwrap());
        assert_eq!(a, b, "deterministic for ({t}, {r}, {c})");
        assert_eq!(a.steps, 2000);
    }
    let e = err(controller_with_policies(
        "actg",
        "t2f",
        "rl:missing.onnx",
        load,
    ));
    assert!(
        e.starts_with("curvature: rl:missing.onnx: missing.onnx: No such file"),
        "{e}"
    );
    let e = err(controller_with_policies(
        "actg",
        "t2f",
        "rl:joint.onnx",
        load,
    ));
    assert!(
        e.contains("3 columns, 1 expected") && e.contains("joint model"),
        "{e}"
    );
    let e = err(controller_with_policies("actg", "t2f", "s2x", load));
    assert!(e.contains("unknown curvature 's2x'"), "{e}");
    // The file's own metadata names its part: another part refuses it.
    assert!(controller_with_policies("actg", "t2f", "rl:curv.onnx", load).is_ok());
    let e = err(controller_with_policies(
        "actg",
        "rl:curv.onnx",
        "s2c",
        load,
    ));
    assert!(
        e.contains("trained for the curvature part, not reset"),
        "{e}"
    );
    let part = |bytes: Vec<u8>| {
        Policy::from_bytes(&bytes, 1)
            .unwrap()
            .component()
            .map(str::to_string)
    };
    assert_eq!(
        part(tiny(64, 1, 7).to_onnx_for(Some("reset")).unwrap()).as_deref(),
        Some("reset")
    );
    assert_eq!(part(tiny(64, 1, 7).to_onnx().unwrap()), None);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, failure_persistence: None, .. Default::default() })]
    /// Mutated model files (bytes flipped, cut, spliced) load or fail with an error value,
    /// never a panic, and a model that loads acts finitely or says why (fuzzing, issue 9).
    #[test]
    fn mutated_onnx_bytes_never_panic(
        flips in proptest::collection::vec((0usize..100_000, proptest::prelude::any::<u8>()), 0..8),
        cut in 0usize..100_000,
        k in proptest::sample::select(vec![1usize, 3]),
    ) {
        let mut b = tiny(64, 1, 9).to_onnx().unwrap();
        for (i, v) in &flips {
            let n = b.len();
            b[i % n] = *v;
        }
        if cut % 3 == 0 {
            b.truncate(cut % b.len());
        }
        if let Ok(p) = Policy::from_bytes(&b, k) {
            let _ = p.act(&obs(3));
        }
    }
}

/// A model names its observation layout and reset action in its metadata (issue 28): the
/// loader reads them (absent: the paper's), refuses a layout it does not know (naming the
/// key), and the `rl:` parts observe and reset by them.
#[test]
fn metadata_names_the_observation_and_the_reset_action() {
    use rdw_core::rl::{Observation, ResetAction};
    let p = tiny(64, 3, 5);
    let plain = Policy::from_bytes(&p.to_onnx_for(Some("joint")).unwrap(), 3).unwrap();
    assert_eq!(
        (plain.observation(), plain.reset_action()),
        (Observation::Paper, ResetAction::Turn)
    );
    let bytes = p
        .to_onnx_with(&[
            ("rdw.component", "joint"),
            (rdw_policy::onnx::METADATA_OBSERVATION, "metric"),
            (rdw_policy::onnx::METADATA_RESET_ACTION, "t2f-offset"),
        ])
        .unwrap();
    for engine in [Engine::Auto, Engine::Tract] {
        let m = Policy::from_bytes_with(&bytes, 3, engine).unwrap();
        assert_eq!(m.observation(), Observation::Metric);
        assert_eq!(m.reset_action(), ResetAction::T2fOffset);
        assert_eq!(m.component(), Some("joint"));
    }
    let bad = p
        .to_onnx_with(&[(rdw_policy::onnx::METADATA_OBSERVATION, "polar-96")])
        .unwrap();
    let e = Policy::from_bytes(&bad, 3).err().unwrap().to_string();
    assert!(
        e.contains("rdw.observation") && e.contains("polar-96"),
        "{e}"
    );

    // Through `rl:`: the metric model walks differently from the same weights under the
    // paper's layout (it sees other inputs), and each is deterministic.
    let walk = |bytes: Vec<u8>| {
        let mut reg = rdw_core::Registry::builtin();
        rdw_policy::register(&mut reg, move |_| Ok(bytes.clone()));
        let sc = rdw_core::Scenario {
            steps: 3_000,
            seed: 4,
            controller: rdw_core::ControllerSpec::parts("rl:m", "rl:m", "rl:m"),
            ..rdw_core::Scenario::default()
        };
        let mut j = reg.journey(&sc).unwrap();
        j.run_to_stop(&mut ()).unwrap();
        let u = *j.sim.user();
        (
            j.summary().resets,
            u.phys_pos.x.to_bits(),
            u.phys_heading.to_bits(),
        )
    };
    let a = walk(bytes.clone());
    assert_eq!(a, walk(bytes));
    assert_ne!(a, walk(p.to_onnx_for(Some("joint")).unwrap()));
}
