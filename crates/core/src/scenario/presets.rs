//! The presets a scenario names: rooms (`square`, `L`, `user-study`, `WxH`: the CLI's `--room`
//! and the page's menu) and virtual layouts (`virtual = "maze"`), plain data and geometry.

use crate::error::Error;
use crate::geom::{Obstacle, RoomShape, Space};
use crate::scenario::{FixedObstacle, ObstacleSpec, RoomKind, RoomSpec, Scenario};
use glam::Vec2;
use serde::{Deserialize, Serialize};

impl Scenario {
    /// The paper's user-study room: 8 x 8 m, two fixed 1.5 m off-limit squares, a 0.5 m
    /// reset buffer, walks of 100 m. The paper does not give the squares' places; we put them
    /// on a diagonal, 2 m from the centre each way.
    pub fn user_study() -> Self {
        let sq = |x, z| FixedObstacle::square(x, z, 1.5);
        Scenario {
            room: RoomSpec {
                width: 8.0,
                depth: 8.0,
                ..RoomSpec::default()
            },
            obstacles: ObstacleSpec {
                fixed: vec![sq(-2.0, 2.0), sq(2.0, -2.0)],
                ..ObstacleSpec::default()
            },
            reset_buffer: 0.5,
            steps: 1000,
            ..Scenario::default()
        }
    }

    /// The room presets `set_room` takes besides `WxH`.
    pub const ROOM_PRESETS: &'static str = "WxH (e.g. 15x15), square, L, T, cross, user-study";

    /// Sets the room from a preset name or `WxH` (the CLI's `--room`, the page's room menu).
    /// `user-study` also sets its obstacles, reset buffer and walk length.
    pub fn set_room(&mut self, name: &str) -> Result<(), Error> {
        match name {
            "square" => self.room = RoomSpec::default(),
            "L" => self.room.shape = RoomKind::L,
            "T" => self.room.shape = RoomKind::T,
            "cross" => self.room.shape = RoomKind::Cross,
            "user-study" => {
                let u = Scenario::user_study();
                self.room = u.room;
                self.obstacles = u.obstacles;
                self.reset_buffer = u.reset_buffer;
                self.steps = u.steps;
                self.distance_km = None;
            }
            _ => {
                let bad = || {
                    Error::invalid(
                        "room",
                        format!("unknown room '{name}' (allowed: {})", Self::ROOM_PRESETS),
                    )
                };
                let dims: Vec<&str> = name.split(['x', 'X']).collect();
                let [w, d] = dims.as_slice() else {
                    return Err(bad());
                };
                let (Ok(w), Ok(d)) = (w.parse::<f32>(), d.parse::<f32>()) else {
                    return Err(bad());
                };
                self.room = RoomSpec {
                    width: w,
                    depth: d,
                    ..RoomSpec::default()
                };
            }
        }
        Ok(())
    }

    /// The room preset this scenario's room is, if any: `user-study` when its room, fixed
    /// obstacles and buffer are the user study's (how the page names a room read from a link).
    pub fn room_preset(&self) -> Option<&'static str> {
        let u = Scenario::user_study();
        if self.room == u.room
            && self.obstacles.fixed == u.obstacles.fixed
            && self.reset_buffer == u.reset_buffer
        {
            return Some("user-study");
        }
        match self.room.shape {
            RoomKind::Rect if self.room.width == self.room.depth => Some("square"),
            RoomKind::L => Some("L"),
            RoomKind::T => Some("T"),
            RoomKind::Cross => Some("cross"),
            _ => None,
        }
    }
}

/// The virtual layout presets (`virtual = "NAME"`); their serde names are the one table of
/// the names (`VIRTUAL_PRESETS`, the CLI's list, the page's menu).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VirtualPreset {
    /// The paper's open plane: no walls.
    Open,
    /// A 20 x 20 m hall with furniture.
    Furnished,
    /// Corridors and rooms on a 30 x 20 m floor.
    Offices,
    /// A 20 x 20 m maze of 4 m cells.
    Maze,
}

impl VirtualPreset {
    /// Every preset, in the order the menus list them.
    pub const ALL: [VirtualPreset; 4] = [
        VirtualPreset::Open,
        VirtualPreset::Furnished,
        VirtualPreset::Offices,
        VirtualPreset::Maze,
    ];
    /// The name files write.
    pub fn name(self) -> String {
        crate::scenario::serde_name(&self)
    }
    /// The preset of that name.
    pub fn from_name(name: &str) -> Option<Self> {
        crate::scenario::from_serde_name(name)
    }
}

