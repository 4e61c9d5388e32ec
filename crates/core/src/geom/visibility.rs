//! Visibility polygons, as Williams, Bera & Manocha's Vis-Poly uses them ("Redirected Walking
//! in Static and Dynamic Scenes Using Visibility Polygons", IEEE TVCG 27(11), 2021; the
//! redirector is `controllers::vispoly`).
//!
//! The visibility polygon of a point is the region seen from it, walls and obstacles
//! blocking the view (the paper's free-space representation, section 4). We compute it by an
//! angular sweep over the scene's corners (and the crossings of overlapping obstacles' edges),
//! exact rather than sampled: at each corner's angle we cast one ray just before and one just
//! after it to learn which edge is seen on either side, then intersect the exact ray with those
//! edges' lines. No crate fits: `geo` has no visibility polygon, the CGAL wrappers need C++,
//! and the `visibility` crates found are unmaintained or for grids; the rooms here have tens of
//! edges, where an O(corners x edges) sweep costs a few microseconds. A scene of more than
//! `INDEX_EDGES_FROM` edges also gets a BVH (`geom::index`, issue 29), so each ray visits
//! the few edges near it: O(corners log edges), the same hits bit for bit.
//!
//! A scene (edges and corners) is built once per layout and kept until the layout changes (the
//! paper room's random obstacles move every 1,000 steps).

use crate::geom::index::Index;
use crate::geom::math::{angle_of, dir};
use crate::geom::space::{Obstacle, Space, outline};
use glam::Vec2;
use parry2d::bounding_volume::Aabb;
use std::cell::Cell;

/// Half the side (m) of the square that stands for the open plane when a scenario has no
/// virtual layout: far larger than any room, so every decision is as with no walls at all.
/// (The same cap as ARC's virtual distances, `arc::OPEN_DISTANCE`.)
pub const OPEN_HALF_SIDE: f32 = 1000.0;

/// Angle (radians) either side of a corner at which the sweep looks past it.
const SWEEP_EPS: f32 = 1e-4;
/// Edges per chunk of `Scene::ray_fast`.
const LANES: usize = 8;
/// Two polygon vertices closer than this (m) are one.
const SAME_POINT: f32 = 1e-4;
/// The most sweep points (corners and crossings) a scene may have for Vis-Poly, which
/// sweeps every one at each step (issue 29): a step stays under 1 ms (`examples/worst_room`
/// on a loaded 2-core machine: 0.5-0.6 ms at 512 corners all in view, 1.1 ms at 768, 1.5 ms
/// at 1,024). The shipped rooms and virtual layouts have at most 200.
pub const MAX_SWEEP_POINTS: usize = 512;

/// Scenes of more edges than this get an index: below it the chunked scan of `ray_fast`
/// is quicker (the virtual presets have at most 100 edges).
const INDEX_EDGES_FROM: usize = 256;

/// The edges of a layout and the angles the sweep must stop at: its corners and the points
/// where two edges cross (overlapping obstacles). Built once per layout.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    edges: Vec<(Vec2, Vec2)>,
    /// The edges' start points and vectors (`b - a`) by coordinate, in chunks of `LANES`
    /// (the last padded with zero-length edges, which no ray meets), for `ray_fast`.
    soa: Vec<[[f32; LANES]; 4]>,
    points: Vec<Vec2>,
    key_boundary: Vec<Vec2>,
    key_obstacles: Vec<Obstacle>,
    /// A BVH over `edges` (leaf `k`: edge `k`), for more than `INDEX_EDGES_FROM` edges.
    index: Option<Index>,
}

/// Where a ray first meets the scene: distance along the ray and the edge's index.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub edge: usize,
}

/// Distance along the ray `p + t d` to the line through `a`, `b`, and the position `s` along
/// the edge (0 at `a`, 1 at `b`); `None` when parallel.
#[inline]
fn ray_line(p: Vec2, d: Vec2, a: Vec2, b: Vec2) -> Option<(f32, f32)> {
    let e = b - a;
    let denom = d.perp_dot(e);
    if denom.abs() < 1e-12 {
        return None;
    }
    let w = a - p;
    Some((w.perp_dot(e) / denom, w.perp_dot(d) / denom))
}

impl Scene {
    /// The scene of a space: boundary edges and obstacle edges.
    pub fn of(space: &Space) -> Scene {
        let b = space.boundary();
        let mut edges: Vec<(Vec2, Vec2)> = outline(b).collect();
        for o in space.obstacles() {
            edges.extend(outline(&o.corners()));
        }
        let mut s = Scene::from_edges(edges);
        s.key_boundary = b.to_vec();
        s.key_obstacles = space.obstacles().to_vec();
        s
    }

    /// A square of half side `half` centred on `c` (the open plane, capped).
    pub fn square(c: Vec2, half: f32) -> Scene {
        let h = Vec2::splat(half);
        let corners = [
            c - h,
            c + Vec2::new(half, -half),
            c + h,
            c + Vec2::new(-half, half),
        ];
        Scene::from_edges((0..4).map(|k| (corners[k], corners[(k + 1) % 4])).collect())
    }

