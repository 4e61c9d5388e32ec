//! Every check of a scenario, in one place: `Scenario::problems` lists each problem with the
//! path of the field at fault (`obstacles.fixed[2].width`), and `Scenario::checked` is the
//! same walk stopped at the first, handing the simulation what it built on the way (the room,
//! the start pose, the virtual layout). The CLI's exit-2 line, the page's repair of a link
//! and `Sim::new` all read these.

use super::{
    FORMAT, FixedObstacle, MAX_FIXED_OBSTACLES, MAX_RANDOM_OBSTACLES, MAX_STEPS, MAX_TURN_SPEED,
    MIN_TURN_SPEED, RoomKind, RoomSpec, Scenario, Stop, VIRTUAL_OBSTACLE_SIZE, VirtualSpec,
    presets,
};
use crate::error::Error;
use crate::geom::space::{MAX_VERTICES, MIN_OBSTACLE_AREA, SURFACE_EPS};
use crate::geom::{Obstacle, RoomShape, Space};
use glam::Vec2;
use serde::Serialize;
use std::fmt;

/// One step of a field path: a key of a table or an index into an array.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// Where a value sits in a scenario: `obstacles.fixed[2].width` is
/// `[Key(obstacles), Key(fixed), Index(2), Key(width)]`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FieldPath(pub Vec<Segment>);

