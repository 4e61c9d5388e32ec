//! `train --users N` (issue 25): PPO with parameter sharing over a crowd
//! (`rdw_core::rl::crowd_env::CrowdEnv`): one policy acts for every user, each user's
//! experiences a trajectory of its own; fixed by the seed; the checks name `users`.

mod common;
use common::tiny;
use train::config::Config;
use train::session;

fn run(cfg: &Config) -> session::Session {
    let mut s = session::from_config_json(&serde_json::to_string(cfg).unwrap()).unwrap();
    s.iterate().unwrap();
    s
}

#[test]
fn two_users_share_one_policy_and_are_fixed_by_the_seed() {
    let mut cfg = tiny("curvature");
    cfg.users = 2;
    cfg.episode_steps = 100;
    let a = run(&cfg);
    // 512 experiences per update: 2 environments x 128 cycles x 2 users, each a user-step.
    assert_eq!(a.state.experiences, 512);
    assert_eq!(a.state.steps, 512);
    let b = run(&cfg);
    assert_eq!(
        (&a.state.nets, &a.state.norm, a.state.steps),
        (&b.state.nets, &b.state.norm, b.state.steps)
    );
    // The crowd's update is not the single user's.
    cfg.users = 1;
    let one = run(&cfg);
    assert_eq!(one.state.experiences, 512);
    assert_ne!(a.state.nets, one.state.nets);
    // The serialised configuration names users only when there are several.
    let json = serde_json::to_value(&a.state.config).unwrap();
    assert_eq!(json["users"], 2);
    let json = serde_json::to_value(&one.state.config).unwrap();
    assert!(json.get("users").is_none(), "{json}");
}

#[test]
fn users_are_checked() {
    for (users, component, buffer, want) in [
        (9, "curvature", 512, "users must be in 1..=8"),
        (0, "curvature", 512, "users must be in 1..=8"),
        (
            2,
            "translation",
            512,
            "users: several users train the curvature part only",
        ),
        (
            3,
            "curvature",
            512,
            "users: buffer_size / envs (256) must be a multiple of users (3)",
        ),
    ] {
        let mut cfg = tiny(component);
        cfg.users = users;
        cfg.buffer_size = buffer;
        let e = cfg.check().unwrap_err();
        assert!(e.contains(want), "{users} {component}: {e}");
    }
    let mut cfg = tiny("curvature");
    cfg.users = 4;
    assert!(cfg.check().is_ok());
}
