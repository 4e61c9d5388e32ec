//! A space (the tracked room, or a virtual layout): a simple-polygon boundary and obstacles
//! (rectangles or simple polygons, each a polygon to every query), with the geometric queries
//! the simulation needs (ray cast, the 60-ray fan, clearance, containment), answered by parry2d.
//!
//! Every wall and obstacle edge is kept as one flat list of parry2d `Segment`s: for the few
//! edges of a room (4 to 12 walls, 4 per rectangular obstacle) a linear scan beats a BVH, and a reset
//! buffer turns each segment into a `Capsule` of that radius, so "how far can the user walk
//! before coming within the buffer" is one ray cast either way. A room of many walls, or many
//! obstacles, also gets a BVH (`geom::index`, issue 29) that each query walks instead of the
//! scan, with the same per-segment functions and so the same bits.

use crate::error::Error;
use crate::geom::index::{INDEX_FROM, Index};
use crate::geom::math::{angle_of, dir};
use glam::Vec2;
use parry2d::bounding_volume::Aabb;
use parry2d::query::{PointQuery, Ray, RayCast};
use parry2d::shape::{Capsule, Segment};
use serde::{Deserialize, Serialize};
use std::cell::Cell;

/// Edges are lengthened by this much (m) at both ends so a ray through a shared vertex
/// cannot slip between two edges' floating-point ends.
const EDGE_OVERLAP: f32 = 1e-4;

/// An edge, lengthened by `EDGE_OVERLAP` at both ends.
fn edge(a: Vec2, b: Vec2) -> Segment {
    let d = (b - a).normalize_or_zero() * EDGE_OVERLAP;
    Segment::new(a - d, b + d)
}

/// One segment and rays from one origin: parry2d 0.31's `RayCast for Segment` (2D), its
/// `closest_points_line_line_parameters_eps` with the same operations in the same order, so
/// the same floats; the pairs it calls parallel (and degenerate segments) go to parry2d.
struct SegmentFan<'a> {
    seg: &'a Segment,
    origin: Vec2,
    sd: Vec2,
    r: Vec2,
    e: f32,
    f: f32,
    n: Vec2,
}

/// parry2d's DEFAULT_EPSILON.
const PARRY_EPS: f32 = f32::EPSILON;

impl<'a> SegmentFan<'a> {
    #[inline(always)]
    fn new(seg: &'a Segment, origin: Vec2) -> Self {
        let sd = seg.b - seg.a;
        let r = origin - seg.a;
        SegmentFan {
            seg,
            origin,
            sd,
            r,
            e: sd.length_squared(),
            f: sd.dot(r),
            n: seg.normal().unwrap_or(Vec2::ZERO),
        }
    }

    /// The new best distance along `d` (`best` if this segment is not hit closer), and
    /// whether parry2d would take the pair as parallel (then the distance is not decided).
    #[inline(always)]
    fn toi(&self, d: Vec2, best: f32) -> (f32, bool) {
        let a = d.length_squared();
        let c = d.dot(self.r);
        let b = d.dot(self.sd);
        let (ae, bb) = (a * self.e, b * b);
        let denom = ae - bb;
        // parry2d: `denom <= eps || ulps_eq!(ae, bb)`; ae, bb >= 0, so the ulps test is on bits.
        let parallel = self.e <= PARRY_EPS
            || a <= PARRY_EPS
            || denom <= PARRY_EPS
            || ae.to_bits().abs_diff(bb.to_bits()) <= 4;
        let s = (b * self.f - c * self.e) / denom;
        let t = (b * s + self.f) / self.e;
        let hit =
            !parallel && s >= 0.0 && s <= best && (0.0..=1.0).contains(&t) && self.n.dot(d) != 0.0;
        (if hit { s } else { best }, parallel)
    }

    /// parry2d itself, for the pairs `toi` leaves undecided.
    fn cast(&self, d: Vec2, best: f32) -> f32 {
        self.seg
            .cast_local_ray(&Ray::new(self.origin, d), best, true)
            .unwrap_or(best)
    }
}

/// One segment against the rays `lanes.0..lanes.1` of a fan (directions `dx`, `dy`),
/// lowering `best` where a ray hits it closer: a branch-free pass (eight rays at a time in
/// AVX2 where the CPU has it, else the compiler's vectorisation of `SegmentFan::toi`), then
/// parry2d for the pairs left undecided (most segments have none).
#[inline(always)]
fn fan_segment<const N: usize>(
    seg: &Segment,
    origin: Vec2,
    dx: &[f32; N],
    dy: &[f32; N],
    best: &mut [f32; N],
    lanes: (usize, usize),
) {
    let (lo, hi) = lanes;
    let p = SegmentFan::new(seg, origin);
    #[cfg(target_arch = "x86_64")]
    if N <= 64 && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above); lo <= hi <= N.
        let parallel = unsafe { fan_avx2::toi_lanes(&p, dx, dy, best, lo, hi) };
        if parallel != 0 {
            for k in lo..hi {
                if parallel & (1u64 << k) != 0 {
                    best[k] = p.cast(Vec2::new(dx[k], dy[k]), best[k]);
                }
            }
        }
        return;
    }
    let mut parallel = [false; N];
    for k in lo..hi {
        (best[k], parallel[k]) = p.toi(Vec2::new(dx[k], dy[k]), best[k]);
    }
    // `|` over every lane (no early exit) keeps this pass vectorised.
    if parallel[lo..hi].iter().fold(false, |any, &q| any | q) {
        for k in lo..hi {
            if parallel[k] {
                best[k] = p.cast(Vec2::new(dx[k], dy[k]), best[k]);
            }
        }
    }
}

/// `SegmentFan::toi` eight rays at a time: the same f32 operations in the same order (glam's
/// `dot` is `x * x' + y * y'`), the same comparisons (ordered, but `!=`, as Rust's), no fused
/// multiply-add. Lanes past `hi` are masked off: never read, written or decided.
#[cfg(target_arch = "x86_64")]
mod fan_avx2 {
    use super::{PARRY_EPS, SegmentFan};
    use core::arch::x86_64::*;

    /// Lowers `best[lo..hi]` where `p`'s segment is hit closer; returns the rays parry2d
    /// must decide (bit k: parallel to the segment, or the segment degenerate).
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn toi_lanes<const N: usize>(
        p: &SegmentFan,
        dx: &[f32; N],
        dy: &[f32; N],
        best: &mut [f32; N],
        lo: usize,
        hi: usize,
    ) -> u64 {
        // SAFETY: masked loads and stores touch only lanes k < hi <= N of the arrays.
        unsafe {
            let splat = _mm256_set1_ps;
            let (sdx, sdy, rx, ry) = (splat(p.sd.x), splat(p.sd.y), splat(p.r.x), splat(p.r.y));
            let (e, f, nx, ny) = (splat(p.e), splat(p.f), splat(p.n.x), splat(p.n.y));
            let eps = splat(PARRY_EPS);
            let (zero, one) = (_mm256_setzero_ps(), splat(1.0));
            let e_small = _mm256_cmp_ps::<_CMP_LE_OQ>(e, eps);
            let four = _mm256_set1_epi32(4);
            let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
            let mut parallel = 0u64;
            let mut k = lo;
            while k < hi {
                let valid = _mm256_cmpgt_epi32(_mm256_set1_epi32((hi - k) as i32), iota);
                let (x, y) = (
                    _mm256_maskload_ps(dx.as_ptr().add(k), valid),
                    _mm256_maskload_ps(dy.as_ptr().add(k), valid),
                );
                let old = _mm256_maskload_ps(best.as_ptr().add(k), valid);
                let a = _mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y));
                let c = _mm256_add_ps(_mm256_mul_ps(x, rx), _mm256_mul_ps(y, ry));
                let b = _mm256_add_ps(_mm256_mul_ps(x, sdx), _mm256_mul_ps(y, sdy));
                let (ae, bb) = (_mm256_mul_ps(a, e), _mm256_mul_ps(b, b));
                let denom = _mm256_sub_ps(ae, bb);
                // parry2d: `denom <= eps || ulps_eq!(ae, bb)`: |bits(ae) - bits(bb)| <= 4.
                let (ia, ib) = (_mm256_castps_si256(ae), _mm256_castps_si256(bb));
                let diff = _mm256_sub_epi32(_mm256_max_epu32(ia, ib), _mm256_min_epu32(ia, ib));
                let ulps =
                    _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_min_epu32(diff, four), diff));
                let par = _mm256_or_ps(
                    _mm256_or_ps(e_small, _mm256_cmp_ps::<_CMP_LE_OQ>(a, eps)),
                    _mm256_or_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(denom, eps), ulps),
                );
                let s = _mm256_div_ps(
                    _mm256_sub_ps(_mm256_mul_ps(b, f), _mm256_mul_ps(c, e)),
                    denom,
                );
                let t = _mm256_div_ps(_mm256_add_ps(_mm256_mul_ps(b, s), f), e);
                let facing = _mm256_add_ps(_mm256_mul_ps(nx, x), _mm256_mul_ps(ny, y));
                let hit = _mm256_and_ps(
                    _mm256_and_ps(
                        _mm256_cmp_ps::<_CMP_GE_OQ>(s, zero),
                        _mm256_cmp_ps::<_CMP_LE_OQ>(s, old),
                    ),
                    _mm256_and_ps(
                        _mm256_and_ps(
                            _mm256_cmp_ps::<_CMP_LE_OQ>(zero, t),
                            _mm256_cmp_ps::<_CMP_LE_OQ>(t, one),
                        ),
                        _mm256_cmp_ps::<_CMP_NEQ_UQ>(facing, zero),
                    ),
                );
                let hit = _mm256_andnot_ps(par, hit);
                _mm256_maskstore_ps(
                    best.as_mut_ptr().add(k),
                    valid,
                    _mm256_blendv_ps(old, s, hit),
                );
                let undecided = _mm256_and_ps(par, _mm256_castsi256_ps(valid));
                parallel |= (_mm256_movemask_ps(undecided) as u64) << k;
                k += 8;
            }
            parallel
        }
    }
}

