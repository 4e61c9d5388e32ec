//! ONNX policies as controller parts and redirectors. Each builds the observation in the
//! model's layout (`rdw_core::rl::Observation`, its metadata's `rdw.observation`) from the
//! context's rays and its own previous action, exactly as `rdw_core::Env` does in training,
//! and maps the action with the core's mappings (the reset's by its `rdw.reset_action`).
//! `register` puts the `rl:` prefix into a registry.

use crate::{Engine, Error, Policy};
use rdw_core::rl::action::{JointAction, curvature_from_action, translation_from_action};
use rdw_core::{
    Context, CurvatureGain, Gains, Info, Part, Redirector, Registry, ResetPolicy, Resolver, Slot,
    TranslationGain,
};
use std::sync::Arc;

fn part_error(part: &str, ctx: &Context, policy: &Policy, e: Error) -> rdw_core::Error {
    rdw_core::Error::Part {
        part: part.into(),
        step: ctx.step(),
        message: format!("policy {}: {e}", policy.label()),
    }
}

/// Runs `policy` on the context's observation with `prev` in the previous-action slot;
/// returns its actions clipped to [-1, 1].
fn act(policy: &Policy, part: &str, ctx: &Context, prev: f32) -> Result<Vec<f32>, rdw_core::Error> {
    let obs = policy
        .observation()
        .observe_with(ctx.space(), ctx.user(), ctx.rays(), prev);
    let a = policy
        .act(&obs)
        .map_err(|e| part_error(part, ctx, policy, e))?;
    Ok(a.into_iter().map(|x| x.clamp(-1.0, 1.0)).collect())
}

/// A one-action ONNX policy serving any one part: the trait the simulation calls decides the
/// mapping (`g_C = 0.1333 a`, `g_T = 1.06 + 0.2 a`, or a reset turn of `180 a` degrees).
/// The observation's previous-action slot holds this part's previous action.
pub struct RlPart {
    policy: Arc<Policy>,
    prev: f32,
}

impl RlPart {
    pub fn new(policy: Arc<Policy>) -> Self {
        RlPart { policy, prev: 0.0 }
    }

    fn act(&mut self, part: &str, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.prev = act(&self.policy, part, ctx, self.prev)?[0];
        Ok(self.prev)
    }
}

impl CurvatureGain for RlPart {
    fn gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        Ok(curvature_from_action(self.act("curvature", ctx)?))
    }
    fn restart(&mut self) {
        self.prev = 0.0;
    }
}

impl TranslationGain for RlPart {
    fn gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        Ok(translation_from_action(self.act("translation", ctx)?))
    }
    fn restart(&mut self) {
        self.prev = 0.0;
    }
}

impl ResetPolicy for RlPart {
    fn heading(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        let a = self.act("reset", ctx)?;
        Ok(self.policy.reset_action().heading(a, ctx))
    }
    fn restart(&mut self) {
        self.prev = 0.0;
    }
}

/// A joint model (3 actions in `JointAction`'s order) as one redirector: one forward
/// pass a step gives both gains; a reset asks anew. The observation's previous-action slot
/// holds the previous curvature action.
pub struct Joint {
    policy: Arc<Policy>,
    prev: f32,
}

impl Joint {
    pub fn new(policy: Arc<Policy>) -> Self {
        Joint { policy, prev: 0.0 }
    }
}

impl Redirector for Joint {
    fn gains(&mut self, ctx: &Context) -> Result<Gains, rdw_core::Error> {
        let a = JointAction::from_slice(&act(&self.policy, "controller", ctx, self.prev)?);
        self.prev = a.curvature;
        Ok(Gains {
            translation: a.translation_gain(),
            curvature: a.curvature_gain(),
        })
    }
    fn translation_gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.gains(ctx).map(|g| g.translation)
    }
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        self.gains(ctx).map(|g| g.curvature)
    }
    fn reset_heading(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        let a = JointAction::from_slice(&act(&self.policy, "reset", ctx, self.prev)?);
        Ok(a.reset_heading_as(self.policy.reset_action(), ctx))
    }
    fn restart(&mut self) {
        self.prev = 0.0;
    }
}

