//! Virtual paths: where the next virtual target goes (paper Table "Path generating methods",
//! SPEC section 4), plus an endless straight line and the replay of recorded walks.
//!
//! Every model yields legs: turn by `turn` from the current virtual heading, then walk
//! `distance`. Because the user always reaches each target exactly, the virtual path depends
//! only on the legs, so two controllers given the same seed walk the same virtual path.

use crate::error::Error;
use crate::geom::math::signed_angle;
use glam::Vec2;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::f32::consts::{FRAC_PI_2, PI};
use std::sync::Arc;

/// One virtual segment: a turn on the spot (radians, counter-clockwise positive), then a walk.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    pub turn: f32,
    pub distance: f32,
}

/// A path-generating method. Its serde names (`office`, `long-walk`, ...) are the one table of
/// the names scenario files, the CLI, the page and Python use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathModel {
    /// unif(2, 8) m, a right angle left or right (the office-building corridor walk).
    Office,
    /// unif(2, 6) m, unif(-pi, pi).
    ExplorationSmall,
    /// unif(8, 12) m, unif(-pi, pi).
    ExplorationLarge,
    /// 1000 m, unif(-pi, pi).
    LongWalk,
    /// unif(2, 12) m, unif(-pi, pi): the paper's default.
    Random,
    /// One endless straight line (beyond the paper).
    Straight,
    /// Legs taken from recorded walks, in order, looping at the end (`replay:FILE_OR_DIR`,
    /// resolved by the registry's path prefix).
    #[serde(skip)]
    Replay(Arc<[Leg]>),
}

/// How the names list a replay: a prefix with its argument.
pub const REPLAY_NAME: &str = "replay:FILE_OR_DIR";

impl PathModel {
    /// The generated paths, in the order the menus list them.
    pub const GENERATED: [PathModel; 6] = [
        PathModel::Office,
        PathModel::ExplorationSmall,
        PathModel::ExplorationLarge,
        PathModel::LongWalk,
        PathModel::Random,
        PathModel::Straight,
    ];

    /// Every name a scenario's `path` takes: the generated ones, then `replay:FILE_OR_DIR`.
    pub fn names() -> Vec<String> {
        let mut v: Vec<String> = Self::GENERATED.iter().map(PathModel::name).collect();
        v.push(REPLAY_NAME.into());
        v
    }

    /// Parses a generated path's name (replays are built with `replay`).
    pub fn from_name(name: &str) -> Result<Self, Error> {
        crate::scenario::from_serde_name(name).ok_or_else(|| {
            Error::invalid(
                "path",
                format!(
                    "unknown path '{name}' (allowed: {})",
                    Self::names().join(", ")
                ),
            )
        })
    }

    /// The name, as `from_name` takes it (`replay` for a replay).
    pub fn name(&self) -> String {
        match self {
            PathModel::Replay(_) => "replay".into(),
            m => crate::scenario::serde_name(m),
        }
    }

    /// A replay of recorded legs; fails if there are none.
    pub fn replay(legs: Vec<Leg>) -> Result<Self, Error> {
        if legs.is_empty() {
            return Err(Error::invalid(
                "path",
                "the replay holds no walk of 0.5 m or more",
            ));
        }
        Ok(PathModel::Replay(legs.into()))
    }
}

/// A path model and its position in a replay.
#[derive(Clone, Debug)]
pub struct PathGen {
    model: PathModel,
    cursor: usize,
}

impl PathGen {
    pub fn new(model: PathModel) -> Self {
        PathGen { model, cursor: 0 }
    }

    pub fn model(&self) -> &PathModel {
        &self.model
    }

    /// The next leg.
    pub fn next_leg(&mut self, rng: &mut impl rand::Rng) -> Leg {
        let any_dir = |rng: &mut dyn FnMut() -> f32| -PI + 2.0 * PI * rng();
        let mut u = || rng.random::<f32>();
        match &self.model {
            PathModel::Office => {
                let distance = 2.0 + 6.0 * u();
                let turn = if u() < 0.5 { -FRAC_PI_2 } else { FRAC_PI_2 };
                Leg { turn, distance }
            }
            PathModel::ExplorationSmall => Leg {
                distance: 2.0 + 4.0 * u(),
                turn: any_dir(&mut u),
            },
            PathModel::ExplorationLarge => Leg {
                distance: 8.0 + 4.0 * u(),
                turn: any_dir(&mut u),
            },
            PathModel::LongWalk => Leg {
                distance: 1000.0,
                turn: any_dir(&mut u),
            },
            PathModel::Random => Leg {
                distance: 2.0 + 10.0 * u(),
                turn: any_dir(&mut u),
            },
            PathModel::Straight => Leg {
                distance: 1.0e6,
                turn: 0.0,
            },
            PathModel::Replay(legs) => {
                let leg = legs[self.cursor % legs.len()];
                self.cursor = (self.cursor + 1) % legs.len();
                leg
            }
        }
    }
}

