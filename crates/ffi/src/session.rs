//! Building a session from what the C caller gives (a room file's text, a controller spec or
//! ONNX bytes, options). No `extern` here: the ABI is in `lib.rs`.

use rdw_core::sim::session::Session;
use rdw_core::{ControllerSpec, Error, Registry, Scenario, Slot};
use std::sync::Arc;

/// What went wrong building a session, for its error code.
pub enum BuildError {
    Room(Error),
    Controller(Error),
    Policy(Error),
    Invalid(Error),
}

/// The inputs of a session besides the room.
pub struct Build<'a> {
    pub room: &'a str,
    /// A registered controller or preset name, or `translation,reset,curvature` parts; empty
    /// with a policy: the policy decides (a joint model whole, a part model in the heuristic).
    pub controller: &'a str,
    /// ONNX bytes, reachable in the spec as `rl:` + `policy_name`.
    pub policy: Option<Vec<u8>>,
    pub policy_name: &'a str,
    /// Replaces the room file's `reset_buffer` when given.
    pub reset_buffer: Option<f32>,
    pub thresholds: Option<&'a str>,
    pub seed: Option<u64>,
}

/// The registry a session resolves names in: the built-in controllers and `rl:` (the given
/// bytes by their name, else a file), as `rdw`'s default registry does for files.
pub fn registry(policy: Option<(String, Arc<Vec<u8>>)>) -> Registry {
    let mut reg = Registry::builtin();
    rdw_policy::register(&mut reg, move |f| match &policy {
        Some((name, bytes)) if name == f => Ok(bytes.as_ref().clone()),
        _ => rdw_policy::read_file(std::path::Path::new(f)),
    });
    reg
}

/// The spec the controller text names (see `Build::controller`).
fn spec(reg: &Registry, b: &Build, rl_name: &str) -> Result<ControllerSpec, BuildError> {
    let text = b.controller.trim();
    if text.is_empty() {
        let Some(bytes) = &b.policy else {
            return reg
                .controller_spec("heuristic")
                .map_err(BuildError::Controller);
        };
        // One action: a part model, placed in the slot its metadata names.
        let part = rdw_policy::Policy::from_bytes(bytes, 1).ok();
        let heuristic = reg
            .controller_spec("heuristic")
            .map_err(BuildError::Controller)?;
        return Ok(match part.as_ref().and_then(|p| p.component()) {
            Some(c) => {
                let slot = Slot::ALL
                    .into_iter()
                    .find(|s| s.name() == c)
                    .ok_or_else(|| {
                        BuildError::Policy(Error::invalid(
                            "policy",
                            format!("the model names the part '{c}'"),
                        ))
                    })?;
                heuristic.with(slot, rl_name)
            }
            None if part.is_some() => {
                return Err(BuildError::Policy(Error::invalid(
                    "policy",
                    "a one-action model without rdw.component metadata: name its slot in controller",
                )));
            }
            None => ControllerSpec::whole(rl_name),
        });
    }
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    match parts.as_slice() {
        [name] => reg.controller_spec(name).map_err(BuildError::Controller),
        [t, r, c] => Ok(ControllerSpec::parts(t, r, c)),
        _ => Err(BuildError::Controller(Error::invalid(
            "controller",
            format!(
                "'{text}': a controller name or three parts 'translation,reset,curvature' ({} given)",
                parts.len()
            ),
        ))),
    }
}

/// The session the inputs describe.
pub fn build(b: &Build) -> Result<Session, BuildError> {
    let rl_name = format!("rl:{}", b.policy_name);
    let reg = registry(
        b.policy
            .clone()
            .map(|p| (b.policy_name.to_string(), Arc::new(p))),
    );
    let mut s = Scenario {
        controller: spec(&reg, b, &rl_name)?,
        ..Scenario::default()
    };
    if let Some(seed) = b.seed {
        s.seed = seed;
    }
    s = s.with_room_file(b.room).map_err(BuildError::Room)?;
    if let Some(buffer) = b.reset_buffer {
        if !buffer.is_finite() || !(0.0..=5.0).contains(&buffer) {
            return Err(BuildError::Invalid(Error::invalid(
                "reset_buffer",
                format!("{buffer} m: from 0 to 5 m (negative: the room file's)"),
            )));
        }
        s.reset_buffer = buffer;
    }
    // The clamp is the scenario's (`thresholds`), so the log's scenario replays with it.
    if let Some(t) = b.thresholds {
        s.thresholds = Some(t.to_string());
    }
    // The scenario's own problems first (room, obstacles), then the controller's.
    if let Err(e) = s.checked() {
        return Err(BuildError::Room(e));
    }
    // The `rl:` resolver's errors begin with the model's name (`rl:FILE: ...`).
    let session = reg.session(&s).map_err(|e| match &e {
        Error::Invalid { message, .. }
            if message.starts_with("rl:") || message.starts_with("rl-tract:") =>
        {
            BuildError::Policy(e)
        }
        Error::Invalid { field, .. } if field == "thresholds" => BuildError::Invalid(e),
        Error::Invalid { field, .. }
            if field.starts_with("controller") || Slot::ALL.iter().any(|s| s.name() == field) =>
        {
            BuildError::Controller(e)
        }
        _ => BuildError::Room(e),
    })?;
    Ok(session)
}