    fn from_edges(edges: Vec<(Vec2, Vec2)>) -> Scene {
        let mut points: Vec<Vec2> = edges.iter().map(|e| e.0).collect();
        points.extend(edges.iter().map(|e| e.1));
        let index = (edges.len() > INDEX_EDGES_FROM)
            .then(|| Index::new(edges.iter().map(|&(a, b)| Aabb::from_points([a, b]))));
        // Proper crossings (both edges' interiors), as the paper's library breaks them.
        let crossing = |i: usize, j: usize| {
            let (a, b) = edges[i];
            let (c, d) = edges[j];
            let len = (b - a).length();
            if len < 1e-9 {
                return None;
            }
            match ray_line(a, (b - a) / len, c, d) {
                Some((t, s)) if t > 1e-6 && t < len - 1e-6 && s > 1e-6 && s < 1.0 - 1e-6 => {
                    Some(a + (b - a) / len * t)
                }
                _ => None,
            }
        };
        match &index {
            None => {
                for i in 0..edges.len() {
                    for j in i + 1..edges.len() {
                        points.extend(crossing(i, j));
                    }
                }
            }
            Some(ix) => {
                // Two edges cross only where their boxes meet; the points are sorted below,
                // so the order they are found in changes nothing.
                let mut near = Vec::new();
                for (i, &(a, b)) in edges.iter().enumerate() {
                    near.clear();
                    ix.in_box(a.min(b), a.max(b), |j| near.push(j));
                    near.sort_unstable();
                    points.extend(
                        near.iter()
                            .filter(|&&j| j > i)
                            .filter_map(|&j| crossing(i, j)),
                    );
                }
            }
        }
        points.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
        points.dedup_by(|p, q| (*p - *q).length_squared() < 1e-12);
        let soa = edges
            .chunks(LANES)
            .map(|c| {
                let mut q = [[0.0; LANES]; 4];
                for (l, &(a, b)) in c.iter().enumerate() {
                    let e = b - a;
                    q[0][l] = a.x;
                    q[1][l] = a.y;
                    q[2][l] = e.x;
                    q[3][l] = e.y;
                }
                q
            })
            .collect();
        Scene {
            edges,
            soa,
            points,
            key_boundary: Vec::new(),
            key_obstacles: Vec::new(),
            index,
        }
    }

    /// Whether this scene was built from a space (not `Scene::square`).
    pub(crate) fn matches_any(&self) -> bool {
        !self.key_boundary.is_empty()
    }

    /// Whether this scene was built from `space` as it is now.
    pub fn matches(&self, space: &Space) -> bool {
        !self.edges.is_empty()
            && self.key_obstacles.as_slice() == space.obstacles()
            && self.key_boundary.as_slice() == space.boundary()
    }

    /// How many points the sweep stops at: the corners and the crossings of edges.
    pub fn sweep_points(&self) -> usize {
        self.points.len()
    }

    /// The edges.
    pub fn edges(&self) -> &[(Vec2, Vec2)] {
        &self.edges
    }

