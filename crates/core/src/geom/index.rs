//! A bounding-volume hierarchy over a scene's pieces (wall segments, obstacles, edges), so a
//! ray cast, a nearest-distance query or a containment test visits the few pieces near the
//! query instead of all of them (issue 29: a room of 10,000 corners made T2F's reset and
//! Vis-Poly's step quadratic).
//!
//! The tree is parry2d 0.31's `partitioning::Bvh` (its PLOC build, the one it recommends
//! for ray casts), walked by its `find_best` and `traverse`; the node tests are ours,
//! because every query here must return bit for bit what a scan over all pieces returns. That holds because each query is a minimum (or a
//! sum of integers, or an "any") of per-piece values computed by the very function the scan
//! calls, which does not depend on the order the pieces are visited in, and because a node
//! is skipped only when no piece in it can take part: each leaf's box is its piece's box
//! grown by `SLACK`, far beyond the rounding of any coordinate within `MAX_COORD` (a unit in
//! the last place there is under 2 mm), so a per-piece result that could count lies inside
//! the grown box whatever the rounding.

use glam::Vec2;
use parry2d::bounding_volume::Aabb;
use parry2d::partitioning::{Bvh, BvhBuildStrategy, BvhNode, TraversalAction};
use std::cell::Cell;

/// How far (m) each leaf's box is grown beyond its piece's own box: 25 units in the last
/// place of the largest coordinate a room may have (`space::MAX_COORD`, 8,192 m, where one
/// is under 1 mm; differences of two coordinates are under 2 mm).
pub(crate) const SLACK: f32 = 0.05;

/// Scenes with at most this many pieces are scanned, not indexed: a scan of a few tens of
/// segments beats a tree walk, and keeps every shipped room on the code it always ran.
pub(crate) const INDEX_FROM: usize = 48;

/// A BVH over pieces numbered `0..n`, each given by its box.
#[derive(Clone, Debug)]
pub(crate) struct Index {
    bvh: Bvh,
}

impl Index {
    /// The index of pieces with these boxes (each grown by `SLACK` here).
    pub(crate) fn new(boxes: impl IntoIterator<Item = Aabb>) -> Index {
        let grown: Vec<Aabb> = boxes
            .into_iter()
            .map(|b| Aabb::new(b.mins - Vec2::splat(SLACK), b.maxs + Vec2::splat(SLACK)))
            .collect();
        Index {
            bvh: Bvh::from_leaves(BvhBuildStrategy::Ploc, &grown),
        }
    }

    /// The least of `max` and every `leaf(i, best)` (a piece's value if below `best`, the
    /// least so far), over the pieces whose grown box, grown again by `reach`, the ray
    /// `origin + t d` can meet for `t` in `[0, best]`: a ray cast's time of impact when
    /// `leaf` casts against piece `i`. Nearer boxes are walked first (parry2d's best-first
    /// `find_best`). Also returns the piece of that least value, if one is below `max`. Adds
    /// the number of pieces visited to `visited`.
    pub(crate) fn min_along_ray(
        &self,
        origin: Vec2,
        d: Vec2,
        reach: f32,
        max: f32,
        visited: &Cell<usize>,
        leaf: impl Fn(usize, f32) -> Option<f32>,
    ) -> (f32, Option<usize>) {
        let inv = Vec2::ONE / d;
        self.bvh
            .find_best(
                max,
                |node: &BvhNode, best| ray_entry(node, origin, d, inv, reach, best),
                |i, best| {
                    visited.set(visited.get() + 1);
                    leaf(i as usize, best)
                },
            )
            .filter(|(_, v)| *v < max)
            .map_or((max, None), |(i, v)| (v, Some(i as usize)))
    }

    /// The least of `max` and every `leaf(i, best)` (a piece's value if below `best`) over
    /// the pieces whose grown box is nearer `p` than `best`: a nearest distance when `leaf`
    /// measures piece `i`'s. Adds the number of pieces visited to `visited`.
    pub(crate) fn min_near(
        &self,
        p: Vec2,
        max: f32,
        visited: &Cell<usize>,
        leaf: impl Fn(usize, f32) -> Option<f32>,
    ) -> f32 {
        self.bvh
            .find_best(
                max,
                |node: &BvhNode, _| box_distance(node, p),
                |i, best| {
                    visited.set(visited.get() + 1);
                    leaf(i as usize, best)
                },
            )
            .map_or(max, |(_, v)| v.min(max))
    }

