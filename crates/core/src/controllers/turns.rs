//! The reset turns of the paper: 2:1 (Williams et al. 2007), T2C (Peck et al. 2010),
//! to-corner and T2F (Chang et al. 2021).

use crate::error::Error;
use crate::geom::math::angle_of;
use crate::registry::{Info, Part, Registry};
use crate::scenario::Slot;
use crate::sim::{Context, ResetPolicy};
use std::f32::consts::PI;

/// 2:1 turn (Williams et al. 2007): turn 180 degrees physically.
pub struct TwoToOne;
impl ResetPolicy for TwoToOne {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(ctx.user().phys_heading + PI)
    }
}

/// Turn-to-centre (T2C; Peck et al. 2010's "to-center"): face the room centre.
pub struct TurnToCentre;
impl ResetPolicy for TurnToCentre {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let c = ctx.to_centre();
        Ok(if c.length_squared() < 1e-12 {
            ctx.user().phys_heading + PI
        } else {
            angle_of(c)
        })
    }
}

/// To-corner: face the room corner (boundary vertex) farthest from the user.
pub struct TurnToCorner;
impl ResetPolicy for TurnToCorner {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        let p = ctx.user().phys_pos;
        let far = ctx.space().boundary().iter().copied().fold(p, |best, v| {
            if (v - p).length_squared() > (best - p).length_squared() {
                v
            } else {
                best
            }
        });
        Ok(angle_of(far - p))
    }
}

/// Turn-to-furthest (T2F, the paper's proposal): face the direction with the longest free
/// straight line from the user, walls and obstacles included.
pub struct TurnToFurthest;
impl ResetPolicy for TurnToFurthest {
    fn heading(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(ctx
            .space()
            .furthest_free(ctx.user().phys_pos, ctx.reset_buffer())
            .0)
    }
}

/// Registers `2to1` (alias `2:1`), `t2c`, `corner` (alias `to-corner`) and `t2f` in the reset
/// slot.
pub fn register(r: &mut Registry) {
    let s = Slot::Reset;
    r.register_part(
        s,
        Info::new("2to1", "2:1 turn: turn 180 degrees", "Williams et al. 2007"),
        || Part::Reset(Box::new(TwoToOne)),
    );
    r.register_part(
        s,
        Info::new("t2c", "turn to face the room centre", "Peck et al. 2010"),
        || Part::Reset(Box::new(TurnToCentre)),
    );
    r.register_part(
        s,
        Info::new(
            "corner",
            "turn to face the farthest room corner",
            "Chang et al. 2021 (after Peck et al. 2010)",
        ),
        || Part::Reset(Box::new(TurnToCorner)),
    );
    r.register_part(
        s,
        Info::new(
            "t2f",
            "turn to the longest free straight line, walls and obstacles included",
            "Chang et al. 2021",
        ),
        || Part::Reset(Box::new(TurnToFurthest)),
    );
    r.alias(s, "2:1", "2to1");
    r.alias(s, "to-corner", "corner");
}