type Loader = dyn Fn(&str) -> Result<Vec<u8>, Error> + Send + Sync;

/// The `rl:` prefix: `rl:FILE` for one part is a one-action model, the same `rl:FILE` for all
/// three a joint model. `load` turns FILE into bytes (a file natively, a model the page was
/// given in the browser). A model whose metadata names another part is refused.
pub struct PolicyResolver {
    load: Arc<Loader>,
    engine: Engine,
    prefix: &'static str,
}

/// `rl-tract:FILE`: as `rl:FILE`, with the forward pass always in tract (suites rdw-2027.1
/// and rdw-2027.2 were measured so, and keep reproducing; `rdw_suite` maps their `rl:` rows).
pub const TRACT_PREFIX: &str = "rl-tract:";

impl PolicyResolver {
    pub fn new(load: impl Fn(&str) -> Result<Vec<u8>, Error> + Send + Sync + 'static) -> Self {
        PolicyResolver {
            load: Arc::new(load),
            engine: Engine::Auto,
            prefix: "rl:",
        }
    }

    fn policy(&self, field: &str, file: &str, k: usize) -> Result<Arc<Policy>, rdw_core::Error> {
        let bad = |e: Error| {
            let hint = match (&e, k) {
                (Error::Shape(m), 1) if m.contains("3 columns") => {
                    " (a joint model: give the same rl:FILE for translation, reset and curvature)"
                }
                _ => "",
            };
            rdw_core::Error::invalid(field, format!("{}{file}: {e}{hint}", self.prefix))
        };
        let bytes = (self.load)(file).map_err(bad)?;
        Ok(Arc::new(
            Policy::from_bytes_with(&bytes, k, self.engine)
                .map_err(bad)?
                .with_label(file),
        ))
    }
}

impl Resolver for PolicyResolver {
    fn part(&self, file: &str, slot: Slot) -> Result<Part, rdw_core::Error> {
        let p = self.policy(slot.name(), file, 1)?;
        if let Some(c) = p.component()
            && c != slot.name()
        {
            return Err(rdw_core::Error::invalid(
                slot.name(),
                format!(
                    "{}{file} was trained for the {c} part, not {slot}",
                    self.prefix
                ),
            ));
        }
        let part = RlPart::new(p);
        Ok(match slot {
            Slot::Translation => Part::Translation(Box::new(part)),
            Slot::Reset => Part::Reset(Box::new(part)),
            Slot::Curvature => Part::Curvature(Box::new(part)),
        })
    }
    fn whole(&self, file: &str) -> Result<Option<Box<dyn Redirector>>, rdw_core::Error> {
        Ok(Some(Box::new(Joint::new(self.policy(
            "controller",
            file,
            3,
        )?))))
    }
}

/// Registers the `rl:` and `rl-tract:` prefixes with `load` in `registry`, and the built-in
/// SRL nets of Strauss et al. 2020 as whole redirectors `srl`, `srl-10` .. `srl-50`
/// (`crate::srl`).
pub fn register(
    registry: &mut Registry,
    load: impl Fn(&str) -> Result<Vec<u8>, Error> + Send + Sync + 'static,
) -> &mut Registry {
    crate::srl::register(registry);
    let rl = PolicyResolver::new(load);
    let tract = PolicyResolver {
        load: rl.load.clone(),
        engine: Engine::Tract,
        prefix: TRACT_PREFIX,
    };
    registry.register_prefix(
        Info::new(
            "rl:",
            "an ONNX policy (Unity ML-Agents 2.x layout): one action for one part, three (curvature, translation, reset) for a joint model",
            "Chang et al. 2021",
        ),
        rl,
    );
    registry.register_prefix(
        Info::new(
            TRACT_PREFIX,
            "an rl: policy with its forward pass in tract (how suites rdw-2027.1/.2 ran them)",
            "Chang et al. 2021",
        ),
        tract,
    )
}
