//! A scenario: everything that fixes a run (room, obstacles, path, controller names, seed),
//! as one serde value. The CLI reads it from TOML, the page from its URL; unknown keys are
//! errors so a typo never silently falls back to a default.

pub mod check;
pub mod crowd;
pub mod generate;
pub mod openrdw2;
pub mod presets;
pub mod room_file;

pub use check::{Checked, FieldPath, Problem, Segment};
pub use crowd::{
    AtEnd, CrowdLayout, CrowdSpec, MovingSpec, Placement, SpaceSpec, UserRule, UserStart,
};

use crate::error::Error;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// A room's outline kind, as scenario files, room files and links spell it (`square`, `l`
/// and `t` still read, as older files wrote them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum RoomKind {
    /// A `width` x `depth` rectangle.
    #[default]
    #[serde(rename = "rect", alias = "square")]
    Rect,
    /// An L in a `size` square.
    #[serde(rename = "L", alias = "l")]
    L,
    /// A T in a `size` square.
    #[serde(rename = "T", alias = "t")]
    T,
    /// A cross in a `size` square.
    #[serde(rename = "cross")]
    Cross,
    /// The simple polygon `polygon`.
    #[serde(rename = "polygon")]
    Polygon,
}

impl RoomKind {
    /// Every kind, in the order the menus list them.
    pub const ALL: [RoomKind; 5] = [
        RoomKind::Rect,
        RoomKind::L,
        RoomKind::T,
        RoomKind::Cross,
        RoomKind::Polygon,
    ];
    /// The name files write: the serde name (so the derive is the one table of spellings).
    pub fn name(self) -> String {
        serde_name(&self)
    }
    /// The kind a name spells, older spellings (`square`, `l`, `t`) included.
    pub fn from_name(name: &str) -> Option<Self> {
        from_serde_name(name)
    }
}

/// The unit variant a serde name spells (aliases included).
pub(crate) fn from_serde_name<T: serde::de::DeserializeOwned>(name: &str) -> Option<T> {
    use serde::de::IntoDeserializer;
    let de: serde::de::value::StrDeserializer<'_, serde::de::value::Error> =
        name.into_deserializer();
    T::deserialize(de).ok()
}

/// The string a unit variant serialises to (its serde name).
pub(crate) fn serde_name<T: Serialize>(v: &T) -> String {
    match toml::Value::try_from(v) {
        Ok(toml::Value::String(s)) => s,
        _ => String::new(),
    }
}

/// The room's boundary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoomSpec {
    /// rect, L, T, cross, or polygon.
    pub shape: RoomKind,
    /// Width (x) and depth (z) of a rect, metres.
    pub width: f32,
    pub depth: f32,
    /// Side of the square an L, T or cross is drawn in.
    pub size: f32,
    /// The vertices of a polygon room, [x, z] each.
    #[serde(deserialize_with = "corners")]
    pub polygon: Vec<[f32; 2]>,
}

impl Default for RoomSpec {
    fn default() -> Self {
        RoomSpec {
            shape: RoomKind::Rect,
            width: 15.0,
            depth: 15.0,
            size: 15.0,
            polygon: Vec::new(),
        }
    }
}

/// A fixed obstacle: a `width` x `depth` rectangle (or a `size` square) centred at (x, z), or
/// a polygon: `polygon`'s corners `[dx, dz]` placed at (x, z) (so moving it is moving (x, z)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedObstacle {
    pub x: f32,
    pub z: f32,
    #[serde(default)]
    pub size: Option<f32>,
    #[serde(default)]
    pub width: Option<f32>,
    #[serde(default)]
    pub depth: Option<f32>,
    /// A polygon obstacle's corners relative to (x, z), metres; it takes no size.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "some_corners"
    )]
    pub polygon: Option<Vec<[f32; 2]>>,
}

/// Polygon corners, each exactly `[x, z]`: serde's `[f32; 2]` reads the first two numbers of
/// a longer array and drops the rest without a word (a height, a typo).
fn corners<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f32; 2]>, D::Error> {
    Ok(some_corners(d)?.unwrap_or_default())
}