impl FieldPath {
    /// Reads the dotted form the errors carry (`room.shape`, `obstacles.fixed[1]`).
    pub fn parse(text: &str) -> Self {
        let mut out = Vec::new();
        for part in text.split('.') {
            let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
            if !key.is_empty() {
                out.push(Segment::Key(key.to_string()));
            }
            while let Some((i, r)) = rest.split_once(']') {
                if let Ok(i) = i.parse() {
                    out.push(Segment::Index(i));
                }
                rest = r.strip_prefix('[').unwrap_or(r);
            }
        }
        FieldPath(out)
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, s) in self.0.iter().enumerate() {
            match s {
                Segment::Key(key) if k == 0 => f.write_str(key)?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

/// A value that cannot make a walk: the field at fault and why.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    /// The field, dotted (`obstacles.fixed[2].width`).
    pub field: String,
    /// The same path, segment by segment (what a repair walks).
    pub path: FieldPath,
    pub message: String,
}

impl From<Error> for Problem {
    /// An error as a problem: `Invalid` names its field; a failed placement concerns
    /// `obstacles.random` (their count is what to change), a trapped user its `start`, a
    /// failing part its name.
    fn from(e: Error) -> Self {
        let field = match &e {
            Error::Invalid { field, .. } => field.clone(),
            Error::Placement { .. } => "obstacles.random".into(),
            Error::Part { part, .. } => part.clone(),
            Error::Trapped { .. } => "start".into(),
        };
        let message = match &e {
            Error::Invalid { message, .. } => message.clone(),
            e => e.to_string(),
        };
        Problem {
            path: FieldPath::parse(&field),
            field,
            message,
        }
    }
}

impl From<&Problem> for Error {
    fn from(p: &Problem) -> Self {
        Error::invalid(p.field.clone(), p.message.clone())
    }
}

/// What a checked scenario hands the simulation.
pub struct Checked {
    /// The room with its fixed obstacles.
    pub space: Space,
    /// The start: position and heading (radians).
    pub start: (Vec2, f32),
    /// The virtual layout; `None` on the open plane.
    pub virtual_space: Option<Space>,
}

impl Scenario {
    /// Every problem of this scenario that needs no registry, in the order the checks run
    /// (the first is what `checked` returns). A field whose value others depend on (the room)
    /// hides the checks that need it.
    pub fn problems(&self) -> Vec<Problem> {
        let mut out = Vec::new();
        if let Some(c) = self.walk_checks(&mut out)
            && out.is_empty()
            && let Err(e) = self.crowd(&c.space)
        {
            out.push(e.into());
        }
        out
    }

    /// The checks stopped at the first problem, and what they built.
    pub fn checked(&self) -> Result<Checked, Error> {
        let mut out = Vec::new();
        match self.walk_checks(&mut out) {
            Some(c) if out.is_empty() => Ok(c),
            _ => Err(out
                .first()
                .map(Error::from)
                .unwrap_or_else(|| Error::invalid("scenario", "does not make a walk"))),
        }
    }

    /// Checks the values that do not need the path or the controller, and builds the room.
    pub fn space(&self) -> Result<Space, Error> {
        let mut out = Vec::new();
        match self.room_checks(&mut out) {
            Some(space) if out.is_empty() => Ok(space),
            _ => Err(out
                .first()
                .map(Error::from)
                .unwrap_or_else(|| Error::invalid("room", "does not make a walk"))),
        }
    }

    /// The one walk over every check: problems into `out`, what was built when all held.
    fn walk_checks(&self, out: &mut Vec<Problem>) -> Option<Checked> {
        let push = |r: Result<(), Error>, out: &mut Vec<Problem>| {
            r.map_err(|e| out.push(e.into())).is_ok()
        };
        push(self.check_format(), out);
        push(self.stop().check(), out);
        let space = self.room_checks(out);
        let start = match self.start {
            Some([x, z, h]) if !(x.is_finite() && z.is_finite() && h.is_finite()) => {
                out.push(
                    Error::invalid(
                        "start",
                        "needs three finite numbers: x, z, heading in degrees",
                    )
                    .into(),
                );
                None
            }
            Some([_, _, h]) if h.abs() > MAX_START_HEADING => {
                out.push(
                    Error::invalid(
                        "start",
                        format!(
                            "heading must be in [-{MAX_START_HEADING}, {MAX_START_HEADING}] degrees, got {}",
                            written(h)
                        ),
                    )
                    .into(),
                );
                None
            }
            Some([x, z, h]) => Some((Vec2::new(x, z), h.to_radians())),
            None => space
                .as_ref()
                .map(|s| (s.centre(), std::f32::consts::FRAC_PI_2)),
        };
        if let (Some(space), Some((pos, _))) = (&space, start) {
            if !space.is_free(pos) {
                push(
                    Err(Error::invalid(
                        "start",
                        format!(
                            "({}, {}) is outside the room or inside an obstacle",
                            pos.x, pos.y
                        ),
                    )),
                    out,
                );
            } else if space.clearance(pos) <= self.reset_buffer + SURFACE_EPS {
                push(
                    Err(Error::invalid(
                        "start",
                        format!(
                            "({}, {}) is within the reset buffer of {} m",
                            pos.x, pos.y, self.reset_buffer
                        ),
                    )),
                    out,
                );
            }
        }
        let virtual_space = match self.virtual_world.space() {
            Err(e) => {
                out.push(e.into());
                None
            }
            Ok(Some(v)) if self.path != "random" => {
                out.push(
                    Error::invalid(
                        "path",
                        format!(
                            "'{}' walks the open plane; a virtual layout makes its own paths along its navigation graph (use path = \"random\" or virtual = \"open\")",
                            self.path
                        ),
                    )
                    .into(),
                );
                Some(v)
            }
            Ok(v) => v,
        };
        Some(Checked {
            space: space?,
            start: start?,
            virtual_space,
        })
    }

    /// The room's checks: bounds, the room, its fit with the buffer, the fixed obstacles.
    fn room_checks(&self, out: &mut Vec<Problem>) -> Option<Space> {
        let n = out.len();
        let mut push = |r: Result<(), Error>| {
            if let Err(e) = r {
                out.push(e.into());
            }
        };
        push(check_reset_buffer(self.reset_buffer));
        if self.obstacles.random > MAX_RANDOM_OBSTACLES {
            push(Err(Error::invalid(
                "obstacles.random",
                format!(
                    "{} random obstacles, at most {MAX_RANDOM_OBSTACLES}",
                    self.obstacles.random
                ),
            )));
        }
        if self.obstacles.fixed.len() > MAX_FIXED_OBSTACLES {
            push(Err(Error::invalid(
                "obstacles.fixed",
                format!(
                    "{} fixed obstacles, at most {MAX_FIXED_OBSTACLES}",
                    self.obstacles.fixed.len()
                ),
            )));
        }
        if self.steps > MAX_STEPS {
            push(Err(Error::invalid(
                "steps",
                format!("{} steps, at most {MAX_STEPS} (100,000 km)", self.steps),
            )));
        }
        if self.obstacles.random > 0
            && !(self.obstacles.size.is_finite() && self.obstacles.size > 0.0)
        {
            push(Err(Error::invalid(
                "obstacles.size",
                format!(
                    "must be a positive number of metres, got {}",
                    self.obstacles.size
                ),
            )));
        }
        let size = self.obstacles.size;
        if self.obstacles.random > 0 && size > 0.0 && size * size < MIN_OBSTACLE_AREA {
            push(Err(Error::invalid(
                "obstacles.size",
                format!(
                    "{} m squares have (nearly) zero area: at least {} m",
                    written(size),
                    MIN_OBSTACLE_AREA.sqrt()
                ),
            )));
        }
        if let Some(w) = self.turn_speed
            && !(w.is_finite() && (MIN_TURN_SPEED..=MAX_TURN_SPEED).contains(&w))
        {
            push(Err(Error::invalid(
                "turn_speed",
                format!(
                    "must be in [{MIN_TURN_SPEED}, {MAX_TURN_SPEED}] degrees per second, got {w}"
                ),
            )));
        }
        let mut space = match self.room.shape().and_then(|s| Space::new(&s)) {
            Ok(s) => s,
            Err(e) => {
                push(Err(e));
                return None;
            }
        };
        if out.len() > n {
            // A bound failed above: the room is not checked further (as before, one problem
            // at a time from here on).
            return None;
        }
        if let Err(e) = check_room_fits_buffer(&space, self.reset_buffer, "room") {
            out.push(e.into());
            return None;
        }
        let corners: usize = self
            .obstacles
            .fixed
            .iter()
            .filter_map(|f| f.polygon.as_ref())
            .map(Vec::len)
            .sum();
        if corners > MAX_VERTICES {
            out.push(
                Error::invalid(
                    "obstacles.fixed",
                    format!("{corners} polygon corners in all, at most {MAX_VERTICES}"),
                )
                .into(),
            );
            return None;
        }
        // Every fixed obstacle is checked on its own, so a link with two bad ones names both.
        let mut obstacles = Vec::with_capacity(self.obstacles.fixed.len());
        for (i, f) in self.obstacles.fixed.iter().enumerate() {
            match FixedObstacle::all(
                std::slice::from_ref(f),
                self.obstacles.size,
                "obstacles.fixed",
            ) {
                Ok(mut o) => obstacles.append(&mut o),
                Err(Error::Invalid { field, message }) => out.push(
                    Error::invalid(
                        field.replacen("obstacles.fixed[0]", &format!("obstacles.fixed[{i}]"), 1),
                        message,
                    )
                    .into(),
                ),
                Err(e) => out.push(e.into()),
            }
        }
        if out.len() > n {
            return None;
        }
        if let Err(e) = space.set_obstacles(obstacles) {
            out.push(
                match e {
                    Error::Invalid { field, message } => Error::Invalid {
                        // A polygon obstacle is named by the x, z its file gives, not by
                        // the centre and size of its bounding box.
                        message: match field
                            .strip_prefix("obstacles[")
                            .and_then(|i| i.strip_suffix(']')?.parse::<usize>().ok())
                            .and_then(|i| self.obstacles.fixed.get(i))
                        {
                            Some(f)
                                if f.polygon.is_some() && message.ends_with("inside the room") =>
                            {
                                format!(
                                    "the polygon at x = {}, z = {} is not fully inside the room",
                                    f.x, f.z
                                )
                            }
                            _ => message,
                        },
                        field: field.replace("obstacles[", "obstacles.fixed["),
                    },
                    e => e,
                }
                .into(),
            );
            return None;
        }
        Some(space)
    }

    /// Refuses a file of a newer format than this build reads.
    pub fn check_format(&self) -> Result<(), Error> {
        if (1..=FORMAT).contains(&self.format) {
            Ok(())
        } else {
            Err(Error::invalid(
                "format",
                format!(
                    "{} is not a scenario format this build reads (1 to {FORMAT}); update RDW Playground or remove the key",
                    self.format
                ),
            ))
        }
    }

    /// The fixed obstacles as geometry.
    pub fn fixed_obstacles(&self) -> Result<Vec<Obstacle>, Error> {
        FixedObstacle::all(
            &self.obstacles.fixed,
            self.obstacles.size,
            "obstacles.fixed",
        )
    }
}

impl RoomSpec {
    /// The boundary this spec describes.
    pub fn shape(&self) -> Result<RoomShape, Error> {
        let pos = |field: &str, v: f32| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(Error::invalid(
                    field,
                    format!("must be a positive number of metres, got {v}"),
                ))
            }
        };
        Ok(match self.shape {
            RoomKind::Rect => RoomShape::Rect {
                width: pos("room.width", self.width)?,
                depth: pos("room.depth", self.depth)?,
            },
            RoomKind::L => RoomShape::L {
                size: pos("room.size", self.size)?,
            },
            RoomKind::T => RoomShape::T {
                size: pos("room.size", self.size)?,
            },
            RoomKind::Cross => RoomShape::Cross {
                size: pos("room.size", self.size)?,
            },
            RoomKind::Polygon => {
                RoomShape::Polygon(self.polygon.iter().map(|p| Vec2::new(p[0], p[1])).collect())
            }
        })
    }
}

