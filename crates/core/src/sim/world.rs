//! Virtual worlds with walls: a layout (the same `Space` type as the tracked room: a polygon
//! boundary and rectangular obstacles), its navigation graph, the presets, and the walk inside
//! one. The paper's user walks an open plane (no layout); alignment methods (ARC, Vis-Poly)
//! need walls to align with.
//!
//! Targets in a layout come from the navigation graph: a grid roadmap of points at least
//! `MARGIN` from every virtual wall, joined to their 8 neighbours where the straight line
//! between them keeps that margin; a walk picks a random node of the start's component, routes
//! to it (Dijkstra over the roadmap) and shortens the route by line of sight, so every leg is a
//! straight line that never comes within `MARGIN` of a virtual wall. A grid roadmap (not a
//! visibility graph) because it is a few lines, deterministic and builds in milliseconds for
//! the presets; line-of-sight shortening removes its zig-zag.

use crate::error::Error;
use crate::geom::math::{angle_of, wrap_angle};
use crate::geom::space::Space;
use crate::sim::path::Leg;
use glam::Vec2;
use rand::RngExt;
use std::collections::{BinaryHeap, VecDeque};

/// Distance (m) a virtual walk keeps from virtual walls and obstacles.
pub const MARGIN: f32 = 0.4;
/// Grid spacing (m) of the roadmap.
pub const GRID: f32 = 0.5;
/// The most roadmap nodes a layout may have (a 100 x 100 m layout at 0.5 m).
pub const MAX_NODES: usize = 40_000;
/// The most segment tests building a roadmap may take (grid points x 5 queries x edges):
/// about half a second, so a layout file can never stall a run or the page.
pub const MAX_BUILD_WORK: u64 = 200_000_000;
/// Routes shorter than this (m) are drawn again, so the user walks somewhere.
const MIN_ROUTE: f32 = 2.0;

/// A virtual layout and its navigation graph (see the module comment).
#[derive(Clone, Debug)]
pub struct World {
    space: Space,
    nodes: Vec<Vec2>,
    /// Neighbours of each node with the edge length.
    edges: Vec<Vec<(u32, f32)>>,
    /// The node the walk starts at: the one nearest the layout's centre in the largest
    /// connected part of the graph.
    start: u32,
    /// The nodes reachable from `start`.
    reachable: Vec<u32>,
}