    /// The first edge the ray from `p` along the unit vector `d` meets.
    pub fn ray(&self, p: Vec2, d: Vec2) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        for k in 0..self.edges.len() {
            if let Some(t) = self.edge_hit(p, d, k)
                && best.is_none_or(|h| t < h.t)
            {
                best = Some(Hit { t, edge: k });
            }
        }
        best
    }

    /// Where the ray from `p` along `d` meets edge `k`, as `ray` counts a meeting.
    #[inline]
    fn edge_hit(&self, p: Vec2, d: Vec2, k: usize) -> Option<f32> {
        let (a, b) = self.edges[k];
        match ray_line(p, d, a, b) {
            Some((t, s)) if t > 1e-7 && (-1e-6..=1.0 + 1e-6).contains(&s) => Some(t),
            _ => None,
        }
    }

    /// `ray` through the index: the least `t` of the edges near the ray, then the first edge
    /// (in index order) of that `t`, as `ray` keeps it. Also returns the number of edges
    /// tested.
    fn ray_indexed(
        &self,
        index: &Index,
        p: Vec2,
        d: Vec2,
        hint: Option<usize>,
    ) -> (Option<Hit>, usize) {
        // The least (t, edge) among the edges visited depth first, each node skipped when
        // the ray enters it beyond the best t (ties are visited).
        let first = |bound: f32, best: Option<Hit>| {
            let mut best = best;
            let visited = index.each_along_ray(p, d, 0.0, bound, |k| {
                if let Some(t) = self.edge_hit(p, d, k)
                    && best.is_none_or(|h| t < h.t || (t == h.t && k < h.edge))
                {
                    best = Some(Hit { t, edge: k });
                }
                best.map_or(f32::INFINITY, |h| h.t)
            });
            (best, visited)
        };
        // The hint's hit, when there is one, bounds the walk from the start.
        if let Some(k) = hint.filter(|&k| k < self.edges.len())
            && let Some(t) = self.edge_hit(p, d, k)
        {
            let (best, visited) = first(t, Some(Hit { t, edge: k }));
            return (best, visited + 1);
        }
        // No bound: the least t best first (parry2d's walk), then the first edge of that t.
        let visited = Cell::new(0);
        let inf = f32::INFINITY;
        let (t, _) = index.min_along_ray(p, d, 0.0, inf, &visited, |k, best| {
            self.edge_hit(p, d, k).filter(|t| *t < best)
        });
        if t == inf {
            return (None, visited.get());
        }
        let (best, ties) = first(t, None);
        (best, visited.get() + ties)
    }

    /// How many edges a ray from `p` along `d` tests (`ray_fast`'s work, issue 29).
    #[cfg(test)]
    pub(crate) fn ray_work(&self, p: Vec2, d: Vec2) -> usize {
        match &self.index {
            Some(index) => self.ray_indexed(index, p, d, None).1,
            None => self.edges.len(),
        }
    }

    /// The visibility polygon of `p`, counter-clockwise from the angle -pi, into `out`
    /// (cleared first). Empty when `p` sees no edge (it is outside every boundary) or is
    /// not finite.
    pub fn visibility_polygon(&self, p: Vec2, out: &mut Vec<Vec2>) {
        self.visibility_polygon_with(p, out, &mut Vec::new());
    }

    /// `visibility_polygon` with a buffer for the sweep's angles.
    pub(crate) fn visibility_polygon_with(
        &self,
        p: Vec2,
        out: &mut Vec<Vec2>,
        angles: &mut Vec<f32>,
    ) {
        out.clear();
        angles.clear();
        if !p.is_finite() {
            return;
        }
        self.angles(p, angles);
        let mut hint = None;
        for &a in angles.iter() {
            let (v, n) = self.at_angle(p, a, &mut hint);
            out.extend_from_slice(&v[..n]);
        }
        out.dedup_by(|a, b| (*a - *b).length_squared() < SAME_POINT * SAME_POINT);
        if out.len() > 1 && (out[0] - out[out.len() - 1]).length_squared() < SAME_POINT * SAME_POINT
        {
            out.pop();
        }
    }

    /// The sweep's angles from `p` (finite): those of the points, sorted, near-equal ones
    /// merged, into `angles` (cleared first).
    pub(crate) fn angles(&self, p: Vec2, angles: &mut Vec<f32>) {
        angles.clear();
        angles.extend(
            self.points
                .iter()
                .filter(|q| (**q - p).length_squared() > 1e-12)
                .map(|q| angle_of(*q - p)),
        );
        angles.sort_unstable_by(f32::total_cmp);
        angles.dedup_by(|a, b| (*a - *b).abs() < 1e-7);
    }

    /// The first edge the ray from `p` along `d` meets, as `ray` finds it (the test
    /// `ray_fast_is_ray`): the same operations on the same values for every edge that can win (`ray_line`'s, a chunk of
    /// edges at a time so that they vectorise), then `ray`'s tests. A padding edge has a zero
    /// vector, so `denom` is 0 and it is skipped as a parallel one.
    ///
    /// `ray` keeps the first edge (in index order) of the least `t` among those passing its
    /// tests, that is the least `(t, edge)`; so does this, whatever the order it tests them
    /// in. It tests the edge `hint` first (the previous ray's, often the winner), then every
    /// chunk. Before dividing, a lane must pass a necessary condition of `ray`'s tests on the
    /// undivided numerators `nt`, `ns` and `denom` (`q = fl(x / y)` is `x / y` within a
    /// relative 2^-24): `t > 1e-7` needs `nt` of `denom`'s sign (exact); `s >= -1e-6` needs
    /// `ns sgn >= -1.0000002e-6 |denom|`, implied by the test against `-2e-6 |denom|`;
    /// `s <= 1 + 1e-6` needs `ns sgn <= 1.0000013 |denom|`, implied by `1.00001`; `t <= best`
    /// needs `nt sgn <= best |denom| (1 + 1.2e-7)`, implied by `fl(best |denom|) 1.00001`
    /// (`best >= 1e-7` and `|denom| >= 1e-12`: no underflow). A chunk none of whose lanes
    /// pass is skipped; the lanes that pass are divided and tested as `ray` does.
    #[inline]
    fn ray_fast(&self, p: Vec2, d: Vec2, hint: Option<usize>) -> Option<Hit> {
        if let Some(index) = &self.index {
            return self.ray_indexed(index, p, d, hint).0;
        }
        let mut best: Option<Hit> = None;
        let mut best_t = f32::INFINITY;
        let mut best_k = usize::MAX;
        let mut lane = |k: usize, nt: f32, ns: f32, denom: f32, best: &mut Option<Hit>| {
            let t = nt / denom;
            let s = ns / denom;
            if t > 1e-7
                && (-1e-6..=1.0 + 1e-6).contains(&s)
                && (best.is_none() || t < best_t || (t == best_t && k < best_k))
            {
                *best = Some(Hit { t, edge: k });
                best_t = t;
                best_k = k;
            }
        };
        if let Some(k) = hint.filter(|&k| k < self.edges.len()) {
            let q = &self.soa[k / LANES];
            let l = k % LANES;
            let (ex, ey) = (q[2][l], q[3][l]);
            let denom = (d.x * ey) - (d.y * ex);
            let (wx, wy) = (q[0][l] - p.x, q[1][l] - p.y);
            if denom.abs() >= 1e-12 {
                lane(
                    k,
                    (wx * ey) - (wy * ex),
                    (wx * d.y) - (wy * d.x),
                    denom,
                    &mut best,
                );
            }
        }
        for (c, q) in self.soa.iter().enumerate() {
            let mut nt = [0.0f32; LANES];
            let mut ns = [0.0f32; LANES];
            let mut den = [0.0f32; LANES];
            let mut mask = 0u32;
            let bound = best.map_or(f32::INFINITY, |h| h.t);
            for l in 0..LANES {
                let (ex, ey) = (q[2][l], q[3][l]);
                let denom = (d.x * ey) - (d.y * ex);
                let (wx, wy) = (q[0][l] - p.x, q[1][l] - p.y);
                nt[l] = (wx * ey) - (wy * ex);
                ns[l] = (wx * d.y) - (wy * d.x);
                den[l] = denom;
                let a = denom.abs();
                let (xt, xs) = if denom < 0.0 {
                    (-nt[l], -ns[l])
                } else {
                    (nt[l], ns[l])
                };
                let pass = a >= 1e-12
                    && xt > 0.0
                    && xs >= -2e-6 * a
                    && xs <= 1.00001 * a
                    && xt <= (bound * a) * 1.00001;
                mask |= (pass as u32) << l;
            }
            while mask != 0 {
                let l = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                lane(c * LANES + l, nt[l], ns[l], den[l], &mut best);
            }
        }
        best
    }

    /// The polygon vertices the sweep puts at the angle `a` seen from `p`: none, one or two
    /// (the first `n` of the array). `hint` is an edge to test first (`ray_fast`), the
    /// last ray's hit afterwards.
    #[inline]
    fn at_angle(&self, p: Vec2, a: f32, hint: &mut Option<usize>) -> ([Vec2; 2], usize) {
        let none = ([Vec2::ZERO; 2], 0);
        let d = dir(a);
        let Some(lo) = self.ray_fast(p, dir(a - SWEEP_EPS), *hint) else {
            return none;
        };
        *hint = Some(lo.edge);
        let Some(hi) = self.ray_fast(p, dir(a + SWEEP_EPS), Some(lo.edge)) else {
            return none;
        };
        *hint = Some(hi.edge);
        let exact = |h: Hit| {
            let (a, b) = self.edges[h.edge];
            match ray_line(p, d, a, b) {
                // The exact ray's crossing with the edge's line, unless the edge is so
                // nearly parallel that the crossing runs off (then the nearby hit).
                Some((t, _)) if t.is_finite() && (t - h.t).abs() <= 1e-2 * h.t + 1e-3 => p + t * d,
                _ => p + h.t * d,
            }
        };
        let (pl, ph) = (exact(lo), exact(hi));
        if (pl - ph).length_squared() < SAME_POINT * SAME_POINT {
            if lo.edge == hi.edge {
                // Inside one edge's run: not a corner of the polygon.
                return none;
            }
            ([pl, pl], 1)
        } else {
            ([pl, ph], 2)
        }
    }

    /// Distance from `p` to the nearest edge.
    pub(crate) fn clearance(&self, p: Vec2) -> f32 {
        let d2 = |k: usize| {
            let (a, b) = self.edges[k];
            let e = b - a;
            let l2 = e.length_squared();
            let s = if l2 > 0.0 {
                ((p - a).dot(e) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a + s * e - p).length_squared()
        };
        match &self.index {
            None => (0..self.edges.len())
                .map(d2)
                .fold(f32::INFINITY, f32::min)
                .sqrt(),
            // sqrt is monotone (and correctly rounded): the least root is the root of the least.
            Some(index) => index.min_near(p, f32::INFINITY, &Cell::new(0), |k, best| {
                Some(d2(k).sqrt()).filter(|d| *d < best)
            }),
        }
    }

    /// The active slice of `p`'s visibility polygon for the unit heading `h`, exactly as
    /// `active_slice` picks it among the slices of the whole polygon, computed from the few
    /// sweep angles around the heading; `None` when that cannot be sure (then compute the
    /// whole polygon). `angles` are the sweep's angles from `p` (`Scene::angles`),
    /// `clearance` `p`'s distance to the nearest edge.
    ///
    /// Why it is the same slice. Every vertex the sweep puts at an angle `a` lies on the ray
    /// from `p` at `a`, to within an angle `err` bounded through the clearance (each vertex
    /// is about that far from `p` at least). Let `delta` be an angle's offset from the
    /// heading's, in (-pi, pi]. A slice contains `h` only if the heading lies in the slice's
    /// arc (to within a tiny slop), so, with `m > err + slop`, no slice contains it whose arc
    /// runs (counter-clockwise, between consecutive vertices) within the offsets above `m`,
    /// through +-pi, and on below `-m`. So we take the nearest angle behind the heading
    /// (offset below `-m`) that gives a vertex, sweep counter-clockwise from it to the first
    /// angle ahead (offset above `m`) that gives a kept vertex, and test the slices between
    /// those vertices in the whole polygon's order. What the whole polygon's construction
    /// does beyond one angle is also done here: the merging of near vertices is a chain from
    /// the first vertex (of the angle -pi on), and our first vertex is kept as there when it
    /// is the first of all or far (3 x `SAME_POINT`) from the vertex before it (the previous
    /// angle's, evaluated too); the last vertex's merge into the first is replayed when the
    /// sweep passes the angle pi, and otherwise cannot touch our last vertex, which is then
    /// far in angle from the first of all.
    pub(crate) fn local_active_slice(
        &self,
        p: Vec2,
        h: Vec2,
        angles: &[f32],
        seq: &mut Vec<(Vec2, bool)>,
        clearance: f32,
    ) -> Option<Slice> {
        use std::f32::consts::{PI, TAU};
        let phi = angle_of(h);
        let n = angles.len();
        if !p.is_finite() || !phi.is_finite() || clearance.is_nan() || clearance < 0.05 || n == 0 {
            return None;
        }
        let m = 2e-4 + 8.0 * f32::EPSILON * (2.0 * p.abs().max_element() + 1.0) / (0.9 * clearance);
        if m.is_nan() || m >= 0.05 {
            return None;
        }
        let offset = |i: usize| {
            let d = angles[i] - phi;
            if d > PI {
                d - TAU
            } else if d <= -PI {
                d + TAU
            } else {
                d
            }
        };
        let mut hint = None;
        // Backward from the heading to the nearest angle behind it that gives a vertex.
        let q = angles.partition_point(|&x| x < phi);
        let mut anchor = None;
        for step in 1..=n {
            let i = (q + n - step) % n;
            let d = offset(i);
            if d >= 0.0 {
                return None; // Past the opposite direction: nothing behind.
            }
            if d < -m {
                let (v, k) = self.at_angle(p, angles[i], &mut hint);
                if k > 0 {
                    anchor = Some((i, v, k));
                    break;
                }
            }
        }
        let (i0, v0, k0) = anchor?;
        // Its first vertex is kept: the first of all (no vertex at an angle before it), or
        // far from the one before.
        for i in (0..i0).rev() {
            let (v, k) = self.at_angle(p, angles[i], &mut hint);
            if k > 0 {
                if (v0[0] - v[k - 1]).length_squared() <= (3.0 * SAME_POINT) * (3.0 * SAME_POINT) {
                    return None;
                }
                break;
            }
        }
        // Forward, merging near vertices as the whole polygon does; `wrap` is where the
        // sweep passed pi (the whole polygon's first vertex), if it did.
        seq.clear();
        let mut wrap = None;
        let keep = |seq: &mut Vec<(Vec2, bool)>, from: usize, v: Vec2, ahead: bool| match seq.last()
        {
            Some(&(b, _))
                if seq.len() > from && (v - b).length_squared() < SAME_POINT * SAME_POINT => {}
            _ => seq.push((v, ahead)),
        };
        for &v in &v0[..k0] {
            keep(seq, 0, v, false);
        }
        let mut last_offset = offset(i0);
        let mut i = i0;
        let mut steps = 0;
        while !seq.last().is_some_and(|&(_, ahead)| ahead) {
            steps += 1;
            if steps >= n {
                return None;
            }
            i += 1;
            if i == n {
                i = 0;
                wrap = Some(seq.len());
            }
            let d = offset(i);
            if d < last_offset {
                return None; // Past the opposite direction: nothing ahead.
            }
            last_offset = d;
            let (v, k) = self.at_angle(p, angles[i], &mut hint);
            for &v in &v[..k] {
                keep(seq, wrap.unwrap_or(0), v, d > m);
            }
        }
        match wrap {
            Some(w) => {
                // The whole polygon's last vertex merges into its first.
                if w < seq.len()
                    && (seq[w].0 - seq[w - 1].0).length_squared() < SAME_POINT * SAME_POINT
                {
                    if w == 1 {
                        return None;
                    }
                    seq.remove(w - 1);
                    let w = w - 1;
                    return self.first_containing(p, h, seq, w);
                }
                self.first_containing(p, h, seq, w)
            }
            None => {
                // Our last vertex is not merged into the first of all: they are far apart
                // in angle (the first of all is at an angle from angles[0] to angles[i0]).
                let ak = angles[i];
                let theta = (ak - angles[i0]).min(angles[0] + TAU - ak) - 2.0 * m;
                if !(theta > 0.0 && 0.9 * clearance * theta.min(1.5).sin() > 3.0 * SAME_POINT) {
                    return None;
                }
                self.first_containing(p, h, seq, seq.len())
            }
        }
    }

    /// The first slice containing `h`, in the whole polygon's order, among the slices between
    /// consecutive vertices of `seq`, whose vertices from `w` on are the whole polygon's first
    /// ones and those before `w` its last ones.
    fn first_containing(&self, p: Vec2, h: Vec2, seq: &[(Vec2, bool)], w: usize) -> Option<Slice> {
        let slice = |j: usize| Slice::new(p, seq[j].0, seq[j + 1].0);
        (w..seq.len().saturating_sub(1))
            .chain(0..w.saturating_sub(1))
            .map(slice)
            .chain((w > 0 && w < seq.len()).then(|| slice(w - 1)))
            .find(|s| s.contains(p, h))
    }
}