/// `corners` for an optional polygon (a fixed obstacle's; `null` in JSON is none).
fn some_corners<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Vec<[f32; 2]>>, D::Error> {
    let Some(all) = Option::<Vec<Vec<f32>>>::deserialize(d)? else {
        return Ok(None);
    };
    let corners = all.into_iter().enumerate().map(|(i, c)| match c[..] {
        [x, z] => Ok([x, z]),
        _ => Err(serde::de::Error::custom(format!(
            "corner {i} has {} numbers: a corner is [x, z], two numbers",
            c.len()
        ))),
    });
    corners.collect::<Result<_, _>>().map(Some)
}

/// A start pose, exactly `[x, z, heading]` (`[f32; 3]` would drop a fourth number; `null` in
/// JSON is none).
fn start_pose<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<[f32; 3]>, D::Error> {
    let Some(v) = Option::<Vec<f32>>::deserialize(d)? else {
        return Ok(None);
    };
    match v[..] {
        [x, z, h] => Ok(Some([x, z, h])),
        _ => Err(serde::de::Error::custom(format!(
            "{} numbers: the start is [x, z, heading in degrees], three numbers",
            v.len()
        ))),
    }
}

impl FixedObstacle {
    /// A `size` square at (x, z).
    pub fn square(x: f32, z: f32, size: f32) -> Self {
        FixedObstacle {
            size: Some(size),
            width: None,
            depth: None,
            ..FixedObstacle::rect(x, z, size, size)
        }
    }

    /// A `width` x `depth` rectangle at (x, z).
    pub fn rect(x: f32, z: f32, width: f32, depth: f32) -> Self {
        FixedObstacle {
            x,
            z,
            size: None,
            width: Some(width),
            depth: Some(depth),
            polygon: None,
        }
    }

    /// Width and depth: its own `width`/`depth`, else its `size`, else the scenario's
    /// obstacle size (the one rule; the page's hit test reads it back through the wasm layer);
    /// a polygon's bounding box.
    pub fn dims(&self, default_size: f32) -> (f32, f32) {
        if let Some(p) = self.polygon.as_ref().filter(|p| !p.is_empty()) {
            let (lo, hi) = crate::geom::space::bounds(p.iter().map(|c| Vec2::new(c[0], c[1])));
            return (hi.x - lo.x, hi.y - lo.y);
        }
        (
            self.width.or(self.size).unwrap_or(default_size),
            self.depth.or(self.size).unwrap_or(default_size),
        )
    }

    /// The same obstacle with its size written out (`dims`), so it keeps it under another
    /// default size (a room file read as a virtual layout); a polygon as it is.
    pub fn sized(&self, default_size: f32) -> FixedObstacle {
        if self.polygon.is_some() {
            return self.clone();
        }
        let (w, d) = self.dims(default_size);
        FixedObstacle::rect(self.x, self.z, w, d)
    }
}

/// Obstacles: random squares re-placed every `replace_every` steps (the paper's), plus fixed ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObstacleSpec {
    pub random: usize,
    /// Side of the random squares, metres.
    pub size: f32,
    /// Steps between re-placements; 0 keeps the first layout.
    pub replace_every: u64,
    pub fixed: Vec<FixedObstacle>,
    /// Obstacles moving along paths (`[[obstacles.moving]]`, issue 25).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub moving: Vec<MovingSpec>,
}

impl Default for ObstacleSpec {
    fn default() -> Self {
        ObstacleSpec {
            random: 0,
            size: 2.5,
            replace_every: 1000,
            fixed: Vec::new(),
            moving: Vec::new(),
        }
    }
}

/// The three decisions of the paper's controller shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Slot {
    Translation,
    Reset,
    Curvature,
}

impl Slot {
    pub const ALL: [Slot; 3] = [Slot::Translation, Slot::Reset, Slot::Curvature];
    pub fn name(self) -> &'static str {
        match self {
            Slot::Translation => "translation",
            Slot::Reset => "reset",
            Slot::Curvature => "curvature",
        }
    }
}

