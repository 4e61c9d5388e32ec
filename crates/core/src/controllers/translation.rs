//! The translation gains of the paper: none, CTG (Azmandian et al. 2015) and ACTG (Chang et
//! al. 2021, Algorithm 1).

use crate::error::Error;
use crate::registry::{Info, Part, Registry};
use crate::scenario::Slot;
use crate::sim::{Context, TranslationGain};
use crate::units::MAX_TRANSLATION;

/// No translation gain: `g_T` = 1.
pub struct NoTranslation;
impl TranslationGain for NoTranslation {
    fn gain(&mut self, _: &Context) -> Result<f32, Error> {
        Ok(1.0)
    }
}

/// Center-based translation gain (CTG, Azmandian et al. 2015): 1.26 while walking away from
/// the centre (dot(to_centre, heading) < 0), else 1.
pub struct Ctg;
impl TranslationGain for Ctg {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(if ctx.to_centre().dot(ctx.user().phys_dir()) < 0.0 {
            MAX_TRANSLATION
        } else {
            1.0
        })
    }
}

/// Advanced CTG (ACTG, the paper's Algorithm 1): `g_T = 1.06 - 0.2 cos(alpha)`, alpha the angle
/// between the heading and the direction to the centre; 1.06 at the centre itself.
pub struct Actg;
impl TranslationGain for Actg {
    fn gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        let c = ctx.to_centre();
        let len = c.length();
        let cos = if len < 1e-6 {
            0.0
        } else {
            c.dot(ctx.user().phys_dir()) / len
        };
        Ok(1.06 - 0.2 * cos)
    }
}

/// Registers `none`, `ctg` and `actg` in the translation slot.
pub fn register(r: &mut Registry) {
    let t = Slot::Translation;
    r.register_part(
        t,
        Info::new("none", "no translation gain (g_T = 1)", "-"),
        || Part::Translation(Box::new(NoTranslation)),
    );
    r.register_part(
        t,
        Info::new(
            "ctg",
            "center-based translation gain: 1.26 while walking away from the centre",
            "Azmandian et al. 2015",
        ),
        || Part::Translation(Box::new(Ctg)),
    );
    r.register_part(
        t,
        Info::new(
            "actg",
            "advanced CTG: g_T = 1.06 - 0.2 cos(angle to the centre)",
            "Chang et al. 2021, Algorithm 1",
        ),
        || Part::Translation(Box::new(Actg)),
    );
}
