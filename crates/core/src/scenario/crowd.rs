//! Several users, separate rooms and moving obstacles (issue 25), as scenario data: `[[users]]`
//! (where each starts), `[crowd]` (how many, how they are placed, when two users reset),
//! `[[spaces]]` (more physical rooms: OpenRDW2's separate spaces) and `[[obstacles.moving]]`.
//! `Scenario::crowd` checks them and builds what the crowd simulation walks.

use super::{FixedObstacle, ObstacleSpec, RoomSpec, Scenario};
use crate::error::Error;
use crate::geom::math::dir;
use crate::geom::space::{Obstacle, SURFACE_EPS, Space};
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// The most users a scenario may hold (issue 25: 1-8).
pub const MAX_USERS: usize = 8;
/// The most moving obstacles.
pub const MAX_MOVING: usize = 16;
/// The most waypoints of one moving obstacle's path.
pub const MAX_WAYPOINTS: usize = 256;
/// The most extra physical rooms (`[[spaces]]`).
pub const MAX_SPACES: usize = 7;
/// The fastest a moving obstacle may go, m/s.
pub const MAX_MOVING_SPEED: f32 = 5.0;
/// Corners of the polygon a circular moving obstacle is drawn as (the geometry holds
/// rectangles and polygons; the 16-gon circumscribes the circle, so it covers it).
pub const CIRCLE_CORNERS: usize = 16;

/// Where one user starts: `[[users]]` with x, z, heading (degrees counter-clockwise from +x)
/// and the room it walks in (`space`, 0 the scenario's `[room]`, k the k-th `[[spaces]]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UserStart {
    pub x: f32,
    pub z: f32,
    #[serde(default = "north")]
    pub heading: f32,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub space: usize,
}

fn north() -> f32 {
    90.0
}
fn is_zero(v: &usize) -> bool {
    *v == 0
}

/// When two users in one room reset each other.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UserRule {
    /// OpenRDW (`Resetter.IfCollideWithPoint`): a user resets when another user's centre is
    /// within `user_buffer` and less than 89 degrees off its heading; only the user walking
    /// toward the other resets, both if both do.
    #[default]
    Openrdw,
    /// pasumi (`src/user.cpp`, `handle_collisions`): within 0.70 m and facing each other
    /// (headings more than 90 degrees apart): both reset. pasumi then waits out its reset
    /// timer; here the other must also be ahead of the user, or a pair walking apart after
    /// their resets would reset again.
    Pasumi,
    /// OSP (Jeon et al. 2022, `Resetter.NeedUserReset`): bodies of radius 0.5 m touch
    /// (centres within 1 m); walking the same way only the one behind resets, else both
    /// (again only a user the other is ahead of).
    Osp,
}

/// How users start when no `[[users]]` gives their places.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Placement {
    /// Evenly on a circle of half the room's inradius (the clearance of its centre from the
    /// walls), facing the centre; user 0 south of it.
    #[default]
    Circle,
    /// OpenRDW's: the corners of the room's bounding box moved 2 m in from both walls, facing
    /// the centre (at most 4 users).
    Corners,
}

/// The `[crowd]` table: how many users and how they meet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrowdSpec {
    /// Users when no `[[users]]` lists them (1-8; the CLI's `--users N`).
    pub count: usize,
    pub placement: Placement,
    pub rule: UserRule,
    /// OpenRDW's rule's distance between users' centres, metres (walls keep `reset_buffer`).
    pub user_buffer: f32,
}

impl Default for CrowdSpec {
    fn default() -> Self {
        CrowdSpec {
            count: 1,
            placement: Placement::Circle,
            rule: UserRule::Openrdw,
            user_buffer: 0.5,
        }
    }
}

impl CrowdSpec {
    pub fn is_default(&self) -> bool {
        *self == CrowdSpec::default()
    }
}

/// One more physical room (`[[spaces]]`): its outline and fixed obstacles, in its own frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpaceSpec {
    pub room: RoomSpec,
    pub obstacles: Vec<FixedObstacle>,
}

/// What a moving obstacle does at the end of its path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AtEnd {
    /// Walks the path back, and forth again.
    #[default]
    Reverse,
    /// Stays at the last waypoint.
    Stop,
}