/// Minimum spacing (m) of the waypoints kept from a recording: the raw samples are ~3 cm
/// apart (30 Hz), shorter than one 0.1 m step, so we keep a point each 0.5 m walked.
pub const REPLAY_SPACING: f32 = 0.5;

/// The largest coordinate (m) of a recorded position: legs between farther points would
/// overflow f32 lengths (found by the fuzzer: 1e38 gave an infinite leg).
pub const MAX_REPLAY_COORD: f32 = 1.0e6;

/// Parses one `user_virtual_positions.csv` (lines `x, z`, no header; blank lines ignored).
/// `name` appears in errors, with the 1-based line number.
pub fn parse_positions_csv(name: &str, text: &str) -> Result<Vec<Vec2>, Error> {
    // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first number.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let bad = || {
            Error::invalid(
                format!("{name} line {}", i + 1),
                format!("expected 'x, z' (two numbers), found '{line}'"),
            )
        };
        let mut it = line.split(',').map(str::trim);
        let (Some(x), Some(z), None) = (it.next(), it.next(), it.next()) else {
            return Err(bad());
        };
        let (Ok(x), Ok(z)) = (x.parse::<f32>(), z.parse::<f32>()) else {
            return Err(bad());
        };
        if !x.is_finite() || !z.is_finite() {
            return Err(bad());
        }
        if x.abs() > MAX_REPLAY_COORD || z.abs() > MAX_REPLAY_COORD {
            return Err(Error::invalid(
                format!("{name} line {}", i + 1),
                format!("({x}, {z}) is more than {MAX_REPLAY_COORD} m from the origin"),
            ));
        }
        out.push(Vec2::new(x, z));
    }
    if out.len() < 2 {
        return Err(Error::invalid(
            name,
            "a recorded walk needs at least two positions",
        ));
    }
    Ok(out)
}

/// Turns recorded positions into legs: waypoints every `REPLAY_SPACING` metres, the first
/// leg straight ahead, each later turn the change of direction between consecutive legs.
pub fn legs_from_positions(points: &[Vec2]) -> Vec<Leg> {
    let mut way = vec![points[0]];
    for p in &points[1..] {
        if (*p - *way.last().unwrap()).length() >= REPLAY_SPACING {
            way.push(*p);
        }
    }
    let mut legs = Vec::new();
    let mut prev: Option<Vec2> = None;
    for w in way.windows(2) {
        let d = w[1] - w[0];
        let turn = match prev {
            None => 0.0,
            Some(pd) => signed_angle(pd, d),
        };
        legs.push(Leg {
            turn,
            distance: d.length(),
        });
        prev = Some(d);
    }
    legs
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn random_legs_in_range() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        let mut g = PathGen::new(PathModel::Random);
        for _ in 0..1000 {
            let l = g.next_leg(&mut rng);
            assert!((2.0..=12.0).contains(&l.distance));
            assert!((-PI..=PI).contains(&l.turn));
        }
        let mut g = PathGen::new(PathModel::Office);
        for _ in 0..100 {
            let l = g.next_leg(&mut rng);
            assert!((l.turn.abs() - FRAC_PI_2).abs() < 1e-6 && (2.0..=8.0).contains(&l.distance));
        }
    }

    #[test]
    fn csv_errors_name_the_line() {
        let err = parse_positions_csv("walk.csv", "1.0, 2.0\n\n3.0; 4.0\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("walk.csv line 3"), "{err}");
        assert!(
            PathModel::from_name("randm")
                .unwrap_err()
                .to_string()
                .contains("allowed")
        );
    }

    /// A fuzzer's find: 1e38 parsed, and the leg between it and 1.8e19 was infinite.
    #[test]
    fn csv_coordinates_are_bounded() {
        let err = parse_positions_csv("w.csv", "18446744073709551615,1e38\n0,0\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("w.csv line 1") && err.contains("from the origin"),
            "{err}"
        );
        let pts = parse_positions_csv("w.csv", "1e6,0\n-1e6,0\n").unwrap();
        assert!(
            legs_from_positions(&pts)
                .iter()
                .all(|l| l.distance.is_finite())
        );
    }

    #[test]
    fn legs_follow_square_walk() {
        let pts: Vec<Vec2> = (0..=40)
            .map(|i| Vec2::new((i as f32 * 0.1).min(2.0), (i as f32 * 0.1 - 2.0).max(0.0)))
            .collect();
        let legs = legs_from_positions(&pts);
        let total: f32 = legs.iter().map(|l| l.distance).sum();
        assert!((total - 4.0).abs() < 0.3, "{total}");
        assert!(
            legs.iter().any(|l| (l.turn - FRAC_PI_2).abs() < 0.3),
            "{legs:?}"
        );
    }
}