impl FixedObstacle {
    /// As geometry, checked: the reason and the field at fault within the obstacle (`x`,
    /// `width`, `polygon`, ...; `None` for the obstacle as a whole).
    pub fn obstacle(&self, default_size: f32) -> Result<Obstacle, (Option<&'static str>, String)> {
        if !(self.x.is_finite() && self.z.is_finite()) {
            let leaf = if self.x.is_finite() { "z" } else { "x" };
            return Err((Some(leaf), "needs finite x and z".into()));
        }
        if let Some(p) = &self.polygon {
            if self.size.is_some() || self.width.is_some() || self.depth.is_some() {
                let leaf = ["size", "width", "depth"]
                    .into_iter()
                    .zip([self.size, self.width, self.depth])
                    .find_map(|(k, v)| v.map(|_| k));
                return Err((
                    leaf,
                    "a polygon obstacle takes no size, width or depth".into(),
                ));
            }
            let at = Vec2::new(self.x, self.z);
            return Obstacle::polygon(p.iter().map(|c| at + Vec2::new(c[0], c[1])).collect())
                .map_err(|e| (Some("polygon"), e));
        }
        let (w, d) = self.dims(default_size);
        if !(w.is_finite() && d.is_finite() && w > 0.0 && d > 0.0) {
            let ok = |v: Option<f32>| v.is_none_or(|v| v.is_finite() && v > 0.0);
            let leaf = [
                ("width", self.width),
                ("depth", self.depth),
                ("size", self.size),
            ]
            .into_iter()
            .find(|(_, v)| !ok(*v))
            .map(|(k, _)| k);
            return Err((leaf, "needs finite x, z and a positive size".into()));
        }
        if w * d < MIN_OBSTACLE_AREA {
            // The key that makes it small: the shorter side's own, else the size.
            let own = if w <= d { self.width } else { self.depth };
            let leaf = match (own, self.size) {
                (Some(_), _) => Some(if w <= d { "width" } else { "depth" }),
                (None, Some(_)) => Some("size"),
                (None, None) => None,
            };
            return Err((
                leaf,
                format!(
                    "{} x {} m has (nearly) zero area: at least {MIN_OBSTACLE_AREA} m^2",
                    written(w),
                    written(d)
                ),
            ));
        }
        Ok(Obstacle::rect(
            Vec2::new(self.x, self.z),
            Vec2::new(w / 2.0, d / 2.0),
        ))
    }

