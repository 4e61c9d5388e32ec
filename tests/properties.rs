//! Property tests over random layouts: whatever the room, obstacles, buffer and controller,
//! the user never ends a step inside an obstacle, outside the room, or inside the buffer, and
//! never stands in a virtual wall, for every registered part and whole redirector.

use proptest::prelude::*;
use rdw_core::scenario::RoomKind;
use rdw_core::{ControllerSpec, Obstacle, Registry, Scenario, Slot, Vec2};
use rdw_tests::journey;

/// Every registered part of a slot: a new heuristic is tested here without a change.
fn names(slot: Slot) -> Vec<String> {
    Registry::builtin()
        .parts(slot)
        .map(|i| i.name.clone())
        .collect()
}

/// Every registered whole redirector, and "" for "three parts instead".
fn wholes() -> Vec<String> {
    let mut v = vec![String::new()];
    v.extend(Registry::builtin().redirectors().map(|i| i.name.clone()));
    v
}

fn scenario() -> impl Strategy<Value = Scenario> {
    (
        (
            prop::sample::select(wholes()),
            prop::sample::select(rdw_core::scenario::presets::virtual_presets()),
            prop::sample::select(vec![None, Some(90.0f32)]),
        ),
        prop::sample::select(vec![
            RoomKind::Rect,
            RoomKind::L,
            RoomKind::T,
            RoomKind::Cross,
        ]),
        6.0f32..20.0,
        0usize..4,
        0.5f32..3.0,
        prop::sample::select(vec![0.0f32, 0.2, 0.5]),
        prop::sample::select(names(Slot::Translation)),
        prop::sample::select(names(Slot::Reset)),
        prop::sample::select(names(Slot::Curvature)),
        prop::sample::select(vec!["random", "office", "exploration-small", "long-walk"]),
        any::<u64>(),
    )
        .prop_map(
            |((whole, world, turn), shape, size, n, osize, buffer, t, r, c, path, seed)| {
                let mut s = Scenario {
                    steps: 3_000,
                    seed,
                    reset_buffer: buffer,
                    path: path.into(),
                    ..Scenario::default()
                };
                s.room.shape = shape;
                s.room.size = size;
                s.room.width = size;
                s.room.depth = size * 0.8;
                s.obstacles.random = n;
                s.obstacles.size = osize.min(size / 4.0);
                s.obstacles.replace_every = 500;
                s.controller.translation = t;
                s.controller.reset = r;
                s.controller.curvature = c;
                if !whole.is_empty() {
                    s.controller = rdw_core::ControllerSpec::whole(&whole);
                }
                s.virtual_world = rdw_core::scenario::VirtualSpec::Preset(world.clone());
                if world != "open" {
                    // A layout walks its own navigation graph.
                    s.path = "random".into();
                }
                s.turn_speed = turn;
                if shape != RoomKind::Rect {
                    // The centroid of an L is inside; of T and cross too. Start there.
                    s.start = None;
                }
                s
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, .. ProptestConfig::default() })]
    #[test]
    fn user_stays_in_free_space(s in scenario()) {
        let mut j = match journey(&s) {
            Ok(j) => j,
            // Placement can legitimately fail in tight rooms; it must say so clearly.
            Err(e) => { prop_assert!(e.to_string().contains("obstacles"), "{e}"); return Ok(()); }
        };
        for _ in 0..s.steps {
            match j.step(&mut ()) {
                Ok(_) => {}
                // A tight room may run out of obstacle layouts; that must be the clear error.
                Err(e @ rdw_core::Error::Placement { .. }) => { prop_assert!(e.to_string().starts_with("obstacles:")); return Ok(()); }
                Err(e) => return Err(TestCaseError::fail(e.to_string())),
            }
            let p = j.sim.user().phys_pos;
            let space = j.sim.space();
            prop_assert!(space.inside_boundary(p), "outside the room at {p:?}");
            prop_assert!(!space.obstacles().iter().any(|o: &Obstacle| o.contains(p)), "inside an obstacle at {p:?}");
            prop_assert!(space.clearance(p) >= s.reset_buffer, "within the buffer at {p:?}: {}", space.clearance(p));
            if let Some(w) = j.sim.world() {
                let v = j.sim.user().virt_pos;
                prop_assert!(w.space().clearance(v) >= rdw_core::sim::world::MARGIN - 0.01 && w.space().is_free(v), "virtual position {v:?} in a virtual wall");
            }
        }
    }
}