/// `atan2(v.y, v.x)` within 0.005 rad (an octant's `atan` as x (pi/4 + 0.273 (1 - x))),
/// for bounds that keep a lane of margin; never for a distance.
#[inline(always)]
fn rough_angle(v: Vec2) -> f32 {
    use std::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    let (ax, ay) = (v.x.abs(), v.y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    if hi.is_nan() || hi <= 0.0 {
        return 0.0;
    }
    let q = lo / hi;
    let mut a = q * (FRAC_PI_4 + 0.273 * (1.0 - q));
    if ay > ax {
        a = FRAC_PI_2 - a;
    }
    if v.x < 0.0 {
        a = PI - a;
    }
    if v.y < 0.0 { -a } else { a }
}

/// The rays of an `N`-ray fan from `origin` (ray `k` along `heading + 2 pi k / N`) that can
/// meet the box `b` or the lengthened edges inside it: at most two index ranges `lo..hi`
/// (the cone wraps past ray 0), or `None` for every ray. Conservative: the box is grown by
/// a millimetre, far beyond the edges' `EDGE_OVERLAP` and any rounding of the cone test; from
/// inside the grown box every ray counts. The cone's edges, as angles (`rough_angle`,
/// within 0.005 rad; a ray's own angle is within 0.001 rad of `heading + 2 pi k / N` while
/// |heading| <= 1e4), become ray indices with one whole ray (0.1 rad at 60 rays) of margin
/// each side, so every ray inside the cone is in the ranges. A ray outside the cone cannot
/// hit the box's edges, so skipping it changes no distance.
#[inline(always)]
fn lane_ranges<const N: usize>(
    b: &Aabb,
    origin: Vec2,
    heading: f32,
) -> Option<[(usize, usize); 2]> {
    const GROW: f32 = 1e-3;
    let (lo, hi) = (b.mins - Vec2::splat(GROW), b.maxs + Vec2::splat(GROW));
    let far = heading.is_nan() || heading.abs() > 1e4;
    if far || !origin.is_finite() || (origin.cmpgt(lo).all() && origin.cmplt(hi).all()) {
        return None;
    }
    let c = [
        lo - origin,
        Vec2::new(hi.x, lo.y) - origin,
        hi - origin,
        Vec2::new(lo.x, hi.y) - origin,
    ];
    // Seen from outside, a box spans less than half a turn: its cone runs from the corner
    // every other corner is left of (`right`) to the one every other is right of (`left`).
    let right = c.iter().find(|v| c.iter().all(|w| v.perp_dot(*w) >= 0.0))?;
    let left = c
        .iter()
        .find(|v| c.iter().all(|w| w.perp_dot(**v) >= 0.0))?;
    let tau = 2.0 * std::f32::consts::PI;
    let step = tau / N as f32;
    let start = rough_angle(*right);
    let mut width = rough_angle(*left) - start;
    if width < 0.0 {
        width += tau;
    }
    // |from| < 2e5 (|heading| <= 1e4): exact in i64. One more ray either side than
    // floor and ceil would give (truncation toward 0 instead of library calls).
    let from = (start - heading) / step;
    let first = (from - 1.0) as i64 - 1;
    let last = (from + width / step + 1.0) as i64 + 1;
    let count = last - first + 1;
    if !(1..N as i64).contains(&count) {
        return None;
    }
    let (first, count) = (first.rem_euclid(N as i64) as usize, count as usize);
    Some(if first + count <= N {
        [(first, first + count), (0, 0)]
    } else {
        [(first, N), (0, first + count - N)]
    })
}

/// Margin (m) kept between the user and the buffer so that the user never starts a ray cast
/// exactly on a surface, where casts are ill-defined.
pub const SURFACE_EPS: f32 = 1e-3;

/// The least area (m^2) of an obstacle, polygon or rectangle: 1 cm^2 (a 5 mm x 2 cm post
/// passes); anything smaller is an input error, not an obstacle.
pub const MIN_OBSTACLE_AREA: f32 = 1e-4;

/// The most corners one polygon obstacle may have (a round pillar is well drawn with 32).
pub const MAX_OBSTACLE_CORNERS: usize = 256;

/// An obstacle: an axis-aligned rectangle (the paper's 2.5 m "cubes" seen from above), or a
/// simple polygon (a counter, a sofa, a round pillar drawn with corners; the room editor's
/// polygon obstacles, issue 12). A polygon keeps its bounding box in `centre` and `half`, so
/// the box tests that skip far obstacles hold for both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Centre (x, z) in metres (of the bounding box, for a polygon).
    pub centre: Vec2,
    /// Half the width (x) and half the depth (z), metres (of the bounding box, for a polygon).
    pub half: Vec2,
    /// A polygon obstacle's corners, counter-clockwise; `None`: the rectangle itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<Vec2>>,
}

impl Obstacle {
    /// A `2 half.x` x `2 half.y` rectangle centred on `centre`.
    pub fn rect(centre: Vec2, half: Vec2) -> Self {
        Obstacle {
            centre,
            half,
            polygon: None,
        }
    }

    /// A square obstacle of side `size` centred on `centre`.
    pub fn square(centre: Vec2, size: f32) -> Self {
        Obstacle::rect(centre, Vec2::splat(size / 2.0))
    }

    /// A polygon obstacle with these corners (either orientation; a closing repeat of the first
    /// corner and repeated corners are dropped, as for a room). Refused, with the reason: fewer
    /// than 3 corners, more than `MAX_OBSTACLE_CORNERS`, a corner not finite, crossing edges,
    /// or less than 1 cm^2 of area.
    pub fn polygon(corners: Vec<Vec2>) -> Result<Self, String> {
        let mut p = corners;
        if p.len() > MAX_OBSTACLE_CORNERS {
            return Err(format!(
                "has {} corners, at most {MAX_OBSTACLE_CORNERS}",
                p.len()
            ));
        }
        if p.iter().any(|v| !v.is_finite()) {
            return Err("corners must be finite numbers".into());
        }
        p.dedup();
        if p.len() > 1 && p.first() == p.last() {
            p.pop();
        }
        if p.len() < 3 {
            return Err("a polygon needs at least 3 corners".into());
        }
        if let Some((i, j)) = crossing_edges(&p) {
            return Err(format!("is self-intersecting: edge {i} crosses edge {j}"));
        }
        let area = signed_area(&p);
        if area.abs() < MIN_OBSTACLE_AREA {
            return Err("has (nearly) zero area".into());
        }
        if area < 0.0 {
            p.reverse();
        }
        let (lo, hi) = bounds(p.iter().copied());
        Ok(Obstacle {
            centre: (lo + hi) / 2.0,
            half: (hi - lo) / 2.0,
            polygon: Some(p),
        })
    }

    /// Corners, counter-clockwise.
    pub fn corners(&self) -> Vec<Vec2> {
        if let Some(p) = &self.polygon {
            return p.clone();
        }
        let (c, h) = (self.centre, self.half);
        vec![
            Vec2::new(c.x - h.x, c.y - h.y),
            Vec2::new(c.x + h.x, c.y - h.y),
            Vec2::new(c.x + h.x, c.y + h.y),
            Vec2::new(c.x - h.x, c.y + h.y),
        ]
    }

    /// Whether `p` is inside or on the obstacle.
    pub fn contains(&self, p: Vec2) -> bool {
        let d = (p - self.centre).abs();
        let in_box = d.x <= self.half.x && d.y <= self.half.y;
        match &self.polygon {
            None => in_box,
            Some(poly) => {
                in_box && (parry2d::utils::point_in_poly2d(p, poly) || on_outline(p, poly))
            }
        }
    }

    /// Whether `p` is strictly inside (not on the outline, within 0.1 mm).
    pub fn strictly_contains(&self, p: Vec2) -> bool {
        match &self.polygon {
            None => {
                let d = (p - self.centre).abs();
                d.x < self.half.x && d.y < self.half.y
            }
            Some(poly) => self.contains(p) && !on_outline(p, poly),
        }
    }

    /// The triangles that fill it (ear clipping, parry2d's `TriMesh::from_polygon`), for drawing.
    pub fn triangles(&self) -> Vec<[Vec2; 3]> {
        let k = self.corners();
        if self.polygon.is_none() {
            return vec![[k[0], k[1], k[2]], [k[0], k[2], k[3]]];
        }
        parry2d::shape::TriMesh::from_polygon(k.clone())
            .map(|m| {
                m.indices()
                    .iter()
                    .map(|t| [k[t[0] as usize], k[t[1] as usize], k[t[2] as usize]])
                    .collect()
            })
            .unwrap_or_default()
    }
}