    /// The obstacles of `list` as geometry (the room's and a virtual layout's), each checked:
    /// an error names `field[i]`.
    pub fn all(
        list: &[FixedObstacle],
        default_size: f32,
        field: &str,
    ) -> Result<Vec<Obstacle>, Error> {
        let corners: usize = list
            .iter()
            .filter_map(|f| f.polygon.as_ref())
            .map(Vec::len)
            .sum();
        if corners > crate::geom::space::MAX_VERTICES {
            return Err(Error::invalid(
                field,
                format!(
                    "{corners} polygon corners in all, at most {}",
                    crate::geom::space::MAX_VERTICES
                ),
            ));
        }
        list.iter()
            .enumerate()
            .map(|(i, f)| {
                f.obstacle(default_size).map_err(|(leaf, e)| match leaf {
                    Some(leaf) => Error::invalid(format!("{field}[{i}].{leaf}"), e),
                    None => Error::invalid(format!("{field}[{i}]"), e),
                })
            })
            .collect()
    }
}

impl VirtualSpec {
    /// The layout's geometry; `None` for the open plane. Errors name `virtual...`.
    pub fn space(&self) -> Result<Option<Space>, Error> {
        let named = |e: Error| match e {
            Error::Invalid { field, message } if !field.starts_with("virtual") => Error::Invalid {
                field: format!("virtual.{field}"),
                message,
            },
            e => e,
        };
        match self {
            VirtualSpec::Preset(name) => presets::preset(name),
            VirtualSpec::Layout(l) => {
                if l.obstacles.len() > MAX_FIXED_OBSTACLES {
                    return Err(Error::invalid(
                        "virtual.obstacles",
                        format!(
                            "{} obstacles, at most {MAX_FIXED_OBSTACLES}",
                            l.obstacles.len()
                        ),
                    ));
                }
                let mut space = Space::new(&l.room.shape().map_err(named)?).map_err(named)?;
                let obstacles =
                    FixedObstacle::all(&l.obstacles, VIRTUAL_OBSTACLE_SIZE, "virtual.obstacles")?;
                space.set_obstacles(obstacles).map_err(named)?;
                Ok(Some(space))
            }
        }
    }
}

