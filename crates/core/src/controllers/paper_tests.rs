//! Unit tests of the paper's heuristics (translation, turns, steering) and the action maps.

use crate::controllers::steering::*;
use crate::controllers::translation::*;
use crate::controllers::turns::*;
use crate::geom::Space;
use crate::geom::math::angle_of;
use crate::geom::space::{Obstacle, RoomShape};
use crate::sim::{Context, CurvatureGain, Pose, ResetPolicy, TranslationGain, User};
use crate::units::MAX_CURVATURE;
use glam::Vec2;
use std::collections::VecDeque;
use std::f32::consts::PI;

fn room() -> Space {
    Space::new(&RoomShape::Rect {
        width: 15.0,
        depth: 15.0,
    })
    .unwrap()
}

fn user(pos: Vec2, heading_deg: f32) -> User {
    User::at(pos, heading_deg.to_radians())
}

const NO_HISTORY: &VecDeque<Pose> = &VecDeque::new();

fn ctx<'a>(u: &'a User, s: &'a Space) -> Context<'a> {
    Context::new(u, s, 0.0, 0, (1.0, 0.0), NO_HISTORY)
}

#[test]
fn actg_by_hand() {
    let s = room();
    // User at (5, 0): the centre is at 180 degrees.
    for (heading, want) in [(180.0, 0.86), (90.0, 1.06), (0.0, 1.26)] {
        let u = user(Vec2::new(5.0, 0.0), heading);
        let g = Actg.gain(&ctx(&u, &s)).unwrap();
        assert!((g - want).abs() < 1e-5, "heading {heading}: {g} != {want}");
    }
}

#[test]
fn ctg_by_hand() {
    let s = room();
    let away = user(Vec2::new(5.0, 0.0), 10.0);
    let toward = user(Vec2::new(5.0, 0.0), 170.0);
    assert_eq!(Ctg.gain(&ctx(&away, &s)).unwrap(), 1.26);
    assert_eq!(Ctg.gain(&ctx(&toward, &s)).unwrap(), 1.0);
}

#[test]
fn two_to_one_turns_180() {
    let s = room();
    let u = user(Vec2::new(7.0, 0.0), 0.0);
    let h = TwoToOne.heading(&ctx(&u, &s)).unwrap();
    assert!((crate::geom::math::wrap_angle(h) - PI).abs() < 1e-5);
}

#[test]
fn t2c_faces_centre_and_corner_faces_far_corner() {
    let s = room();
    let u = user(Vec2::new(7.0, 7.0), 0.0);
    let h = TurnToCentre.heading(&ctx(&u, &s)).unwrap();
    assert!((h - (-0.75 * PI)).abs() < 1e-5, "{h}");
    let u = user(Vec2::new(7.0, 3.0), 0.0);
    let h = TurnToCorner.heading(&ctx(&u, &s)).unwrap();
    let want = angle_of(Vec2::new(-7.5, -7.5) - Vec2::new(7.0, 3.0));
    assert!((h - want).abs() < 1e-5, "{h} vs {want}");
}

#[test]
fn t2f_picks_the_open_direction() {
    // User at the east wall; an obstacle covers the west and the centre. T2F must not
    // face the centre (blocked at 2.25 m) but a long free line past the obstacle.
    let mut s = room();
    s.set_obstacles(vec![Obstacle::rect(
        Vec2::new(0.0, 0.0),
        Vec2::new(3.0, 3.0),
    )])
    .unwrap();
    let u = user(Vec2::new(7.0, 0.0), 0.0);
    let c = ctx(&u, &s);
    let h = TurnToFurthest.heading(&c).unwrap();
    let free = s.ray(u.phys_pos, h, 100.0);
    assert!(free > 12.0, "free line {free} at {} deg", h.to_degrees());
    assert!(s.ray(u.phys_pos, PI, 100.0) < 4.1);
    // It also beats every direction of a 0.5-degree scan.
    let best_scan = (0..720)
        .map(|k| s.ray(u.phys_pos, (k as f32 * 0.5).to_radians(), 100.0))
        .fold(0.0, f32::max);
    assert!(free >= best_scan - 1e-3, "{free} < {best_scan}");
}

/// The gain once smoothing has settled at a fixed pose.
fn settled(part: &mut dyn CurvatureGain, u: &User, s: &Space) -> f32 {
    (0..50)
        .map(|_| part.gain(&ctx(u, s)).unwrap())
        .last()
        .unwrap()
}

#[test]
fn s2c_turns_toward_centre_and_fades() {
    let s = room();
    // Centre to the left (heading +z at (5,0): centre at 180 deg, i.e. +90 deg CCW).
    let u = user(Vec2::new(5.0, 0.0), 90.0);
    let g = settled(&mut SteerToCentre::default(), &u, &s);
    // Counter-clockwise turn: negative g_C, full strength (bearing 90 > 45, far from centre).
    assert!((g + MAX_CURVATURE).abs() < 1e-4, "{g}");
    // Centre to the right: positive.
    let u = user(Vec2::new(-5.0, 0.0), 90.0);
    let g = settled(&mut SteerToCentre::default(), &u, &s);
    assert!((g - MAX_CURVATURE).abs() < 1e-4, "{g}");
    // Bearing 22.5 degrees: sin(45 deg) of the maximum.
    let u = user(Vec2::new(5.0, 0.0), 180.0 - 22.5);
    let g = settled(&mut SteerToCentre::default(), &u, &s);
    assert!(
        (g.abs() - MAX_CURVATURE * std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-4,
        "{g}"
    );
    // 0.625 m from the centre at bearing 90: half strength.
    let u = user(Vec2::new(0.625, 0.0), 90.0);
    let g = settled(&mut SteerToCentre::default(), &u, &s);
    assert!((g.abs() - MAX_CURVATURE * 0.5).abs() < 1e-4, "{g}");
}

#[test]
fn s2c_smooths_over_steps() {
    let s = room();
    let u = user(Vec2::new(5.0, 0.0), 90.0);
    let mut s2c = SteerToCentre::default();
    let first = s2c.gain(&ctx(&u, &s)).unwrap();
    assert!(
        (first + STEER_SMOOTHING * MAX_CURVATURE).abs() < 1e-6,
        "{first}"
    );
    assert!((STEER_SMOOTHING - (1.0 - 0.875f32.powi(6))).abs() < 1e-6);
}

#[test]
fn s2c_uses_a_temporary_target_when_centre_is_behind() {
    let s = room();
    // At (5,0) heading +x: the centre is 180 degrees behind. The temporary target is 4 m
    // to the side; the steering is then toward it, at full strength.
    let u = user(Vec2::new(5.0, 0.0), 0.0);
    let mut s2c = SteerToCentre::default();
    let g = s2c.gain(&ctx(&u, &s)).unwrap();
    assert!(s2c.temp_target.is_some());
    assert!(
        (g.abs() - STEER_SMOOTHING * MAX_CURVATURE).abs() < 1e-5,
        "{g}"
    );
}

#[test]
fn s2o_aims_at_a_tangent_point() {
    let s = room();
    // At (7,0) facing the centre, the tangent points of the 5 m circle lie 45.6 degrees
    // either side; bearing > 45 so the gain is full strength.
    let u = user(Vec2::new(7.0, 0.0), 180.0);
    let g = settled(&mut SteerToOrbit::default(), &u, &s);
    assert!((g.abs() - MAX_CURVATURE).abs() < 1e-3, "{g}");
}