/// Every registered part (the heuristic in the other slots) and every whole redirector walks
/// 20,000 steps in the paper's room with 3 random 2.5 m obstacles (placed anew every 1,000
/// steps): no error, the user always in free space. A new method is walked here unasked.
#[test]
fn every_registered_name_walks_20000_steps_in_free_space() {
    let reg = Registry::builtin();
    let mut specs: Vec<ControllerSpec> = Slot::ALL
        .iter()
        .flat_map(|&slot| {
            names(slot)
                .into_iter()
                .map(move |n| ControllerSpec::default().with(slot, &n))
        })
        .collect();
    specs.extend(reg.redirectors().map(|i| ControllerSpec::whole(&i.name)));
    assert!(specs.len() > 20, "{} names", specs.len());
    for spec in specs {
        let mut s = Scenario {
            steps: 20_000,
            controller: spec.clone(),
            ..Scenario::default()
        };
        s.obstacles.random = 3;
        let mut j = reg.journey(&s).unwrap();
        let label = spec.label();
        for step in 0..s.steps {
            j.step(&mut ())
                .unwrap_or_else(|e| panic!("{label} step {step}: {e}"));
            let p = j.sim.user().phys_pos;
            let space = j.sim.space();
            assert!(space.is_free(p), "{label} step {step}: {p} not free");
            assert!(
                !space.obstacles().iter().any(|o| o.contains(p)),
                "{label} step {step}: {p} in an obstacle"
            );
        }
    }
}

#[test]
fn fixed_obstacles_are_walked_around() {
    let mut s = Scenario {
        steps: 20_000,
        ..Scenario::default()
    };
    s.obstacles.fixed = vec![rdw_core::scenario::FixedObstacle::square(3.0, 0.0, 2.0)];
    let mut j = journey(&s).unwrap();
    let o = j.sim.space().obstacles()[0].clone();
    for _ in 0..s.steps {
        j.step(&mut ()).unwrap();
        assert!(!o.contains(j.sim.user().phys_pos));
    }
    assert!(j.summary().resets > 0);
    let _ = Vec2::ZERO;
}

/// Long journeys on the paper's preset with every reset policy: the invariant holds at every
/// one of 300,000 steps (an escape through a wall at a grazing angle once took ~100 km to show).
#[test]
fn long_journeys_stay_inside() {
    for reset in ["t2f", "t2c", "2to1", "corner"] {
        for obstacles in [0usize, 3] {
            let mut s = Scenario {
                steps: 300_000,
                seed: 21 + obstacles as u64,
                ..Scenario::default()
            };
            s.obstacles.random = obstacles;
            s.controller.reset = reset.into();
            let mut j = journey(&s).unwrap();
            for k in 0..s.steps {
                j.step(&mut ())
                    .unwrap_or_else(|e| panic!("{reset}/{obstacles}: {e}"));
                let p = j.sim.user().phys_pos;
                assert!(
                    j.sim.space().is_free(p),
                    "{reset}/{obstacles}: left the free space at step {k}: {p:?}"
                );
            }
        }
    }
}

/// The reset buffer changed mid-walk: the walk goes on, keeps the new buffer from then on, and
/// a buffer the user already stands within (or a room too small for it, or NaN) is refused
/// with the old one kept.
#[test]
fn reset_buffer_changes_mid_walk() {
    let s = Scenario {
        seed: 5,
        ..Scenario::default()
    };
    let mut j = journey(&s).unwrap();
    j.run(2_000, &mut ()).unwrap();
    let sim = &mut j.sim;
    let c = j.controller.redirector();
    let steps = sim.steps();
    sim.set_reset_buffer(1.0).unwrap();
    assert_eq!(sim.steps(), steps, "the walk is not restarted");
    assert_eq!(sim.reset_buffer(), 1.0);
    let resets = sim.summary().resets;
    for k in 0..20_000 {
        sim.step(c, &mut ()).unwrap();
        let c = sim.space().clearance(sim.user().phys_pos);
        assert!(c >= 1.0, "within the new buffer at step {k}: {c}");
    }
    assert!(sim.summary().resets > resets);
    for bad in [f32::NAN, -0.5, 7.6] {
        let e = sim.set_reset_buffer(bad).unwrap_err().to_string();
        assert!(e.contains("reset_buffer"), "{bad}: {e}");
        assert_eq!(sim.reset_buffer(), 1.0);
    }
    // Next to a wall a larger buffer than the user's clearance is refused.
    let c = sim.space().clearance(sim.user().phys_pos);
    if c < 7.0 {
        let e = sim.set_reset_buffer(c + 0.01).unwrap_err().to_string();
        assert!(e.contains("already that close"), "{e}");
    }
}
