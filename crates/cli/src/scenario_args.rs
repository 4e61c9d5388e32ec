//! The scenario flags of `rdw eval` (and the Python package's `Scenario`), turned into a
//! `Scenario` by one rule: a flag overrides the `--scenario` file, which overrides the
//! paper's defaults.

use crate::load;
use clap::Args;
use rdw_core::scenario::VirtualSpec;
use rdw_core::{Error, Scenario};
use std::collections::HashSet;
use std::fmt::Display;
use std::path::PathBuf;

/// The scenario flags of `rdw eval` and the Python package's `Scenario`. Every flag
/// overrides the `--scenario` file, which overrides the paper's defaults.
#[derive(Args, Clone, Default)]
pub struct ScenarioArgs {
    /// A TOML scenario file (room, obstacles, path, steps, seed, start, controller).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Room: WxH in metres (e.g. 15x15), or a preset: square, L, T, cross, user-study.
    #[arg(long)]
    pub room: Option<String>,
    /// A room file: TOML with a [room] table (shape/width/depth/size/polygon) and optional [[obstacles.fixed]].
    #[arg(long, conflicts_with = "room")]
    pub room_file: Option<PathBuf>,
    /// An OpenRDW2 tracking-space file (`TrackingSpaces/*.txt`): its room or separate rooms,
    /// obstacles and users' starts replace the scenario's (`Scenario::from_openrdw2`).
    #[arg(long, conflicts_with_all = ["room", "room_file"])]
    pub openrdw2: Option<PathBuf>,
    /// Number of random square obstacles, re-placed every 1,000 steps.
    #[arg(long, allow_negative_numbers = true)]
    pub obstacles: Option<usize>,
    /// Side of the random obstacles, metres.
    #[arg(long, allow_negative_numbers = true)]
    pub obstacle_size: Option<f32>,
    /// Reset when the next step would come closer than this to a wall or obstacle, metres.
    #[arg(long, allow_negative_numbers = true)]
    pub reset_buffer: Option<f32>,
    /// Virtual path: office, exploration-small, exploration-large, long-walk, random, straight, or replay:FILE_OR_DIR.
    #[arg(long)]
    pub path: Option<String>,
    /// Steps of 0.1 m (1,000,000 = 99.25 km on the paper's preset, where the last bit of
    /// each leg is shorter).
    #[arg(long, allow_negative_numbers = true)]
    pub steps: Option<u64>,
    /// Stop after this many physical kilometres instead of a number of steps (the page's rule).
    #[arg(long, conflicts_with = "steps", allow_negative_numbers = true)]
    pub distance: Option<f64>,
    /// Random seed (path and obstacles).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Start pose X,Z,HEADING_DEG (heading counter-clockwise from +x).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Virtual world: open (the paper's plane), furnished, offices, maze, or a room file
    /// (the --room-file schema) drawn as the virtual layout. In a layout the path follows its
    /// navigation graph.
    #[arg(long = "virtual")]
    pub virtual_world: Option<String>,
    /// Turn in place toward each new target at this many degrees per second (OpenRDW's walker:
    /// 90) instead of instantly, with the controller's rotation gain; resets take time too.
    #[arg(long, allow_negative_numbers = true)]
    pub turn_speed: Option<f32>,
}

impl ScenarioArgs {
    /// The files these flags name: `--scenario`, `--room-file` and a `--virtual` room file
    /// (the scenario's own inputs come from `output::scenario_inputs`).
    pub fn inputs(&self) -> rdw_io::Inputs {
        let mut inputs = rdw_io::Inputs::new();
        for (flag, p) in [
            ("scenario", &self.scenario),
            ("room-file", &self.room_file),
            ("openrdw2", &self.openrdw2),
        ] {
            if let Some(p) = p {
                inputs.add(format!("--{flag} {}", p.display()), p);
            }
        }
        if let Some(v) = &self.virtual_world
            && std::path::Path::new(v).is_file()
        {
            inputs.add(format!("--virtual {v}"), v);
        }
        inputs
    }