/// The largest room the input caps allow (issue 29's worst case): `star_room` with
/// `MAX_VERTICES` (10,000) wall corners and `MAX_FIXED_OBSTACLES` (1,000) pillars of ten
/// corners (10,000 polygon corners, the cap on them too). For the work tests and
/// `examples/worst_room.rs`.
pub fn largest_room(controller: crate::scenario::ControllerSpec) -> Scenario {
    use crate::geom::space::MAX_VERTICES;
    use crate::scenario::MAX_FIXED_OBSTACLES;
    star_room(MAX_VERTICES, MAX_FIXED_OBSTACLES, controller)
}

/// A star of `corners` corners (even), 80 m and 79.5 m from the centre by turns, so that
/// every corner is seen from the middle, with `pillars` (at most 1,024) ten-corner pillars
/// of 0.4 m radius on a 3 m grid; the user starts in the middle, between four pillars.
pub fn star_room(
    corners: usize,
    pillars: usize,
    controller: crate::scenario::ControllerSpec,
) -> Scenario {
    use std::f32::consts::TAU;
    let polygon = (0..corners)
        .map(|k| {
            let a = TAU * k as f32 / corners as f32;
            let r = if k % 2 == 0 { 80.0 } else { 79.5 };
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    let fixed = (0..pillars.min(1024))
        .map(|i| {
            let (x, z) = (
                3.0 * ((i % 32) as f32 - 15.5),
                3.0 * ((i / 32) as f32 - 15.5),
            );
            let pillar = (0..10)
                .map(|k| {
                    let a = TAU * k as f32 / 10.0;
                    [0.4 * a.cos(), 0.4 * a.sin()]
                })
                .collect();
            // A polygon's corners are relative to its (x, z).
            FixedObstacle {
                polygon: Some(pillar),
                size: None,
                ..FixedObstacle::square(x, z, 0.8)
            }
        })
        .collect();
    Scenario {
        room: RoomSpec {
            shape: RoomKind::Polygon,
            polygon,
            ..RoomSpec::default()
        },
        obstacles: ObstacleSpec {
            fixed,
            ..ObstacleSpec::default()
        },
        controller,
        ..Scenario::default()
    }
}

/// The names of the layout presets, "open" being the paper's plane.
pub fn virtual_presets() -> Vec<String> {
    VirtualPreset::ALL.map(VirtualPreset::name).to_vec()
}

/// A virtual layout by preset name; `None` for the open plane.
pub fn preset(name: &str) -> Result<Option<Space>, Error> {
    let Some(kind) = VirtualPreset::from_name(name) else {
        return Err(Error::invalid(
            "virtual",
            format!(
                "unknown layout '{name}' (allowed: {}, or a table with room and obstacles)",
                virtual_presets().join(", ")
            ),
        ));
    };
    let rect = |x: f32, z: f32, w: f32, d: f32| {
        Obstacle::rect(Vec2::new(x, z), Vec2::new(w / 2.0, d / 2.0))
    };
    let room = |w: f32, d: f32| Space::new(&RoomShape::Rect { width: w, depth: d });
    let (mut space, obstacles) = match kind {
        VirtualPreset::Open => return Ok(None),
        // A 20 x 20 m hall with furniture: tables, shelves along walls, a sofa, pillars.
        VirtualPreset::Furnished => (
            room(20.0, 20.0)?,
            vec![
                rect(-5.0, 5.0, 3.0, 1.5),
                rect(5.0, 5.0, 3.0, 1.5),
                rect(-5.0, -5.0, 1.5, 3.0),
                rect(5.0, -4.0, 4.0, 1.0),
                rect(0.0, 0.0, 1.0, 1.0),
                rect(-9.0, 0.0, 1.0, 6.0),
                rect(9.0, 2.0, 1.0, 5.0),
                rect(0.0, 9.0, 6.0, 1.0),
                rect(2.0, -8.0, 2.0, 2.0),
                rect(-2.5, -1.0, 0.6, 0.6),
            ],
        ),
        // Corridors and rooms: a 30 x 20 m floor, a 3 m corridor along x at z in [-1.5, 1.5]
        // and a cross corridor at x in [-1.5, 1.5]; rooms off them through 1.5 m doors.
        VirtualPreset::Offices => {
            let t = 0.2; // wall thickness
            let mut w = Vec::new();
            // Corridor walls along x (z = +-1.5), with doors at x = -10, -5, 5, 10 (1.5 m).
            for z in [-1.5 - t / 2.0, 1.5 + t / 2.0] {
                let xs = [-14.99, -10.75, -9.25, -5.75, -4.25, -1.5];
                let mut k = 0;
                while k + 1 < xs.len() {
                    let (a, b) = (xs[k], xs[k + 1]);
                    w.push(rect((a + b) / 2.0, z, b - a, t));
                    w.push(rect(-(a + b) / 2.0, z, b - a, t));
                    k += 2;
                }
            }
            // Cross corridor walls along z (x = +-1.5), doors at z = +-6.
            for x in [-1.5 - t / 2.0, 1.5 + t / 2.0] {
                let zs = [1.5 + t, 5.25, 6.75, 9.99];
                let mut k = 0;
                while k + 1 < zs.len() {
                    let (a, b) = (zs[k], zs[k + 1]);
                    w.push(rect(x, (a + b) / 2.0, t, b - a));
                    w.push(rect(x, -(a + b) / 2.0, t, b - a));
                    k += 2;
                }
            }
            // Walls between rooms (x = +-7.5), from the corridor to the outer wall.
            for x in [-7.5, 7.5] {
                w.push(rect(x, 5.75 + t / 2.0, t, 8.49 - t));
                w.push(rect(x, -5.75 - t / 2.0, t, 8.49 - t));
            }
            (room(30.0, 20.0)?, w)
        }
        // A 20 x 20 m maze of 4 m cells (5 x 5), walls 0.2 m thick: a perfect maze (every
        // cell reachable, one way between any two) carved by a depth-first search whose
        // choices come from a fixed xorshift sequence, so the preset never changes.
        VirtualPreset::Maze => {
            const N: usize = 5;
            let (t, c, o) = (0.2, 4.0, -10.0);
            // open[cell][k]: the wall toward neighbour k (0 east, 1 north, 2 west, 3 south).
            let mut open = [[false; 4]; N * N];
            let mut seen = [false; N * N];
            let mut stack = vec![0usize];
            seen[0] = true;
            let mut x: u32 = 0x2545_f491;
            while let Some(&cell) = stack.last() {
                let (i, j) = (cell % N, cell / N);
                let next: Vec<(usize, usize)> = [(1i32, 0i32), (0, 1), (-1, 0), (0, -1)]
                    .iter()
                    .enumerate()
                    .filter_map(|(k, &(di, dj))| {
                        let (ni, nj) = (i as i32 + di, j as i32 + dj);
                        (ni >= 0 && nj >= 0 && (ni as usize) < N && (nj as usize) < N)
                            .then(|| (k, nj as usize * N + ni as usize))
                    })
                    .filter(|&(_, n)| !seen[n])
                    .collect();
                if next.is_empty() {
                    stack.pop();
                    continue;
                }
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                let (k, n) = next[x as usize % next.len()];
                open[cell][k] = true;
                open[n][(k + 2) % 4] = true;
                seen[n] = true;
                stack.push(n);
            }
            let clip = |v: f32| v.clamp(o + 0.01, -o - 0.01);
            let mut w = Vec::new();
            for j in 0..N {
                for i in 0..N {
                    let cell = j * N + i;
                    let (x0, z0) = (o + c * i as f32, o + c * j as f32);
                    if i + 1 < N && !open[cell][0] {
                        let (a, b) = (clip(z0 - t / 2.0), clip(z0 + c + t / 2.0));
                        w.push(rect(x0 + c, (a + b) / 2.0, t, b - a));
                    }
                    if j + 1 < N && !open[cell][1] {
                        let (a, b) = (clip(x0 - t / 2.0), clip(x0 + c + t / 2.0));
                        w.push(rect((a + b) / 2.0, z0 + c, b - a, t));
                    }
                }
            }
            (room(20.0, 20.0)?, w)
        }
    };
    space.set_obstacles(obstacles)?;
    Ok(Some(space))
}
