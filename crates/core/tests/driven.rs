//! The driven core against the simulation: the simulated walker, a pose source that reads the
//! session's gains, gives the simulation's resets at the same steps and its gains bit for
//! bit for the paper's preset; and a session's log replays exactly.

use rdw_core::sim::driven::{DecisionKind, HeadPose, ResetPhase};
use rdw_core::sim::session::{SessionLog, replay};
use rdw_core::sim::{Observer, ResetEvent, StepEvent};
use rdw_core::{Registry, Scenario};

#[derive(Default)]
struct Record {
    resets: Vec<(u64, u32)>,
    gains: Vec<(u32, u32)>,
}

impl Observer for Record {
    fn on_reset(&mut self, e: &ResetEvent) {
        self.resets.push((e.step, e.angle_deg.to_bits()));
    }
    fn on_step(&mut self, e: &StepEvent) {
        self.gains
            .push((e.gains.translation.to_bits(), e.gains.curvature.to_bits()));
    }
}

#[test]
fn the_walker_driven_session_is_the_simulation_for_the_papers_preset() {
    let reg = Registry::builtin();
    let s = Scenario {
        controller: reg.controller_spec("heuristic").unwrap(),
        ..Scenario::default()
    };
    let steps = 30_000;
    // Resets: the session's observer sees them as they begin, with the simulation's step.
    let mut j = reg.journey(&s).unwrap();
    let mut sim = Record::default();
    j.run(steps, &mut sim).unwrap();
    let (mut session, mut walker) = reg.walked_session(&s).unwrap();
    session.set_logging(false);
    let mut resets = Vec::new();
    let mut gains = Vec::new();
    for _ in 0..steps {
        let k = walker.steps();
        let w = walker.step(&mut session).unwrap();
        if let Some(a) = w.reset_angle_deg {
            resets.push((k, a.to_bits()));
        }
        gains.push((w.translation.to_bits(), w.curvature.to_bits()));
    }
    assert!(sim.resets.len() > 100, "{} resets", sim.resets.len());
    assert_eq!(resets, sim.resets, "resets (step, angle bits)");
    assert_eq!(gains, sim.gains, "gains bits, step by step");
    // The last move is measured when the pose after it arrives.
    session.update(walker.pose()).unwrap();
    let c = session.driven.counts();
    assert_eq!(c.resets as usize, sim.resets.len());
    let (phys, virt) = walker.walked();
    let m = j.sim.metrics();
    assert_eq!(
        phys.to_bits(),
        m.physical_m.to_bits(),
        "the walker's own sum"
    );
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(
        rel(c.physical_m, m.physical_m) < 1e-6,
        "{} vs {}",
        c.physical_m,
        m.physical_m
    );
    assert!(
        rel(c.virtual_m, m.virtual_m) < 1e-6,
        "{} vs {}",
        c.virtual_m,
        m.virtual_m
    );
    assert!(rel(virt, m.virtual_m) < 1e-9);
}

/// Other controllers walk too (2:1 resets, APF, ARC in a layout) and their logs replay.
#[test]
fn sessions_of_other_controllers_walk_and_replay_exactly() {
    let reg = Registry::builtin();
    for (controller, virtual_world) in [
        ("none", None),
        ("messinger-apf", None),
        ("arc", Some("furnished")),
    ] {
        let mut s = Scenario {
            controller: reg.controller_spec(controller).unwrap(),
            reset_buffer: 0.2,
            ..Scenario::default()
        };
        if let Some(v) = virtual_world {
            s = s.with_room_file(&format!("virtual = \"{v}\"")).unwrap();
        }
        let (mut session, mut walker) = reg.walked_session(&s).unwrap();
        for _ in 0..3_000 {
            walker.step(&mut session).unwrap();
        }
        assert!(session.driven.counts().resets > 0, "{controller}");
        for json in [true, false] {
            let text = session.log_text(json).unwrap();
            let log = SessionLog::parse(&text).unwrap();
            assert_eq!(log.rows.len(), session.log().len());
            let mut again = reg.session(&log.scenario).unwrap();
            let n = replay(&mut again, &log).unwrap().unwrap();
            assert!(n >= 3_000, "{controller}: {n} frames");
        }
    }
}