/// A moving obstacle (`[[obstacles.moving]]`): a circle of `radius` or a polygon (corners
/// relative to its position) moving along `path` at `speed` m/s, from its first waypoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MovingSpec {
    /// Waypoints [x, z], at least two.
    pub path: Vec<[f32; 2]>,
    /// m/s; pasumi's `dynamic_path1.txt` moves about 0.28.
    #[serde(default = "pasumi_speed")]
    pub speed: f32,
    /// A circle's radius, metres (when no `polygon`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f32; 2]>>,
    #[serde(default)]
    pub at_end: AtEnd,
    /// The room it moves in (0: `[room]`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub space: usize,
}

fn pasumi_speed() -> f32 {
    0.28
}

impl MovingSpec {
    /// Its outline relative to its position: the polygon, or the circle's 16-gon.
    pub fn outline(&self) -> Vec<Vec2> {
        match &self.polygon {
            Some(p) => p.iter().map(|c| Vec2::new(c[0], c[1])).collect(),
            None => {
                let r = self.radius.unwrap_or(0.3);
                let n = CIRCLE_CORNERS as f32;
                // Circumscribed: the edges' midpoints lie on the circle.
                let rc = r / libm::cosf(std::f32::consts::PI / n);
                (0..CIRCLE_CORNERS)
                    .map(|k| rc * dir(std::f32::consts::TAU * k as f32 / n))
                    .collect()
            }
        }
    }
    /// The obstacle at position `p`.
    pub fn at(&self, p: Vec2) -> Result<Obstacle, Error> {
        Obstacle::polygon(self.outline().into_iter().map(|c| c + p).collect())
            .map_err(|m| Error::invalid("obstacles.moving", m))
    }
}

/// What the crowd checks built: each room, each user's room and start, the moving obstacles.
#[derive(Clone, Debug)]
pub struct CrowdLayout {
    /// Room 0 is the scenario's `[room]` with its fixed obstacles; then `[[spaces]]`.
    pub spaces: Vec<Space>,
    /// Each user's room, position and heading (radians).
    pub users: Vec<(usize, Vec2, f32)>,
    pub moving: Vec<MovingSpec>,
}

impl CrowdLayout {
    /// Whether the users walk separate rooms (OpenRDW2): then they never meet, and resets
    /// are synchronised.
    pub fn separate(&self) -> bool {
        self.spaces.len() > 1
    }
}

impl Scenario {
    /// Whether this scenario needs the crowd simulation: more than one user, another room, or
    /// moving obstacles. Otherwise it is the one-user simulation of the paper.
    pub fn is_crowd(&self) -> bool {
        self.users.len() > 1
            || self.crowd.count > 1
            || !self.spaces.is_empty()
            || !self.obstacles.moving.is_empty()
    }

    /// The users' count: `[[users]]`'s, else `crowd.count` (one per room with `[[spaces]]`).
    pub fn user_count(&self) -> usize {
        if !self.users.is_empty() {
            self.users.len()
        } else if !self.spaces.is_empty() && self.crowd.count <= 1 {
            self.spaces.len() + 1
        } else {
            self.crowd.count
        }
    }