/// The lower-left and upper-right corners of the box around `pts`.
pub fn bounds(pts: impl IntoIterator<Item = Vec2>) -> (Vec2, Vec2) {
    pts.into_iter().fold(
        (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN)),
        |(lo, hi), v| (lo.min(v), hi.max(v)),
    )
}

/// The edges of a closed polygon, `(corner i, corner i + 1)`.
pub(crate) fn outline(p: &[Vec2]) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
    (0..p.len()).map(move |i| (p[i], p[(i + 1) % p.len()]))
}

/// One edge's term of parry2d 0.31's `point_in_poly2d` (the same operations in the same
/// order): 1 if the edge `a`-`b` crosses the horizontal line through `pt` to its right.
#[inline]
fn winding_step(pt: Vec2, a: Vec2, b: Vec2) -> i32 {
    let seg_dir = b - a;
    let dpt = pt - a;
    let perp = dpt.perp_dot(seg_dir);
    match (dpt.y >= 0.0, b.y > pt.y) {
        (true, true) if perp < 0.0 => 1,
        (false, false) if perp > 0.0 => 1,
        _ => 0,
    }
}

/// Whether `p` lies on the polygon's outline (within 0.1 mm).
fn on_outline(p: Vec2, poly: &[Vec2]) -> bool {
    outline(poly).any(|(a, b)| Segment::new(a, b).distance_to_local_point(p, true) <= 1e-4)
}