impl std::fmt::Display for Slot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A controller by name: the names of its translation, reset and curvature parts, as the
/// registry knows them (`Registry::controller`). The same name in all three slots names a
/// whole redirector (a registered one, or a joint `rl:FILE` model). The one type for this
/// in the CLI, the trainer, the page and the scenario files.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    pub translation: String,
    pub reset: String,
    pub curvature: String,
}

impl ControllerSpec {
    /// A controller made of three named parts.
    pub fn parts(translation: &str, reset: &str, curvature: &str) -> Self {
        ControllerSpec {
            translation: translation.into(),
            reset: reset.into(),
            curvature: curvature.into(),
        }
    }
    /// A whole redirector by name.
    pub fn whole(name: &str) -> Self {
        Self::parts(name, name, name)
    }
    /// The redirector's name, if all three slots name the same.
    pub fn whole_name(&self) -> Option<&str> {
        (self.translation == self.reset && self.reset == self.curvature)
            .then_some(self.translation.as_str())
    }
    /// The names in slot order (translation, reset, curvature).
    pub fn names(&self) -> [&str; 3] {
        [&self.translation, &self.reset, &self.curvature]
    }
    /// The name in one slot.
    pub fn get(&self, slot: Slot) -> &str {
        match slot {
            Slot::Translation => &self.translation,
            Slot::Reset => &self.reset,
            Slot::Curvature => &self.curvature,
        }
    }
    /// The same with one slot renamed.
    pub fn with(mut self, slot: Slot, name: &str) -> Self {
        *match slot {
            Slot::Translation => &mut self.translation,
            Slot::Reset => &mut self.reset,
            Slot::Curvature => &mut self.curvature,
        } = name.into();
        self
    }
    /// "(ACTG, T2F, S2C)"-style label; a whole controller's name alone.
    pub fn label(&self) -> String {
        if let Some(name) = self.whole_name() {
            return name.to_uppercase();
        }
        format!(
            "({}, {}, {})",
            self.translation.to_uppercase(),
            self.reset.to_uppercase(),
            self.curvature.to_uppercase()
        )
    }
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec {
            translation: "actg".into(),
            reset: "t2f".into(),
            curvature: "s2c".into(),
        }
    }
}

/// The virtual world: a layout preset by name (`virtual = "maze"`; "open" is the paper's
/// open plane) or a layout in the tracked space's schema (`[virtual.room]` and
/// `[[virtual.obstacles]]`, obstacles 1 m squares unless sized).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum VirtualSpec {
    Preset(String),
    Layout(VirtualLayoutSpec),
}

/// The side (m) of a written-out layout's obstacle that gives no size of its own.
pub const VIRTUAL_OBSTACLE_SIZE: f32 = 1.0;

/// A virtual layout written out: its boundary and its obstacles.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VirtualLayoutSpec {
    pub room: RoomSpec,
    pub obstacles: Vec<FixedObstacle>,
}

impl Default for VirtualSpec {
    fn default() -> Self {
        VirtualSpec::Preset("open".into())
    }
}

impl VirtualSpec {
    /// Whether this is the paper's open plane.
    pub fn is_open(&self) -> bool {
        matches!(self, VirtualSpec::Preset(p) if p == "open")
    }
}

/// The largest turning speed (degrees per second) a scenario may give.
pub const MAX_TURN_SPEED: f32 = 3600.0;
/// The smallest: a half turn then takes 180 s (1,800 ticks), which bounds a step's time.
pub const MIN_TURN_SPEED: f32 = 1.0;