/// A changed gain in a log is found, and named by its frame.
#[test]
fn a_replay_names_the_first_frame_that_differs() {
    let reg = Registry::builtin();
    let s = Scenario::default();
    let (mut session, mut walker) = reg.walked_session(&s).unwrap();
    for _ in 0..500 {
        walker.step(&mut session).unwrap();
    }
    let mut log = SessionLog::parse(&session.log_text(true).unwrap()).unwrap();
    let (i, row) = log
        .rows
        .iter_mut()
        .enumerate()
        .filter(|(_, r)| {
            r.frame
                .is_some_and(|f| f.decision == Some(DecisionKind::Walk))
        })
        .nth(300)
        .unwrap();
    let f = row.frame.as_mut().unwrap();
    f.gains.curvature = f32::from_bits(f.gains.curvature.to_bits() ^ 1);
    let mut again = reg.session(&log.scenario).unwrap();
    let m = replay(&mut again, &log).unwrap().unwrap_err();
    assert_eq!(m.row, i);
    assert!(m.to_string().contains("curvature"), "{m}");
}

/// Head-on into a wall: the reset is due before the buffer is crossed, the 2:1 turn of 180
/// degrees turns the view a full circle, and the virtual heading ends where it began.
#[test]
fn a_measured_two_to_one_reset_turns_the_view_a_full_circle() {
    let reg = Registry::builtin();
    let s = Scenario {
        controller: reg.controller_spec("none").unwrap(),
        reset_buffer: 0.5,
        ..Scenario::default()
    };
    let mut session = reg.session(&s).unwrap();
    let (lo, hi) = session.driven.space().bounds();
    let x = (lo.x + hi.x) / 2.0;
    let mut z = (lo.y + hi.y) / 2.0;
    let yaw = std::f32::consts::FRAC_PI_2; // toward +z
    let dt = 1.0 / 90.0;
    let mut t = 0.0;
    let mut due_at = None;
    // Walk at 1 m/s toward the wall at hi.y.
    while t < 20.0 {
        let f = session.update(HeadPose::new(t, x, z, yaw)).unwrap();
        if f.reset == ResetPhase::Due {
            due_at = Some((z, f));
            break;
        }
        z += dt as f32;
        t += dt;
    }
    let (z_due, f) = due_at.expect("a reset before the wall");
    assert!(hi.y - z_due > 0.5, "due {} m from the wall", hi.y - z_due);
    let start_heading = f.virt_heading;
    let target = f.reset_target.unwrap();
    assert!(
        (rdw_core::geom::math::wrap_angle(target - yaw).abs() - std::f32::consts::PI).abs() < 1e-3
    );
    // Turn 180 degrees on the spot over 1.5 s; the view turns twice as fast.
    let sense = f.reset_turn.unwrap().signum();
    let mut done = None;
    for k in 1..=135 {
        t += dt;
        let a = yaw + sense * std::f32::consts::PI * k as f32 / 135.0;
        let f = session.update(HeadPose::new(t, x, z_due, a)).unwrap();
        if k == 45 {
            // A third of the way (60 degrees): the view has turned 120.
            let seen = rdw_core::geom::math::wrap_angle(f.virt_heading - start_heading);
            assert!(
                (seen.abs().to_degrees() - 120.0).abs() < 0.5,
                "{}",
                seen.to_degrees()
            );
        }
        if f.reset == ResetPhase::Done {
            done = Some(f);
            break;
        }
    }
    let f = done.expect("the reset ends within 5 degrees of the target");
    assert_eq!(f.virt_heading.to_bits(), start_heading.to_bits());
    assert_eq!(f.decision, Some(DecisionKind::Walk));
    assert_eq!(session.driven.counts().resets, 1);
}