impl World {
    /// Builds the roadmap of a layout; an error naming `virtual` if no point of it is at least
    /// `MARGIN` from the walls, no route from the start can be `MIN_ROUTE` long, or the graph
    /// is too large.
    pub fn new(space: Space) -> Result<Self, Error> {
        let (lo, hi) = space.bounds();
        let nx = ((hi.x - lo.x) / GRID).floor() as usize + 1;
        let nz = ((hi.y - lo.y) / GRID).floor() as usize + 1;
        if nx.saturating_mul(nz) > MAX_NODES * 4 {
            return Err(Error::invalid(
                "virtual",
                format!(
                    "a layout of {:.0} x {:.0} m is too large for its {GRID} m roadmap (at most {MAX_NODES} nodes)",
                    hi.x - lo.x,
                    hi.y - lo.y
                ),
            ));
        }
        let edges_n = (space.boundary().len()
            + space
                .obstacles()
                .iter()
                .map(|o| o.corners().len())
                .sum::<usize>()) as u64;
        let work = (nx as u64)
            .saturating_mul(nz as u64)
            .saturating_mul(5)
            .saturating_mul(edges_n);
        if work > MAX_BUILD_WORK {
            return Err(Error::invalid(
                "virtual",
                format!(
                    "a {:.0} x {:.0} m layout with {} obstacles is too much for its {GRID} m roadmap (at most {MAX_BUILD_WORK} segment tests, this needs {work}): use fewer obstacles or a smaller layout",
                    hi.x - lo.x,
                    hi.y - lo.y,
                    space.obstacles().len()
                ),
            ));
        }
        // Centre the grid in the bounding box so symmetric layouts get symmetric graphs.
        let off = Vec2::new(
            ((hi.x - lo.x) - GRID * (nx - 1) as f32) / 2.0,
            ((hi.y - lo.y) - GRID * (nz - 1) as f32) / 2.0,
        );
        let mut index = vec![u32::MAX; nx * nz];
        let mut nodes = Vec::new();
        for j in 0..nz {
            for i in 0..nx {
                let p = lo + off + GRID * Vec2::new(i as f32, j as f32);
                if space.is_free(p) && space.clearance(p) >= MARGIN {
                    index[j * nx + i] = nodes.len() as u32;
                    nodes.push(p);
                }
            }
        }
        if nodes.len() > MAX_NODES {
            return Err(Error::invalid(
                "virtual",
                format!(
                    "the layout's roadmap has {} nodes, at most {MAX_NODES}",
                    nodes.len()
                ),
            ));
        }
        if nodes.is_empty() {
            return Err(Error::invalid(
                "virtual",
                format!("no point of the layout is {MARGIN} m from its walls and obstacles"),
            ));
        }
        let mut edges = vec![Vec::new(); nodes.len()];
        // Half the neighbourhood (the other half is the reverse edge).
        const NEIGHBOURS: [(isize, isize); 4] = [(1, 0), (0, 1), (1, 1), (-1, 1)];
        for j in 0..nz {
            for i in 0..nx {
                let a = index[j * nx + i];
                if a == u32::MAX {
                    continue;
                }
                for (di, dj) in NEIGHBOURS {
                    let (bi, bj) = (i as isize + di, j as isize + dj);
                    if bi < 0 || bj < 0 || bi as usize >= nx || bj as usize >= nz {
                        continue;
                    }
                    let b = index[bj as usize * nx + bi as usize];
                    if b == u32::MAX {
                        continue;
                    }
                    let (pa, pb) = (nodes[a as usize], nodes[b as usize]);
                    if clear(&space, pa, pb) {
                        let d = pa.distance(pb);
                        edges[a as usize].push((b, d));
                        edges[b as usize].push((a, d));
                    }
                }
            }
        }
        // The largest connected part, by breadth-first search from every unseen node.
        let mut comp = vec![u32::MAX; nodes.len()];
        let mut best: (usize, u32) = (0, 0);
        for s in 0..nodes.len() {
            if comp[s] != u32::MAX {
                continue;
            }
            let mut q = VecDeque::from([s as u32]);
            comp[s] = s as u32;
            let mut size = 0;
            while let Some(n) = q.pop_front() {
                size += 1;
                for &(m, _) in &edges[n as usize] {
                    if comp[m as usize] == u32::MAX {
                        comp[m as usize] = s as u32;
                        q.push_back(m);
                    }
                }
            }
            if size > best.0 {
                best = (size, s as u32);
            }
        }
        let reachable: Vec<u32> = (0..nodes.len() as u32)
            .filter(|&n| comp[n as usize] == best.1)
            .collect();
        let centre = space.centre();
        let start = *reachable
            .iter()
            .min_by(|&&a, &&b| {
                nodes[a as usize]
                    .distance_squared(centre)
                    .total_cmp(&nodes[b as usize].distance_squared(centre))
            })
            .expect("the largest part has a node");
        // A floor too small for a route is refused rather than walked back and forth on the
        // spot (a 1.5 m square layout "walked" 2 km inside the 0.5 m square of its roadmap).
        let from = nodes[start as usize];
        let reach = reachable
            .iter()
            .map(|&n| nodes[n as usize].distance(from))
            .fold(0.0, f32::max);
        if reach < MIN_ROUTE {
            return Err(Error::invalid(
                "virtual",
                format!(
                    "the layout's walkable floor (points {MARGIN} m from its walls and obstacles) reaches only {reach:.2} m from the start; a walk needs routes of {MIN_ROUTE} m"
                ),
            ));
        }
        Ok(World {
            space,
            nodes,
            edges,
            start,
            reachable,
        })
    }

    /// The layout.
    pub fn space(&self) -> &Space {
        &self.space
    }
    /// Where the walk starts (virtual position).
    pub fn start(&self) -> Vec2 {
        self.nodes[self.start as usize]
    }
    /// The roadmap's nodes.
    pub fn nodes(&self) -> &[Vec2] {
        &self.nodes
    }

    /// The nearest node reachable from the start with a clear line from `p`, else the
    /// nearest reachable node.
    fn node_near(&self, p: Vec2) -> u32 {
        let by_dist = |&&a: &&u32, &&b: &&u32| {
            self.nodes[a as usize]
                .distance_squared(p)
                .total_cmp(&self.nodes[b as usize].distance_squared(p))
        };
        let mut near: Vec<u32> = self.reachable.clone();
        near.sort_by(|a, b| by_dist(&a, &b));
        near.iter()
            .take(16)
            .copied()
            .find(|&n| clear(&self.space, p, self.nodes[n as usize]))
            .unwrap_or(near[0])
    }

