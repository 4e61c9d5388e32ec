//! What the page hands the module by name before it builds a walk: ONNX policies (`rl:NAME`
//! parts) and recorded walks (`replay:NAME` paths). Both are kept per wasm instance, so the
//! page and its benchmark worker each register what they use.

use rdw_core::sim::path::{legs_from_positions, parse_positions_csv};
use rdw_core::{Error, Info, PathModel, Registry};
use std::cell::RefCell;
use std::collections::HashMap;

/// A registered model: its bytes, its number of actions, the part its file names (if any).
type Model = (Vec<u8>, usize, Option<String>);

thread_local! {
    static MODELS: RefCell<HashMap<String, Model>> = RefCell::new(HashMap::new());
    static WALKS: RefCell<HashMap<String, PathModel>> = RefCell::new(HashMap::new());
}

/// Checks an ONNX policy and keeps it under `name`. Returns its number of actions:
/// 1 (one part) or 3 (a joint model).
#[cfg(feature = "rl")]
pub fn add_model(name: &str, bytes: Vec<u8>) -> Result<usize, String> {
    let policy = match rdw_policy::Policy::from_bytes(&bytes, 1) {
        Ok(p) => p,
        Err(one) => {
            rdw_policy::Policy::from_bytes(&bytes, 3).map_err(|_| format!("{name}: {one}"))?
        }
    };
    let (k, component) = (policy.actions(), policy.component().map(str::to_string));
    MODELS.with(|m| {
        m.borrow_mut()
            .insert(name.to_string(), (bytes, k, component))
    });
    Ok(k)
}

#[cfg(not(feature = "rl"))]
pub fn add_model(name: &str, _bytes: Vec<u8>) -> Result<usize, String> {
    Err(format!(
        "{name}: this build has no RL support (feature `rl` off)"
    ))
}

/// The bytes of a registered model.
pub fn model_bytes(name: &str) -> Option<Vec<u8>> {
    MODELS.with(|m| m.borrow().get(name).map(|v| v.0.clone()))
}

/// The registered models: (name, actions, the part its file names).
pub fn models() -> Vec<(String, usize, Option<String>)> {
    let mut v: Vec<(String, usize, Option<String>)> = MODELS.with(|m| {
        m.borrow()
            .iter()
            .map(|(k, v)| (k.clone(), v.1, v.2.clone()))
            .collect()
    });
    v.sort();
    v
}

/// Parses a recorded walk (`x, z` lines) and keeps it as the path `replay:NAME`. Returns
/// its length in metres.
pub fn add_walk(name: &str, csv: &str) -> Result<f32, Error> {
    let legs = legs_from_positions(&parse_positions_csv(name, csv)?);
    let length = legs.iter().map(|l| l.distance).sum();
    let model = PathModel::replay(legs)?;
    WALKS.with(|w| w.borrow_mut().insert(name.to_string(), model));
    Ok(length)
}

/// The registry the page builds its walks with: the core's heuristics, `rl:NAME` for a
/// registered model, `replay:NAME` for a registered walk.
pub fn registry() -> Registry {
    let mut reg = Registry::builtin();
    #[cfg(feature = "rl")]
    rdw_policy::register(&mut reg, |name| {
        model_bytes(name).ok_or_else(|| rdw_policy::Error::Io {
            path: name.into(),
            message: "no such model is loaded".into(),
        })
    });
    reg.register_path_prefix(
        Info::new(
            "replay:",
            "a recorded walk the page loaded",
            "OpenRDW (Li et al. 2021) recordings",
        ),
        |walk| {
            WALKS
                .with(|w| w.borrow().get(walk).cloned())
                .ok_or_else(|| {
                    Error::invalid("path", format!("no recorded walk '{walk}' is loaded"))
                })
        },
    );
    reg
}
