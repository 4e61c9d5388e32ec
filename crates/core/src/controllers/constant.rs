//! Constant curvature: the physical path bends by the largest unnoticed curvature gain at every
//! step, one way, so a virtually straight walk becomes a physical circle of 7.5 m radius. The
//! oldest redirection (Razzaque, Kohn & Whitton, "Redirected Walking", Eurographics 2001, which
//! bends every straight walk toward one side) and the condition curvature detection thresholds
//! are measured on (Steinicke et al., IEEE TVCG 16(1), 2010). A baseline for the steering
//! methods: it knows nothing of the room.

use crate::error::Error;
use crate::registry::{Info, Part, Registry};
use crate::scenario::Slot;
use crate::sim::{Context, CurvatureGain};
use crate::units::MAX_CURVATURE;

/// `g_C` = the largest curvature, counter-clockwise (negative: positive `g_C` is clockwise).
pub struct ConstantCurvature;

impl CurvatureGain for ConstantCurvature {
    fn gain(&mut self, _: &Context) -> Result<f32, Error> {
        Ok(-MAX_CURVATURE)
    }
}

/// Registers `constant` in the curvature slot.
pub fn register(r: &mut Registry) {
    r.register_part(
        Slot::Curvature,
        Info::new(
            "constant",
            "constant curvature: bend every step left at 1/7.5 m (a 7.5 m circle)",
            "Razzaque et al. 2001; Steinicke et al. 2010",
        ),
        || Part::Curvature(Box::new(ConstantCurvature)),
    );
}

#[cfg(test)]
mod tests {
    use crate::{ControllerSpec, Registry, Scenario};

    /// On the open plane with no resets a virtually straight walk turns counter-clockwise at
    /// 1/7.5 rad per metre physically: after 100 steps (10 m) the heading is 10/7.5 rad left.
    #[test]
    fn walks_a_circle() {
        let s = Scenario {
            steps: 100,
            path: "straight".into(),
            room: crate::scenario::RoomSpec {
                width: 100.0,
                depth: 100.0,
                ..Default::default()
            },
            controller: ControllerSpec::parts("none", "t2f", "constant"),
            ..Scenario::default()
        };
        let mut j = Registry::builtin().journey(&s).unwrap();
        let h0 = j.sim.user().phys_heading;
        j.run(100, &mut ()).unwrap();
        let turned = crate::geom::math::wrap_angle(j.sim.user().phys_heading - h0);
        assert_eq!(j.sim.metrics().resets, 0);
        assert!((turned - 10.0 / 7.5).abs() < 1e-3, "{turned}");
    }
}