    /// A route from `from` to a random reachable node at least `MIN_ROUTE` away, as
    /// waypoints after `from`, shortened by line of sight.
    pub fn route(&self, from: Vec2, rng: &mut impl rand::Rng) -> Vec<Vec2> {
        let a = self.node_near(from);
        for _ in 0..32 {
            // u32, not usize: the same draw on wasm32 and 64-bit targets.
            let goal = self.reachable[rng.random_range(0..self.reachable.len() as u32) as usize];
            if self.nodes[goal as usize].distance(from) < MIN_ROUTE {
                continue;
            }
            if let Some(nodes) = self.shortest(a, goal) {
                return self.shorten(from, &nodes);
            }
        }
        // No far goal drawn (a small or narrow floor): the farthest node will do.
        let goal = *self
            .reachable
            .iter()
            .max_by(|&&x, &&y| {
                self.nodes[x as usize]
                    .distance_squared(from)
                    .total_cmp(&self.nodes[y as usize].distance_squared(from))
            })
            .expect("non-empty");
        let nodes = self.shortest(a, goal).unwrap_or_else(|| vec![goal]);
        self.shorten(from, &nodes)
    }

    /// Dijkstra over the roadmap: the node sequence from `a` to `b` (both included).
    fn shortest(&self, a: u32, b: u32) -> Option<Vec<u32>> {
        #[derive(PartialEq)]
        struct Item(f32, u32);
        impl Eq for Item {}
        impl PartialOrd for Item {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for Item {
            // Smallest distance first; ties by node index, so routes are deterministic.
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
            }
        }
        let n = self.nodes.len();
        let mut dist = vec![f32::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = BinaryHeap::from([Item(0.0, a)]);
        dist[a as usize] = 0.0;
        while let Some(Item(d, u)) = heap.pop() {
            if u == b {
                break;
            }
            if d > dist[u as usize] {
                continue;
            }
            for &(v, w) in &self.edges[u as usize] {
                let nd = d + w;
                if nd < dist[v as usize] {
                    dist[v as usize] = nd;
                    prev[v as usize] = u;
                    heap.push(Item(nd, v));
                }
            }
        }
        if !dist[b as usize].is_finite() {
            return None;
        }
        let mut path = vec![b];
        while *path.last().expect("non-empty") != a {
            path.push(prev[*path.last().expect("non-empty") as usize]);
        }
        path.reverse();
        Some(path)
    }

    /// Line-of-sight shortening: from each point, jump to the farthest route node in view.
    fn shorten(&self, from: Vec2, route: &[u32]) -> Vec<Vec2> {
        let pts: Vec<Vec2> = route.iter().map(|&n| self.nodes[n as usize]).collect();
        let mut out = Vec::new();
        let mut here = from;
        let mut i = 0;
        while i < pts.len() {
            let mut j = pts.len() - 1;
            while j > i && !clear(&self.space, here, pts[j]) {
                j -= 1;
            }
            if pts[j].distance(here) > 1e-4 {
                out.push(pts[j]);
            }
            here = pts[j];
            i = j + 1;
        }
        out
    }
}

/// Whether the straight line from `a` to `b` keeps `MARGIN` from every wall and obstacle.
fn clear(space: &Space, a: Vec2, b: Vec2) -> bool {
    let d = b - a;
    let len = d.length();
    len < 1e-6 || space.free_length(a, d / len, MARGIN - 1e-3, len) >= len
}

/// The walk inside a layout: legs to the waypoints of routes drawn one after another.
#[derive(Clone, Debug)]
pub struct WorldWalk {
    world: std::sync::Arc<World>,
    queue: VecDeque<Vec2>,
}

impl WorldWalk {
    pub fn new(world: std::sync::Arc<World>) -> Self {
        WorldWalk {
            world,
            queue: VecDeque::new(),
        }
    }
    pub fn world(&self) -> &World {
        &self.world
    }
    /// The next leg from the user's virtual pose: the turn toward the next waypoint and its
    /// distance.
    pub fn next_leg(&mut self, pos: Vec2, heading: f32, rng: &mut impl rand::Rng) -> Leg {
        loop {
            if self.queue.is_empty() {
                self.queue.extend(self.world.route(pos, rng));
                if self.queue.is_empty() {
                    // No route at all (`World::new` refuses such layouts): stand still,
                    // turning around, rather than fail mid-walk.
                    return Leg {
                        turn: std::f32::consts::PI,
                        distance: 0.0,
                    };
                }
            }
            let w = self.queue.pop_front().expect("non-empty");
            let d = w - pos;
            if d.length() > 1e-4 {
                return Leg {
                    turn: wrap_angle(angle_of(d) - heading),
                    distance: d.length(),
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{Obstacle, RoomShape};
    use crate::scenario::presets::{preset, virtual_presets};
    use rand::SeedableRng;

    #[test]
    fn presets_build_fast_and_connect() {
        for name in virtual_presets() {
            let t = std::time::Instant::now();
            let Some(space) = preset(&name).unwrap() else {
                assert_eq!(name, "open");
                continue;
            };
            let w = World::new(space).unwrap();
            let secs = t.elapsed().as_secs_f64();
            // Most of the free floor is one connected part (the walk reaches every room).
            let share = w.reachable.len() as f64 / w.nodes.len() as f64;
            assert!(share > 0.95, "{name}: {share} of the nodes reachable");
            assert!(secs < 5.0, "{name} took {secs} s");
        }
    }

    #[test]
    fn routes_never_cross_a_wall() {
        for name in ["furnished", "offices", "maze"] {
            let w = World::new(preset(name).unwrap().unwrap()).unwrap();
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(7);
            let mut walk = WorldWalk::new(std::sync::Arc::new(w.clone()));
            let (mut p, mut h) = (w.start(), 0.0f32);
            let mut far = 0.0f32;
            for _ in 0..300 {
                let leg = walk.next_leg(p, h, &mut rng);
                h = wrap_angle(h + leg.turn);
                let q = p + leg.distance * crate::geom::math::dir(h);
                assert!(
                    clear(w.space(), p, q) || leg.distance < 1e-3,
                    "{name}: leg {p} -> {q} crosses a wall"
                );
                assert!(w.space().is_free(q), "{name}: {q} in a wall");
                far = far.max(q.distance(w.start()));
                p = q;
            }
            // The walk goes places (more than half the layout's half-diagonal).
            assert!(far > w.space().diagonal() / 4.0, "{name}: only {far} m");
        }
    }

    #[test]
    fn a_wall_splits_the_graph_and_routes_go_round_it() {
        // 10 x 10 m with a wall across x = 0 except a 2 m gap at the top: from (-3, -3) to
        // (3, -3) the route must pass the gap (z > 2), so it is longer than the 6 m line.
        let mut s = Space::new(&RoomShape::Rect {
            width: 10.0,
            depth: 10.0,
        })
        .unwrap();
        s.set_obstacles(vec![Obstacle::rect(
            Vec2::new(0.0, -1.0),
            Vec2::new(0.1, 3.99),
        )])
        .unwrap();
        let w = World::new(s).unwrap();
        let a = w.node_near(Vec2::new(-3.0, -3.0));
        let b = w.node_near(Vec2::new(3.0, -3.0));
        let route = w.shortest(a, b).unwrap();
        let pts = w.shorten(w.nodes[a as usize], &route);
        let top = pts.iter().map(|p| p.y).fold(f32::MIN, f32::max);
        assert!(top > 2.9, "route stays below the gap: {pts:?}");
        let len: f32 = std::iter::once(w.nodes[a as usize])
            .chain(pts.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|p| p[0].distance(p[1]))
            .sum();
        // Two straight lines via the gap's corner near (0, 3.4): about 2 x 7.0 m.
        assert!(len > 12.0 && len < 16.0, "{len}");
    }

    #[test]
    fn unknown_and_impossible_layouts_are_refused() {
        assert!(
            preset("castle")
                .unwrap_err()
                .to_string()
                .contains("virtual")
        );
        let tiny = Space::new(&RoomShape::Rect {
            width: 0.5,
            depth: 0.5,
        })
        .unwrap();
        assert!(
            World::new(tiny)
                .unwrap_err()
                .to_string()
                .contains("virtual")
        );
    }

    /// A 1.5 m square layout leaves a 0.5 m square of roadmap (four nodes 0.4 m from the
    /// walls): it was walked, 2 km back and forth inside it. Refused, naming `virtual`; a
    /// 4 m square, whose routes can reach 2 m, still walks.
    #[test]
    fn a_layout_too_small_for_a_route_is_refused() {
        use crate::scenario::{RoomSpec, Scenario, VirtualLayoutSpec, VirtualSpec};
        let layout = |side: f32| Scenario {
            virtual_world: VirtualSpec::Layout(VirtualLayoutSpec {
                room: RoomSpec {
                    width: side,
                    depth: side,
                    ..RoomSpec::default()
                },
                obstacles: Vec::new(),
            }),
            steps: 20_000,
            ..Scenario::default()
        };
        let reg = crate::Registry::builtin();
        for side in [1.0, 1.5, 2.5, 3.0] {
            let e = reg.journey(&layout(side)).err().map(|e| e.to_string());
            let e = e.unwrap_or_else(|| panic!("a {side} m layout walks"));
            assert!(
                e.starts_with("virtual: ") && e.contains("2 m"),
                "{side}: {e}"
            );
        }
        let mut j = reg.journey(&layout(4.0)).unwrap();
        j.run_to_stop(&mut ()).unwrap();
        assert!(j.summary().virtual_m > 1000.0);
    }

    /// Records the virtual positions of a journey, one per step.
    #[derive(Default)]
    struct VirtualTrail(Vec<Vec2>);
    impl crate::Observer for VirtualTrail {
        fn on_step(&mut self, e: &crate::StepEvent) {
            self.0.push(e.user.virt_pos);
        }
    }

    #[test]
    fn the_virtual_walk_never_crosses_a_virtual_wall() {
        use crate::scenario::{Scenario, VirtualSpec};
        for name in ["furnished", "offices", "maze"] {
            let sc = Scenario {
                virtual_world: VirtualSpec::Preset(name.into()),
                steps: 20_000,
                ..Scenario::default()
            };
            let mut j = crate::Registry::builtin().journey(&sc).unwrap();
            let w = j.sim.world().unwrap().clone();
            let mut trail = VirtualTrail::default();
            j.run_to_stop(&mut trail).unwrap();
            let mut prev = w.start();
            for (k, &p) in trail.0.iter().enumerate() {
                // A step moves along one leg (a corner is reached exactly), so the segment
                // between consecutive positions lies on a leg.
                assert!(
                    clear(w.space(), prev, p),
                    "{name}: step {k} from {prev} to {p} passes a virtual wall"
                );
                prev = p;
            }
            assert!(j.summary().resets > 0, "{name}: no resets in 2 km");
        }
    }

    #[test]
    fn a_layout_refuses_the_open_plane_paths() {
        use crate::scenario::{Scenario, VirtualSpec};
        let sc = Scenario {
            virtual_world: VirtualSpec::Preset("maze".into()),
            path: "office".into(),
            ..Scenario::default()
        };
        let e = crate::Registry::builtin()
            .sim(&sc)
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with("path:"), "{e}");
    }

    /// Scales every turn by 1.24 and counts the ticks it is asked.
    struct Dilate(u32);
    impl crate::Redirector for Dilate {
        fn rotation_gain(&mut self, _: &crate::Context) -> Result<f32, Error> {
            self.0 += 1;
            Ok(1.24)
        }
    }

    #[test]
    fn timed_turns_take_their_time_and_apply_the_rotation_gain() {
        use crate::scenario::Scenario;
        // The office path turns 90 degrees at every leg; at 90 deg/s with g_R = 1.24 the
        // physical turn is 90 / 1.24 = 72.58 deg, taking 0.806 s: 8 full ticks of 9 degrees
        // and a part tick (9 ticks asked).
        let sc = Scenario {
            path: "office".into(),
            turn_speed: Some(90.0),
            steps: 2,
            ..Scenario::default()
        };
        let reg = crate::Registry::builtin();
        let mut sim = reg.sim(&sc).unwrap();
        let h0 = sim.user().phys_heading;
        let v0 = sim.user().virt_heading;
        let mut r = Dilate(0);
        let mut injected = 0.0;
        struct Inj<'a>(&'a mut f32);
        impl crate::Observer for Inj<'_> {
            fn on_step(&mut self, e: &crate::StepEvent) {
                *self.0 += e.rotation_injected;
            }
        }
        sim.step(&mut r, &mut Inj(&mut injected)).unwrap();
        let dv = wrap_angle(sim.user().virt_heading - v0).abs();
        let dp = wrap_angle(sim.user().phys_heading - h0).abs();
        assert!((dv.to_degrees() - 90.0).abs() < 1e-3, "virtual turn {dv}");
        assert!(
            (dp.to_degrees() - 90.0 / 1.24).abs() < 1e-2,
            "physical turn {dp}"
        );
        assert_eq!(r.0, 9);
        let want_t = 0.1 + (90.0 / 1.24) / 90.0;
        assert!(
            (sim.time_s() - want_t).abs() < 1e-4,
            "{} vs {want_t}",
            sim.time_s()
        );
        assert!((injected.to_degrees() - (90.0 - 90.0 / 1.24)).abs() < 1e-2);
        // Instant turns (the paper) ask once and take no time.
        let sc = Scenario {
            turn_speed: None,
            ..sc
        };
        let mut sim = reg.sim(&sc).unwrap();
        let mut r = Dilate(0);
        sim.step(&mut r, &mut ()).unwrap();
        assert_eq!(r.0, 1);
        assert!((sim.time_s() - 0.1).abs() < 1e-9);
    }
}
