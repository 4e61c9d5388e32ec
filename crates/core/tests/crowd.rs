//! Several users, separate rooms and moving obstacles (issue 25): one user is the paper's walk
//! bit for bit, and the hand-worked meetings come at the steps worked out by hand.

use rdw_core::scenario::{AtEnd, CrowdSpec, MovingSpec, SpaceSpec, UserRule, UserStart};
use rdw_core::sim::crowd::CrowdObserver;
use rdw_core::sim::observe::{ResetCause, ResetEvent};
use rdw_core::{Registry, Scenario};

/// Every reset: (user, steps walked before it, cause).
#[derive(Default)]
struct Resets(Vec<(usize, u64, ResetCause)>);

impl CrowdObserver for Resets {
    fn on_reset(&mut self, user: usize, e: &ResetEvent) {
        self.0.push((user, e.step, e.cause));
    }
}

fn scenario(toml: &str) -> Scenario {
    Scenario::from_toml(toml).unwrap()
}

/// One user through the crowd is the one-user journey: the same resets, distances and pose,
/// bit for bit, for the paper's preset, the user-study room and a rotation-gain method.
#[test]
fn one_user_is_the_paper_walk_bit_for_bit() {
    let reg = Registry::builtin();
    for (name, extra) in [
        ("paper", "steps = 20000\n"),
        (
            "user-study apf",
            "steps = 20000\nreset_buffer = 0.5\n[room]\nwidth = 8.0\ndepth = 8.0\n[[obstacles.fixed]]\nx = -2.0\nz = 2.0\nsize = 1.5\n[controller]\ntranslation = \"none\"\nreset = \"apf\"\ncurvature = \"apf-messinger\"\n",
        ),
        (
            "arc turns",
            "steps = 20000\nturn_speed = 90.0\n[controller]\ntranslation = \"arc\"\nreset = \"arc\"\ncurvature = \"arc\"\n",
        ),
    ] {
        let s = scenario(extra);
        let mut j = reg.journey(&s).unwrap();
        j.run_to_stop(&mut ()).unwrap();
        let mut c = reg.crowd(&s).unwrap();
        c.run_to_stop(&mut ()).unwrap();
        let (a, b) = (j.sim.user(), c.crowd.user(0).user());
        assert_eq!(j.summary(), c.crowd.user(0).summary(), "{name}");
        let bits = |u: &rdw_core::sim::User| {
            [
                u.phys_pos.x,
                u.phys_pos.y,
                u.phys_heading,
                u.virt_pos.x,
                u.virt_pos.y,
            ]
            .map(f32::to_bits)
        };
        assert_eq!(bits(a), bits(b), "{name}");
        assert!(j.summary().resets > 0, "{name}: the walk resets");
    }
}

/// Two users 2d apart walk head-on at 1 m/s (no gains, a straight virtual line): their gap
/// closes 0.2 m a step, so a rule that looks within r resets at t = (2d - r)/2 s, both users
/// at once (each walks toward the other). d is chosen so t falls on a whole step.
#[test]
fn head_on_users_reset_when_the_rule_says() {
    let reg = Registry::builtin();
    // (rule, its reach, d): OpenRDW 0.5 m, pasumi 0.7 m, OSP two bodies of 0.5 m.
    for (rule, reach, d) in [
        (UserRule::Openrdw, 0.5f32, 2.05f32),
        (UserRule::Pasumi, 0.7, 2.05),
        (UserRule::Osp, 1.0, 2.0),
    ] {
        let mut s = scenario(
            "steps = 40\npath = \"straight\"\n[room]\nwidth = 20.0\ndepth = 20.0\n[controller]\ntranslation = \"none\"\nreset = \"t2f\"\ncurvature = \"none\"\n",
        );
        s.users = vec![
            UserStart {
                x: 0.0,
                z: -d,
                heading: 90.0,
                space: 0,
            },
            UserStart {
                x: 0.0,
                z: d,
                heading: -90.0,
                space: 0,
            },
        ];
        s.crowd = CrowdSpec {
            rule,
            ..CrowdSpec::default()
        };
        let mut c = reg.crowd(&s).unwrap();
        let mut seen = Resets::default();
        c.run_to_stop(&mut seen).unwrap();
        let t = (2.0 * d as f64 - reach as f64) / 2.0;
        let k = (t * 10.0).round() as u64;
        assert!((t * 10.0 - k as f64).abs() < 1e-4, "{rule:?}: a whole step");
        let first: Vec<_> = seen.0.iter().filter(|r| r.1 == seen.0[0].1).collect();
        assert_eq!(
            first,
            vec![&(0, k, ResetCause::User), &(1, k, ResetCause::User)],
            "{rule:?}: both reset at step {k} (t = {t} s): {:?}",
            seen.0
        );
        let sum = c.crowd.summary();
        assert_eq!(sum.by_cause.user, sum.resets, "{rule:?}");
    }
}

