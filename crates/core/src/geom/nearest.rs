//! Nearest points of segments, boxes, outlines and a whole space (the APF fields, ARC and
//! the gradient resets share them).

use crate::geom::space::{Obstacle, Space, outline};
use glam::Vec2;

/// Squared distances below this (m^2) are "on the surface": the term has no direction and is
/// left out (no NaN at a wall or a corner).
pub(crate) const ON_SURFACE2: f32 = 1e-12;

/// The nearest point of segment `a`-`b` to `p`.
#[inline]
pub(crate) fn nearest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = b - a;
    let l2 = ab.length_squared();
    if l2 <= 0.0 {
        return a;
    }
    let t = ((p - a).dot(ab) / l2).clamp(0.0, 1.0);
    a + t * ab
}

/// The nearest point of an obstacle's outline to `p`, and the outline's outward normal there
/// (the normal of the nearest side; for `p` outside, the side the clamp landed on).
#[inline]
pub(crate) fn nearest_on_box(p: Vec2, o: &Obstacle) -> (Vec2, Vec2) {
    if let Some(poly) = &o.polygon {
        return nearest_on_polygon(p, poly);
    }
    let (lo, hi) = (o.centre - o.half, o.centre + o.half);
    let q = Vec2::new(p.x.clamp(lo.x, hi.x), p.y.clamp(lo.y, hi.y));
    // Distances from p to the four side lines (negative outside that side).
    let sides = [
        (p.x - lo.x, Vec2::NEG_X),
        (hi.x - p.x, Vec2::X),
        (p.y - lo.y, Vec2::NEG_Y),
        (hi.y - p.y, Vec2::Y),
    ];
    if q != p {
        // Outside: the side p is farthest beyond.
        let n = sides
            .iter()
            .fold((f32::MAX, Vec2::X), |m, s| if s.0 < m.0 { *s } else { m })
            .1;
        return (q, n);
    }
    // Inside (or on the outline): project onto the nearest side.
    let (d, n) = sides
        .iter()
        .fold((f32::MAX, Vec2::X), |m, s| if s.0 < m.0 { *s } else { m });
    (p + d * n, n)
}

/// The nearest point of a polygon obstacle's outline (counter-clockwise corners) to `p`, and
/// the outward normal of that edge (its right normal).
fn nearest_on_polygon(p: Vec2, poly: &[Vec2]) -> (Vec2, Vec2) {
    let (q, _, n) = nearest_on_outline(p, poly, -1.0, Vec2::X);
    (q, n)
}

/// The nearest point to `p` of the closed outline `pts` (counter-clockwise), its squared
/// distance, and the unit normal of that edge on side `side` (1: the left, into a room; -1:
/// the right, out of an obstacle); `fallback` for an edge of no length.
fn nearest_on_outline(p: Vec2, pts: &[Vec2], side: f32, fallback: Vec2) -> (Vec2, f32, Vec2) {
    let mut best = (p, f32::MAX, fallback);
    for (a, c) in outline(pts) {
        let q = nearest_on_segment(p, a, c);
        let d2 = (p - q).length_squared();
        if d2 < best.1 {
            // Times 1 or -1: exact, so the room's normals are the bits they were.
            best = (q, d2, ((c - a).perp() * side).normalize_or(fallback));
        }
    }
    best
}

/// The nearest point of any wall or obstacle to `p`, its distance, and the unit vector from
/// that point toward the walkable side (`p - point` normalised; the surface's own normal when
/// `p` lies on it). The "normal" of OpenRDW2's MR2C, R2G and SFR2G resetters
/// (`Utilities.GetNearestDistAndPosToObstacleAndTrackingSpace`).
pub(crate) fn nearest_surface(space: &Space, p: Vec2) -> (Vec2, f32, Vec2) {
    // The boundary is counter-clockwise: the left normal points into the room.
    let b = space.boundary();
    let mut best = match space.wall_index() {
        None => nearest_on_outline(p, b, 1.0, Vec2::Y),
        // The scan's answer: the first edge of the least squared distance (`first_nearest`).
        Some(index) => {
            let edge = |i: usize| (b[i], b[(i + 1) % b.len()]);
            let d2 = |i: usize| {
                let (a, c) = edge(i);
                (p - nearest_on_segment(p, a, c)).length_squared()
            };
            match index.first_nearest(p, d2) {
                None => (p, f32::MAX, Vec2::Y),
                Some((i, d2)) => {
                    let (a, c) = edge(i);
                    let n = (c - a).perp().normalize_or(Vec2::Y);
                    (nearest_on_segment(p, a, c), d2, n)
                }
            }
        }
    };
    let obstacle = |o: &Obstacle| {
        let (q, out) = nearest_on_box(p, o);
        let d2 = if o.contains(p) {
            0.0
        } else {
            (p - q).length_squared()
        };
        (q, d2, out)
    };
    let obstacles = space.obstacles();
    match space.obstacle_index() {
        None => {
            for o in obstacles {
                let (q, d2, out) = obstacle(o);
                if d2 < best.1 {
                    best = (q, d2, out);
                }
            }
        }
        // The first obstacle of the least distance replaces the walls' if nearer, as in the scan.
        Some(index) => {
            if let Some((i, d2)) = index.first_nearest(p, |i| obstacle(&obstacles[i]).1)
                && d2 < best.1
            {
                best = obstacle(&obstacles[i]);
            }
        }
    }
    let (q, d2, surface_normal) = best;
    // Inside an obstacle d2 is 0: the side's outward normal.
    let away = if d2 >= ON_SURFACE2 {
        (p - q) / d2.sqrt()
    } else {
        surface_normal
    };
    (q, d2.sqrt(), away)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With the index (issue 29), `nearest_surface` gives the scan's point, distance and
    /// normal bit for bit in the largest room the caps allow, near walls and pillars.
    #[test]
    fn indexed_nearest_surface_is_the_scan() {
        use rand::{RngExt, SeedableRng};
        let s = crate::scenario::presets::largest_room(Default::default());
        let corners = s.room.polygon.iter().map(|c| Vec2::new(c[0], c[1]));
        let mut space = Space::new(&crate::geom::RoomShape::Polygon(corners.collect())).unwrap();
        let fixed = crate::scenario::FixedObstacle::all(&s.obstacles.fixed, 1.0, "fixed");
        space.set_obstacles(fixed.unwrap()).unwrap();
        assert!(space.wall_index().is_some() && space.obstacle_index().is_some());
        let scan = |p: Vec2| {
            let mut best = nearest_on_outline(p, space.boundary(), 1.0, Vec2::Y);
            for o in space.obstacles() {
                let (q, out) = nearest_on_box(p, o);
                let d2 = if o.contains(p) {
                    0.0
                } else {
                    (p - q).length_squared()
                };
                if d2 < best.1 {
                    best = (q, d2, out);
                }
            }
            let (q, d2, n) = best;
            let away = if d2 >= ON_SURFACE2 {
                (p - q) / d2.sqrt()
            } else {
                n
            };
            (q, d2.sqrt(), away)
        };
        let bits = |(q, d, n): (Vec2, f32, Vec2)| [q.x, q.y, d, n.x, n.y].map(f32::to_bits);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(29);
        let pts: Vec<Vec2> = space.vertices().collect();
        for i in 0..4000 {
            let p = if i % 2 == 0 {
                Vec2::new(rng.random_range(-82.0..82.0), rng.random_range(-82.0..82.0))
            } else {
                pts[rng.random_range(0..pts.len())]
                    + Vec2::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5))
            };
            assert_eq!(bits(nearest_surface(&space, p)), bits(scan(p)), "{p}");
        }
    }
}
