//! Shared helpers of the cross-crate tests, also compiled to wasm32 by `rdw-det-wasm` so the
//! browser-free determinism check runs the very same code on both targets.

use rdw_core::rl::{Component, Env};
use rdw_core::{Journey, Registry, Scenario};

/// FNV-1a over 32-bit words (the core's one hasher): a cheap, portable fingerprint of a
/// trajectory.
pub use rdw_core::hash::Fnv;

/// The journey of a scenario with the built-in registry.
pub fn journey(s: &Scenario) -> Result<Journey, rdw_core::Error> {
    Registry::builtin().journey(s)
}

/// Runs `j` for `steps`, hashing the physical pose after every step.
pub fn fingerprint_sim(j: &mut Journey, steps: u64) -> Result<serde_json::Value, rdw_core::Error> {
    let mut h = Fnv::default();
    for _ in 0..steps {
        j.step(&mut ())?;
        let u = j.sim.user();
        h.f32(u.phys_pos.x);
        h.f32(u.phys_pos.y);
        h.f32(u.phys_heading);
    }
    let u = j.sim.user();
    Ok(serde_json::json!({
        "trajectory_fnv": h.hex(),
        "final": [u.phys_pos.x, u.phys_pos.y, u.phys_heading],
        "summary": j.summary(),
    }))
}

/// The scenarios of the determinism check: several rooms, paths and every heuristic part.
pub fn determinism_cases() -> Vec<(&'static str, Scenario)> {
    let mut cases = Vec::new();
    let base = Scenario {
        steps: 200_000,
        seed: 7,
        ..Scenario::default()
    };
    cases.push(("heuristic-0obst", base.clone()));
    let mut s = base.clone();
    s.obstacles.random = 3;
    cases.push(("heuristic-3obst", s));
    let mut s = base.clone();
    s.steps = 100_000;
    s.room.shape = rdw_core::scenario::RoomKind::L;
    s.reset_buffer = 0.3;
    s.path = "exploration-small".into();
    s.controller.translation = "ctg".into();
    s.controller.reset = "2to1-paper".into();
    s.controller.curvature = "s2o".into();
    s.obstacles.random = 1;
    s.obstacles.size = 1.5;
    cases.push(("L-buffer-s2o", s));
    let mut s = Scenario::user_study();
    s.steps = 50_000;
    s.path = "office".into();
    s.controller.reset = "t2c".into();
    cases.push(("user-study-t2c", s));
    let mut s = base.clone();
    s.steps = 50_000;
    s.room.shape = rdw_core::scenario::RoomKind::Cross;
    s.path = "long-walk".into();
    s.controller.reset = "corner".into();
    cases.push(("cross-corner-longwalk", s));
    // The field's methods (issue 10): APF steering with the gradient resets, ARC and Vis-Poly
    // in virtual layouts, timed turns with rotation gains.
    use rdw_core::ControllerSpec;
    use rdw_core::scenario::VirtualSpec;
    let field = |name: &'static str, spec: ControllerSpec, world: &str, turn: Option<f32>| {
        let mut s = base.clone();
        s.steps = 30_000;
        s.obstacles.random = 2;
        s.controller = spec;
        s.virtual_world = VirtualSpec::Preset(world.into());
        s.turn_speed = turn;
        (name, s)
    };
    cases.push(field(
        "apf-r2g",
        ControllerSpec::parts("apf", "r2g", "apf"),
        "open",
        None,
    ));
    cases.push(field(
        "messinger-sfr2g-turns",
        ControllerSpec::parts("none", "sfr2g", "apf-messinger-openrdw2"),
        "open",
        Some(90.0),
    ));
    cases.push(field(
        "bachmann-apfreset-mr2c",
        ControllerSpec::parts("actg", "mr2c", "apf-bachmann"),
        "open",
        None,
    ));
    cases.push(field(
        "arc-maze-turns",
        ControllerSpec::whole("arc"),
        "maze",
        Some(90.0),
    ));
    cases.push(field(
        "vispoly-offices",
        ControllerSpec::whole("vis-poly"),
        "offices",
        None,
    ));
    cases.push(field(
        "heuristic-furnished-r2c",
        ControllerSpec::parts("actg", "r2c", "s2c"),
        "furnished",
        Some(90.0),
    ));
    cases
}

/// The RL environment's observations and rewards under a fixed action sequence.
pub fn env_fingerprint(
    component: Component,
    steps: u64,
) -> Result<serde_json::Value, rdw_core::Error> {
    let mut sc = Scenario::default();
    sc.obstacles.random = 2;
    let mut env = Env::new(sc, component, 2_000)?;
    let mut h = Fnv::default();
    let mut obs = env.reset(3)?;
    let mut total = 0.0f64;
    for k in 0..steps {
        for o in obs {
            h.f32(o);
        }
        let a = libm::sinf(k as f32 * 0.37);
        let t = env.step(a)?;
        h.f32(t.reward);
        total += t.reward as f64;
        obs = if t.truncated {
            env.reset(k + 11)?
        } else {
            t.obs
        };
    }
    Ok(serde_json::json!({ "obs_reward_fnv": h.hex(), "reward_sum": total }))
}