/// Bad input is refused with the field named and changes nothing.
#[test]
fn hostile_updates_are_refused_by_field() {
    let reg = Registry::builtin();
    let mut session = reg.session(&Scenario::default()).unwrap();
    let (lo, hi) = session.driven.space().bounds();
    let c = (lo + hi) / 2.0;
    let (cx, cz) = (c.x, c.y);
    let f = session.update(HeadPose::new(1.0, cx, cz, 0.0)).unwrap();
    assert_eq!(f.reset, ResetPhase::None);
    let err = |p: HeadPose, s: &mut rdw_core::sim::Session| s.update(p).unwrap_err().to_string();
    assert!(err(HeadPose::new(0.5, cx, cz, 0.0), &mut session).starts_with("t:"));
    assert!(err(HeadPose::new(100.0, cx, cz, 0.0), &mut session).starts_with("t:"));
    assert!(err(HeadPose::new(1.1, f32::NAN, cz, 0.0), &mut session).starts_with("x:"));
    assert!(err(HeadPose::new(1.1, cx, f32::INFINITY, 0.0), &mut session).starts_with("z:"));
    assert!(err(HeadPose::new(1.1, cx, cz, f32::NAN), &mut session).starts_with("yaw:"));
    assert!(err(HeadPose::new(f64::NAN, cx, cz, 0.0), &mut session).starts_with("t:"));
    assert_eq!(session.log().len(), 1, "refused updates are not logged");
    // After a pause, resync re-anchors and the walk goes on.
    session.resync(HeadPose::new(100.0, cx, cz, 1.0)).unwrap();
    let f = session
        .update(HeadPose::new(100.05, cx, cz + 0.01, 1.0))
        .unwrap();
    assert_eq!(f.reset, ResetPhase::None);
    // Outside the room: a reset back in, never an error.
    let f = session
        .update(HeadPose::new(100.2, hi.x + 5.0, cz, 0.0))
        .unwrap();
    assert_eq!(f.reset, ResetPhase::Due);
    assert!(f.reset_target.unwrap().abs() > 3.0, "{:?}", f.reset_target);
}

/// The simulated person at 90 Hz in a 5 x 5 m room: every reset it meets is turned and ends
/// at the virtual heading it began at; the head track file reads back bit for bit and drives
/// a new session to the same frames.
#[test]
fn the_simulated_person_turns_every_reset_and_its_track_replays() {
    use rdw_core::sim::walker::{Person, head_track_csv, parse_head_track};
    let reg = Registry::builtin();
    let s = Scenario::default()
        .with_room_file("[room]\nshape = \"rect\"\nwidth = 5.0\ndepth = 5.0")
        .unwrap();
    let mut session = reg.session(&s).unwrap();
    let (pos, yaw) = s.checked().unwrap().start;
    let mut person = Person::new(pos, yaw, 90.0);
    let mut poses = Vec::new();
    let mut began = None;
    let mut done = 0;
    while person.pose().t < 120.0 {
        poses.push(person.pose());
        let f = person.step(&mut session).unwrap();
        match f.reset {
            ResetPhase::Due => {
                assert!(began.is_none(), "a reset began while one was turning");
                began = Some(f.virt_heading);
            }
            ResetPhase::Done => {
                assert_eq!(Some(f.virt_heading.to_bits()), began.map(f32::to_bits));
                began = None;
                done += 1;
            }
            _ => {}
        }
    }
    let c = *session.driven.counts();
    assert!(done >= 5, "{done} resets done in 120 s");
    assert!(c.resets as i64 - done as i64 <= 1);
    assert!(c.turn_ticks > 0, "turns on the spot give turn ticks");
    assert!(c.physical_m > 60.0, "{} m", c.physical_m);
    let text = head_track_csv(&poses);
    let back = parse_head_track("track", &text).unwrap();
    assert_eq!(back.len(), poses.len());
    assert!(
        back.iter()
            .zip(&poses)
            .all(|(a, b)| a.t.to_bits() == b.t.to_bits()
                && a.x.to_bits() == b.x.to_bits()
                && a.z.to_bits() == b.z.to_bits()
                && a.yaw.to_bits() == b.yaw.to_bits())
    );
    let mut again = reg.session(&s).unwrap();
    let mut frames = session.log().iter().filter_map(|r| r.frame);
    for p in &back {
        let f = again.update(*p).unwrap();
        assert_eq!(Some(f), frames.next());
    }
    assert!(
        parse_head_track("t", "t,x,z,yaw\n0,1,2\n")
            .unwrap_err()
            .to_string()
            .starts_with("t line 2")
    );
}