    /// Checks the crowd's fields against the built room 0 and builds the rest; the first
    /// problem names its field (`users[2]`, `crowd.count`, `spaces[0].room`,
    /// `obstacles.moving[1]`).
    pub fn crowd(&self, room0: &Space) -> Result<CrowdLayout, Error> {
        let n = self.user_count();
        if !(1..=MAX_USERS).contains(&n) {
            let field = if self.users.is_empty() {
                "crowd.count"
            } else {
                "users"
            };
            return Err(Error::invalid(
                field,
                format!("{n} users: 1 to {MAX_USERS}"),
            ));
        }
        let b = self.crowd.user_buffer;
        if !(b.is_finite() && (0.0..=5.0).contains(&b)) {
            return Err(Error::invalid(
                "crowd.user_buffer",
                format!("must be in [0, 5] metres, got {b}"),
            ));
        }
        if self.spaces.len() > MAX_SPACES {
            return Err(Error::invalid(
                "spaces",
                format!("{} extra rooms, at most {MAX_SPACES}", self.spaces.len()),
            ));
        }
        if self.is_crowd() && self.obstacles.random > 0 {
            return Err(Error::invalid(
                "obstacles.random",
                "random obstacles are placed for one user alone; with several users, rooms or moving obstacles give fixed ones",
            ));
        }
        let mut spaces = vec![room0.clone()];
        for (k, sp) in self.spaces.iter().enumerate() {
            let one = Scenario {
                room: sp.room.clone(),
                obstacles: ObstacleSpec {
                    fixed: sp.obstacles.clone(),
                    ..ObstacleSpec::default()
                },
                ..Scenario::default()
            };
            let one = Scenario {
                reset_buffer: self.reset_buffer,
                ..one
            };
            let space = one.space().map_err(|e| match e {
                Error::Invalid { field, message } => Error::invalid(
                    format!(
                        "spaces[{k}].{}",
                        field.replace("obstacles.fixed", "obstacles")
                    ),
                    message,
                ),
                e => e,
            })?;
            spaces.push(space);
        }
        let users = if self.users.is_empty() {
            self.placed(n, &spaces)?
        } else {
            let mut out = Vec::with_capacity(n);
            for (i, u) in self.users.iter().enumerate() {
                let field = format!("users[{i}]");
                if !(u.x.is_finite() && u.z.is_finite() && u.heading.is_finite()) {
                    return Err(Error::invalid(
                        field,
                        "x, z and heading must be finite numbers",
                    ));
                }
                if u.heading.abs() > 3600.0 {
                    return Err(Error::invalid(
                        format!("{field}.heading"),
                        format!("must be in [-3600, 3600] degrees, got {}", u.heading),
                    ));
                }
                if u.space >= spaces.len() {
                    return Err(Error::invalid(
                        format!("{field}.space"),
                        format!(
                            "room {} does not exist: 0 is [room], 1 to {} are [[spaces]]",
                            u.space,
                            spaces.len() - 1
                        ),
                    ));
                }
                out.push((u.space, Vec2::new(u.x, u.z), u.heading.to_radians()));
            }
            out
        };
        for (i, &(k, p, _)) in users.iter().enumerate() {
            let field = if self.users.is_empty() {
                "crowd.placement".to_string()
            } else {
                format!("users[{i}]")
            };
            let s = &spaces[k];
            if !s.is_free(p) || s.clearance(p) <= self.reset_buffer + SURFACE_EPS {
                return Err(Error::invalid(
                    field,
                    format!(
                        "user {i} at ({}, {}) is outside room {k}, inside an obstacle or within the reset buffer",
                        p.x, p.y
                    ),
                ));
            }
            if let Some(j) = users[..i]
                .iter()
                .position(|&(kj, q, _)| kj == k && (q - p).length() <= b)
            {
                return Err(Error::invalid(
                    field,
                    format!("user {i} starts within user_buffer ({b} m) of user {j}"),
                ));
            }
        }
        if self.obstacles.moving.len() > MAX_MOVING {
            return Err(Error::invalid(
                "obstacles.moving",
                format!(
                    "{} moving obstacles, at most {MAX_MOVING}",
                    self.obstacles.moving.len()
                ),
            ));
        }
        for (i, m) in self.obstacles.moving.iter().enumerate() {
            check_moving(m, i, &spaces, &users, self.reset_buffer)?;
        }
        Ok(CrowdLayout {
            spaces,
            users,
            moving: self.obstacles.moving.clone(),
        })
    }

    /// The starts `crowd.placement` gives `n` users (each in room 0, or user k in room k when
    /// there are `[[spaces]]` and one user per room).
    fn placed(&self, n: usize, spaces: &[Space]) -> Result<Vec<(usize, Vec2, f32)>, Error> {
        if spaces.len() > 1 {
            if n != spaces.len() {
                return Err(Error::invalid(
                    "users",
                    format!(
                        "{n} users in {} rooms: give each user's room in [[users]]",
                        spaces.len()
                    ),
                ));
            }
            return Ok(spaces
                .iter()
                .enumerate()
                .map(|(k, s)| (k, s.centre(), std::f32::consts::FRAC_PI_2))
                .collect());
        }
        let s = &spaces[0];
        let c = s.centre();
        if n == 1 {
            // One user: the scenario's start (the paper's run).
            let (p, h) = match self.start {
                Some([x, z, h]) => (Vec2::new(x, z), h.to_radians()),
                None => (c, std::f32::consts::FRAC_PI_2),
            };
            return Ok(vec![(0, p, h)]);
        }
        let facing = |p: Vec2| crate::geom::math::angle_of(c - p);
        match self.crowd.placement {
            Placement::Circle => {
                let walls = Space::new(&self.room.shape()?)?;
                let r = walls.clearance(c) / 2.0;
                Ok((0..n)
                    .map(|i| {
                        let a = -std::f32::consts::FRAC_PI_2
                            + std::f32::consts::TAU * i as f32 / n as f32;
                        let p = c + r * dir(a);
                        (0, p, facing(p))
                    })
                    .collect())
            }
            Placement::Corners => {
                if n > 4 {
                    return Err(Error::invalid(
                        "crowd.placement",
                        format!("corners hold at most 4 users, not {n}"),
                    ));
                }
                let (lo, hi) = crate::geom::space::bounds(s.boundary().iter().copied());
                let (lo, hi) = (lo + Vec2::splat(2.0), hi - Vec2::splat(2.0));
                let corners = [lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)];
                Ok(corners[..n].iter().map(|&p| (0, p, facing(p))).collect())
            }
        }
    }
}