impl Stop {
    /// Checks the rule's number.
    pub fn check(&self) -> Result<(), Error> {
        match *self {
            Stop::Distance { metres } if !(metres.is_finite() && metres > 0.0 && metres <= 1e8) => {
                Err(Error::invalid(
                    "distance_km",
                    format!(
                        "must be a positive number of km, at most 100000, got {}",
                        metres / 1000.0
                    ),
                ))
            }
            _ => Ok(()),
        }
    }
}

/// The largest start heading (degrees, either sign): past a turn or two a heading is a typo,
/// and f32 loses the degree itself beyond 1e7 (`--start 0,0,1e30` was walked).
pub const MAX_START_HEADING: f32 = 360.0;

/// A number as a user would write it: 1e30, not thirty-one digits.
fn written(v: f32) -> String {
    if v != 0.0 && !(1e-4..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A reset buffer is a finite number of metres, 0 or more (scenarios and the page's control).
pub(crate) fn check_reset_buffer(buffer: f32) -> Result<(), Error> {
    if buffer.is_finite() && buffer >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            "reset_buffer",
            format!("must be 0 or more metres, got {buffer}"),
        ))
    }
}

/// The room leaves at least one step of walking room beyond `buffer`; the error names `field`.
pub(crate) fn check_room_fits_buffer(space: &Space, buffer: f32, field: &str) -> Result<(), Error> {
    let need = buffer + crate::units::STEP + crate::geom::space::SURFACE_EPS;
    if space.max_clearance_estimate() > need {
        return Ok(());
    }
    let e = space.extent();
    Err(Error::invalid(
        field,
        format!(
            "{} x {} m leaves no room to walk with a reset buffer of {buffer} m",
            e.x, e.y
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ObstacleSpec;

    #[test]
    fn every_problem_is_named_by_its_field_path() {
        let mut s = Scenario {
            reset_buffer: -1.0,
            turn_speed: Some(0.0),
            obstacles: ObstacleSpec {
                fixed: vec![
                    FixedObstacle::square(3.0, 3.0, 1.0),
                    FixedObstacle::rect(-3.0, 3.0, -2.0, 1.0),
                ],
                ..ObstacleSpec::default()
            },
            ..Scenario::default()
        };
        let fields: Vec<String> = s.problems().into_iter().map(|p| p.field).collect();
        assert_eq!(fields, ["reset_buffer", "turn_speed"]);
        // With the bounds right, each bad obstacle is named down to its field.
        s.reset_buffer = 0.0;
        s.turn_speed = None;
        s.obstacles
            .fixed
            .push(FixedObstacle::rect(-3.0, -3.0, 1.0, f32::NAN));
        let p = s.problems();
        let fields: Vec<&str> = p.iter().map(|p| p.field.as_str()).collect();
        assert_eq!(
            fields,
            ["obstacles.fixed[1].width", "obstacles.fixed[2].depth"]
        );
        assert_eq!(
            p[0].path,
            FieldPath(vec![
                Segment::Key("obstacles".into()),
                Segment::Key("fixed".into()),
                Segment::Index(1),
                Segment::Key("width".into()),
            ])
        );
        assert_eq!(p[0].path.to_string(), p[0].field);
        // `checked` stops at the first, as an error naming the same field.
        let e = s.checked().err().unwrap().to_string();
        assert!(e.starts_with("obstacles.fixed[1].width: "), "{e}");
        // A good scenario has none, and `checked` builds its room and start.
        s.obstacles.fixed.truncate(1);
        assert!(s.problems().is_empty());
        let c = s.checked().unwrap();
        assert_eq!(c.space.obstacles().len(), 1);
        assert_eq!(c.start.0, c.space.centre());
        // A start in an obstacle and a layout with a path of its own: both named.
        s.start = Some([3.0, 3.0, 0.0]);
        s.virtual_world = VirtualSpec::Preset("maze".into());
        s.path = "office".into();
        let fields: Vec<String> = s.problems().into_iter().map(|p| p.field).collect();
        assert_eq!(fields, ["start", "path"]);
    }

    /// A 2,000-corner circle, radius `r` m, as a scenario's room.
    fn circle_room(r: f64) -> Scenario {
        let polygon = (0..2000)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 2000.0;
                [(r * a.cos()) as f32, (r * a.sin()) as f32]
            })
            .collect();
        let room = RoomSpec {
            shape: RoomKind::Polygon,
            polygon,
            ..RoomSpec::default()
        };
        Scenario {
            room,
            ..Scenario::default()
        }
    }

    /// A 2,000-corner circle is a simple convex room at the largest radius the bounds allow
    /// (`MAX_COORD`) and at the smallest (a step beyond the buffer): the crossing test's
    /// absolute 1e-6 tolerance refused its short edges as self-intersecting. Bow-ties, large
    /// and small, are still refused.
    #[test]
    fn fine_circles_are_rooms_and_bow_ties_are_not() {
        use crate::geom::space::MAX_COORD;
        circle_room(MAX_COORD as f64).checked().unwrap();
        // The smallest radius to the millimetre: each smaller one leaves no room to walk.
        let ok = |mm: u32| circle_room(mm as f64 / 1000.0).checked();
        let smallest = (100..200).find(|&mm| ok(mm).is_ok());
        let smallest = smallest.unwrap_or_else(|| panic!("{}", ok(150).err().unwrap()));
        assert!(smallest <= 105, "{smallest} mm");
        for mm in 100..smallest {
            let e = ok(mm).err().unwrap().to_string();
            assert!(e.contains("no room to walk"), "{mm} mm: {e}");
        }
        for size in [0.2f32, 4.0, MAX_COORD] {
            let mut s = Scenario::default();
            s.room.shape = RoomKind::Polygon;
            s.room.polygon = vec![[0.0, 0.0], [size, size], [size, 0.0], [0.0, size]];
            let e = s.checked().err().unwrap().to_string();
            assert!(
                e.contains("room.polygon: is self-intersecting"),
                "{size}: {e}"
            );
            // A corner on a far edge (touching, not crossing) is not simple either.
            s.room.polygon = vec![[0.0, 0.0], [size, 0.0], [size, size], [size / 2.0, 0.0]];
            let e = s.checked().err().unwrap().to_string();
            assert!(e.contains("is self-intersecting"), "{size}: {e}");
        }
    }

    /// `--start 0,0,1e30`: a heading f32 cannot turn (1e30 degrees is no direction) is
    /// refused, naming `start` and the number as written.
    #[test]
    fn a_start_heading_out_of_range_is_refused() {
        let mut s = Scenario::default();
        for h in [1e30f32, -1e30, 360.5, f32::MAX] {
            s.start = Some([0.0, 0.0, h]);
            let e = s.checked().err().unwrap().to_string();
            assert!(
                e.starts_with("start: ") && e.contains("heading"),
                "{h}: {e}"
            );
            assert!(!e.contains("000000000"), "{e}");
        }
        s.start = Some([0.0, 0.0, 1e30]);
        assert!(s.checked().err().unwrap().to_string().contains("1e30"));
        for h in [-360.0f32, -90.0, 0.0, 45.0, 360.0] {
            s.start = Some([0.0, 0.0, h]);
            s.checked().unwrap();
        }
    }

    /// An obstacle of 1e-30 m was walked as if it were there (a polygon obstacle already
    /// needed 1 cm^2): rectangles, random squares and a layout's obstacles need it too.
    #[test]
    fn obstacles_without_area_are_refused() {
        let mut s = Scenario::default();
        s.obstacles.fixed = vec![FixedObstacle::square(3.0, 3.0, 1e-30)];
        let e = s.checked().err().unwrap().to_string();
        assert!(
            e.starts_with("obstacles.fixed[0].size: ") && e.contains("1e-30"),
            "{e}"
        );
        s.obstacles.fixed = vec![FixedObstacle::rect(3.0, 3.0, 2.0, 1e-5)];
        let e = s.checked().err().unwrap().to_string();
        assert!(e.starts_with("obstacles.fixed[0].depth: "), "{e}");
        // 1 cm^2 is enough, as for a polygon (a 5 mm x 2 cm post).
        s.obstacles.fixed = vec![FixedObstacle::rect(3.0, 3.0, 0.005, 0.02)];
        s.checked().unwrap();
        s.obstacles.fixed.clear();
        s.obstacles.random = 3;
        s.obstacles.size = 1e-30;
        let e = s.checked().err().unwrap().to_string();
        assert!(
            e.starts_with("obstacles.size: 1e-30 m squares") && e.ends_with("at least 0.01 m"),
            "{e}"
        );
        // A negative size is one problem, not two.
        s.obstacles.size = -1e-30;
        assert_eq!(s.problems().len(), 1);
        s.obstacles.size = 0.01;
        s.checked().unwrap();
        s.obstacles.random = 0;
        s.virtual_world = VirtualSpec::Layout(crate::scenario::VirtualLayoutSpec {
            room: RoomSpec::default(),
            obstacles: vec![FixedObstacle::rect(1.0, 1.0, 1e-6, 1.0)],
        });
        let e = s.checked().err().unwrap().to_string();
        assert!(e.starts_with("virtual.obstacles[0].width: "), "{e}");
    }

    #[test]
    fn field_paths_read_back() {
        for f in [
            "room.shape",
            "obstacles.fixed[12].polygon",
            "virtual.obstacles[0]",
            "seed",
        ] {
            assert_eq!(FieldPath::parse(f).to_string(), f);
        }
    }
}