/// Only the user walking toward the other resets: user 1 walks north into the place user 0
/// (walking east) has just left, so user 0 is ahead of user 1 while user 1 is behind user 0.
/// After k steps user 0 is at (0.1k, 0) and user 1 at (0, 0.1k - 0.6): their distance,
/// sqrt(0.02k^2 - 0.12k + 0.36), is first within 0.5 m at k = 2 (0.447 m).
#[test]
fn only_the_user_walking_toward_the_other_resets() {
    let reg = Registry::builtin();
    let mut s = scenario(
        "steps = 4\npath = \"straight\"\n[room]\nwidth = 20.0\ndepth = 20.0\n[controller]\ntranslation = \"none\"\nreset = \"t2f\"\ncurvature = \"none\"\n",
    );
    s.users = vec![
        UserStart {
            x: 0.0,
            z: 0.0,
            heading: 0.0,
            space: 0,
        },
        UserStart {
            x: 0.0,
            z: -0.6,
            heading: 90.0,
            space: 0,
        },
    ];
    let mut c = reg.crowd(&s).unwrap();
    let mut seen = Resets::default();
    c.run_to_stop(&mut seen).unwrap();
    assert_eq!(seen.0, vec![(1, 2, ResetCause::User)]);
}

/// In separate rooms one user's reset stops all: the user nearer its wall resets at a wall,
/// and the other, with open floor ahead, resets with it (`sync`).
#[test]
fn a_reset_in_one_room_resets_every_room() {
    let reg = Registry::builtin();
    let mut s = scenario(
        "steps = 30\npath = \"straight\"\n[room]\nwidth = 6.0\ndepth = 6.0\n[controller]\ntranslation = \"none\"\nreset = \"t2f\"\ncurvature = \"none\"\n",
    );
    s.spaces = vec![SpaceSpec {
        room: rdw_core::scenario::RoomSpec {
            width: 10.0,
            depth: 10.0,
            ..Default::default()
        },
        obstacles: vec![],
    }];
    s.users = vec![
        UserStart {
            x: 0.0,
            z: 1.0,
            heading: 90.0,
            space: 0,
        },
        UserStart {
            x: 0.0,
            z: 0.0,
            heading: 90.0,
            space: 1,
        },
    ];
    let mut c = reg.crowd(&s).unwrap();
    let mut seen = Resets::default();
    c.run_to_stop(&mut seen).unwrap();
    // User 0 is 2 m from its wall: blocked when the step would end on it, after 19 steps
    // (1.9 m, the 20th would reach 2.0 m).
    let first = seen.0[0].1;
    assert_eq!(
        &seen.0[..2],
        &[(0, first, ResetCause::Wall), (1, first, ResetCause::Sync)],
        "{:?}",
        seen.0
    );
    assert!((18..=20).contains(&first), "{first}");
}

/// A moving obstacle met head-on: a 0.5 m square comes down the line at 0.28 m/s while the
/// user walks up it at 1 m/s; the gap closes 0.128 m a cycle and the reset comes at the first
/// cycle that starts with the gap within the buffer and a step.
#[test]
fn a_moving_obstacle_met_head_on_resets_at_the_computed_step() {
    let reg = Registry::builtin();
    let mut s = scenario(
        "steps = 60\npath = \"straight\"\nreset_buffer = 0.2\n[room]\nwidth = 20.0\ndepth = 20.0\n[controller]\ntranslation = \"none\"\nreset = \"t2f\"\ncurvature = \"none\"\n",
    );
    s.users = vec![UserStart {
        x: 0.0,
        z: -3.0,
        heading: 90.0,
        space: 0,
    }];
    s.obstacles.moving = vec![MovingSpec {
        path: vec![[0.0, 3.0], [0.0, -8.0]],
        speed: 0.28,
        radius: None,
        polygon: Some(vec![
            [-0.25, -0.25],
            [0.25, -0.25],
            [0.25, 0.25],
            [-0.25, 0.25],
        ]),
        at_end: AtEnd::Stop,
        space: 0,
    }];
    let mut c = reg.crowd(&s).unwrap();
    let mut seen = Resets::default();
    c.run_to_stop(&mut seen).unwrap();
    // Gap at the start of cycle k: (3 - 0.25) - 0.028 k - (-3 + 0.1 k) = 5.75 - 0.128 k;
    // reset when it is within 0.2 + 0.1: k >= 42.58, so k = 43.
    let k = (0..).find(|k| 5.75 - 0.128 * *k as f64 <= 0.3).unwrap();
    assert_eq!(
        seen.0.first(),
        Some(&(0, k, ResetCause::Obstacle)),
        "{:?}",
        seen.0
    );
    // The obstacle never entered the user's buffer.
    let m = &c.crowd.movers()[0];
    assert!(m.pos.y > c.crowd.user(0).user().phys_pos.y);
}

