//! A scenario: everything that fixes a run (room, obstacles, path, controller names, seed),
//! as one serde value. The CLI reads it from TOML, the page from its URL; unknown keys are
//! errors so a typo never silently falls back to a default.

use crate::error::Error;
use crate::space::{Obstacle, RoomShape, Space};
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// The room's boundary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RoomSpec {
    /// rect, L, T, cross, or polygon.
    pub shape: String,
    /// Width (x) and depth (z) of a rect, metres.
    pub width: f32,
    pub depth: f32,
    /// Side of the square an L, T or cross is drawn in.
    pub size: f32,
    /// The vertices of a polygon room, [x, z] each.
    pub polygon: Vec<[f32; 2]>,
}

impl Default for RoomSpec {
    fn default() -> Self {
        RoomSpec {
            shape: "rect".into(),
            width: 15.0,
            depth: 15.0,
            size: 15.0,
            polygon: Vec::new(),
        }
    }
}

/// The names `RoomSpec::shape` accepts.
pub const ROOM_SHAPES: &str = "rect, L, T, cross, polygon";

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
        Ok(match self.shape.as_str() {
            "rect" | "square" => RoomShape::Rect {
                width: pos("room.width", self.width)?,
                depth: pos("room.depth", self.depth)?,
            },
            "L" | "l" => RoomShape::L {
                size: pos("room.size", self.size)?,
            },
            "T" | "t" => RoomShape::T {
                size: pos("room.size", self.size)?,
            },
            "cross" => RoomShape::Cross {
                size: pos("room.size", self.size)?,
            },
            "polygon" => {
                RoomShape::Polygon(self.polygon.iter().map(|p| Vec2::new(p[0], p[1])).collect())
            }
            other => {
                return Err(Error::invalid(
                    "room.shape",
                    format!("unknown shape '{other}' (allowed: {ROOM_SHAPES})"),
                ));
            }
        })
    }
}

/// A fixed obstacle: a `width` x `depth` rectangle (or a `size` square) centred at (x, z).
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
}

impl Default for ObstacleSpec {
    fn default() -> Self {
        ObstacleSpec {
            random: 0,
            size: 2.5,
            replace_every: 1000,
            fixed: Vec::new(),
        }
    }
}

/// Part names of the controller (see `parts`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    pub translation: String,
    pub reset: String,
    pub curvature: String,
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

/// One run, fully specified. The defaults are the paper's preset: 15 x 15 m, no obstacles,
/// random path, no buffer, 100 km, the heuristic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    pub room: RoomSpec,
    pub obstacles: ObstacleSpec,
    /// Distance (m) from walls and obstacles at which a reset triggers.
    pub reset_buffer: f32,
    /// A path name, or `replay:FILE_OR_DIR` (resolved by the caller).
    pub path: String,
    pub steps: u64,
    pub seed: u64,
    /// Start pose [x, z, heading in degrees counter-clockwise from +x]; default: the room
    /// centre, facing +z.
    pub start: Option<[f32; 3]>,
    pub controller: ControllerSpec,
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            room: RoomSpec::default(),
            obstacles: ObstacleSpec::default(),
            reset_buffer: 0.0,
            path: "random".into(),
            steps: 1_000_000,
            seed: 1,
            start: None,
            controller: ControllerSpec::default(),
        }
    }
}

impl Scenario {
    /// The paper's user-study room: 8 x 8 m, two fixed 1.5 m off-limit squares, a 0.5 m
    /// reset buffer, walks of 100 m. The paper does not give the squares' places; we put them
    /// on a diagonal, 2 m from the centre each way.
    pub fn user_study() -> Self {
        let sq = |x, z| FixedObstacle {
            x,
            z,
            size: Some(1.5),
            width: None,
            depth: None,
        };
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

    /// Parses TOML; errors carry the key and line.
    pub fn from_toml(text: &str) -> Result<Self, Error> {
        toml::from_str(text).map_err(|e| {
            Error::invalid(
                "scenario",
                e.to_string().replace('\n', " ").trim().to_string(),
            )
        })
    }

    /// The fixed obstacles as geometry.
    pub fn fixed_obstacles(&self) -> Result<Vec<Obstacle>, Error> {
        self.obstacles
            .fixed
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let w = f.width.or(f.size).unwrap_or(self.obstacles.size);
                let d = f.depth.or(f.size).unwrap_or(self.obstacles.size);
                if !(w.is_finite()
                    && d.is_finite()
                    && w > 0.0
                    && d > 0.0
                    && f.x.is_finite()
                    && f.z.is_finite())
                {
                    return Err(Error::invalid(
                        format!("obstacles.fixed[{i}]"),
                        "needs finite x, z and a positive size",
                    ));
                }
                Ok(Obstacle {
                    centre: Vec2::new(f.x, f.z),
                    half: Vec2::new(w / 2.0, d / 2.0),
                })
            })
            .collect()
    }

    /// Checks the values that do not need the path or the controller, and builds the room.
    pub fn space(&self) -> Result<Space, Error> {
        check_reset_buffer(self.reset_buffer)?;
        if self.obstacles.random > 0
            && !(self.obstacles.size.is_finite() && self.obstacles.size > 0.0)
        {
            return Err(Error::invalid(
                "obstacles.size",
                format!(
                    "must be a positive number of metres, got {}",
                    self.obstacles.size
                ),
            ));
        }
        let mut space = Space::new(&self.room.shape()?)?;
        check_room_fits_buffer(&space, self.reset_buffer, "room")?;
        space
            .set_obstacles(self.fixed_obstacles()?)
            .map_err(|e| match e {
                Error::Invalid { field, message } => Error::Invalid {
                    field: field.replace("obstacles[", "obstacles.fixed["),
                    message,
                },
                e => e,
            })?;
        Ok(space)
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
    let need = buffer + crate::sim::STEP + crate::space::SURFACE_EPS;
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

    #[test]
    fn typo_is_an_error_naming_the_key() {
        let err = Scenario::from_toml("stepz = 5").unwrap_err().to_string();
        assert!(err.contains("stepz"), "{err}");
        let err = Scenario::from_toml("[room]\nshape = \"hexagon\"")
            .unwrap()
            .space()
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("room.shape") && err.contains("allowed"),
            "{err}"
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
    fn toml_round_trip() {
        let s = Scenario::user_study();
        let text = toml::to_string(&s).unwrap();
        assert_eq!(Scenario::from_toml(&text).unwrap(), s);
    }
}
