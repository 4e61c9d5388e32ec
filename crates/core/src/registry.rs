//! The open registry: controller names -> constructors, each with a one-line description and
//! its citation, shown by the CLI's help and the page's menus; prefix resolvers for names that
//! carry an argument (`rl:FILE`, `replay:FILE_OR_DIR`); and the builder of a journey from a
//! scenario. `Registry::builtin()` holds the paper's heuristics; outside code registers its
//! own (see `examples/own_controller.rs`).

use crate::error::Error;
pub use crate::scenario::Slot;
use crate::scenario::{ControllerSpec, Problem, Scenario};
use crate::sim::crowd::{Crowd, CrowdJourney};
use crate::sim::driven::{Driven, Targets};
use crate::sim::path::{PathGen, PathModel};
use crate::sim::session::Session;
use crate::sim::step::path_rng;
use crate::sim::thresholds::{Clamped, Thresholds};
use crate::sim::walker::Walker;
use crate::sim::world::WorldWalk;
use crate::sim::{
    Controller, CurvatureGain, Journey, Parts, Redirector, ResetPolicy, Sim, TranslationGain,
};
use serde::{Deserialize, Serialize};

/// The threshold set a scenario names, or the error naming `thresholds` and the sets.
fn thresholds_of(s: &Scenario) -> Result<Option<Thresholds>, Error> {
    let Some(name) = &s.thresholds else {
        return Ok(None);
    };
    Thresholds::named(name).map(Some).ok_or_else(|| {
        let names: Vec<&str> = crate::sim::thresholds::SETS
            .iter()
            .map(|t| t.name)
            .collect();
        Error::invalid(
            "thresholds",
            format!("unknown set '{name}' (allowed: {})", names.join(", ")),
        )
    })
}

/// A built part, for one slot.
pub enum Part {
    Translation(Box<dyn TranslationGain>),
    Reset(Box<dyn ResetPolicy>),
    Curvature(Box<dyn CurvatureGain>),
}

impl Part {
    pub fn slot(&self) -> Slot {
        match self {
            Part::Translation(_) => Slot::Translation,
            Part::Reset(_) => Slot::Reset,
            Part::Curvature(_) => Slot::Curvature,
        }
    }
}

/// What the help and the menus show of an entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// The name it is built by (for a prefix resolver: the prefix, e.g. `rl:`).
    pub name: String,
    /// One line: what it does.
    pub description: String,
    /// Where it comes from: authors, year (and venue).
    pub citation: String,
}

impl Info {
    pub fn new(name: &str, description: &str, citation: &str) -> Self {
        Info {
            name: name.into(),
            description: description.into(),
            citation: citation.into(),
        }
    }
}

/// Builds parts and redirectors from the text after a prefix (`rl:` + a model file).
pub trait Resolver: Send + Sync {
    /// The part for `slot` named by `arg`.
    fn part(&self, arg: &str, slot: Slot) -> Result<Part, Error>;
    /// A whole redirector named by `arg` (given for all three slots), if this resolver
    /// makes those; `None` builds the three parts one by one instead.
    fn whole(&self, _arg: &str) -> Result<Option<Box<dyn Redirector>>, Error> {
        Ok(None)
    }
}

type PartCtor = Box<dyn Fn() -> Part + Send + Sync>;
type RedirectorCtor = Box<dyn Fn() -> Box<dyn Redirector> + Send + Sync>;
type PathResolver = Box<dyn Fn(&str) -> Result<PathModel, Error> + Send + Sync>;

struct PartEntry {
    slot: Slot,
    info: Info,
    aliases: Vec<String>,
    make: PartCtor,
}

/// Names -> constructors; see the module comment.
#[derive(Default)]
pub struct Registry {
    parts: Vec<PartEntry>,
    redirectors: Vec<(Info, RedirectorCtor)>,
    presets: Vec<(Info, ControllerSpec)>,
    prefixes: Vec<(Info, Box<dyn Resolver>)>,
    paths: Vec<(Info, PathResolver)>,
}

impl Registry {
    /// No entries at all.
    pub fn empty() -> Self {
        Registry::default()
    }

    /// Registers a part for `slot`; a later entry of the same name replaces the earlier.
    pub fn register_part(
        &mut self,
        slot: Slot,
        info: Info,
        make: impl Fn() -> Part + Send + Sync + 'static,
    ) -> &mut Self {
        self.parts
            .retain(|e| !(e.slot == slot && e.info.name == info.name));
        self.parts.push(PartEntry {
            slot,
            info,
            aliases: Vec::new(),
            make: Box::new(make),
        });
        self
    }