/// One run, fully specified. The defaults are the paper's preset: 15 x 15 m, no obstacles,
/// random path, no buffer, 100 km, the heuristic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The file format version (`FORMAT`); files without it are version 1.
    pub format: u32,
    pub room: RoomSpec,
    pub obstacles: ObstacleSpec,
    /// Distance (m) from walls and obstacles at which a reset triggers.
    pub reset_buffer: f32,
    /// A path name, or `replay:FILE_OR_DIR` (resolved by the caller).
    pub path: String,
    /// Steps of 0.1 m the journey lasts, unless `distance_km` is given.
    pub steps: u64,
    /// Physical kilometres the journey lasts (instead of `steps`): the page's "run 100 km".
    pub distance_km: Option<f64>,
    pub seed: u64,
    /// Start pose [x, z, heading in degrees counter-clockwise from +x]; default: the room
    /// centre, facing +z.
    #[serde(deserialize_with = "start_pose")]
    pub start: Option<[f32; 3]>,
    pub controller: ControllerSpec,
    /// The virtual world (`virtual = "maze"`); the open plane by default.
    #[serde(rename = "virtual", skip_serializing_if = "VirtualSpec::is_open")]
    pub virtual_world: VirtualSpec,
    /// Degrees per second at which the user turns in place toward a new target (OpenRDW's
    /// walker: 90); absent = the paper's instant turn. Resets then take the time of their turn.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_speed: Option<f32>,
    /// A perceptual threshold set the controller's gains are clamped into
    /// (`sim::thresholds::SETS`: `steinicke-2010`, `grechkin-2016`); absent: the step's own
    /// clamps only. A study app that must stay unnoticed sets it (the C ABI's option).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<String>,
    /// Where each user starts (`[[users]]`); none: one user at `start`, or `crowd.count`
    /// placed by `crowd.placement`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub users: Vec<UserStart>,
    /// How many users and how they meet (`[crowd]`).
    #[serde(skip_serializing_if = "CrowdSpec::is_default")]
    pub crowd: CrowdSpec,
    /// More physical rooms, one or more users in each (OpenRDW2's separate spaces).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub spaces: Vec<SpaceSpec>,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            format: FORMAT,
            room: RoomSpec::default(),
            obstacles: ObstacleSpec::default(),
            reset_buffer: 0.0,
            path: "random".into(),
            steps: 1_000_000,
            distance_km: None,
            seed: 1,
            start: None,
            controller: ControllerSpec::default(),
            virtual_world: VirtualSpec::default(),
            turn_speed: None,
            thresholds: None,
            users: Vec::new(),
            crowd: CrowdSpec::default(),
            spaces: Vec::new(),
        }
    }
}

impl Scenario {
    /// Parses TOML; errors carry the key and line.
    pub fn from_toml(text: &str) -> Result<Self, Error> {
        let s: Scenario = toml::from_str(text).map_err(|e| {
            Error::invalid(
                "scenario",
                e.to_string().replace('\n', " ").trim().to_string(),
            )
        })?;
        s.check_format()?;
        Ok(s)
    }

    /// When the journey ends: `distance_km` if given, else `steps`.
    pub fn stop(&self) -> Stop {
        match self.distance_km {
            Some(km) => Stop::Distance {
                metres: km * 1000.0,
            },
            None => Stop::Steps(self.steps),
        }
    }
}

/// The most random obstacles a scenario may ask for (the paper uses 0 to 3): bounds the time
/// to place them or to say that they do not fit (under a second).
pub const MAX_RANDOM_OBSTACLES: usize = 64;
/// The most fixed obstacles a scenario may hold.
pub const MAX_FIXED_OBSTACLES: usize = 1000;
/// The longest journey in steps: 100,000 km.
pub const MAX_STEPS: u64 = 1_000_000_000;

/// The scenario format this build writes: 1 (fields `format` and `distance_km` were added
/// without changing the meaning of the rest; files without `format` read as 1).
pub const FORMAT: u32 = 1;