    /// The scenario these flags describe. A flag that changes a value a file gave says so on
    /// stderr, in the words the user and the file wrote.
    pub fn resolve(&self) -> Result<Scenario, Error> {
        let mut s = match &self.scenario {
            Some(p) => load::scenario_file(p)?,
            None => Scenario::default(),
        };
        // The keys the files give: a default the file left alone is not the file's value.
        let keys: HashSet<String> = [&self.scenario, &self.room_file]
            .into_iter()
            .flatten()
            .flat_map(|p| load::file_keys(p))
            .collect();
        if let Some(r) = &self.room {
            let before = s.clone();
            s.set_room(r)?;
            // What the preset replaces (the user study's: its obstacles, buffer and steps too)
            // that the file gave.
            let replaced: Vec<&str> = [
                ("room", "room"),
                ("obstacles", "obstacles"),
                ("reset_buffer", "reset buffer"),
                ("steps", "steps"),
            ]
            .into_iter()
            .filter(|(k, _)| (*k == "room" || r == "user-study") && keys.contains(*k))
            .map(|(_, words)| words)
            .collect();
            if s != before && !replaced.is_empty() {
                rdw_io::errln!(
                    "note: --room {r} replaces the scenario file's {}",
                    replaced.join(", ")
                )?;
            }
        }
        if let Some(f) = &self.room_file {
            s = load::room_file(f, s)?;
        }
        if let Some(f) = &self.openrdw2 {
            s = load::openrdw2(f, s)?;
        }
        let note = |flag: &str, given: &dyn Display, key: &str, file: &dyn Display| {
            if keys.contains(key) {
                rdw_io::errln!("note: --{flag} {given} overrides the file's {key} = {file}")?;
            }
            Ok::<(), Error>(())
        };
        // A flag wins over a file; the note only when it changes the file's value.
        macro_rules! set {
            ($flag:literal, $key:literal, $slot:expr, $v:expr) => {{
                let v = $v;
                if $slot != v {
                    note($flag, &v, $key, &$slot)?;
                }
                $slot = v;
            }};
        }
        if let Some(n) = self.obstacles {
            set!("obstacles", "obstacles.random", s.obstacles.random, n);
        }
        if let Some(v) = self.obstacle_size {
            set!("obstacle-size", "obstacles.size", s.obstacles.size, v);
        }
        if let Some(v) = self.reset_buffer {
            set!("reset-buffer", "reset_buffer", s.reset_buffer, v);
        }
        if let Some(v) = &self.path {
            set!("path", "path", s.path, v.clone());
        }
        if let Some(v) = self.steps {
            set!("steps", "steps", s.steps, v);
            s.distance_km = None;
        }
        if let Some(v) = self.distance {
            if s.distance_km != Some(v) {
                let file = s.distance_km.map_or("none".into(), |d| d.to_string());
                note("distance", &v, "distance_km", &file)?;
            }
            s.distance_km = Some(v);
        }
        if let Some(v) = self.seed {
            set!("seed", "seed", s.seed, v);
        }
        if let Some(v) = &self.virtual_world {
            let path = std::path::Path::new(v);
            let spec = if path.is_file() {
                layout_file(path)?
            } else {
                VirtualSpec::Preset(v.clone())
            };
            if s.virtual_world != spec {
                let file = match &s.virtual_world {
                    VirtualSpec::Preset(p) => p.clone(),
                    VirtualSpec::Layout(_) => "(a layout)".into(),
                };
                note("virtual", v, "virtual", &file)?;
            }
            s.virtual_world = spec;
        }
        if let Some(v) = self.turn_speed {
            if s.turn_speed != Some(v) {
                let file = s.turn_speed.map_or("none".into(), |w| w.to_string());
                note("turn-speed", &v, "turn_speed", &file)?;
            }
            s.turn_speed = Some(v);
        }
        if let Some(v) = &self.start {
            let parts: Vec<Result<f32, _>> =
                v.split(',').map(|x| x.trim().parse::<f32>()).collect();
            match parts.as_slice() {
                [Ok(x), Ok(z), Ok(h)] => {
                    let start = Some([*x, *z, *h]);
                    if s.start != start {
                        let file = s
                            .start
                            .map_or("none".into(), |[x, z, h]| format!("{x},{z},{h}"));
                        note("start", v, "start", &file)?;
                    }
                    s.start = start;
                }
                _ => {
                    return Err(Error::invalid(
                        "start",
                        format!("expected X,Z,HEADING_DEG (three numbers), got '{v}'"),
                    ));
                }
            }
        }
        Ok(s)
    }
}

/// A layout file (`--virtual FILE`, the room-file schema) read by the core's reader
/// (`VirtualLayoutSpec::from_room_file`), which refuses the keys a layout cannot hold; errors
/// name `virtual` and the file.
fn layout_file(path: &std::path::Path) -> Result<rdw_core::scenario::VirtualSpec, Error> {
    let named = |m: String| Error::invalid("virtual", format!("{}: {m}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| named(e.to_string()))?;
    let layout =
        rdw_core::scenario::VirtualLayoutSpec::from_room_file(&text).map_err(|e| match e {
            Error::Invalid { message, .. } => named(message),
            e => e,
        })?;
    Ok(rdw_core::scenario::VirtualSpec::Layout(layout))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--virtual FILE` dropped every key of the file but the room and obstacles: a layout
    /// file's `steps = 500` walked the default million steps. Refused now, naming the key;
    /// the repository's room files still read as layouts.
    #[test]
    fn a_layout_file_with_steps_is_refused() {
        let dir = std::env::temp_dir().join(format!("rdw-layout-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("layout.toml");
        std::fs::write(&file, "steps = 500\n[room]\nwidth = 12.0\ndepth = 9.0\n").unwrap();
        let args = |v: &std::path::Path| ScenarioArgs {
            virtual_world: Some(v.display().to_string()),
            ..ScenarioArgs::default()
        };
        let e = args(&file).resolve().err().map(|e| e.to_string());
        std::fs::remove_dir_all(&dir).unwrap();
        let e = e.expect("the layout file's steps were dropped");
        assert!(e.starts_with("virtual: ") && e.contains("`steps`"), "{e}");
        let room =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../rooms/user-study.toml");
        let s = args(&room).resolve().unwrap();
        assert!(matches!(
            s.virtual_world,
            rdw_core::scenario::VirtualSpec::Layout(_)
        ));
        assert_eq!(s.steps, Scenario::default().steps);
    }
}