/// A moving obstacle's checks: a path of 2 to 256 finite waypoints in its room, a speed in
/// (0, 5] m/s, a shape, and its outline inside the room all along the path (sampled every
/// 0.1 m) and clear of every user's start.
fn check_moving(
    m: &MovingSpec,
    i: usize,
    spaces: &[Space],
    users: &[(usize, Vec2, f32)],
    buffer: f32,
) -> Result<(), Error> {
    let field = format!("obstacles.moving[{i}]");
    if m.space >= spaces.len() {
        return Err(Error::invalid(
            format!("{field}.space"),
            format!("room {} does not exist", m.space),
        ));
    }
    if !(2..=MAX_WAYPOINTS).contains(&m.path.len()) {
        return Err(Error::invalid(
            format!("{field}.path"),
            format!("{} waypoints: 2 to {MAX_WAYPOINTS}", m.path.len()),
        ));
    }
    if m.path.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::invalid(
            format!("{field}.path"),
            "waypoints must be finite [x, z]",
        ));
    }
    if !(m.speed.is_finite() && m.speed > 0.0 && m.speed <= MAX_MOVING_SPEED) {
        return Err(Error::invalid(
            format!("{field}.speed"),
            format!("must be in (0, {MAX_MOVING_SPEED}] m/s, got {}", m.speed),
        ));
    }
    match (&m.radius, &m.polygon) {
        (Some(_), Some(_)) => {
            return Err(Error::invalid(
                field,
                "give a radius or a polygon, not both",
            ));
        }
        (Some(r), None) if !(r.is_finite() && *r > 0.01 && *r <= 5.0) => {
            return Err(Error::invalid(
                format!("{field}.radius"),
                format!("must be in (0.01, 5] metres, got {r}"),
            ));
        }
        _ => {}
    }
    let room = &spaces[m.space];
    let start = m
        .at(Vec2::new(m.path[0][0], m.path[0][1]))
        .map_err(|e| match e {
            Error::Invalid { message, .. } => Error::invalid(format!("{field}.polygon"), message),
            e => e,
        })?;
    let pts: Vec<Vec2> = m.path.iter().map(|c| Vec2::new(c[0], c[1])).collect();
    // At most 4,096 samples in all, at least one per 0.1 m up to that.
    let total: f32 = pts.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    let spacing = (total / 4096.0).max(0.1);
    for w in pts.windows(2) {
        let len = (w[1] - w[0]).length();
        let n = (len / spacing).ceil().max(1.0) as usize;
        for k in 0..=n {
            let p = w[0].lerp(w[1], k as f32 / n as f32);
            if !room.obstacle_fits(&m.at(p)?) {
                return Err(Error::invalid(
                    format!("{field}.path"),
                    format!(
                        "at ({:.2}, {:.2}) the obstacle is not fully inside room {}",
                        p.x, p.y, m.space
                    ),
                ));
            }
        }
    }
    let mut trial = room.clone();
    let mut with = room.obstacles().to_vec();
    with.push(start);
    trial.set_obstacles(with)?;
    for (u, &(k, p, _)) in users.iter().enumerate() {
        if k == m.space && trial.clearance(p) <= buffer + SURFACE_EPS {
            return Err(Error::invalid(
                field,
                format!("starts on user {u} (within the reset buffer of its start)"),
            ));
        }
    }
    Ok(())
}
