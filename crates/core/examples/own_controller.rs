//! Your own controller, in one file plus one registration line: a steering-only method (a toy:
//! steer to centre at half strength), registered beside the built-in heuristics and walked
//! 100 km through the same calls the `rdw` command uses (`Registry::journey`,
//! `Journey::run_to_stop`). A crate of your own gets the whole command line the same way:
//! `rdw::run(registry)` with `rdw::default_registry()` as the start.
//!
//! `cargo run --release -p rdw-core --example own_controller`

use rdw_core::controllers::steering::SteerToCentre;
use rdw_core::units::MAX_CURVATURE;
use rdw_core::{
    Context, ControllerSpec, CurvatureGain, Error, Info, Redirector, Registry, Scenario,
};

/// Half-strength S2C: steering-only, so it writes one function; the reset is the trait's
/// default (T2F) and the translation gain stays 1.
#[derive(Default)]
struct HalfS2c(SteerToCentre);

impl Redirector for HalfS2c {
    fn curvature_gain(&mut self, ctx: &Context) -> Result<f32, Error> {
        Ok(0.5 * self.0.gain(ctx)?)
    }
}

fn main() -> Result<(), Error> {
    let mut registry = Registry::builtin();
    // The one registration line.
    registry.register_redirector(
        Info::new("half-s2c", "S2C at half strength", "an example"),
        || Box::new(HalfS2c::default()),
    );

    let mut results = Vec::new();
    for spec in [
        ControllerSpec::whole("half-s2c"),
        ControllerSpec::parts("none", "t2f", "s2c"),
    ] {
        let scenario = Scenario {
            controller: spec,
            distance_km: Some(100.0),
            ..Scenario::default()
        };
        let mut journey = registry.journey(&scenario)?;
        journey.run_to_stop(&mut ())?;
        let s = journey.summary();
        println!(
            "{:<22} {:>5} resets in {:.1} km, max |g_C| allowed {:.4}/m",
            journey.label(),
            s.resets,
            s.physical_m / 1000.0,
            MAX_CURVATURE
        );
        results.push(s);
    }
    // Half the steering keeps the user nearer the walls: more resets than full S2C.
    assert!(results[0].physical_m >= 100_000.0 && results[0].resets > results[1].resets);
    Ok(())
}
