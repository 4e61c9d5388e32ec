//! OpenRDW2's own tracking-space files (tests/data/openrdw2, Apache-2.0, see its README) read
//! as scenarios and walked through `Registry::crowd`: the users start where the files say, in
//! the rooms the files give, and in separate rooms every reset is everyone's.

use rdw_core::scenario::openrdw2::OpenRdw2File;
use rdw_core::sim::crowd::CrowdObserver;
use rdw_core::sim::observe::{ResetCause, ResetEvent};
use rdw_core::{Registry, Scenario, Vec2};
use std::collections::BTreeMap;

const SINGLE: &str =
    include_str!("../../../tests/data/openrdw2/sample_single_space_multi_users.txt");
const SQUARES: &str = include_str!("../../../tests/data/openrdw2/3_squares.txt");

/// Every reset: (user, step, cause).
#[derive(Default)]
struct Resets(Vec<(usize, u64, ResetCause)>);

impl CrowdObserver for Resets {
    fn on_reset(&mut self, user: usize, e: &ResetEvent) {
        self.0.push((user, e.step, e.cause));
    }
}

/// The starts, read against the file's lines by hand.
#[test]
fn the_files_read_as_they_are_written() {
    // sample_single_space_multi_users.txt: "4", the virtual square, //, the 10 m room
    // (lines 10-13), three obstacles, /, then four users of four lines each.
    let f = OpenRdw2File::parse(SINGLE).unwrap();
    assert_eq!(f.user_count, 4);
    assert_eq!(f.rooms.len(), 1);
    let r = &f.rooms[0];
    assert_eq!(
        r.outline.corners,
        [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]
    );
    assert_eq!(r.obstacles.len(), 3);
    assert_eq!(
        r.obstacles[2].corners,
        [[-3.0, 2.0], [3.0, 2.0], [3.0, 3.0], [-3.0, 3.0]]
    );
    // Lines 37-40: "0,-4", "1,0", "0,-4", "1,0".
    let u = &r.users[1];
    assert_eq!(u.line, 37);
    assert_eq!(
        (u.physical, u.physical_dir, u.virtual_pos, u.virtual_dir),
        ([0.0, -4.0], [1.0, 0.0], [0.0, -4.0], [1.0, 0.0])
    );
    let s = f.scenario().unwrap();
    assert!(s.spaces.is_empty());
    assert_eq!(s.obstacles.fixed.len(), 3);
    let starts: Vec<(f32, f32, f32, usize)> = s
        .users
        .iter()
        .map(|u| (u.x, u.z, u.heading, u.space))
        .collect();
    // Directions (-1,0), (1,0), (0,1), (0,-1): headings 180, 0, 90, -90 degrees.
    assert_eq!(
        starts,
        [
            (0.0, 0.0, 180.0, 0),
            (0.0, -4.0, 0.0, 0),
            (-4.0, 0.0, 90.0, 0),
            (4.0, 0.0, -90.0, 0)
        ]
    );

    // 3_squares.txt: three rooms at their own coordinates (not OpenRDW2's display origins).
    let f = OpenRdw2File::parse(SQUARES).unwrap();
    assert_eq!(f.rooms.len(), 3);
    assert_eq!(
        f.rooms[1].outline.corners,
        [[-7.0, 0.0], [-2.0, 0.0], [-2.0, 5.0], [-7.0, 5.0]]
    );
    let s = Scenario::from_openrdw2(SQUARES).unwrap();
    assert_eq!(s.spaces.len(), 2);
    assert_eq!(
        s.spaces[1].room.polygon,
        [[-7.0, -7.0], [-2.0, -7.0], [-2.0, -2.0], [-7.0, -2.0]]
    );
    let starts: Vec<(f32, f32, f32, usize)> = s
        .users
        .iter()
        .map(|u| (u.x, u.z, u.heading, u.space))
        .collect();
    assert_eq!(
        starts,
        [
            (2.0, 2.0, 0.0, 0),
            (-3.0, 2.0, 90.0, 1),
            (-3.0, -3.0, -90.0, 2)
        ]
    );
}