/// One slice of a visibility polygon: the triangle from the viewer to one polygon edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slice {
    /// Its first and second far corners, counter-clockwise.
    pub a: Vec2,
    pub b: Vec2,
    /// Area (m^2).
    pub area: f32,
    /// Unit vector halving the slice's angle.
    pub bisector: Vec2,
    /// Distance from the viewer to the far edge's line (the triangle's height).
    pub height: f32,
}

impl Slice {
    fn new(p: Vec2, a: Vec2, b: Vec2) -> Slice {
        let (ua, ub) = (a - p, b - p);
        let area = 0.5 * ua.perp_dot(ub).abs();
        let na = ua.normalize_or_zero();
        let nb = ub.normalize_or_zero();
        let sum = na + nb;
        let bisector = if sum.length_squared() > 1e-12 {
            sum.normalize()
        } else {
            // Opposite rays (the viewer on the far edge): the normal on the slice's side.
            na.perp()
        };
        let w = (b - a).length();
        let height = if w > 1e-9 {
            2.0 * area / w
        } else {
            ua.length()
        };
        Slice {
            a,
            b,
            area,
            bisector,
            height,
        }
    }

    /// Whether the direction `h` (unit) from the viewer `p` lies in the slice.
    fn contains(&self, p: Vec2, h: Vec2) -> bool {
        let (ua, ub) = (self.a - p, self.b - p);
        ua.perp_dot(h) >= 0.0 && h.perp_dot(ub) >= 0.0 && ua.perp_dot(ub) >= 0.0
    }
}

