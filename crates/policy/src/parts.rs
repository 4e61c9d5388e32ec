//! ONNX policies as controller parts. Each part builds the observation with
//! `rdw_core::rl::observe` from the context and its own previous action, exactly as
//! `rdw_core::Env` does in training, and maps the action with the core's mappings.

use crate::{Error, Policy};
use rdw_core::controller::{
    curvature_from_action, reset_turn_from_action, translation_from_action,
};
use rdw_core::rl::observe;
use rdw_core::{Context, Controller, CurvatureGain, ResetPolicy, TranslationGain};
use std::sync::{Arc, Mutex};

fn part_error(part: &str, ctx: &Context, policy: &Policy, e: Error) -> rdw_core::Error {
    rdw_core::Error::Part {
        part: part.into(),
        step: ctx.step,
        message: format!("policy {}: {e}", policy.label()),
    }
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

    /// Runs the policy and returns its action clipped to [-1, 1].
    fn act(&mut self, part: &str, ctx: &Context) -> Result<f32, rdw_core::Error> {
        let obs = observe(ctx.space, ctx.user, self.prev);
        let a = self
            .policy
            .act(&obs)
            .map_err(|e| part_error(part, ctx, &self.policy, e))?;
        self.prev = a[0].clamp(-1.0, 1.0);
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
        Ok(ctx.user.phys_heading + reset_turn_from_action(self.act("reset", ctx)?))
    }
    fn restart(&mut self) {
        self.prev = 0.0;
    }
}

/// A joint model's shared state: one forward pass per step serves translation and
/// curvature (actions in the order curvature, translation, reset); a reset asks anew.
/// The observation's previous-action slot holds the previous curvature action.
struct Joint {
    policy: Arc<Policy>,
    cached: Option<(u64, [f32; 3])>,
    prev: f32,
}

impl Joint {
    fn act(&mut self, part: &str, ctx: &Context) -> Result<[f32; 3], rdw_core::Error> {
        let obs = observe(ctx.space, ctx.user, self.prev);
        let a = self
            .policy
            .act(&obs)
            .map_err(|e| part_error(part, ctx, &self.policy, e))?;
        Ok([
            a[0].clamp(-1.0, 1.0),
            a[1].clamp(-1.0, 1.0),
            a[2].clamp(-1.0, 1.0),
        ])
    }
    /// The gains' actions at this step, computed once.
    fn gains(&mut self, part: &str, ctx: &Context) -> Result<[f32; 3], rdw_core::Error> {
        if let Some((s, a)) = self.cached
            && s == ctx.step
        {
            return Ok(a);
        }
        let a = self.act(part, ctx)?;
        self.cached = Some((ctx.step, a));
        self.prev = a[0];
        Ok(a)
    }
}

type Shared = Arc<Mutex<Joint>>;

fn lock(s: &Shared) -> std::sync::MutexGuard<'_, Joint> {
    s.lock().unwrap_or_else(|p| p.into_inner())
}

struct JointTranslation(Shared);
struct JointCurvature(Shared);
struct JointReset(Shared);

impl TranslationGain for JointTranslation {
    fn gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        Ok(translation_from_action(
            lock(&self.0).gains("translation", ctx)?[1],
        ))
    }
    fn restart(&mut self) {
        let mut j = lock(&self.0);
        j.cached = None;
        j.prev = 0.0;
    }
}

impl CurvatureGain for JointCurvature {
    fn gain(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        Ok(curvature_from_action(
            lock(&self.0).gains("curvature", ctx)?[0],
        ))
    }
    fn restart(&mut self) {
        let mut j = lock(&self.0);
        j.cached = None;
        j.prev = 0.0;
    }
}

impl ResetPolicy for JointReset {
    fn heading(&mut self, ctx: &Context) -> Result<f32, rdw_core::Error> {
        let mut j = lock(&self.0);
        let a = j.act("reset", ctx)?;
        // The reset turns the user: the gains of this step must see the new heading.
        j.cached = None;
        Ok(ctx.user.phys_heading + reset_turn_from_action(a[2]))
    }
}

/// The three parts of a joint model (k = 3: curvature, translation, reset) sharing one model.
pub fn joint_parts(
    policy: Arc<Policy>,
) -> (
    Box<dyn TranslationGain>,
    Box<dyn ResetPolicy>,
    Box<dyn CurvatureGain>,
) {
    let s: Shared = Arc::new(Mutex::new(Joint {
        policy,
        cached: None,
        prev: 0.0,
    }));
    (
        Box::new(JointTranslation(s.clone())),
        Box::new(JointReset(s.clone())),
        Box::new(JointCurvature(s)),
    )
}

/// A controller whose three parts are one joint model.
pub fn joint_controller(policy: Arc<Policy>, name: &str) -> Controller {
    let (translation, reset, curvature) = joint_parts(policy);
    Controller {
        translation,
        reset,
        curvature,
        names: [name.into(), name.into(), name.into()],
    }
}

/// Builds a controller from part names as the CLI takes them: `rl:FILE` loads an ONNX
/// policy for that part through `load`, anything else is a heuristic of `rdw_core::parts`.
/// The same `rl:FILE` for all three parts is a joint model (3 actions: curvature,
/// translation, reset); otherwise each `rl:` model has 1 action.
pub fn controller_with_policies(
    translation: &str,
    reset: &str,
    curvature: &str,
    load: impl Fn(&str) -> Result<Vec<u8>, Error>,
) -> Result<Controller, rdw_core::Error> {
    let rl = |s: &str| s.strip_prefix("rl:").map(str::to_string);
    let loaded = |part: &str, file: &str, k: usize| -> Result<Arc<Policy>, rdw_core::Error> {
        let bad = |e: Error| {
            let hint = match (&e, k) {
                (Error::Shape(m), 1) if m.contains("3 columns") => {
                    " (a joint model: give the same rl:FILE for translation, reset and curvature)"
                }
                _ => "",
            };
            rdw_core::Error::invalid(part, format!("rl:{file}: {e}{hint}"))
        };
        let bytes = load(file).map_err(bad)?;
        Ok(Arc::new(
            Policy::from_bytes(&bytes, k).map_err(bad)?.with_label(file),
        ))
    };
    if let (Some(t), Some(r), Some(c)) = (rl(translation), rl(reset), rl(curvature))
        && t == r
        && r == c
    {
        return Ok(joint_controller(loaded("controller", &t, 3)?, translation));
    }
    let translation_part: Box<dyn TranslationGain> = match rl(translation) {
        Some(f) => Box::new(RlPart::new(loaded("translation", &f, 1)?)),
        None => rdw_core::parts::translation(translation)?,
    };
    let reset_part: Box<dyn ResetPolicy> = match rl(reset) {
        Some(f) => Box::new(RlPart::new(loaded("reset", &f, 1)?)),
        None => rdw_core::parts::reset(reset)?,
    };
    let curvature_part: Box<dyn CurvatureGain> = match rl(curvature) {
        Some(f) => Box::new(RlPart::new(loaded("curvature", &f, 1)?)),
        None => rdw_core::parts::curvature(curvature)?,
    };
    Ok(Controller {
        translation: translation_part,
        reset: reset_part,
        curvature: curvature_part,
        names: [translation.into(), reset.into(), curvature.into()],
    })
}