/// The held-out family's twelve room files (`scenario::generate`, `HELD_OUT_SEED`), hashed:
/// the generator draws the same rooms natively and on wasm32.
pub fn rooms_fingerprint() -> Result<serde_json::Value, rdw_core::Error> {
    use rdw_core::scenario::generate::{HELD_OUT_SEED, RoomParams, room_file};
    let mut h = rdw_core::hash::Fnv::with_basis(rdw_core::hash::OFFSET);
    for i in 0..12 {
        h.bytes(room_file(&RoomParams::HELD_OUT, HELD_OUT_SEED, i)?.as_bytes());
    }
    Ok(serde_json::json!({ "room_files_fnv": h.hex() }))
}

/// A driven session walked by the simulated person at 90 Hz for `seconds` in the user-study
/// room with `controller`: the log's hash and the counters (the driven core's numbers are the
/// same natively and on wasm32, as the simulation's are).
pub fn driven_fingerprint(
    controller: &str,
    seconds: f64,
) -> Result<serde_json::Value, rdw_core::Error> {
    let reg = Registry::builtin();
    let s = Scenario {
        controller: reg.controller_spec(controller)?,
        ..Scenario::default()
    }
    .with_room_file(include_str!("../../rooms/user-study.toml"))?;
    let mut session = reg.session(&s)?;
    let (pos, yaw) = s.checked()?.start;
    let mut person = rdw_core::sim::walker::Person::new(pos, yaw, 90.0);
    while person.pose().t < seconds {
        person.step(&mut session)?;
    }
    let mut h = Fnv::default();
    h.bytes(session.log_text(true)?.as_bytes());
    Ok(serde_json::json!({ "log_fnv": h.hex(), "counts": session.driven.counts() }))
}

/// A crowd walked for `cycles` (issue 25): every user's trajectory hashed, the crowd's
/// figures by cause.
pub fn crowd_fingerprint(toml: &str, cycles: u64) -> Result<serde_json::Value, rdw_core::Error> {
    struct Hash(Fnv);
    impl rdw_core::sim::crowd::CrowdObserver for Hash {
        fn on_step(&mut self, user: usize, e: &rdw_core::sim::StepEvent) {
            self.0.word(user as u32);
            for v in [e.user.phys_pos.x, e.user.phys_pos.y, e.user.phys_heading] {
                self.0.f32(v);
            }
        }
    }
    let reg = Registry::builtin();
    let s = Scenario::from_toml(toml)?;
    let mut c = reg.crowd(&s)?;
    let mut h = Hash(Fnv::default());
    for _ in 0..cycles {
        c.step(&mut h)?;
    }
    Ok(serde_json::json!({ "trajectory_fnv": h.0.hex(), "summary": c.crowd.summary() }))
}

/// The whole determinism report, one JSON object; native and wasm32 must print the same.
pub fn determinism_report() -> Result<String, rdw_core::Error> {
    let mut out = serde_json::Map::new();
    for (name, s) in determinism_cases() {
        let mut j = journey(&s)?;
        out.insert(name.into(), fingerprint_sim(&mut j, s.steps)?);
    }
    out.insert(
        "env-curvature".into(),
        env_fingerprint(Component::Curvature, 3_000)?,
    );
    out.insert("env-reset".into(), env_fingerprint(Component::Reset, 60)?);
    out.insert("rooms-held-out".into(), rooms_fingerprint()?);
    out.insert(
        "driven-heuristic".into(),
        driven_fingerprint("heuristic", 120.0)?,
    );
    out.insert(
        "driven-messinger-apf".into(),
        driven_fingerprint("messinger-apf", 60.0)?,
    );
    out.insert(
        "crowd-4-users".into(),
        crowd_fingerprint(
            "[room]\nwidth = 10.0\ndepth = 10.0\n[crowd]\ncount = 4\n[controller]\ntranslation = \"actg\"\nreset = \"t2f\"\ncurvature = \"s2c\"\n",
            20_000,
        )?,
    );
    out.insert(
        "crowd-moving-obstacles".into(),
        crowd_fingerprint(
            "reset_buffer = 0.2\n[room]\nwidth = 10.0\ndepth = 10.0\n[crowd]\ncount = 2\nrule = \"osp\"\n[[obstacles.moving]]\npath = [[-3.0, 3.0], [3.0, 3.0], [3.0, -3.0]]\nradius = 0.4\n[[obstacles.moving]]\npath = [[-3.0, -3.0], [-3.0, 2.0]]\npolygon = [[-0.5, -0.3], [0.5, -0.3], [0.0, 0.4]]\nspeed = 0.5\nat_end = \"stop\"\n",
            20_000,
        )?,
    );
    Ok(serde_json::to_string_pretty(&serde_json::Value::Object(out)).expect("json"))
}