/// The slices of the polygon `poly` seen from `p`, into `out`.
pub fn slices(p: Vec2, poly: &[Vec2], out: &mut Vec<Slice>) {
    out.clear();
    let n = poly.len();
    for i in 0..n {
        out.push(Slice::new(p, poly[i], poly[(i + 1) % n]));
    }
}

/// The slice the heading `h` points into (the paper's "active slice"), else the slice whose
/// bisector is nearest the heading.
pub fn active_slice(p: Vec2, h: Vec2, slices: &[Slice]) -> Option<usize> {
    slices.iter().position(|s| s.contains(p, h)).or_else(|| {
        (0..slices.len()).max_by(|&i, &j| {
            slices[i]
                .bisector
                .dot(h)
                .total_cmp(&slices[j].bisector.dot(h))
        })
    })
}

/// The physical slice most like the virtual active slice: among the slices ahead (bisector
/// within 90 degrees of the heading `h`; all if none is ahead), the one whose area is nearest
/// `area` (Williams et al.'s simulator, `vis_poly_rdw::set_steer_target`: area difference,
/// front half).
pub fn most_similar_slice(h: Vec2, area: f32, slices: &[Slice]) -> Option<usize> {
    let pick = |ahead: bool| {
        (0..slices.len())
            .filter(|&i| !ahead || slices[i].bisector.dot(h) >= 0.0)
            .min_by(|&i, &j| {
                (slices[i].area - area)
                    .abs()
                    .total_cmp(&(slices[j].area - area).abs())
            })
    };
    pick(true).or_else(|| pick(false))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::geom::math::dir;

    use crate::testing::{near, rect_room as room};

    #[test]
    fn square_room_with_one_box() {
        // 10 x 10 room centred on the origin, a box over [2, 4] x [-1, 1], viewer at the
        // origin. The box's near face (x = 2) spans atan(1/2) = 26.57 degrees either side;
        // its far corners (4, +-1) at 14.04 degrees are hidden behind it. Counter-clockwise
        // from -180 degrees the polygon is: corner (-5,-5) at -135, corner (5,-5) at -45,
        // then the ray through the box corner (2,-1) meets the east wall at y = -1 x 5/2 =
        // -2.5: (5,-2.5), then (2,-1), (2,1), (5,2.5), corner (5,5) at 45, corner (-5,5) at
        // 135: 8 vertices.
        let mut s = room(10.0, 10.0);
        s.set_obstacles(vec![Obstacle::rect(
            Vec2::new(3.0, 0.0),
            Vec2::new(1.0, 1.0),
        )])
        .unwrap();
        let scene = Scene::of(&s);
        let mut poly = Vec::new();
        scene.visibility_polygon(Vec2::ZERO, &mut poly);
        let want = [
            Vec2::new(-5.0, -5.0),
            Vec2::new(5.0, -5.0),
            Vec2::new(5.0, -2.5),
            Vec2::new(2.0, -1.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(5.0, 2.5),
            Vec2::new(5.0, 5.0),
            Vec2::new(-5.0, 5.0),
        ];
        assert_eq!(poly.len(), 8, "{poly:?}");
        for (got, w) in poly.iter().zip(want) {
            assert!(near(*got, w), "{got} vs {w} in {poly:?}");
        }
        // Area: the room (100) minus the shadow, the trapezoid between x = 2 and x = 5 of
        // half-heights 1 and 2.5: (2 + 5) / 2 x 3 = 10.5, so 89.5.
        let mut sl = Vec::new();
        slices(Vec2::ZERO, &poly, &mut sl);
        let area: f32 = sl.iter().map(|s| s.area).sum();
        assert!((area - 89.5).abs() < 1e-3, "{area}");
        // The slice from (2,-1) to (2,1) is the one straight ahead: area 2, height 2.
        let a = active_slice(Vec2::ZERO, Vec2::X, &sl).unwrap();
        assert!(near(sl[a].a, Vec2::new(2.0, -1.0)) && near(sl[a].b, Vec2::new(2.0, 1.0)));
        assert!((sl[a].area - 2.0).abs() < 1e-4 && (sl[a].height - 2.0).abs() < 1e-4);
    }

    #[test]
    fn overlapping_boxes_and_open_square() {
        // Two overlapping boxes: the crossing corner is a vertex, nothing inside either.
        let mut s = room(10.0, 10.0);
        s.set_obstacles(vec![
            Obstacle::square(Vec2::new(3.0, 0.0), 2.0),
            Obstacle::square(Vec2::new(3.5, 0.5), 2.0),
        ])
        .unwrap();
        let scene = Scene::of(&s);
        let mut poly = Vec::new();
        scene.visibility_polygon(Vec2::new(-1.0, 0.0), &mut poly);
        assert!(poly.len() >= 8, "{poly:?}");
        for v in &poly {
            assert!(
                !s.obstacles().iter().any(|o| {
                    let d = (*v - o.centre).abs();
                    d.x < o.half.x - 1e-3 && d.y < o.half.y - 1e-3
                }),
                "vertex {v} inside a box"
            );
        }
        let open = Scene::square(Vec2::new(3.0, 4.0), OPEN_HALF_SIDE);
        open.visibility_polygon(Vec2::new(3.0, 4.0), &mut poly);
        assert_eq!(poly.len(), 4);
        // A viewer on a corner or outside everything gives no NaN.
        scene.visibility_polygon(Vec2::new(5.0, 5.0), &mut poly);
        assert!(poly.iter().all(|v| v.is_finite()));
        scene.visibility_polygon(Vec2::new(50.0, 0.0), &mut poly);
        assert!(poly.iter().all(|v| v.is_finite()));
        scene.visibility_polygon(Vec2::NAN, &mut poly);
        assert!(poly.is_empty());
    }

    /// Every virtual preset, then the paper's 15 x 15 m room with three obstacles.
    fn presets_and_paper_room() -> Vec<Space> {
        let mut layouts: Vec<Space> = crate::scenario::presets::virtual_presets()
            .iter()
            .filter_map(|n| crate::scenario::presets::preset(n).unwrap())
            .collect();
        let mut r = room(15.0, 15.0);
        r.set_obstacles(vec![
            Obstacle::square(Vec2::new(2.0, 1.0), 2.5),
            Obstacle::square(Vec2::new(3.0, 2.0), 2.5),
            Obstacle::square(Vec2::new(-4.0, -3.0), 2.5),
        ])
        .unwrap();
        layouts.push(r);
        layouts
    }

    /// The local active slice (when it is sure) is bit for bit the one `active_slice` picks
    /// in the whole polygon, and `ray_fast` finds what `ray` does: every virtual preset and
    /// the paper room with obstacles, at many positions (free or not) and headings.
    #[test]
    fn local_slice_is_the_whole_polygons() {
        let layouts = presets_and_paper_room();
        let mut x: u32 = 0x1234_5678;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        let (mut local, mut total) = (0, 0);
        for space in &layouts {
            let scene = Scene::of(space);
            let (lo, hi) = space.bounds();
            let (mut poly, mut sl, mut angles, mut seq) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for k in 0..3000 {
                let mut p = lo + (hi - lo) * Vec2::new(rnd(), rnd());
                if k % 10 == 0 {
                    // On a corner's line of sight: snap to a corner's x or y.
                    let c = scene.points[k % scene.points.len()];
                    p.x = c.x;
                }
                scene.visibility_polygon(p, &mut poly);
                slices(p, &poly, &mut sl);
                scene.angles(p, &mut angles);
                let clear = scene.clearance(p);
                for j in 0..8 {
                    let h = dir(rnd() * 6.4 - 3.2);
                    let h = if j == 0 { Vec2::X } else { h };
                    let want = active_slice(p, h, &sl).map(|i| sl[i]);
                    let free = space.clearance(p) > 0.1;
                    total += free as usize;
                    if let Some(got) = scene.local_active_slice(p, h, &angles, &mut seq, clear) {
                        local += free as usize;
                        let w = want.expect("a local slice where the polygon has none");
                        for (g, w) in [
                            (got.a.x, w.a.x),
                            (got.a.y, w.a.y),
                            (got.b.x, w.b.x),
                            (got.b.y, w.b.y),
                            (got.area, w.area),
                            (got.height, w.height),
                        ] {
                            assert_eq!(g.to_bits(), w.to_bits(), "{p} {h}: {got:?} vs {w:?}");
                        }
                    }
                    let d = h;
                    assert_eq!(scene.ray(p, d), scene.ray_fast(p, d, None));
                }
            }
        }
        // Nearly all in free space by the local sweep.
        println!("local {local} of {total}");
        assert!(local * 10 > total * 8, "{local} of {total}");
    }

    /// The scene of `presets::largest_room`: 20,000 edges, indexed.
    fn largest_scene() -> (Space, Scene) {
        let s = crate::scenario::presets::largest_room(Default::default());
        let corners = s.room.polygon.iter().map(|c| Vec2::new(c[0], c[1]));
        let mut space = Space::new(&crate::geom::RoomShape::Polygon(corners.collect())).unwrap();
        let fixed = crate::scenario::FixedObstacle::all(&s.obstacles.fixed, 1.0, "fixed");
        space.set_obstacles(fixed.unwrap()).unwrap();
        let scene = Scene::of(&space);
        (space, scene)
    }

    /// With the index (issue 29), `ray_fast` (any hint) is `ray` and `clearance` the scan,
    /// bit for bit, in the largest room the caps allow; and a ray tests a bounded number of
    /// edges, not all 20,000.
    #[test]
    fn indexed_scene_is_the_scan() {
        let (space, scene) = largest_scene();
        assert!(scene.index.is_some());
        let ne = scene.edges().len();
        let mut x: u32 = 0x2929_2929;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        let (mut tested, mut worst) = (0, 0);
        let mut angles = Vec::new();
        for k in 0..300 {
            let p = if k % 2 == 0 {
                Vec2::new(rnd() * 164.0 - 82.0, rnd() * 164.0 - 82.0)
            } else {
                scene.points[(rnd() * scene.points.len() as f32) as usize % scene.points.len()]
                    + Vec2::new(rnd() - 0.5, rnd() - 0.5) * 0.2
            };
            let scan = scene
                .edges()
                .iter()
                .map(|&(a, b)| {
                    let e = b - a;
                    let l2 = e.length_squared();
                    let s = if l2 > 0.0 {
                        ((p - a).dot(e) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    (a + s * e - p).length_squared()
                })
                .fold(f32::INFINITY, f32::min)
                .sqrt();
            assert_eq!(scene.clearance(p).to_bits(), scan.to_bits(), "{p}");
            scene.angles(p, &mut angles);
            let mut rays: Vec<Vec2> = (0..8).map(|_| dir(rnd() * 6.4 - 3.2)).collect();
            rays.extend([Vec2::X, Vec2::Y]);
            for &a in angles.iter().step_by(1 + angles.len() / 8) {
                rays.extend([dir(a - SWEEP_EPS), dir(a), dir(a + SWEEP_EPS)]);
            }
            for d in rays {
                let want = scene.ray(p, d);
                for hint in [
                    None,
                    want.map(|h| h.edge),
                    Some((rnd() * ne as f32) as usize % ne),
                ] {
                    let got = scene.ray_fast(p, d, hint);
                    assert_eq!(
                        got.map(|h| (h.t.to_bits(), h.edge)),
                        want.map(|h| (h.t.to_bits(), h.edge)),
                        "{p} {d} {hint:?}"
                    );
                    tested += 1;
                }
                if space.is_free(p) {
                    worst = worst.max(scene.ray_work(p, d));
                }
            }
        }
        println!("{tested} rays, at most {worst} edges tested by one from free space");
        assert!(tested > 5_000, "{tested}");
        assert!(worst <= 400, "{worst} edges for one ray");
    }

    /// The crossings of overlapping obstacles found through the index are the pairwise
    /// scan's, in a scene of 300 overlapping squares' edges.
    #[test]
    fn indexed_crossings_are_the_scan() {
        let mut x: u32 = 0x1357_9bdf;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        let mut edges = Scene::square(Vec2::ZERO, 10.0).edges().to_vec();
        for _ in 0..75 {
            let (c, h) = (
                Vec2::new(rnd() * 16.0 - 8.0, rnd() * 16.0 - 8.0),
                0.3 + rnd(),
            );
            let o = Obstacle::rect(c, Vec2::new(h, h * (0.5 + rnd())));
            edges.extend(outline(&o.corners()));
        }
        let scene = Scene::from_edges(edges.clone());
        assert!(scene.index.is_some());
        // The scan before the index.
        let mut points: Vec<Vec2> = edges.iter().map(|e| e.0).collect();
        points.extend(edges.iter().map(|e| e.1));
        for i in 0..edges.len() {
            for j in i + 1..edges.len() {
                let (a, b) = edges[i];
                let (c, d) = edges[j];
                let len = (b - a).length();
                if let Some((t, s)) = ray_line(a, (b - a) / len, c, d)
                    && t > 1e-6
                    && t < len - 1e-6
                    && s > 1e-6
                    && s < 1.0 - 1e-6
                {
                    points.push(a + (b - a) / len * t);
                }
            }
        }
        points.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
        points.dedup_by(|p, q| (*p - *q).length_squared() < 1e-12);
        assert!(points.len() > edges.len() + 100, "{}", points.len());
        let bits = |v: &[Vec2]| {
            v.iter()
                .map(|p| (p.x.to_bits(), p.y.to_bits()))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&scene.points), bits(&points));
    }

    /// `ray_fast` (its necessary condition before dividing, any hint)
    /// finds bit for bit what `ray` does: every virtual preset, the paper room with obstacles,
    /// a rotated box (many directions) and the open square, at random positions (free or not)
    /// along random rays, rays at the sweep's angles (corners +- `SWEEP_EPS`) and rays nearly
    /// along the axes.
    #[test]
    fn ray_fast_is_ray() {
        let layouts = presets_and_paper_room();
        let mut scenes: Vec<Scene> = layouts.iter().map(Scene::of).collect();
        scenes.push(Scene::square(Vec2::new(3.0, -2.0), OPEN_HALF_SIDE));
        // A star of 40 edges in 40 directions and one of 6 inside a square room.
        let star = |n: usize, c: Vec2| -> Vec<(Vec2, Vec2)> {
            (0..n)
                .map(|k| {
                    let a = k as f32 * std::f32::consts::TAU / n as f32;
                    (c + 2.0 * dir(a), c + 7.0 * dir(a + 0.3))
                })
                .collect()
        };
        scenes.push(Scene::from_edges(star(40, Vec2::ZERO)));
        let mut e6 = star(6, Vec2::new(1.0, 0.5));
        e6.extend(Scene::square(Vec2::ZERO, 10.0).edges().iter().copied());
        e6.extend(
            star(6, Vec2::new(-4.0, -3.0))
                .iter()
                .map(|&(a, b)| (a * 0.5, b * 0.5)),
        );
        scenes.push(Scene::from_edges(e6));
        let mut x: u32 = 0x9e37_79b9;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        let mut tested = 0usize;
        let mut angles = Vec::new();
        for scene in &scenes {
            let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
            for &(a, b) in scene.edges() {
                lo = lo.min(a.min(b));
                hi = hi.max(a.max(b));
            }
            let (lo, hi) = (lo.max(Vec2::splat(-60.0)), hi.min(Vec2::splat(60.0)));
            let ne = scene.edges().len();
            for k in 0..400 {
                let mut p = lo + (hi - lo) * Vec2::new(rnd(), rnd());
                if k % 7 == 0 {
                    p.y = scene.points[k % scene.points.len()].y;
                }
                scene.angles(p, &mut angles);
                let mut rays: Vec<Vec2> = (0..16).map(|_| dir(rnd() * 6.4 - 3.2)).collect();
                rays.extend([Vec2::X, Vec2::Y, -Vec2::X, -Vec2::Y]);
                rays.extend((0..4).map(|_| dir((rnd() - 0.5) * 0.05)));
                rays.extend(
                    (0..4).map(|_| dir(std::f32::consts::FRAC_PI_2 + (rnd() - 0.5) * 0.05)),
                );
                for &a in angles.iter().step_by(1 + angles.len() / 24) {
                    rays.extend([dir(a - SWEEP_EPS), dir(a), dir(a + SWEEP_EPS)]);
                }
                for d in rays {
                    let want = scene.ray(p, d);
                    let hints = [
                        None,
                        want.map(|h| h.edge),
                        Some((rnd() * ne as f32) as usize % ne),
                        Some(ne + 3),
                    ];
                    for hint in hints {
                        let got = scene.ray_fast(p, d, hint);
                        assert_eq!(
                            got.map(|h| (h.t.to_bits(), h.edge)),
                            want.map(|h| (h.t.to_bits(), h.edge)),
                            "{p} {d} {hint:?}"
                        );
                        tested += 1;
                    }
                }
            }
        }
        assert!(tested > 100_000, "{tested}");
    }
}
