//! Controller parts by name, as the CLI, the scenario files, the trainer and the page name
//! them, and the three-part `Controller` a simulation runs.

use crate::controller::*;
use crate::error::Error;

/// Translation-gain algorithms.
pub const TRANSLATION_NAMES: &str = "none, ctg, actg";
/// Reset policies.
pub const RESET_NAMES: &str = "2to1, t2c, corner, t2f";
/// Curvature-gain algorithms.
pub const CURVATURE_NAMES: &str = "none, s2c, s2o";

/// Builds a heuristic translation part by name.
pub fn translation(name: &str) -> Result<Box<dyn TranslationGain>, Error> {
    Ok(match name {
        "none" => Box::new(NoTranslation),
        "ctg" => Box::new(Ctg),
        "actg" => Box::new(Actg),
        "external" => Box::new(ExternalTranslation),
        _ => return Err(unknown("translation", name, TRANSLATION_NAMES)),
    })
}

/// Builds a heuristic reset part by name.
pub fn reset(name: &str) -> Result<Box<dyn ResetPolicy>, Error> {
    Ok(match name {
        "2to1" | "2:1" => Box::new(TwoToOne),
        "t2c" => Box::new(TurnToCentre),
        "corner" | "to-corner" => Box::new(TurnToCorner),
        "t2f" => Box::new(TurnToFurthest),
        "external" => Box::new(ExternalReset),
        _ => return Err(unknown("reset", name, RESET_NAMES)),
    })
}

/// Builds a heuristic curvature part by name.
pub fn curvature(name: &str) -> Result<Box<dyn CurvatureGain>, Error> {
    Ok(match name {
        "none" => Box::new(NoCurvature),
        "s2c" => Box::new(SteerToCentre::default()),
        "s2o" => Box::new(SteerToOrbit::default()),
        "external" => Box::new(ExternalCurvature),
        _ => return Err(unknown("curvature", name, CURVATURE_NAMES)),
    })
}

fn unknown(field: &str, name: &str, allowed: &str) -> Error {
    Error::invalid(
        field,
        format!("unknown {field} '{name}' (allowed: {allowed})"),
    )
}

/// A redirection controller: one part each for translation, reset and curvature, with the
/// names they were built from (for labels and reports).
pub struct Controller {
    pub translation: Box<dyn TranslationGain>,
    pub reset: Box<dyn ResetPolicy>,
    pub curvature: Box<dyn CurvatureGain>,
    pub names: [String; 3],
}

impl Controller {
    /// Builds the three parts by name.
    pub fn from_names(
        translation_name: &str,
        reset_name: &str,
        curvature_name: &str,
    ) -> Result<Self, Error> {
        Ok(Controller {
            translation: translation(translation_name)?,
            reset: reset(reset_name)?,
            curvature: curvature(curvature_name)?,
            names: [
                translation_name.into(),
                reset_name.into(),
                curvature_name.into(),
            ],
        })
    }

    /// The paper's best heuristic, (ACTG, T2F, S2C).
    pub fn heuristic() -> Self {
        Self::from_names("actg", "t2f", "s2c").expect("built-in names")
    }

    /// "(ACTG, T2F, S2C)"-style label.
    pub fn label(&self) -> String {
        format!(
            "({}, {}, {})",
            self.names[0].to_uppercase(),
            self.names[1].to_uppercase(),
            self.names[2].to_uppercase()
        )
    }

    /// Forgets every part's state.
    pub fn restart(&mut self) {
        self.translation.restart();
        self.reset.restart();
        self.curvature.restart();
    }
}