/// When a journey ends: the one rule of the CLI, the page and the benchmarks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stop {
    /// After this many steps.
    Steps(u64),
    /// Once this many metres were walked physically.
    Distance { metres: f64 },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typo_is_an_error_naming_the_key() {
        let err = Scenario::from_toml("stepz = 5").unwrap_err().to_string();
        assert!(err.contains("stepz"), "{err}");
        // The shape is a typed name: an unknown one fails as the file is read, naming the
        // line, the key and the names allowed.
        let err = Scenario::from_toml("[room]\nshape = \"hexagon\"")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("line 2")
                && err.contains("shape = \"hexagon\"")
                && err.contains("`cross`"),
            "{err}"
        );
        // Every spelling older files wrote still reads.
        for (name, kind) in [
            ("square", RoomKind::Rect),
            ("l", RoomKind::L),
            ("t", RoomKind::T),
        ] {
            let s = Scenario::from_toml(&format!("[room]\nshape = \"{name}\"")).unwrap();
            assert_eq!(s.room.shape, kind);
        }
        assert_eq!(
            RoomKind::ALL.map(RoomKind::name),
            ["rect", "L", "T", "cross", "polygon"]
        );
    }

    #[test]
    fn small_room_and_outside_obstacle_are_errors() {
        let mut s = Scenario::default();
        s.room.width = 1.0;
        s.room.depth = 1.0;
        s.reset_buffer = 0.5;
        assert!(
            s.space()
                .unwrap_err()
                .to_string()
                .contains("no room to walk")
        );
        let s = Scenario::from_toml("[[obstacles.fixed]]\nx = 7.0\nz = 0.0\nsize = 2.5").unwrap();
        let err = s.space().unwrap_err().to_string();
        assert!(
            err.contains("obstacles.fixed[0]") && err.contains("not fully inside"),
            "{err}"
        );
    }

    #[test]
    fn room_file_round_trip() {
        let mut s = Scenario::user_study();
        s.room = RoomSpec {
            shape: RoomKind::Polygon,
            polygon: vec![
                [-5.0, -5.0],
                [5.0, -5.0],
                [5.0, 0.35],
                [0.0, 0.35],
                [0.0, 5.0],
                [-5.0, 5.0],
            ],
            ..RoomSpec::default()
        };
        s.obstacles.fixed = vec![FixedObstacle::rect(-2.35, 1.05, 1.1, 0.6)];
        s.reset_buffer = 0.3;
        let text = s.room_file().unwrap();
        assert!(text.contains("2.35") && !text.contains("2.349"), "{text}");
        // Read into another scenario, the file replaces the room, obstacles and buffer only.
        let base = Scenario {
            seed: 9,
            ..Scenario::default()
        };
        let r = base.with_room_file(&text).unwrap();
        assert_eq!(
            (&r.room, &r.obstacles.fixed, r.reset_buffer),
            (&s.room, &s.obstacles.fixed, s.reset_buffer)
        );
        assert_eq!(
            (r.seed, r.steps, r.obstacles.random),
            (9, base.steps, base.obstacles.random)
        );
        r.space().unwrap();
        let err = base
            .with_room_file("[room]\ncolour = 1")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("room file") && err.contains("colour"),
            "{err}"
        );
    }

    #[test]
    fn polygon_obstacles_in_room_files() {
        let text = "[[obstacles.fixed]]\nx = 2.0\nz = 1.0\npolygon = [[0.0, 0.0], [1.5, 0.0], [0.0, 1.0]]\n";
        let base = Scenario::default();
        let s = base.with_room_file(text).unwrap();
        let o = &s.fixed_obstacles().unwrap()[0];
        assert_eq!(o.corners().len(), 3);
        assert!(o.contains(Vec2::new(2.2, 1.2)) && !o.contains(Vec2::new(3.2, 1.9)));
        // Written and read back unchanged; it walks.
        let again = base.with_room_file(&s.room_file().unwrap()).unwrap();
        assert_eq!(again.obstacles.fixed, s.obstacles.fixed);
        let mut walk = s.clone();
        walk.steps = 20_000;
        crate::testing::walk_in_free_space(&walk);
        // A polygon with a size is refused, naming the obstacle.
        let bad = base
            .with_room_file(&format!("{text}size = 2.0\n"))
            .and_then(|s| s.space())
            .unwrap_err()
            .to_string();
        assert!(
            bad.contains("obstacles.fixed[0]") && bad.contains("takes no size"),
            "{bad}"
        );
        let bow =
            "[[obstacles.fixed]]\nx = 0.0\nz = 3.0\npolygon = [[0, 0], [1, 1], [1, 0], [0, 1]]\n";
        let bad = base
            .with_room_file(bow)
            .and_then(|s| s.space())
            .unwrap_err()
            .to_string();
        assert!(
            bad.contains("obstacles.fixed[0]") && bad.contains("self-intersecting"),
            "{bad}"
        );
    }

    #[test]
    fn every_controller_walks_round_a_polygon_obstacle() {
        // A pentagon pillar at (2, 1) and an L-shaped counter in a corner, in the L room.
        let text = "[room]\nshape = \"L\"\nsize = 12.0\n\n[[obstacles.fixed]]\nx = -3.0\nz = 1.0\npolygon = [[0.6, 0.0], [0.19, 0.57], [-0.49, 0.35], [-0.49, -0.35], [0.19, -0.57]]\n\n[[obstacles.fixed]]\nx = -6.0\nz = -6.0\npolygon = [[0, 0], [3, 0], [3, 0.6], [0.6, 0.6], [0.6, 3], [0, 3]]\n";
        let room = Scenario::default().with_room_file(text).unwrap();
        for c in [
            "heuristic",
            "thomas-apf",
            "messinger-apf",
            "arc",
            "vis-poly",
            "none",
        ] {
            let mut s = room.clone();
            s.controller = crate::registry::Registry::builtin()
                .controller_spec(c)
                .unwrap();
            s.steps = 5_000;
            let j = crate::testing::walk_in_free_space(&s);
            assert!(j.sim.summary().physical_m > 100.0, "{c}");
        }
    }

    /// A polygon corner is `[x, z]`: a third number (a height, a typo) was dropped without a
    /// word, in scenario files and room files alike. Now refused, naming the key.
    #[test]
    fn a_corner_takes_two_numbers() {
        let room = "[room]\nshape = \"polygon\"\npolygon = [[0, 0], [4, 0, 1], [4, 4]]\n";
        let obstacle =
            "[[obstacles.fixed]]\nx = 2.0\nz = 1.0\npolygon = [[0, 0], [1, 0], [0, 1, 2]]\n";
        for text in [room, obstacle] {
            let e = Scenario::from_toml(text).unwrap_err().to_string();
            assert!(
                e.contains("polygon") && e.contains("two numbers") && !e.contains('\n'),
                "{e}"
            );
            let e = Scenario::default()
                .with_room_file(text)
                .unwrap_err()
                .to_string();
            assert!(
                e.starts_with("room file") && e.contains("two numbers"),
                "{e}"
            );
        }
        let one = "[room]\nshape = \"polygon\"\npolygon = [[0, 0], [4], [4, 4]]\n";
        assert!(Scenario::from_toml(one).is_err());
        let good = Scenario::from_toml(&room.replace("0, 1]", "0]")).unwrap();
        assert_eq!(good.room.polygon, [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]]);
        let s = Scenario::from_toml(&obstacle.replace("1, 2]", "1]")).unwrap();
        assert_eq!(
            s.obstacles.fixed[0].polygon.as_ref().unwrap()[2],
            [0.0, 1.0]
        );
    }

    /// The start is `[x, z, heading]`: a fourth number was dropped the same way.
    #[test]
    fn a_start_takes_three_numbers() {
        let e = Scenario::from_toml("start = [1.0, 2.0, 90.0, 5.0]")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("start") && e.contains("three numbers") && !e.contains('\n'),
            "{e}"
        );
        assert!(Scenario::from_toml("start = [1.0, 2.0]").is_err());
        let s = Scenario::from_toml("start = [1.0, 2.0, 90.0]").unwrap();
        assert_eq!(s.start, Some([1.0, 2.0, 90.0]));
        assert_eq!(Scenario::from_toml("seed = 2").unwrap().start, None);
        // JSON (the page, Python) writes none as null, and reads it back.
        let mut s = Scenario::default();
        s.obstacles.fixed = vec![FixedObstacle::square(1.0, 1.0, 1.0)];
        let json = serde_json::to_string(&s).unwrap();
        assert!(json.contains("\"start\":null"), "{json}");
        assert_eq!(serde_json::from_str::<Scenario>(&json).unwrap(), s);
        let json = r#"{"obstacles": {"fixed": [{"x": 1, "z": 1, "polygon": null}]}}"#;
        let read: Scenario = serde_json::from_str(json).unwrap();
        assert_eq!(read.obstacles.fixed[0].polygon, None);
    }

    #[test]
    fn toml_round_trip() {
        let s = Scenario::user_study();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(Scenario::from_toml(&text).unwrap(), s);
    }
}