    /// Calls `bound = leaf(i)` for every piece `i` whose grown box, grown again by `reach`,
    /// the ray `origin + t d` meets for `t` in `[0, bound]` (all the pieces that can give a
    /// time of impact of `bound` or less; `leaf` returns the bound anew, never larger), depth
    /// first, and returns how many.
    pub(crate) fn each_along_ray(
        &self,
        origin: Vec2,
        d: Vec2,
        reach: f32,
        mut bound: f32,
        mut leaf: impl FnMut(usize) -> f32,
    ) -> usize {
        let inv = Vec2::ONE / d;
        let mut visited = 0;
        self.bvh.traverse(|node: &BvhNode| {
            if ray_entry(node, origin, d, inv, reach, bound) == f32::MAX {
                return TraversalAction::Prune;
            }
            if let Some(i) = node.leaf_data() {
                visited += 1;
                bound = leaf(i as usize).min(bound);
            }
            TraversalAction::Continue
        });
        visited
    }

    /// The first piece (least `i`) of the least `d2(i)` below `f32::MAX`, and that value,
    /// where `d2(i)` is the squared distance from `p` to a point of piece `i`: what a scan
    /// in order keeping strictly smaller values finds. First the least distance `r` (sqrt is
    /// monotone, so the root of the least `d2` is the least root), then every piece within
    /// `r` for the first of that `d2`.
    pub(crate) fn first_nearest(&self, p: Vec2, d2: impl Fn(usize) -> f32) -> Option<(usize, f32)> {
        let r = self.min_near(p, f32::INFINITY, &Cell::new(0), |i, best| {
            Some(d2(i).sqrt()).filter(|d| *d < best)
        });
        let mut first: Option<(usize, f32)> = None;
        self.within(p, r, |i| {
            let v = d2(i);
            let better = match first {
                None => v < f32::MAX,
                Some((j, w)) => v < w || (v == w && i < j),
            };
            if better {
                first = Some((i, v));
            }
        });
        first
    }

    /// Calls `leaf(i)` for every piece `i` whose grown box is within `r` of `p` (all the
    /// pieces a distance of `r` or less can come from), and returns how many.
    pub(crate) fn within(&self, p: Vec2, r: f32, leaf: impl FnMut(usize)) -> usize {
        // NaN compares false: visited, as a scan would.
        self.visit(|node| box_distance(node, p) > r, leaf)
    }

    /// Calls `leaf(i)` for every piece `i` whose grown box meets the box `lo`-`hi`, and
    /// returns the number of pieces visited.
    pub(crate) fn in_box(&self, lo: Vec2, hi: Vec2, leaf: impl FnMut(usize)) -> usize {
        self.visit(
            |node| {
                let (nlo, nhi) = (node.mins(), node.maxs());
                nlo.x > hi.x || nlo.y > hi.y || nhi.x < lo.x || nhi.y < lo.y
            },
            leaf,
        )
    }

    /// Calls `leaf(i)` for every piece `i` in no node that `prune` rules out, depth first,
    /// and returns how many.
    fn visit(&self, prune: impl Fn(&BvhNode) -> bool, mut leaf: impl FnMut(usize)) -> usize {
        let mut visited = 0;
        self.bvh.traverse(|node: &BvhNode| {
            if prune(node) {
                return TraversalAction::Prune;
            }
            if let Some(i) = node.leaf_data() {
                visited += 1;
                leaf(i as usize);
            }
            TraversalAction::Continue
        });
        visited
    }
}

/// The distance from `p` to the node's box (0 inside).
#[inline]
fn box_distance(node: &BvhNode, p: Vec2) -> f32 {
    let q = p.clamp(node.mins(), node.maxs());
    (p - q).length()
}

/// When the ray `origin + t d` enters the node's box grown by `reach` (0 if it starts
/// inside), or `f32::MAX` if it misses the box for `t` in `[0, max]` (a slab test; `inv` is
/// `1 / d`, infinite along an axis the ray does not move on). `find_best` skips a node whose
/// entry is not below the best so far; what is not a clear miss (a NaN) enters.
#[inline(always)]
fn ray_entry(node: &BvhNode, origin: Vec2, d: Vec2, inv: Vec2, reach: f32, max: f32) -> f32 {
    let lo = node.mins() - Vec2::splat(reach);
    let hi = node.maxs() + Vec2::splat(reach);
    let (mut t0, mut t1) = (0.0f32, max);
    // One slab: a ray parallel to it is inside it or never meets the box.
    let mut slab = |o: f32, dk: f32, ik: f32, lo: f32, hi: f32| {
        if dk == 0.0 {
            return o >= lo && o <= hi;
        }
        let (a, b) = ((lo - o) * ik, (hi - o) * ik);
        let (near, far) = if a <= b { (a, b) } else { (b, a) };
        // Comparisons, not min/max: a NaN leaves the bounds as they were.
        if near > t0 {
            t0 = near;
        }
        if far < t1 {
            t1 = far;
        }
        true
    };
    if !slab(origin.x, d.x, inv.x, lo.x, hi.x) || !slab(origin.y, d.y, inv.y, lo.y, hi.y) {
        return f32::MAX;
    }
    if t0 > t1 { f32::MAX } else { t0 }
}