    /// Another name for a registered part (accepted, not listed).
    pub fn alias(&mut self, slot: Slot, alias: &str, name: &str) -> &mut Self {
        if let Some(e) = self
            .parts
            .iter_mut()
            .find(|e| e.slot == slot && e.info.name == name)
        {
            e.aliases.push(alias.into());
        }
        self
    }

    /// Registers a whole redirector, named in all three slots of a `ControllerSpec`.
    pub fn register_redirector(
        &mut self,
        info: Info,
        make: impl Fn() -> Box<dyn Redirector> + Send + Sync + 'static,
    ) -> &mut Self {
        self.redirectors.retain(|(i, _)| i.name != info.name);
        self.redirectors.push((info, Box::new(make)));
        self
    }

    /// Registers a named combination of parts (`--controller NAME`).
    pub fn register_preset(&mut self, info: Info, spec: ControllerSpec) -> &mut Self {
        self.presets.retain(|(i, _)| i.name != info.name);
        self.presets.push((info, spec));
        self
    }

    /// Registers a resolver for part names starting with `info.name` (e.g. `rl:`).
    pub fn register_prefix(&mut self, info: Info, resolver: impl Resolver + 'static) -> &mut Self {
        self.prefixes.retain(|(i, _)| i.name != info.name);
        self.prefixes.push((info, Box::new(resolver)));
        self
    }

    /// Registers a resolver for path names starting with `info.name` (e.g. `replay:`).
    pub fn register_path_prefix(
        &mut self,
        info: Info,
        resolve: impl Fn(&str) -> Result<PathModel, Error> + Send + Sync + 'static,
    ) -> &mut Self {
        self.paths.retain(|(i, _)| i.name != info.name);
        self.paths.push((info, Box::new(resolve)));
        self
    }

    /// The parts registered for `slot`, in registration order.
    pub fn parts(&self, slot: Slot) -> impl Iterator<Item = &Info> {
        self.parts
            .iter()
            .filter(move |e| e.slot == slot)
            .map(|e| &e.info)
    }
    /// The whole redirectors.
    pub fn redirectors(&self) -> impl Iterator<Item = &Info> {
        self.redirectors.iter().map(|(i, _)| i)
    }
    /// The presets and the parts they name.
    pub fn presets(&self) -> impl Iterator<Item = (&Info, &ControllerSpec)> {
        self.presets.iter().map(|(i, s)| (i, s))
    }
    /// The part-name prefixes.
    pub fn prefixes(&self) -> impl Iterator<Item = &Info> {
        self.prefixes.iter().map(|(i, _)| i)
    }
    /// The path-name prefixes.
    pub fn path_prefixes(&self) -> impl Iterator<Item = &Info> {
        self.paths.iter().map(|(i, _)| i)
    }