/// The first two non-adjacent edges of a closed polygon that cross or touch, if any. Exact
/// orientation signs (`orient`), so no length or size enters: parry2d's test with an absolute
/// 1e-6 m^2 tolerance took the short edges of a fine circle (2,000 corners, radius 0.1 m) for
/// parallel ones lying on each other.
fn crossing_edges(p: &[Vec2]) -> Option<(usize, usize)> {
    let n = p.len();
    let boxes: Vec<(Vec2, Vec2)> = outline(p).map(|(a, b)| (a.min(b), a.max(b))).collect();
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            let (bi, bj) = (boxes[i], boxes[j]);
            // Boxes apart: the edges cannot meet (most pairs end here).
            if adjacent || bi.1.cmplt(bj.0).any() || bj.1.cmplt(bi.0).any() {
                continue;
            }
            if segments_meet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// The sign of the turn a -> b -> c (1 counter-clockwise, -1 clockwise, 0 in line), from
/// the f32 corners as they are: the f64 determinant's sign where it exceeds its rounding
/// bound (Shewchuk's orient2d filter, with room to spare), else 0. So a turn is never given
/// the wrong sign, and only corners in line to 1e-15 of the edges' size count as in line.
fn orient(a: Vec2, b: Vec2, c: Vec2) -> i8 {
    let (ax, ay) = (a.x as f64, a.y as f64);
    let l = (b.x as f64 - ax) * (c.y as f64 - ay);
    let r = (b.y as f64 - ay) * (c.x as f64 - ax);
    let det = l - r;
    let bound = 4.0 * f64::EPSILON * (l.abs() + r.abs());
    if det > bound {
        1
    } else if det < -bound {
        -1
    } else {
        0
    }
}

/// Whether the closed segments ab and cd share a point: they cross, or an end of one lies
/// on the other (in line by `orient` and within its box).
fn segments_meet(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let within = |p: Vec2, q: Vec2, x: Vec2| x.cmpge(p.min(q)).all() && x.cmple(p.max(q)).all();
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    (o1 * o2 < 0 && o3 * o4 < 0)
        || (o1 == 0 && within(a, b, c))
        || (o2 == 0 && within(a, b, d))
        || (o3 == 0 && within(c, d, a))
        || (o4 == 0 && within(c, d, b))
}

/// Named room shapes. Sizes are in metres; the shapes other than `Rect` are drawn on a
/// `size` x `size` square centred on the origin.
#[derive(Clone, Debug, PartialEq)]
pub enum RoomShape {
    /// A `width` x `depth` rectangle centred on the origin (the paper: 15 x 15).
    Rect { width: f32, depth: f32 },
    /// An L: the square minus its upper-right quarter.
    L { size: f32 },
    /// A T: a bar across the top third and a stem a third wide.
    T { size: f32 },
    /// A plus-shaped cross with arms a third of the size wide.
    Cross { size: f32 },
    /// Any simple polygon (x, z), either orientation.
    Polygon(Vec<Vec2>),
}

impl RoomShape {
    /// The boundary vertices.
    pub fn vertices(&self) -> Vec<Vec2> {
        let v = |pts: &[(f32, f32)], s: f32| {
            pts.iter().map(|&(x, z)| Vec2::new(x * s, z * s)).collect()
        };
        match self {
            RoomShape::Rect { width, depth } => {
                let (w, d) = (width / 2.0, depth / 2.0);
                vec![
                    Vec2::new(-w, -d),
                    Vec2::new(w, -d),
                    Vec2::new(w, d),
                    Vec2::new(-w, d),
                ]
            }
            // Unit shapes on [-0.5, 0.5]^2, scaled.
            RoomShape::L { size } => v(
                &[
                    (-0.5, -0.5),
                    (0.5, -0.5),
                    (0.5, 0.0),
                    (0.0, 0.0),
                    (0.0, 0.5),
                    (-0.5, 0.5),
                ],
                *size,
            ),
            RoomShape::T { size } => {
                let t = 1.0 / 6.0;
                v(
                    &[
                        (-t, -0.5),
                        (t, -0.5),
                        (t, 0.5 - 2.0 * t),
                        (0.5, 0.5 - 2.0 * t),
                        (0.5, 0.5),
                        (-0.5, 0.5),
                        (-0.5, 0.5 - 2.0 * t),
                        (-t, 0.5 - 2.0 * t),
                    ],
                    *size,
                )
            }
            RoomShape::Cross { size } => {
                let t = 1.0 / 6.0;
                v(
                    &[
                        (-t, -0.5),
                        (t, -0.5),
                        (t, -t),
                        (0.5, -t),
                        (0.5, t),
                        (t, t),
                        (t, 0.5),
                        (-t, 0.5),
                        (-t, t),
                        (-0.5, t),
                        (-0.5, -t),
                        (-t, -t),
                    ],
                    *size,
                )
            }
            RoomShape::Polygon(p) => p.clone(),
        }
    }
}

/// The largest room coordinate (m): within 8,192 m an f32's unit in the last place is under
/// 1 mm, so a 0.1 m step is still resolved everywhere in the room.
pub const MAX_COORD: f32 = 8192.0;
/// The most corners a room polygon may have.
pub const MAX_VERTICES: usize = 10_000;

/// The tracked space: boundary, obstacles and the precomputed edge list.
#[derive(Clone, Debug)]
pub struct Space {
    boundary: Vec<Vec2>,
    obstacles: Vec<Obstacle>,
    walls: Vec<Segment>,
    /// Per obstacle: its box (a cheap first test for rays, and a rectangle's exact distance)
    /// and edges.
    obstacle_edges: Vec<(Aabb, Vec<Segment>)>,
    /// A BVH over `walls` (leaf `i`: wall `i`, from boundary corner `i` to `i + 1`), for a
    /// room of more than `INDEX_FROM` walls.
    wall_index: Option<Index>,
    /// A BVH over the obstacles' boxes (leaf `i`: obstacle `i`, whose edges are then scanned
    /// as without it), for more than `OBSTACLE_INDEX_FROM` obstacles or
    /// `OBSTACLE_EDGES_INDEX_FROM` edges.
    obstacle_index: Option<Index>,
    centre: Vec2,
    bbox_min: Vec2,
    bbox_max: Vec2,
}

/// The wall and the obstacle a nearby ray hit first (`Space::free_length_hinted`).
#[derive(Clone, Copy, Debug, Default)]
struct Hint {
    wall: Option<usize>,
    obstacle: Option<usize>,
}

/// More obstacles than this get an index (the virtual presets have at most 24).
const OBSTACLE_INDEX_FROM: usize = 32;
/// More obstacle edges than this in all get an index too (a few big polygon obstacles).
const OBSTACLE_EDGES_INDEX_FROM: usize = 512;

fn signed_area(p: &[Vec2]) -> f32 {
    let n = p.len();
    (0..n).map(|i| p[i].perp_dot(p[(i + 1) % n])).sum::<f32>() / 2.0
}

fn centroid(p: &[Vec2], area: f32) -> Vec2 {
    let n = p.len();
    let mut c = Vec2::ZERO;
    for i in 0..n {
        let (a, b) = (p[i], p[(i + 1) % n]);
        c += (a + b) * a.perp_dot(b);
    }
    c / (6.0 * area)
}

impl Space {
    /// Builds a room from a boundary polygon, with no obstacles. Fails on fewer than three
    /// vertices, a zero area, or edges that cross.
    pub fn new(shape: &RoomShape) -> Result<Self, Error> {
        let mut boundary = shape.vertices();
        if boundary.len() > MAX_VERTICES {
            return Err(Error::invalid(
                "room.polygon",
                format!("has {} vertices, at most {MAX_VERTICES}", boundary.len()),
            ));
        }
        if boundary.iter().any(|v| !v.is_finite()) {
            return Err(Error::invalid(
                "room.polygon",
                "vertices must be finite numbers",
            ));
        }
        if let Some(v) = boundary.iter().find(|v| v.abs().max_element() > MAX_COORD) {
            return Err(Error::invalid(
                "room",
                format!(
                    "a corner at ({}, {}) is more than {MAX_COORD} m from the origin: f32 could no longer resolve a 0.1 m step there (a unit in the last place stays under 1 mm within {MAX_COORD} m)",
                    v.x, v.y
                ),
            ));
        }
        // A closed ring (the first corner repeated at the end) and repeated corners are the
        // same polygon: drop the repeats instead of calling the edges crossed.
        boundary.dedup();
        if boundary.len() > 1 && boundary.first() == boundary.last() {
            boundary.pop();
        }
        if boundary.len() < 3 {
            return Err(Error::invalid("room.polygon", "needs at least 3 vertices"));
        }
        if let Some((i, j)) = crossing_edges(&boundary) {
            return Err(Error::invalid(
                "room.polygon",
                format!("is self-intersecting: edge {i} crosses edge {j}"),
            ));
        }
        let mut area = signed_area(&boundary);
        if area.abs() < 1e-3 {
            return Err(Error::invalid("room.polygon", "has zero area"));
        }
        if area < 0.0 {
            boundary.reverse();
            area = -area;
        }
        let centre = centroid(&boundary, area);
        let (bbox_min, bbox_max) = bounds(boundary.iter().copied());
        let walls: Vec<Segment> = outline(&boundary).map(|(a, b)| edge(a, b)).collect();
        let wall_index = (walls.len() > INDEX_FROM)
            .then(|| Index::new(walls.iter().map(|s| Aabb::from_points([s.a, s.b]))));
        Ok(Space {
            boundary,
            obstacles: Vec::new(),
            walls,
            obstacle_edges: Vec::new(),
            wall_index,
            obstacle_index: None,
            centre,
            bbox_min,
            bbox_max,
        })
    }

    /// The BVH over the walls (leaf `i`: boundary corner `i` to `i + 1`), if the room has one.
    pub(crate) fn wall_index(&self) -> Option<&Index> {
        self.wall_index.as_ref()
    }

    /// The BVH over the obstacles (leaf `i`: obstacle `i`), if the room has one.
    pub(crate) fn obstacle_index(&self) -> Option<&Index> {
        self.obstacle_index.as_ref()
    }

    /// The boundary, counter-clockwise.
    pub fn boundary(&self) -> &[Vec2] {
        &self.boundary
    }

    /// The current obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The room centre used by S2C, T2C, CTG and ACTG: the area centroid of the boundary
    /// (the middle of a rectangle).
    pub fn centre(&self) -> Vec2 {
        self.centre
    }

    /// Lower-left and upper-right corners of the bounding box.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        (self.bbox_min, self.bbox_max)
    }

    /// Width (x) and depth (z) of the bounding box.
    pub fn extent(&self) -> Vec2 {
        self.bbox_max - self.bbox_min
    }

    /// Length of the bounding box's diagonal, the observation's distance scale.
    pub fn diagonal(&self) -> f32 {
        self.extent().length()
    }

    /// Whether `p` is inside the boundary (on it counts as inside).
    #[inline]
    pub fn inside_boundary(&self, p: Vec2) -> bool {
        let Some(index) = &self.wall_index else {
            return parry2d::utils::point_in_poly2d(p, &self.boundary);
        };
        // parry2d's crossing count, over the edges that can count: those whose height range
        // holds p (the tests on y are exact) and that reach right of p (one wholly left of
        // it, by more than `SLACK`, has the sign that does not count, rounding included).
        let (b, n) = (&self.boundary, self.boundary.len());
        let mut winding = 0i32;
        index.in_box(p, Vec2::new(f32::INFINITY, p.y), |i| {
            winding += winding_step(p, b[i], b[(i + 1) % n]);
        });
        winding % 2 == 1
    }

    /// Whether an obstacle lies fully inside the boundary: its corners inside, no wall vertex
    /// strictly inside it (which catches the reflex corner of an L) and, for a polygon, no
    /// wall crossing one of its edges.
    pub fn obstacle_fits(&self, o: &Obstacle) -> bool {
        let corners = o.corners();
        // A proper crossing (exact signs, as for the outlines themselves); touching or lying
        // along a wall is allowed.
        let crosses = |(a, b): (Vec2, Vec2), (c, d): (Vec2, Vec2)| {
            orient(a, b, c) * orient(a, b, d) < 0 && orient(c, d, a) * orient(c, d, b) < 0
        };
        let fits =
            o.half.x > 0.0 && o.half.y > 0.0 && corners.iter().all(|c| self.inside_boundary(*c));
        let Some(index) = &self.wall_index else {
            return fits
                && !self.boundary.iter().any(|v| o.strictly_contains(*v))
                && (o.polygon.is_none()
                    || !outline(&corners).any(|e| outline(&self.boundary).any(|w| crosses(e, w))));
        };
        // The same tests on the walls near the obstacle: corner `j` (wall `j`'s start) can be
        // inside it, or wall `j` cross an edge, only where wall `j`'s box meets its box.
        let (b, n) = (&self.boundary, self.boundary.len());
        let wall = |j: usize| (b[j], b[(j + 1) % n]);
        let mut corner_in = false;
        index.in_box(o.centre - o.half, o.centre + o.half, |j| {
            corner_in = corner_in || o.strictly_contains(b[j]);
        });
        let mut crossing = false;
        if fits && !corner_in && o.polygon.is_some() {
            for (a, c) in outline(&corners) {
                index.in_box(a.min(c), a.max(c), |j| {
                    crossing = crossing || crosses((a, c), wall(j));
                });
            }
        }
        fits && !corner_in && !crossing
    }

    /// Replaces the obstacles. Each must fit inside the room (field `obstacles[i]`).
    pub fn set_obstacles(&mut self, obstacles: Vec<Obstacle>) -> Result<(), Error> {
        for (i, o) in obstacles.iter().enumerate() {
            if !o.centre.is_finite() || !o.half.is_finite() || o.half.x <= 0.0 || o.half.y <= 0.0 {
                return Err(Error::invalid(
                    format!("obstacles[{i}]"),
                    "needs a finite centre and a positive size",
                ));
            }
            if !self.obstacle_fits(o) {
                return Err(Error::invalid(
                    format!("obstacles[{i}]"),
                    format!(
                        "at ({}, {}) with size {} x {} is not fully inside the room",
                        o.centre.x,
                        o.centre.y,
                        o.half.x * 2.0,
                        o.half.y * 2.0
                    ),
                ));
            }
        }
        self.obstacle_edges = obstacles
            .iter()
            .map(|o| {
                let c = o.corners();
                (
                    Aabb::new(o.centre - o.half, o.centre + o.half),
                    outline(&c).map(|(a, b)| edge(a, b)).collect(),
                )
            })
            .collect();
        let edges: usize = self.obstacle_edges.iter().map(|(_, e)| e.len()).sum();
        self.obstacle_index = (obstacles.len() > OBSTACLE_INDEX_FROM
            || edges > OBSTACLE_EDGES_INDEX_FROM)
            .then(|| {
                // An obstacle's box holds its edges but for their `EDGE_OVERLAP` (`SLACK` covers it).
                Index::new(self.obstacle_edges.iter().map(|(b, _)| *b))
            });
        self.obstacles = obstacles;
        Ok(())
    }

    /// Whether `p` is in the walkable area: inside the boundary and outside every obstacle.
    #[inline]
    pub fn is_free(&self, p: Vec2) -> bool {
        self.inside_boundary(p) && !self.in_obstacle(p)
    }

    /// Whether `p` is inside or on an obstacle.
    #[inline]
    fn in_obstacle(&self, p: Vec2) -> bool {
        let Some(index) = &self.obstacle_index else {
            return self.obstacles.iter().any(|o| o.contains(p));
        };
        // `contains` holds only within an obstacle's box, which its leaf's holds.
        let mut any = false;
        index.in_box(p, p, |i| any = any || self.obstacles[i].contains(p));
        any
    }

    /// Obstacle `i`'s distance from `p`: a rectangle's is its box's, a polygon's its nearest
    /// edge's.
    #[inline]
    fn obstacle_distance(&self, i: usize, p: Vec2) -> f32 {
        let (b, e) = &self.obstacle_edges[i];
        if self.obstacles[i].polygon.is_none() {
            b.distance_to_local_point(p, true)
        } else {
            e.iter()
                .map(|s| s.distance_to_local_point(p, true))
                .fold(f32::MAX, f32::min)
        }
    }

    /// Distance from `p` to the nearest wall or obstacle, 0 if `p` is not free.
    pub fn clearance(&self, p: Vec2) -> f32 {
        if !self.is_free(p) {
            return 0.0;
        }
        if self.wall_index.is_none() && self.obstacle_index.is_none() {
            // The scan, as it always was (the common small room: no extra work per call).
            let walls = self
                .walls
                .iter()
                .map(|s| s.distance_to_local_point(p, true));
            let boxes = (0..self.obstacles.len()).map(|i| self.obstacle_distance(i, p));
            return walls.chain(boxes).fold(f32::MAX, f32::min);
        }
        // A minimum: the same whichever order the index visits walls and obstacles in.
        let visited = Cell::new(0);
        let walls = match &self.wall_index {
            None => self
                .walls
                .iter()
                .map(|s| s.distance_to_local_point(p, true))
                .fold(f32::MAX, f32::min),
            Some(index) => index.min_near(p, f32::MAX, &visited, |i, best| {
                Some(self.walls[i].distance_to_local_point(p, true)).filter(|d| *d < best)
            }),
        };
        let obstacles = match &self.obstacle_index {
            None => (0..self.obstacles.len())
                .map(|i| self.obstacle_distance(i, p))
                .fold(f32::MAX, f32::min),
            Some(index) => index.min_near(p, f32::MAX, &visited, |i, best| {
                Some(self.obstacle_distance(i, p)).filter(|d| *d < best)
            }),
        };
        walls.min(obstacles)
    }

    /// How far the user at `origin` can walk along the unit vector `d` before coming within
    /// `buffer` of a wall or an obstacle; `max` if nothing is closer. `origin` must be free and
    /// farther than `buffer` from every edge.
    #[inline]
    pub fn free_length(&self, origin: Vec2, d: Vec2, buffer: f32, max: f32) -> f32 {
        if self.wall_index.is_none() && self.obstacle_index.is_none() {
            return self.free_length_scan(origin, d, buffer, max);
        }
        self.free_length_counted(origin, d, buffer, max).0
    }

    /// `free_length` by a scan of every segment, as it always was (the common small room).
    fn free_length_scan(&self, origin: Vec2, d: Vec2, buffer: f32, max: f32) -> f32 {
        let ray = Ray::new(origin, d);
        let mut best = max;
        let cast = |s: &Segment, best: &mut f32| {
            let t = if buffer <= 0.0 {
                s.cast_local_ray(&ray, *best, true)
            } else {
                Capsule::new(s.a, s.b, buffer).cast_local_ray(&ray, *best, true)
            };
            if let Some(t) = t {
                *best = t;
            }
        };
        for s in &self.walls {
            cast(s, &mut best);
        }
        for (b, edges) in &self.obstacle_edges {
            // Skip the edges when the ray misses the (buffer-grown) box.
            let grown = Aabb::new(
                b.mins - Vec2::splat(buffer + EDGE_OVERLAP),
                b.maxs + Vec2::splat(buffer + EDGE_OVERLAP),
            );
            if grown.cast_local_ray(&ray, best, true).is_some() {
                for s in edges {
                    cast(s, &mut best);
                }
            }
        }
        best
    }

    /// `free_length`, and how many segments it cast against (the work, issue 29).
    pub(crate) fn free_length_counted(
        &self,
        origin: Vec2,
        d: Vec2,
        buffer: f32,
        max: f32,
    ) -> (f32, usize) {
        let (t, visited) = self.free_length_hinted(origin, d, buffer, max, &mut Hint::default());
        (t, visited)
    }

    /// `free_length`, casting first against the wall and the obstacle in `hint` (a nearby
    /// ray's, which often bound this one's hit closely, so the index skips more) and leaving
    /// there this ray's; with how many segments it cast against. A least value over the
    /// same segments, so the hint changes no bit.
    fn free_length_hinted(
        &self,
        origin: Vec2,
        d: Vec2,
        buffer: f32,
        max: f32,
        hint: &mut Hint,
    ) -> (f32, usize) {
        let ray = Ray::new(origin, d);
        let cast = |s: &Segment, best: f32| {
            if buffer <= 0.0 {
                s.cast_local_ray(&ray, best, true)
            } else {
                Capsule::new(s.a, s.b, buffer).cast_local_ray(&ray, best, true)
            }
        };
        let visited = Cell::new(0);
        // Obstacle `i`'s edges, skipped when the ray misses its (buffer-grown) box.
        let obstacle = |i: usize, mut best: f32| {
            let (b, edges) = &self.obstacle_edges[i];
            let grown = Aabb::new(
                b.mins - Vec2::splat(buffer + EDGE_OVERLAP),
                b.maxs + Vec2::splat(buffer + EDGE_OVERLAP),
            );
            if grown.cast_local_ray(&ray, best, true).is_some() {
                visited.set(visited.get() + edges.len());
                for s in edges {
                    if let Some(t) = cast(s, best) {
                        best = t;
                    }
                }
            }
            best
        };
        // Each part is the least time of impact of its segments (each cast's own, whatever
        // the best so far), so the index's order of visits changes no bit; but for the box
        // pre-test kept from the scan, which could skip an obstacle another order casts
        // only where two surfaces lie within a few ulps along the ray.
        let mut best = max;
        if let Some(i) = hint.obstacle.filter(|i| *i < self.obstacle_edges.len()) {
            best = obstacle(i, best);
        }
        if let Some(t) = hint.wall.and_then(|i| cast(self.walls.get(i)?, best)) {
            visited.set(visited.get() + 1);
            best = t;
        }
        match &self.wall_index {
            None => {
                visited.set(visited.get() + self.walls.len());
                for s in &self.walls {
                    if let Some(t) = cast(s, best) {
                        best = t;
                    }
                }
            }
            Some(index) => {
                let (t, i) = index.min_along_ray(origin, d, buffer, best, &visited, |i, best| {
                    cast(&self.walls[i], best).filter(|t| *t < best)
                });
                best = t;
                hint.wall = i.or(hint.wall);
            }
        }
        match &self.obstacle_index {
            None => {
                for i in 0..self.obstacle_edges.len() {
                    best = obstacle(i, best);
                }
            }
            Some(index) => {
                // The leaf visits themselves are not segment casts: `obstacle` counts those.
                let leaves = Cell::new(0);
                let (t, i) = index.min_along_ray(origin, d, buffer, best, &leaves, |i, best| {
                    Some(obstacle(i, best)).filter(|t| *t < best)
                });
                best = t;
                hint.obstacle = i.or(hint.obstacle);
            }
        }
        (best, visited.get())
    }

    /// Whether a full step of `step` metres from `p` along the unit vector `d` is allowed: the
    /// path stays outside the buffer (one ray cast against buffer-grown edges) and the end point
    /// keeps `SURFACE_EPS` more. The end-point test also catches a ray so nearly parallel to a
    /// wall that the cast misses it.
    pub fn step_ok(&self, p: Vec2, d: Vec2, step: f32, buffer: f32) -> bool {
        let need = step + SURFACE_EPS;
        self.free_length(p, d, buffer, need) >= need
            && self.clearance(p + step * d) >= buffer + SURFACE_EPS
    }

    /// Distance to the first wall or obstacle along a heading (no buffer): one range-finder
    /// ray, as used by the RL observation.
    pub fn ray(&self, origin: Vec2, heading: f32, max: f32) -> f32 {
        self.free_length(origin, dir(heading), 0.0, max)
    }

    /// `N` range-finder rays at once, ray `k` along `heading + 2 pi k / N` (the RL observation's
    /// fan): bit for bit what `N` calls of [`Space::ray`] return, in one pass over the room's
    /// few segments. Why by hand: parry2d casts one ray against one shape, and for 60 rays
    /// against 4-16 segments its per-call work (a normal normalised per hit, the obstacle box
    /// test) was most of an RL decision. Each ray-segment pair repeats parry2d 0.31's
    /// arithmetic for a segment (`closest_points_line_line_parameters_eps`, same operations in
    /// the same order, so the same floats), in a branch-free loop the compiler vectorises; the
    /// pairs parry2d would call parallel, and degenerate segments, go to parry2d itself.
    pub fn ray_fan<const N: usize>(&self, origin: Vec2, heading: f32, max: f32) -> [f32; N] {
        let step = 2.0 * std::f32::consts::PI / N as f32;
        let mut dx = [0.0f32; N];
        let mut dy = [0.0f32; N];
        let angle: [f32; N] = std::array::from_fn(|k| heading + step * k as f32);
        // `sincosf` gives `dir`'s cosf and sinf bits (the same kernels) in one reduction;
        // `sincosf_fan` is that, bit for bit, four rays at a time.
        crate::geom::sincos::sincosf_fan(&angle, &mut dy, &mut dx);
        let mut best = [max; N];
        if self.wall_index.is_some() || self.obstacle_index.is_some() {
            // Many segments: one indexed cast per ray (what `ray` computes, bit for bit).
            for k in 0..N {
                best[k] = self.free_length(origin, Vec2::new(dx[k], dy[k]), 0.0, max);
            }
            return best;
        }
        // Each wall and obstacle against only the rays that can meet its box (`lane_ranges`).
        let mut fan = |segs: &[Segment], b: &Aabb| {
            let ranges = lane_ranges::<N>(b, origin, heading).unwrap_or([(0, N), (0, 0)]);
            for seg in segs {
                for r in ranges.into_iter().filter(|r| r.0 < r.1) {
                    fan_segment(seg, origin, &dx, &dy, &mut best, r);
                }
            }
        };
        for seg in &self.walls {
            fan(
                std::slice::from_ref(seg),
                &Aabb::new(seg.a.min(seg.b), seg.a.max(seg.b)),
            );
        }
        for (b, edges) in &self.obstacle_edges {
            fan(edges, b);
        }
        best
    }

    /// Every corner of the scene: wall vertices and obstacle corners.
    pub fn vertices(&self) -> impl Iterator<Item = Vec2> + '_ {
        self.boundary
            .iter()
            .copied()
            .chain(self.obstacles.iter().flat_map(|o| o.corners()))
    }

    /// The heading with the longest free straight line from `p` (what T2F turns to), and
    /// that length. Exact rather than a 1-degree scan: along a single edge the hit distance
    /// grows away from the edge's normal, so the longest line points at a scene corner or
    /// grazes past one; we cast 0.01 degrees either side of each corner. With a
    /// buffer the corners are rounded, so a 1-degree scan is added to the candidates.
    pub fn furthest_free(&self, p: Vec2, buffer: f32) -> (f32, f32) {
        const GRAZE: f32 = 1.745e-4; // 0.01 degree
        let max = self.diagonal() * 2.0;
        if self.wall_index.is_some() || self.obstacle_index.is_some() {
            return self.furthest_free_indexed(p, buffer, max, GRAZE);
        }
        let mut best = (0.0f32, -1.0f32);
        let mut consider = |a: f32| {
            let len = self.free_length(p, dir(a), buffer, max);
            if len > best.1 {
                best = (a, len);
            }
        };
        for v in self.vertices() {
            let off = v - p;
            if off.length_squared() < 1e-12 {
                continue;
            }
            let a = angle_of(off);
            consider(a - GRAZE);
            consider(a + GRAZE);
        }
        if buffer > 0.0 {
            for k in 0..360 {
                consider((k as f32).to_radians());
            }
        }
        (crate::geom::math::wrap_angle(best.0), best.1.max(0.0))
    }

    /// `furthest_free` in a room with an index: the same candidate headings, each cast in
    /// the order of their angles so that each ray's hit hints the next (neighbours mostly
    /// hit the same wall or obstacle), then the first longest in the scan's order (`>`
    /// keeps the first of equal lengths), so the same heading and length bit for bit.
    fn furthest_free_indexed(&self, p: Vec2, buffer: f32, max: f32, graze: f32) -> (f32, f32) {
        let mut headings = Vec::new();
        for v in self.vertices() {
            let off = v - p;
            if off.length_squared() < 1e-12 {
                continue;
            }
            let a = angle_of(off);
            headings.extend([a - graze, a + graze]);
        }
        if buffer > 0.0 {
            headings.extend((0..360).map(|k| (k as f32).to_radians()));
        }
        let mut order: Vec<usize> = (0..headings.len()).collect();
        order.sort_unstable_by(|&i, &j| headings[i].total_cmp(&headings[j]));
        let mut lengths = vec![0.0f32; headings.len()];
        let mut hint = Hint::default();
        for i in order {
            lengths[i] = self
                .free_length_hinted(p, dir(headings[i]), buffer, max, &mut hint)
                .0;
        }
        let mut best = (0.0f32, -1.0f32);
        for (a, len) in headings.into_iter().zip(lengths) {
            if len > best.1 {
                best = (a, len);
            }
        }
        (crate::geom::math::wrap_angle(best.0), best.1.max(0.0))
    }

    /// A coarse check that the room leaves somewhere to walk: the largest clearance over a
    /// 64 x 64 grid of the bounding box.
    pub fn max_clearance_estimate(&self) -> f32 {
        let (lo, ext) = (self.bbox_min, self.extent());
        let mut best = 0.0f32;
        for i in 0..64 {
            for j in 0..64 {
                let p = lo + ext * Vec2::new((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0);
                best = best.max(self.clearance(p));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::PI;

    /// `libm::sincosf` is `dir`'s `cosf` and `sinf` bit for bit (the ray fan relies on it),
    /// over every heading the fan can ask for and a stride through all finite floats.
    #[test]
    fn sincosf_is_cosf_and_sinf() {
        let check = |x: f32| {
            let (s, c) = libm::sincosf(x);
            let d = dir(x);
            assert_eq!(
                (c.to_bits(), s.to_bits()),
                (d.x.to_bits(), d.y.to_bits()),
                "{x}"
            );
        };
        let mut x = -4.0 * PI;
        while x < 4.0 * PI {
            check(x);
            x = f32::from_bits(if x < 0.0 {
                x.to_bits() - 97
            } else {
                x.to_bits() + 97
            });
            if x.abs() < 1e-30 {
                x = 1e-30; // across zero; the stride covers tiny values below
            }
        }
        for b in (0..0x7f80_0000u32).step_by(4099) {
            check(f32::from_bits(b));
            check(-f32::from_bits(b));
        }
    }

    /// The fan of rays equals one `ray` call per ray bit for bit: rectangles, an L, a
    /// polygon with slanted walls, with and without obstacles, from random free points and at
    /// headings along the walls (where parry2d's parallel branch decides).
    /// The AVX2 pass of a segment against a fan gives `SegmentFan::toi`'s distances and its
    /// undecided (parallel) rays, lane for lane, bit for bit: random segments (some
    /// degenerate, some axis-aligned), origins, directions (some along the segment), bests
    /// and ranges.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_fan_pass_is_toi() {
        use rand::{RngExt, SeedableRng};
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(29);
        let v = |r: &mut rand_pcg::Pcg64Mcg| {
            Vec2::new(
                r.random::<f32>() * 20.0 - 10.0,
                r.random::<f32>() * 20.0 - 10.0,
            )
        };
        let (mut undecided, mut hits) = (0, 0);
        for i in 0..20_000 {
            let a = v(&mut rng);
            let b = match i % 5 {
                0 => a,                                                 // degenerate
                1 => Vec2::new(a.x, rng.random::<f32>() * 20.0 - 10.0), // axis-aligned
                _ => v(&mut rng),
            };
            let seg = Segment::new(a, b);
            let origin = v(&mut rng);
            let p = SegmentFan::new(&seg, origin);
            let (mut dx, mut dy) = ([0.0f32; 60], [0.0f32; 60]);
            for k in 0..60 {
                let d = match k % 7 {
                    0 => (b - a).normalize_or_zero(),
                    1 => Vec2::new(0.0, 1.0),
                    _ => crate::geom::math::dir(rng.random::<f32>() * 7.0),
                };
                (dx[k], dy[k]) = (d.x, d.y);
            }
            let best0: [f32; 60] = std::array::from_fn(|_| rng.random::<f32>() * 30.0);
            let lo = rng.random_range(0..60);
            let hi = rng.random_range(lo..=60);
            let mut best = best0;
            // SAFETY: the CPU has AVX2 (checked above); lo <= hi <= 60.
            let par = unsafe { fan_avx2::toi_lanes(&p, &dx, &dy, &mut best, lo, hi) };
            for k in 0..60 {
                if !(lo..hi).contains(&k) {
                    assert_eq!(best[k].to_bits(), best0[k].to_bits(), "lane {k} outside");
                    assert_eq!(par & (1 << k), 0);
                    continue;
                }
                let (t, parallel) = p.toi(Vec2::new(dx[k], dy[k]), best0[k]);
                assert_eq!(best[k].to_bits(), t.to_bits(), "{seg:?} {origin} lane {k}");
                assert_eq!(par & (1 << k) != 0, parallel, "{seg:?} {origin} lane {k}");
                undecided += parallel as usize;
                hits += (t != best0[k]) as usize;
            }
        }
        assert!(undecided > 1000 && hits > 10_000, "{undecided} {hits}");
    }

    #[test]
    fn ray_fan_is_ray_by_ray() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(11);
        let poly = RoomShape::Polygon(vec![
            Vec2::new(-6.0, -5.0),
            Vec2::new(7.3, -6.1),
            Vec2::new(5.0, 4.2),
            Vec2::new(0.3, 7.7),
            Vec2::new(-4.9, 3.3),
        ]);
        let shapes = [
            RoomShape::Rect {
                width: 15.0,
                depth: 15.0,
            },
            RoomShape::Rect {
                width: 8.0,
                depth: 4.5,
            },
            RoomShape::L { size: 15.0 },
            RoomShape::Cross { size: 12.0 },
            poly,
        ];
        let mut checked = 0;
        for shape in &shapes {
            let bare = Space::new(shape).unwrap();
            for count in [0, 1, 3, 6] {
                let layout = crate::sim::layout::RandomLayout {
                    count,
                    size: 1.5,
                    every: 0,
                };
                let space = layout.place(&bare, &[], &[], 0.0, &mut rng).unwrap();
                let (lo, hi) = space.bounds();
                for i in 0..400 {
                    let p = lo + (hi - lo) * Vec2::new(rng.random(), rng.random());
                    if space.clearance(p) < 0.01 {
                        continue;
                    }
                    // Also headings far from [-pi, pi] (a walk's heading is not wrapped),
                    // up to past the 1e4 rad where the fan stops bounding its lanes.
                    let heading = match i % 6 {
                        0 => 0.0,
                        1 => PI / 2.0 * (i % 7) as f32,
                        4 => (rng.random::<f32>() - 0.5) * 400.0,
                        5 => (rng.random::<f32>() - 0.5) * 2.4e4,
                        _ => rng.random::<f32>() * 2.0 * PI - PI,
                    };
                    let max = space.diagonal();
                    let fan = space.ray_fan::<60>(p, heading, max);
                    let step = 2.0 * PI / 60.0;
                    for (k, got) in fan.iter().enumerate() {
                        let want = space.ray(p, heading + step * k as f32, max);
                        assert_eq!(
                            got.to_bits(),
                            want.to_bits(),
                            "{shape:?} {count} {p} {heading} ray {k}"
                        );
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 5_000, "{checked}");
    }

    /// `presets::largest_room`'s space: 10,000 walls and 1,000 ten-corner pillars.
    fn largest() -> Space {
        let s = crate::scenario::presets::largest_room(Default::default());
        let corners = s.room.polygon.iter().map(|c| Vec2::new(c[0], c[1]));
        let mut space = Space::new(&RoomShape::Polygon(corners.collect())).unwrap();
        let fixed = crate::scenario::FixedObstacle::all(&s.obstacles.fixed, 1.0, "fixed");
        space.set_obstacles(fixed.unwrap()).unwrap();
        space
    }

    /// The scan `free_length` did before the index (walls, then each obstacle whose grown
    /// box the ray meets), the reference the indexed cast must equal bit for bit.
    fn scan_free_length(s: &Space, origin: Vec2, d: Vec2, buffer: f32, max: f32) -> f32 {
        let ray = Ray::new(origin, d);
        let mut best = max;
        let cast = |seg: &Segment, best: &mut f32| {
            let t = if buffer <= 0.0 {
                seg.cast_local_ray(&ray, *best, true)
            } else {
                Capsule::new(seg.a, seg.b, buffer).cast_local_ray(&ray, *best, true)
            };
            if let Some(t) = t {
                *best = t;
            }
        };
        s.walls.iter().for_each(|seg| cast(seg, &mut best));
        for (b, edges) in &s.obstacle_edges {
            let grown = Aabb::new(
                b.mins - Vec2::splat(buffer + EDGE_OVERLAP),
                b.maxs + Vec2::splat(buffer + EDGE_OVERLAP),
            );
            if grown.cast_local_ray(&ray, best, true).is_some() {
                edges.iter().for_each(|seg| cast(seg, &mut best));
            }
        }
        best
    }

    /// The scan `clearance` did before the index.
    fn scan_clearance(s: &Space, p: Vec2) -> f32 {
        let inside = parry2d::utils::point_in_poly2d(p, &s.boundary)
            && !s.obstacles.iter().any(|o| o.contains(p));
        if !inside {
            return 0.0;
        }
        let walls = s.walls.iter().map(|w| w.distance_to_local_point(p, true));
        let boxes = (0..s.obstacles.len()).map(|i| s.obstacle_distance(i, p));
        walls.chain(boxes).fold(f32::MAX, f32::min)
    }

    /// In the largest room the caps allow, the indexed queries give the scan's bits: ray
    /// casts (no buffer, a buffer; from free points, from on the walls' ring, at headings
    /// along walls and toward corners), the 60-ray fan, clearance, containment, the nearest
    /// surface, and obstacle fitting.
    #[test]
    fn index_is_the_scan_in_the_largest_room() {
        use rand::{RngExt, SeedableRng};
        let s = largest();
        assert!(s.wall_index.is_some() && s.obstacle_index.is_some());
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(29);
        let corners: Vec<Vec2> = s.vertices().collect();
        let (mut rays, mut points) = (0, 0);
        for i in 0..3000 {
            let p = match i % 3 {
                0 => Vec2::new(rng.random_range(-82.0..82.0), rng.random_range(-82.0..82.0)),
                // Near a corner (a wall's or a pillar's), where hits are nearly tied.
                _ => {
                    corners[rng.random_range(0..corners.len())]
                        + Vec2::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3))
                }
            };
            assert_eq!(
                s.inside_boundary(p),
                parry2d::utils::point_in_poly2d(p, &s.boundary),
                "{p}"
            );
            assert_eq!(
                s.clearance(p).to_bits(),
                scan_clearance(&s, p).to_bits(),
                "{p}"
            );
            points += 1;
            if !s.is_free(p) {
                continue;
            }
            let toward = corners[rng.random_range(0..corners.len())] - p;
            let headings = [
                rng.random_range(-PI..PI),
                angle_of(toward),
                angle_of(toward) + 1.745e-4,
                0.0,
                PI / 2.0,
            ];
            for a in headings {
                for buffer in [0.0, 0.2] {
                    let got = s.free_length(p, dir(a), buffer, 400.0);
                    let want = scan_free_length(&s, p, dir(a), buffer, 400.0);
                    assert_eq!(got.to_bits(), want.to_bits(), "{p} {a} {buffer}");
                    rays += 1;
                }
            }
            if i % 50 == 0 {
                let fan = s.ray_fan::<60>(p, 0.3, s.diagonal());
                for (k, f) in fan.iter().enumerate() {
                    let r = s.ray(p, 0.3 + 2.0 * PI / 60.0 * k as f32, s.diagonal());
                    assert_eq!(f.to_bits(), r.to_bits(), "{p} ray {k}");
                }
            }
        }
        assert!(rays > 5_000 && points == 3000, "{rays} {points}");
    }

    /// Random star-shaped rooms of 60 to 3,000 corners (long and short walls in every
    /// direction, deep occlusion) with 40 squares and 4 polygon obstacles: the indexed casts,
    /// clearance, containment and T2F's heading give the scans' bits.
    #[test]
    fn index_is_the_scan_in_random_rooms() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(2929);
        let mut checked = 0;
        for n in [60, 300, 3000] {
            let mut angles: Vec<f32> = (0..n).map(|_| rng.random_range(-PI..PI)).collect();
            angles.sort_by(f32::total_cmp);
            angles.dedup();
            let corners = angles
                .iter()
                .map(|&a| rng.random_range(20.0..80.0f32) * dir(a))
                .collect();
            let mut s = Space::new(&RoomShape::Polygon(corners)).unwrap();
            let mut obstacles: Vec<Obstacle> = (0..40)
                .map(|_| {
                    let c = Vec2::new(rng.random_range(-14.0..14.0), rng.random_range(-14.0..14.0));
                    Obstacle::square(c, rng.random_range(0.3..2.5))
                })
                .collect();
            for k in 0..4 {
                let c = Vec2::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0));
                let m = 3 + 40 * k;
                let pts = (0..m)
                    .map(|j| {
                        let r = if j % 2 == 0 { 1.5 } else { 0.6 };
                        c + r * dir(j as f32 * 2.0 * PI / m as f32)
                    })
                    .collect();
                obstacles.push(Obstacle::polygon(pts).unwrap());
            }
            s.set_obstacles(obstacles).unwrap();
            assert!(s.wall_index.is_some() && s.obstacle_index.is_some());
            for i in 0..400 {
                let p = Vec2::new(rng.random_range(-40.0..40.0), rng.random_range(-40.0..40.0));
                assert_eq!(
                    s.clearance(p).to_bits(),
                    scan_clearance(&s, p).to_bits(),
                    "{p}"
                );
                assert_eq!(
                    s.inside_boundary(p),
                    parry2d::utils::point_in_poly2d(p, &s.boundary),
                    "{p}"
                );
                if !s.is_free(p) {
                    continue;
                }
                for buffer in [0.0, 0.3] {
                    for _ in 0..6 {
                        let a = rng.random_range(-PI..PI);
                        let got = s.free_length(p, dir(a), buffer, 500.0);
                        let want = scan_free_length(&s, p, dir(a), buffer, 500.0);
                        assert_eq!(got.to_bits(), want.to_bits(), "{p} {a} {buffer}");
                    }
                    if i % 20 == 0 && s.clearance(p) > buffer + 0.01 {
                        // T2F's heading and length, against the scan's candidate loop.
                        let max = s.diagonal() * 2.0;
                        let mut best = (0.0f32, -1.0f32);
                        let mut consider = |a: f32| {
                            let len = scan_free_length(&s, p, dir(a), buffer, max);
                            if len > best.1 {
                                best = (a, len);
                            }
                        };
                        for v in s.vertices() {
                            if (v - p).length_squared() < 1e-12 {
                                continue;
                            }
                            let a = angle_of(v - p);
                            consider(a - 1.745e-4);
                            consider(a + 1.745e-4);
                        }
                        if buffer > 0.0 {
                            (0..360).for_each(|k| consider((k as f32).to_radians()));
                        }
                        let want = (crate::geom::math::wrap_angle(best.0), best.1.max(0.0));
                        let got = s.furthest_free(p, buffer);
                        assert_eq!(
                            (got.0.to_bits(), got.1.to_bits()),
                            (want.0.to_bits(), want.1.to_bits()),
                            "{p} {buffer}"
                        );
                    }
                }
                checked += 1;
            }
        }
        assert!(checked > 300, "{checked}");
    }

    /// Issue 29's regression test: in the largest room the caps allow, a ray cast, a
    /// clearance and containment visit a bounded number of segments, not all 20,000 (a scan
    /// visited every one; T2F's reset casts two rays per corner, so a scan made it quadratic).
    #[test]
    fn work_per_query_is_bounded_in_the_largest_room() {
        let s = largest();
        let mut worst = 0;
        for k in 0..720 {
            let a = k as f32 * PI / 360.0;
            for p in [Vec2::ZERO, Vec2::new(1.4, 0.3), Vec2::new(-60.0, 40.0)] {
                for buffer in [0.0, 0.2] {
                    worst = worst.max(s.free_length_counted(p, dir(a), buffer, 400.0).1);
                }
            }
        }
        println!("at most {worst} segments per ray");
        assert!(worst <= 400, "{worst} segments for one ray");
    }

    fn room15() -> Space {
        Space::new(&RoomShape::Rect {
            width: 15.0,
            depth: 15.0,
        })
        .unwrap()
    }

    #[test]
    fn rect_queries() {
        let s = room15();
        assert_eq!(s.centre(), Vec2::ZERO);
        assert!((s.clearance(Vec2::new(5.0, 0.0)) - 2.5).abs() < 1e-5);
        assert!((s.ray(Vec2::ZERO, 0.0, 100.0) - 7.5).abs() < 1e-5);
        assert!((s.ray(Vec2::ZERO, PI / 4.0, 100.0) - 7.5 * 2f32.sqrt()).abs() < 1e-4);
        assert!(!s.is_free(Vec2::new(8.0, 0.0)));
    }

    #[test]
    fn buffer_shortens_free_length() {
        let s = room15();
        let l = s.free_length(Vec2::ZERO, Vec2::X, 0.5, 100.0);
        assert!((l - 7.0).abs() < 1e-4, "{l}");
    }

    #[test]
    fn obstacle_blocks_ray_and_must_fit() {
        let mut s = room15();
        s.set_obstacles(vec![Obstacle::square(Vec2::new(3.0, 0.0), 2.0)])
            .unwrap();
        assert!((s.ray(Vec2::ZERO, 0.0, 100.0) - 2.0).abs() < 1e-5);
        assert!(!s.is_free(Vec2::new(3.0, 0.5)));
        let err = s
            .set_obstacles(vec![Obstacle::square(Vec2::new(7.0, 0.0), 2.0)])
            .unwrap_err();
        assert!(err.to_string().contains("obstacles[0]"), "{err}");
    }

    #[test]
    fn furthest_free_points_at_far_corner() {
        let s = room15();
        let (a, len) = s.furthest_free(Vec2::new(5.0, 5.0), 0.0);
        // From (5,5) the far corner (-7.5,-7.5) is at 225 degrees, 12.5*sqrt(2) away.
        assert!((len - 12.5 * 2f32.sqrt()).abs() < 1e-2, "{len}");
        assert!(
            (crate::geom::math::wrap_angle(a - 1.25 * PI)).abs() < 1e-3,
            "{a}"
        );
    }

    #[test]
    fn self_intersecting_polygon_is_rejected() {
        let bow = RoomShape::Polygon(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 4.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(0.0, 4.0),
        ]);
        let err = Space::new(&bow).unwrap_err().to_string();
        assert!(err.contains("self-intersecting"), "{err}");
    }

    /// A triangle (0,0)-(2,0)-(0,2) placed at (2, -1): a polygon obstacle as the rectangle's
    /// queries see it.
    fn triangle_room() -> Space {
        let mut s = room15();
        let t = Obstacle::polygon(vec![
            Vec2::new(2.0, -1.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(4.0, -1.0),
        ])
        .unwrap();
        s.set_obstacles(vec![t]).unwrap();
        s
    }

    #[test]
    fn polygon_obstacle_blocks_rays_and_counts_in_clearance() {
        let s = triangle_room();
        // Its vertical edge x = 2 (z in -1..1) blocks the ray along +x from the centre.
        assert!((s.ray(Vec2::ZERO, 0.0, 100.0) - 2.0).abs() < 1e-3);
        // Above the triangle's tip the ray along +x passes (the box alone would block it).
        let above = s.ray(Vec2::new(0.0, 1.5), 0.0, 100.0);
        assert!((above - 7.5).abs() < 1e-3, "{above}");
        // Clearance to the hypotenuse, not to the box: from (3.5, 0.5) the box is 0 away.
        let p = Vec2::new(3.5, 0.5);
        assert!(s.is_free(p));
        let want = (p.x + p.y - 3.0).abs() / 2f32.sqrt();
        assert!(
            (s.clearance(p) - want).abs() < 1e-4,
            "{} vs {want}",
            s.clearance(p)
        );
        assert!(!s.is_free(Vec2::new(2.5, -0.5)));
        // The fan equals ray by ray.
        let fan: [f32; 60] = s.ray_fan(Vec2::new(0.5, 0.2), 0.3, 20.0);
        for (k, f) in fan.iter().enumerate() {
            let r = s.ray(Vec2::new(0.5, 0.2), 0.3 + 2.0 * PI / 60.0 * k as f32, 20.0);
            assert_eq!(f.to_bits(), r.to_bits(), "ray {k}");
        }
    }

    /// A 0.2 mm thick bar obstacle across a 0.2 mm wall spike: every corner of the bar is in
    /// the room and no wall corner is in the bar, only their short edges (0.5 and 0.6 mm)
    /// cross, which parry2d's absolute 1e-6 tolerance took for parallel: the bar "fitted".
    #[test]
    fn short_edges_crossing_a_wall_do_not_fit() {
        let w = 1e-4;
        let room = RoomShape::Polygon(
            [
                (-5.0, -5.0),
                (-w, -5.0),
                (-w, -3e-4),
                (-w, 3e-4),
                (-w, 3.0),
                (w, 3.0),
                (w, 3e-4),
                (w, -3e-4),
                (w, -5.0),
                (5.0, -5.0),
                (5.0, 5.0),
                (-5.0, 5.0),
            ]
            .map(|(x, z)| Vec2::new(x, z))
            .to_vec(),
        );
        let s = Space::new(&room).unwrap();
        let bar = |dx: f32| {
            let xs = [-1.0, -2.5e-4, 2.5e-4, 1.0];
            let low = xs.map(|x| Vec2::new(x + dx, -1e-4));
            let high = xs.map(|x| Vec2::new(x + dx, 1e-4));
            let corners = low.into_iter().chain(high.into_iter().rev()).collect();
            Obstacle::polygon(corners).unwrap()
        };
        assert!(!s.obstacle_fits(&bar(0.0)));
        // Beside the spike it fits.
        assert!(s.obstacle_fits(&bar(-2.0)));
    }

    #[test]
    fn polygon_obstacles_are_checked() {
        let bow = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(
            Obstacle::polygon(bow)
                .unwrap_err()
                .contains("self-intersecting")
        );
        let two = vec![Vec2::ZERO, Vec2::X, Vec2::X];
        assert!(Obstacle::polygon(two).unwrap_err().contains("at least 3"));
        let flat = vec![Vec2::ZERO, Vec2::X, Vec2::new(2.0, 0.0)];
        assert!(Obstacle::polygon(flat).unwrap_err().contains("zero area"));
        let nan = vec![Vec2::ZERO, Vec2::X, Vec2::new(f32::NAN, 1.0)];
        assert!(Obstacle::polygon(nan).unwrap_err().contains("finite"));
        // Clockwise corners come out counter-clockwise, with their bounding box.
        let cw = Obstacle::polygon(vec![Vec2::ZERO, Vec2::Y, Vec2::ONE, Vec2::X]).unwrap();
        assert!(signed_area(cw.polygon.as_ref().unwrap()) > 0.0);
        assert_eq!((cw.centre, cw.half), (Vec2::splat(0.5), Vec2::splat(0.5)));
        // A sliver through the L's reflex corner: all corners inside, but edges cross walls.
        let s = Space::new(&RoomShape::L { size: 15.0 }).unwrap();
        let sliver = Obstacle::polygon(vec![
            Vec2::new(-1.0, 1.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(1.2, -0.8),
            Vec2::new(-0.8, 1.2),
        ])
        .unwrap();
        assert!(sliver.corners().iter().all(|c| s.inside_boundary(*c)));
        assert!(!s.obstacle_fits(&sliver));
        // An L-shaped counter in the room's corner, touching both walls, fits.
        let counter = Obstacle::polygon(vec![
            Vec2::new(-7.5, -7.5),
            Vec2::new(-4.5, -7.5),
            Vec2::new(-4.5, -6.9),
            Vec2::new(-6.9, -6.9),
            Vec2::new(-6.9, -4.5),
            Vec2::new(-7.5, -4.5),
        ])
        .unwrap();
        assert!(room15().obstacle_fits(&counter));
        assert_eq!(counter.triangles().len(), 4);
    }

    #[test]
    fn l_shape_centre_and_fit() {
        let s = Space::new(&RoomShape::L { size: 15.0 }).unwrap();
        assert!((s.centre() - Vec2::new(-1.25, -1.25)).length() < 1e-4);
        // Straddles the reflex corner at (0,0): corners inside but the corner pokes in.
        assert!(!s.obstacle_fits(&Obstacle::square(Vec2::new(0.5, 0.5), 2.0)));
        assert!(s.obstacle_fits(&Obstacle::square(Vec2::new(-3.0, -3.0), 2.0)));
    }
}
