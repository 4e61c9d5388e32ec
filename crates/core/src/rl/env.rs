//! The gym-like environment (SPEC section 6): one simulation whose RL-controlled part (or all
//! three) takes the agent's action; `(obs, reward, terminated, truncated)` per decision.

use crate::sim::Context;

use crate::error::Error;
use crate::registry::Registry;
use crate::rl::action::Component;
use crate::rl::action::{
    JointAction, curvature_from_action, reset_turn_from_action, translation_from_action,
};
use crate::rl::observation::{OBS_SIZE, observe, observe_with};
use crate::rl::reward::{DELTA_PENALTY, RESET_REWARD, RewardInput, near_obstacle_reward, reward};
use crate::scenario::{ControllerSpec, Scenario};
use crate::sim::rays;
use crate::sim::redirector::{Controller, Redirector};
use crate::sim::{Decision, Sim};

/// The heuristic whose `component` part is the agent's action (set before each decision).
struct Acting {
    heuristic: Controller,
    component: Component,
    /// The agent's actions: [the part's action] or, joint, [curvature, translation, reset].
    action: [f32; 3],
}

impl Acting {
    fn new(registry: &Registry, component: Component) -> Result<Self, Error> {
        Ok(Acting {
            heuristic: registry.controller(&ControllerSpec::default())?,
            component,
            action: [0.0; 3],
        })
    }
}

impl Redirector for Acting {
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        match self.component {
            Component::Translation => Ok(translation_from_action(self.action[0])),
            Component::Joint => Ok(JointAction::from_slice(&self.action).translation_gain()),
            _ => self.heuristic.redirector().translation_gain(ctx),
        }
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        match self.component {
            Component::Curvature => Ok(curvature_from_action(self.action[0])),
            Component::Joint => Ok(JointAction::from_slice(&self.action).curvature_gain()),
            _ => self.heuristic.redirector().curvature_gain(ctx),
        }
    }
    fn rotation_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        self.heuristic.redirector().rotation_gain(ctx)
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        match self.component {
            Component::Reset => {
                Ok(ctx.user().phys_heading + reset_turn_from_action(self.action[0]))
            }
            Component::Joint => {
                Ok(JointAction::from_slice(&self.action).reset_heading(ctx.user().phys_heading))
            }
            _ => self.heuristic.redirector().reset_heading(ctx),
        }
    }
    fn restart(&mut self) {
        self.heuristic.redirector().restart();
    }
}

/// One transition of `Env::step`.
#[derive(Clone, Debug)]
pub struct Transition {
    pub obs: [f32; OBS_SIZE],
    pub reward: f32,
    /// The episode ended in a terminal state (gymnasium's `terminated`). The paper's task has
    /// none: a walk ends only at its length, so this is always false.
    pub terminated: bool,
    /// The episode reached its length (gymnasium's `truncated`): bootstrap from `obs`.
    pub truncated: bool,
    /// Simulation steps this transition covered (1, or more for the reset part).
    pub sim_steps: u64,
    /// Resets in this transition.
    pub resets: u64,
}

/// A gym-like environment: one simulation whose `component` part takes the agent's action.
/// Curvature and translation act every step; the reset part acts at resets only, and a
/// decision's reward sums everything up to and including the next reset (SPEC section 6).
pub struct Env {
    scenario: Scenario,
    registry: Registry,
    component: Component,
    episode_steps: u64,
    sim: Sim,
    redirector: Acting,
    prev_action: f32,
    /// Joint: a reset is due and the next action is its heading.
    reset_due: bool,
    delta_weight: f32,
}

impl Env {
    /// An environment on `scenario` (its room, obstacles and path; its controller is replaced).
    /// Each episode lasts `episode_steps` simulation steps with freshly placed obstacles.
    pub fn new(
        scenario: Scenario,
        component: Component,
        episode_steps: u64,
    ) -> Result<Self, Error> {
        Self::with_registry(scenario, component, episode_steps, Registry::builtin())
    }

    /// The same with the parts and paths of `registry` (e.g. one that resolves `replay:`
    /// files, so an agent can train on recorded walks).
    pub fn with_registry(
        scenario: Scenario,
        component: Component,
        episode_steps: u64,
        registry: Registry,
    ) -> Result<Self, Error> {
        if episode_steps == 0 {
            return Err(Error::invalid("episode_steps", "must be at least 1"));
        }
        let sim = registry.sim(&scenario)?;
        let redirector = Acting::new(&registry, component)?;
        Ok(Env {
            scenario,
            registry,
            component,
            episode_steps,
            sim,
            redirector,
            prev_action: 0.0,
            reset_due: false,
            delta_weight: DELTA_PENALTY,
        })
    }