    /// What follows the registered part prefix `name` starts with (`rl:m.onnx` -> `m.onnx`):
    /// the file a prefixed part reads, for callers that check or hash inputs.
    pub fn prefix_arg<'a>(&self, name: &'a str) -> Option<&'a str> {
        self.prefixes()
            .find_map(|p| name.strip_prefix(p.name.as_str()))
    }
    /// The same for a path name (`replay:walks` -> `walks`).
    pub fn path_prefix_arg<'a>(&self, path: &'a str) -> Option<&'a str> {
        self.path_prefixes()
            .find_map(|p| path.strip_prefix(p.name.as_str()))
    }

    fn allowed(&self, slot: Slot) -> String {
        let mut v: Vec<String> = self.parts(slot).map(|i| i.name.clone()).collect();
        v.extend(self.prefixes().map(|i| format!("{}FILE", i.name)));
        v.join(", ")
    }

    /// Builds the part `name` for `slot`.
    pub fn part(&self, slot: Slot, name: &str) -> Result<Part, Error> {
        if let Some(e) = self.parts.iter().find(|e| {
            e.slot == slot && (e.info.name == name || e.aliases.iter().any(|a| a == name))
        }) {
            return Ok((e.make)());
        }
        for (info, r) in &self.prefixes {
            if let Some(arg) = name.strip_prefix(info.name.as_str()) {
                let p = r.part(arg, slot)?;
                if p.slot() != slot {
                    return Err(Error::invalid(
                        slot.name(),
                        format!("{name} built a {} part", p.slot()),
                    ));
                }
                return Ok(p);
            }
        }
        let hint = if self.redirectors.iter().any(|(i, _)| i.name == name) {
            " (a whole controller: give it for all three parts, or --controller)"
        } else {
            ""
        };
        Err(Error::invalid(
            slot.name(),
            format!(
                "unknown {slot} '{name}' (allowed: {}){hint}",
                self.allowed(slot)
            ),
        ))
    }

    /// Builds the controller a spec names: a whole redirector when all three slots name the
    /// same registered redirector (or a prefix resolver makes one), else three parts.
    pub fn controller(&self, spec: &ControllerSpec) -> Result<Controller, Error> {
        if let Some(name) = spec.whole_name() {
            if let Some((_, make)) = self.redirectors.iter().find(|(i, _)| i.name == name) {
                return Ok(Controller::new(make(), spec.clone()));
            }
            for (info, r) in &self.prefixes {
                if let Some(arg) = name.strip_prefix(info.name.as_str())
                    && let Some(whole) = r.whole(arg)?
                {
                    return Ok(Controller::new(whole, spec.clone()));
                }
            }
        }
        let translation = match self.part(Slot::Translation, &spec.translation)? {
            Part::Translation(p) => p,
            _ => unreachable!("part() checks the slot"),
        };
        let reset = match self.part(Slot::Reset, &spec.reset)? {
            Part::Reset(p) => p,
            _ => unreachable!("part() checks the slot"),
        };
        let curvature = match self.part(Slot::Curvature, &spec.curvature)? {
            Part::Curvature(p) => p,
            _ => unreachable!("part() checks the slot"),
        };
        Ok(Controller::new(
            Box::new(Parts {
                translation,
                reset,
                curvature,
            }),
            spec.clone(),
        ))
    }

    /// The spec `--controller NAME` means: a preset, a whole redirector, or a prefixed name
    /// (a joint `rl:FILE`) given for all three parts.
    pub fn controller_spec(&self, name: &str) -> Result<ControllerSpec, Error> {
        if let Some((_, s)) = self.presets.iter().find(|(i, _)| i.name == name) {
            return Ok(s.clone());
        }
        if self.redirectors.iter().any(|(i, _)| i.name == name)
            || self
                .prefixes
                .iter()
                .any(|(i, _)| name.starts_with(i.name.as_str()))
        {
            return Ok(ControllerSpec::whole(name));
        }
        let mut allowed: Vec<String> = self.presets.iter().map(|(i, _)| i.name.clone()).collect();
        allowed.extend(self.redirectors.iter().map(|(i, _)| i.name.clone()));
        allowed.extend(self.prefixes().map(|i| format!("{}FILE", i.name)));
        Err(Error::invalid(
            "controller",
            format!(
                "unknown controller '{name}' (allowed: {})",
                allowed.join(", ")
            ),
        ))
    }

    /// Resolves a path name: a generated path, or a registered prefix (`replay:`).
    pub fn path(&self, name: &str) -> Result<PathModel, Error> {
        for (info, resolve) in &self.paths {
            if let Some(arg) = name.strip_prefix(info.name.as_str()) {
                return resolve(arg);
            }
        }
        match name.split_once(':') {
            Some((prefix, _)) => Err(Error::invalid(
                "path",
                format!(
                    "'{name}': no resolver for '{prefix}:' paths is registered here (allowed: {})",
                    PathModel::names().join(", ")
                ),
            )),
            None => PathModel::from_name(name),
        }
    }

    /// The simulation of a scenario: its room, obstacles, start and path (the controller is
    /// given at each step).
    pub fn sim(&self, s: &Scenario) -> Result<Sim, Error> {
        let mut checked = s.checked()?;
        if s.is_crowd() {
            return Err(Error::invalid(
                if s.obstacles.moving.is_empty() {
                    "users"
                } else {
                    "obstacles.moving"
                },
                "several users, rooms or moving obstacles walk as a crowd (Registry::crowd, `rdw eval --users`)",
            ));
        }
        if !s.users.is_empty() {
            // One user listed in [[users]]: its start, checked as the crowd's.
            let layout = s.crowd(&checked.space)?;
            checked.start = (layout.users[0].1, layout.users[0].2);
        }
        Sim::new(s, checked, self.path(&s.path)?)
    }

    /// A crowd: the scenario's users, each a simulation of its own with its own seed
    /// (`crowd::user_seed`; user 0 keeps the scenario's) and its own controller, in their
    /// rooms, with the moving obstacles. One user is exactly `journey`'s walk.
    pub fn crowd(&self, s: &Scenario) -> Result<CrowdJourney, Error> {
        let checked = s.checked()?;
        let layout = s.crowd(&checked.space)?;
        let mut sims = Vec::with_capacity(layout.users.len());
        let mut controllers = Vec::with_capacity(layout.users.len());
        for (i, &(room, pos, heading)) in layout.users.iter().enumerate() {
            let one = Scenario {
                seed: crate::sim::crowd::user_seed(s.seed, i),
                ..s.clone()
            };
            let c = crate::scenario::Checked {
                space: layout.spaces[room].clone(),
                start: (pos, heading),
                virtual_space: checked.virtual_space.clone(),
            };
            sims.push(Sim::new(&one, c, self.path(&s.path)?)?);
            controllers.push(self.scenario_controller(s)?);
        }
        let crowd = Crowd::new(
            sims,
            &layout,
            s.crowd.rule,
            s.crowd.user_buffer,
            s.reset_buffer,
        )?;
        Ok(CrowdJourney {
            crowd,
            controllers,
            stop: s.stop(),
        })
    }

    /// Every problem of a scenario: its own (`Scenario::problems`), then its path's and its
    /// controller's names as this registry resolves them. Empty: a walk can start (but for
    /// random obstacles that do not fit, found when they are placed).
    pub fn problems(&self, s: &Scenario) -> Vec<Problem> {
        let mut out = s.problems();
        if let Err(e) = self.path(&s.path) {
            out.push(e.into());
        }
        if let Err(e) = self.controller(&s.controller) {
            out.push(
                match e {
                    Error::Invalid { field, message } if !field.starts_with("controller") => {
                        Error::invalid(format!("controller.{field}"), message)
                    }
                    e => e,
                }
                .into(),
            );
        }
        if let Err(e) = thresholds_of(s) {
            out.push(e.into());
        }
        out
    }

    /// A journey: the scenario's simulation, its controller and its stop rule.
    pub fn journey(&self, s: &Scenario) -> Result<Journey, Error> {
        let sim = self.sim(s)?;
        Ok(Journey {
            sim,
            controller: self.scenario_controller(s)?,
            stop: s.stop(),
        })
    }

    /// A scenario's controller: its spec, clamped into its `thresholds` set if it names one.
    pub fn scenario_controller(&self, s: &Scenario) -> Result<Controller, Error> {
        let c = self.controller(&s.controller)?;
        Ok(match thresholds_of(s)? {
            None => c,
            Some(t) => c.map(|r| Box::new(Clamped::new(r, t))),
        })
    }

    /// A driven session of the scenario (the page's VR mode, the C ABI, Python's
    /// `rdw.Session`): its room with the obstacles the simulation places at the start, its
    /// reset buffer and controller; the virtual targets are its path's legs (or its virtual
    /// layout's roadmap), from the path's seed. The start pose is the first update's.
    pub fn session(&self, s: &Scenario) -> Result<Session, Error> {
        let sim = self.sim(s)?;
        let world = sim.world().cloned().map(std::sync::Arc::new);
        self.session_in(s, &sim, world)
    }

    /// The session of `s` in the room `sim` placed and the virtual layout `world`.
    fn session_in(
        &self,
        s: &Scenario,
        sim: &Sim,
        world: Option<std::sync::Arc<crate::sim::World>>,
    ) -> Result<Session, Error> {
        let virt_start = world.as_ref().map_or(glam::Vec2::ZERO, |w| w.start());
        let targets = Targets::Path {
            path: PathGen::new(self.path(&s.path)?),
            world: world.map(WorldWalk::new),
            rng: path_rng(s.seed),
            current: None,
        };
        let driven = Driven::new(
            sim.space().clone(),
            s.reset_buffer,
            virt_start,
            std::f32::consts::FRAC_PI_2,
            targets,
        );
        Ok(Session::new(
            driven,
            self.scenario_controller(s)?,
            s.clone(),
        ))
    }

    /// A session and the simulated walker that drives it: the scenario's start, path and
    /// seed, so it walks what `journey` walks. One simulation is built for both: its room,
    /// its start and its virtual layout (whose roadmap both walk, each with its own queue).
    pub fn walked_session(&self, s: &Scenario) -> Result<(Session, Walker), Error> {
        let sim = self.sim(s)?;
        let world = sim.world().cloned().map(std::sync::Arc::new);
        let session = self.session_in(s, &sim, world.clone())?;
        let u = sim.user();
        let walker = Walker::new(
            (u.phys_pos, u.phys_heading),
            world.as_ref().map_or(glam::Vec2::ZERO, |w| w.start()),
            PathGen::new(self.path(&s.path)?),
            world.map(WorldWalk::new),
            path_rng(s.seed),
        );
        Ok((session, walker))
    }
}