/// Four users in the 10 m room with its three obstacles: 6,000 cycles, every user always in
/// the free floor, and they meet (user resets) as well as meet walls.
#[test]
fn four_users_walk_the_single_room_file() {
    let mut s = Scenario::from_openrdw2(SINGLE).unwrap();
    s.steps = 6_000;
    s.reset_buffer = 0.2;
    let reg = Registry::builtin();
    let mut j = reg.crowd(&s).unwrap();
    // The first poses are the file's.
    let p = j.crowd.user(3).user();
    assert_eq!(p.phys_pos, Vec2::new(4.0, 0.0));
    // Direction (0, -1): the heading -90 degrees (its cosine is -4e-8 in f32).
    assert!(
        (p.phys_dir - Vec2::new(0.0, -1.0)).length() < 1e-6,
        "{}",
        p.phys_dir
    );
    let mut obs = Resets::default();
    while !j.done() {
        j.step(&mut obs).unwrap();
        for i in 0..4 {
            let u = j.crowd.user(i);
            assert!(
                u.space().is_free(u.user().phys_pos),
                "user {i} left the free floor at cycle {}",
                j.crowd.cycles()
            );
        }
    }
    assert_eq!(j.crowd.cycles(), 6_000);
    let sum = j.crowd.summary();
    assert_eq!(sum.users, 4);
    assert!(sum.by_cause.wall > 0 && sum.by_cause.user > 0, "{sum:?}");
    assert_eq!(sum.by_cause.sync, 0, "one room: no synchronised resets");
    assert_eq!(sum.resets as usize, obs.0.len());
    // Each user walked about 600 m (0.1 m a step, less the resets' turns).
    for s in j.crowd.summaries() {
        assert!(s.physical_m > 400.0, "{s:?}");
    }
}

/// Three separate 5 m rooms: each reset is every user's, at the same cycle, so the users'
/// reset counts are equal; the others' are `sync`.
#[test]
fn three_separate_squares_reset_together() {
    let mut s = Scenario::from_openrdw2(SQUARES).unwrap();
    s.steps = 5_000;
    s.reset_buffer = 0.2;
    let reg = Registry::builtin();
    let mut j = reg.crowd(&s).unwrap();
    assert!(j.crowd.separate());
    assert_eq!(
        (0..3).map(|i| j.crowd.room_of(i)).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    assert_eq!(j.crowd.user(2).user().phys_pos, Vec2::new(-3.0, -3.0));
    let mut obs = Resets::default();
    j.run_to_stop(&mut obs).unwrap();
    let sums = j.crowd.summaries();
    assert!(sums[0].resets > 10, "{:?}", sums[0]);
    assert!(
        sums.iter().all(|x| x.resets == sums[0].resets),
        "{:?}",
        sums.iter().map(|x| x.resets).collect::<Vec<_>>()
    );
    // Grouped by step: every reset step holds all three users, at least one for a reason of
    // its own (a wall) and the rest synchronised.
    let mut by_step: BTreeMap<u64, Vec<(usize, ResetCause)>> = BTreeMap::new();
    for &(u, step, c) in &obs.0 {
        by_step.entry(step).or_default().push((u, c));
    }
    for (step, v) in &by_step {
        let mut users: Vec<usize> = v.iter().map(|x| x.0).collect();
        users.sort();
        assert_eq!(users, [0, 1, 2], "step {step}");
        assert!(
            v.iter().any(|x| x.1 != ResetCause::Sync),
            "step {step}: {v:?}"
        );
    }
    let sum = j.crowd.summary();
    assert!(sum.by_cause.sync > 0 && sum.by_cause.user == 0, "{sum:?}");
    assert_eq!(sum.resets_cv, 0.0);
    assert_eq!(sum.resets_max_over_min, Some(1.0));
}