    /// Weighs the reward's gain-change term |delta g| by `w` instead of the paper's 0.1;
    /// `w` must be finite and at least 0 (field `delta_penalty`).
    pub fn with_delta_penalty(mut self, w: f32) -> Result<Self, Error> {
        self.delta_weight = check_delta_penalty(w)?;
        Ok(self)
    }

    pub fn component(&self) -> Component {
        self.component
    }
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// Starts an episode with `seed` and returns the first observation.
    pub fn reset(&mut self, seed: u64) -> Result<[f32; OBS_SIZE], Error> {
        let mut sc = self.scenario.clone();
        sc.seed = seed;
        self.sim = self.registry.sim(&sc)?;
        self.redirector = Acting::new(&self.registry, self.component)?;
        self.prev_action = 0.0;
        self.reset_due = false;
        match self.component {
            Component::Reset => {
                // Walk to the first reset decision.
                let (obs, _, _, _) = self.walk_to_decision()?;
                Ok(obs)
            }
            Component::Joint => {
                self.reset_due = self.sim.pending(&mut self.redirector)? == Some(Decision::Reset);
                Ok(observe(self.sim.space(), self.sim.user(), 0.0))
            }
            _ => {
                self.sim.settle(&mut self.redirector, &mut ())?;
                Ok(observe(self.sim.space(), self.sim.user(), 0.0))
            }
        }
    }

    /// Walks heuristically until a reset is due or the episode ends; returns the observation
    /// there, the summed reward, whether the episode ended, and the steps walked.
    fn walk_to_decision(&mut self) -> Result<([f32; OBS_SIZE], f32, bool, u64), Error> {
        let mut total = 0.0;
        let mut n = 0;
        loop {
            if self.sim.steps() >= self.episode_steps {
                let obs = observe(self.sim.space(), self.sim.user(), self.prev_action);
                return Ok((obs, total, true, n));
            }
            if self.sim.pending(&mut self.redirector)? == Some(Decision::Reset) {
                let r = rays(self.sim.space(), self.sim.user());
                total += RESET_REWARD;
                return Ok((
                    observe_with(self.sim.space(), self.sim.user(), &r, self.prev_action),
                    total,
                    false,
                    n,
                ));
            }
            self.sim.step(&mut self.redirector, &mut ())?;
            n += 1;
            total += near_obstacle_reward(&rays(self.sim.space(), self.sim.user()));
        }
    }

    /// Applies `action` (clipped to [-1, 1]) and advances to the next decision.
    pub fn step(&mut self, action: f32) -> Result<Transition, Error> {
        self.step_actions(&[action])
    }

    /// Applies `actions` (one, or three for `Joint`: curvature, translation, reset; each
    /// clipped to [-1, 1]) and advances to the next decision.
    pub fn step_actions(&mut self, actions: &[f32]) -> Result<Transition, Error> {
        let part = self.component.name();
        if actions.len() != self.component.actions() {
            return Err(Error::invalid(
                "action",
                format!(
                    "{} action(s) for the {part} part, {} expected",
                    actions.len(),
                    self.component.actions()
                ),
            ));
        }
        let mut a = [0.0f32; 3];
        for (slot, &x) in a.iter_mut().zip(actions) {
            if !x.is_finite() {
                return Err(Error::Part {
                    part: part.into(),
                    step: self.sim.steps(),
                    message: format!("action is {x}"),
                });
            }
            *slot = x.clamp(-1.0, 1.0);
        }
        self.redirector.action = a;
        let resets_before = self.sim.metrics().resets;
        let t = match self.component {
            Component::Reset => {
                // The due reset, with this action.
                self.sim.settle(&mut self.redirector, &mut ())?;
                self.prev_action = a[0];
                let (obs, reward, done, n) = self.walk_to_decision()?;
                Transition {
                    obs,
                    reward,
                    terminated: false,
                    truncated: done,
                    sim_steps: n,
                    resets: 0,
                }
            }
            Component::Joint if self.reset_due => {
                // A reset decision: the due reset turns to this action's heading; no step is
                // walked (the walking step that made it due was charged the reset).
                self.sim.settle(&mut self.redirector, &mut ())?;
                self.reset_due = false;
                let r = rays(self.sim.space(), self.sim.user());
                Transition {
                    obs: observe_with(self.sim.space(), self.sim.user(), &r, self.prev_action),
                    reward: near_obstacle_reward(&r),
                    terminated: false,
                    truncated: self.sim.steps() >= self.episode_steps,
                    sim_steps: 0,
                    resets: 0,
                }
            }
            _ => {
                let (last_t, last_c) = self.sim.last_gains();
                let info = self.sim.step(&mut self.redirector, &mut ())?;
                let reset = if self.component == Component::Joint {
                    // A due reset is the agent's next decision.
                    self.reset_due =
                        self.sim.pending(&mut self.redirector)? == Some(Decision::Reset);
                    self.reset_due
                } else {
                    // Settle the next target and any reset now, so this action is charged.
                    self.sim.settle(&mut self.redirector, &mut ())?.is_some()
                };
                self.prev_action = a[0];
                let r = rays(self.sim.space(), self.sim.user());
                let reward = reward(
                    self.component,
                    &RewardInput {
                        curvature: info.curvature,
                        last_curvature: last_c,
                        translation: info.translation,
                        last_translation: last_t,
                        reset,
                        rays: &r,
                        delta_weight: self.delta_weight,
                    },
                );
                let obs = observe_with(self.sim.space(), self.sim.user(), &r, a[0]);
                Transition {
                    obs,
                    reward,
                    terminated: false,
                    truncated: self.sim.steps() >= self.episode_steps,
                    sim_steps: 1,
                    resets: 0,
                }
            }
        };
        Ok(Transition {
            resets: self.sim.metrics().resets - resets_before,
            ..t
        })
    }
}