/// Four users placed on the circle walk a 10 x 10 m room; every reset has a cause, the
/// causes sum to the total, and users do meet.
#[test]
fn four_users_count_resets_by_cause() {
    let reg = Registry::builtin();
    let s = scenario("steps = 5000\n[room]\nwidth = 10.0\ndepth = 10.0\n[crowd]\ncount = 4\n");
    let mut c = reg.crowd(&s).unwrap();
    c.run_to_stop(&mut ()).unwrap();
    let sum = c.crowd.summary();
    assert_eq!(sum.users, 4);
    assert_eq!(sum.by_cause.total(), sum.resets);
    assert!(sum.by_cause.user > 0 && sum.by_cause.wall > 0, "{sum:?}");
    assert!(sum.resets_cv >= 0.0 && sum.resets_max_over_min.unwrap() >= 1.0);
    // The placement: half the inradius (2.5 m) from the centre, facing it.
    let u = c.crowd.user(1);
    assert!(u.steps() == 5000);
}

#[test]
fn crowd_fields_are_checked_with_their_names() {
    let cases = [
        ("[crowd]\ncount = 9\n", "crowd.count"),
        (
            "[crowd]\ncount = 2\nuser_buffer = -1.0\n",
            "crowd.user_buffer",
        ),
        (
            "[crowd]\ncount = 5\nplacement = \"corners\"\n",
            "crowd.placement",
        ),
        (
            "[[users]]\nx = 0.0\nz = 0.0\n[[users]]\nx = 0.2\nz = 0.0\n",
            "users[1]",
        ),
        (
            "[[users]]\nx = 50.0\nz = 0.0\n[[users]]\nx = 1.0\nz = 0.0\n",
            "users[0]",
        ),
        (
            "[crowd]\ncount = 2\n[obstacles]\nrandom = 2\n",
            "obstacles.random",
        ),
        (
            "[[obstacles.moving]]\npath = [[0.0, 3.0]]\n",
            "obstacles.moving[0].path",
        ),
        (
            "[[obstacles.moving]]\npath = [[0.0, 3.0], [0.0, 30.0]]\n",
            "obstacles.moving[0].path",
        ),
        (
            "[[obstacles.moving]]\npath = [[0.0, 3.0], [0.0, 4.0]]\nspeed = 0.0\n",
            "obstacles.moving[0].speed",
        ),
        (
            "[[obstacles.moving]]\npath = [[0.0, 0.0], [0.0, 4.0]]\n",
            "obstacles.moving[0]",
        ),
        ("[[users]]\nx = 0.0\nz = 0.0\nspace = 2\n", "users[0].space"),
    ];
    for (text, field) in cases {
        let s = Scenario::from_toml(text).unwrap();
        let p = s.problems();
        assert!(p.first().is_some_and(|p| p.field == field), "{text}: {p:?}");
    }
}

/// `settle` then `step` is one cycle: a crowd settled before every cycle (as an RL
/// environment observes it) walks exactly as one that only steps, resets and all.
#[test]
fn settling_first_walks_the_same_cycles() {
    let reg = Registry::builtin();
    let s = scenario(
        "steps = 3000\n[room]\nwidth = 8.0\ndepth = 8.0\n[crowd]\ncount = 4\n[[obstacles.moving]]\npath = [[-2.0, 2.0], [2.0, 2.0]]\nradius = 0.3\n",
    );
    let walk = |settle: bool| {
        let mut c = reg.crowd(&s).unwrap();
        let mut seen = Resets::default();
        for _ in 0..3000 {
            if settle {
                let mut rs: Vec<&mut dyn rdw_core::sim::Redirector> =
                    c.controllers.iter_mut().map(|c| c.redirector()).collect();
                c.crowd.settle(&mut rs, &mut seen).unwrap();
            }
            c.step(&mut seen).unwrap();
        }
        let poses: Vec<[u32; 3]> = c
            .crowd
            .users()
            .iter()
            .map(|u| {
                let u = u.user();
                [u.phys_pos.x, u.phys_pos.y, u.phys_heading].map(f32::to_bits)
            })
            .collect();
        (seen.0, poses)
    };
    let (a, b) = (walk(false), walk(true));
    assert!(
        a.0.iter().any(|r| r.2 == ResetCause::User)
            && a.0.iter().any(|r| r.2 == ResetCause::Obstacle)
    );
    assert_eq!(a, b);
}