/// The reward's gain-change weight checked: finite and at least 0 (field `delta_penalty`).
pub(crate) fn check_delta_penalty(w: f32) -> Result<f32, Error> {
    if !w.is_finite() || w < 0.0 {
        return Err(Error::invalid(
            "delta_penalty",
            format!("must be a finite number >= 0, got {w}"),
        ));
    }
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Space;
    use crate::geom::space::RoomShape;
    use crate::rl::action::*;
    use crate::rl::reward::*;
    use crate::sim::{Context, User};
    use crate::units::*;
    use glam::Vec2;
    use std::f32::consts::PI;

    fn centre_user(heading: f32) -> (Space, User) {
        let s = Space::new(&RoomShape::Rect {
            width: 15.0,
            depth: 15.0,
        })
        .unwrap();
        let u = User::at(Vec2::new(3.75, 0.0), heading);
        (s, u)
    }

    #[test]
    fn observation_by_hand() {
        // At (3.75, 0) facing +z: the centre is to the left (+90 deg from the heading).
        let (s, u) = centre_user(PI / 2.0);
        let o = observe(&s, &u, 0.25);
        let diag = 15.0 * 2f32.sqrt();
        assert!((o[0] - 0.5).abs() < 1e-6 && o[1].abs() < 1e-6);
        // Angle from the direction to the centre (-x) to the heading (+z): -90 deg -> -0.5.
        assert!((o[2] + 0.5).abs() < 1e-5, "{}", o[2]);
        // Ray 0 along +z: 7.5 m; ray 15 (90 deg CCW, -x): 11.25 m; ray 45 (+x): 3.75 m.
        assert!((o[3] - 7.5 / diag).abs() < 1e-5);
        assert!((o[3 + 15] - 11.25 / diag).abs() < 1e-5);
        assert!((o[3 + 45] - 3.75 / diag).abs() < 1e-5);
        assert_eq!(o[63], 0.25);
        assert!(o.iter().all(|x| (-1.0..=1.0).contains(x)));
    }

    #[test]
    fn reward_by_hand() {
        let (s, u) = centre_user(0.0);
        let r = rays(&s, &u);
        // Nearest wall 3.75 m (ray 0), farthest the corners: sqrt(11.25^2 + 7.5^2) = 13.52 m.
        let near = near_obstacle_reward(&r);
        let far = (11.25f32 * 11.25 + 7.5 * 7.5).sqrt();
        // The 6-degree rays miss the exact corner direction, so allow a little.
        assert!((near - 0.2 * (3.75 / far - 1.0)).abs() < 5e-3, "{near}");
        let input = RewardInput {
            curvature: MAX_CURVATURE,
            last_curvature: 0.0,
            translation: 1.26,
            last_translation: 1.0,
            reset: true,
            rays: &r,
            delta_weight: DELTA_PENALTY,
        };
        assert!((reward(Component::Curvature, &input) - (near - 45.0 - 0.01 - 0.1)).abs() < 1e-4);
        assert!((reward(Component::Translation, &input) - (near - 45.0 - 0.01 - 0.1)).abs() < 1e-4);
        assert!((reward(Component::Reset, &input) - (near - 45.0)).abs() < 1e-4);
        // A heavier gain-change weight costs |delta g| (here 1, normalised) times the extra.
        let heavy = RewardInput {
            delta_weight: 1.0,
            ..input
        };
        let extra = reward(Component::Curvature, &input) - reward(Component::Curvature, &heavy);
        assert!((extra - 0.9).abs() < 1e-4, "{extra}");
        assert_eq!(
            reward(Component::Reset, &heavy),
            reward(Component::Reset, &input)
        );
    }

    #[test]
    fn delta_penalty_is_checked() {
        let env = || Env::new(Scenario::default(), Component::Curvature, 10).unwrap();
        assert!(env().with_delta_penalty(1.0).is_ok());
        for bad in [-0.1, f32::NAN, f32::INFINITY] {
            let e = env().with_delta_penalty(bad).err().unwrap().to_string();
            assert!(e.contains("delta_penalty"), "{e}");
        }
    }

    #[test]
    fn env_steps_and_reset_decisions() {
        let sc = Scenario {
            steps: 0,
            ..Scenario::default()
        };
        let mut env = Env::new(sc.clone(), Component::Curvature, 500).unwrap();
        env.reset(1).unwrap();
        let (mut n, mut resets, mut total) = (0, 0, 0.0);
        loop {
            let t = env.step(1.0).unwrap();
            n += 1;
            resets += t.resets;
            total += t.reward;
            if t.truncated {
                break;
            }
        }
        assert_eq!(n, 500);
        assert!(
            resets > 0 && total < -45.0 * resets as f32 + 1.0,
            "{resets} {total}"
        );
        assert!(env.step(f32::NAN).is_err());

        let mut env = Env::new(sc, Component::Reset, 3_000).unwrap();
        env.reset(2).unwrap();
        let t = env.step(0.0).unwrap();
        assert!(
            t.sim_steps > 1,
            "a reset decision spans the walk to the next reset"
        );
        assert_eq!(t.resets, 1);
        assert!(t.reward <= -45.0, "{}", t.reward);
    }

    /// The joint environment walks exactly as a joint model does at inference
    /// (`rdw_policy::Joint`: both gains from a step's actions, the heading from the reset
    /// action when a reset is due): the same constant actions through the environment and
    /// through a redirector in the plain simulation give the same walk, pose for pose.
    #[test]
    fn joint_env_walks_as_the_joint_redirector() {
        struct Const([f32; 3]);
        impl Redirector for Const {
            fn translation_gain(&mut self, _: &Context) -> Result<f32, Error> {
                Ok(JointAction::from_slice(&self.0).translation_gain())
            }
            fn curvature_gain(&mut self, _: &Context) -> Result<f32, Error> {
                Ok(JointAction::from_slice(&self.0).curvature_gain())
            }
            fn reset_heading(&mut self, ctx: &Context) -> Result<f32, Error> {
                Ok(JointAction::from_slice(&self.0).reset_heading(ctx.user().phys_heading))
            }
        }
        let sc = Scenario {
            steps: 0,
            seed: 3,
            ..Scenario::default()
        };
        for a in [[0.7f32, -0.4, 0.3], [-1.0, 1.0, -0.8]] {
            let mut env = Env::new(sc.clone(), Component::Joint, 4_000).unwrap();
            env.reset(3).unwrap();
            let (mut decisions, mut reset_decisions, mut resets) = (0, 0, 0);
            loop {
                let t = env.step_actions(&a).unwrap();
                decisions += 1;
                resets += t.resets;
                if t.sim_steps == 0 {
                    reset_decisions += 1;
                    assert_eq!(t.resets, 1, "a reset decision does one reset");
                }
                if t.truncated {
                    break;
                }
            }
            assert!(
                resets > 0 && reset_decisions == resets,
                "{resets} {reset_decisions}"
            );
            assert_eq!(decisions, 4_000 + reset_decisions);
            let mut sim = Registry::builtin().sim(&sc).unwrap();
            let mut r = Const(a);
            while sim.steps() < 4_000 {
                sim.step(&mut r, &mut ()).unwrap();
            }
            assert_eq!(sim.user(), env.sim().user(), "actions {a:?}");
            assert_eq!(sim.metrics().resets, env.sim().metrics().resets);
        }
        let mut env = Env::new(sc, Component::Joint, 100).unwrap();
        env.reset(1).unwrap();
        let e = env.step(0.5).unwrap_err().to_string();
        assert!(e.contains("action") && e.contains("3 expected"), "{e}");
        assert!(env.step_actions(&[0.0, f32::NAN, 0.0]).is_err());
    }
}
