//! Random obstacle layouts (the paper's: 2.5 m squares placed anew every 1,000 steps), the
//! one placement rule the simulation and the page's "random" button use.

use crate::error::Error;
use crate::geom::math::dir;
use crate::geom::space::{Obstacle, SURFACE_EPS, Space};
use crate::scenario::ObstacleSpec;
use crate::units::STEP;
use glam::Vec2;
use rand::RngExt;

/// Draws tried before random obstacles are declared impossible to place.
pub const MAX_PLACEMENT_DRAWS: usize = 1000;
/// Obstacles drawn in all before giving up: many obstacles get fewer draws, so refusing an
/// impossible layout takes bounded time (1,000 draws up to 20 obstacles, as always).
pub const PLACEMENT_BUDGET: usize = 20_000;

/// `count` random squares of side `size`, placed anew every `every` steps (0: once).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomLayout {
    pub count: usize,
    pub size: f32,
    pub every: u64,
}

impl RandomLayout {
    /// Places the squares: uniformly, fully inside the room, overlaps allowed, all drawn anew
    /// until every point of `keep_clear` is farther than `buffer` from them and can still
    /// take a step. Returns the space with `fixed` and the new squares.
    pub fn place(
        &self,
        space: &Space,
        fixed: &[Obstacle],
        keep_clear: &[Vec2],
        buffer: f32,
        rng: &mut impl rand::Rng,
    ) -> Result<Space, Error> {
        let (lo, hi) = space.bounds();
        let half = self.size / 2.0;
        let draws = MAX_PLACEMENT_DRAWS.min((PLACEMENT_BUDGET / self.count.max(1)).max(1));
        // A step may end an ulp nearer a wall than the step check allowed ((g_T x 0.1) / g_T
        // rounds above 0.1 m): then no draw can give the user more room than the walls do,
        // so the new obstacles need only keep what the room and fixed obstacles leave.
        let mut walls = space.clone();
        walls.set_obstacles(fixed.to_vec())?;
        let need: Vec<f32> = keep_clear
            .iter()
            .map(|p| (buffer + SURFACE_EPS).min(walls.clearance(*p) - 1e-6))
            .collect();
        for _ in 0..draws {
            let mut all = fixed.to_vec();
            for _ in 0..self.count {
                let x = lo.x + half + (hi.x - lo.x - self.size) * rng.random::<f32>();
                let z = lo.y + half + (hi.y - lo.y - self.size) * rng.random::<f32>();
                all.push(Obstacle::square(Vec2::new(x, z), self.size));
            }
            if !all[fixed.len()..].iter().all(|o| space.obstacle_fits(o)) {
                continue;
            }
            let mut trial = space.clone();
            if trial.set_obstacles(all).is_err() {
                continue;
            }
            // Clear, and some heading still allows a step: T2F's, else (a user standing
            // against a wall, whose longest line grazes it) any of a 1-degree scan, the same
            // fall-back order as the reset's.
            let clear = |(p, need): (&Vec2, &f32)| {
                let (a, _) = trial.furthest_free(*p, buffer);
                trial.clearance(*p) > *need
                    && (trial.step_ok(*p, dir(a), STEP, buffer)
                        || (0..360)
                            .any(|k| trial.step_ok(*p, dir((k as f32).to_radians()), STEP, buffer)))
            };
            if keep_clear.iter().zip(&need).all(clear) {
                return Ok(trial);
            }
        }
        let p = keep_clear.first().copied().unwrap_or(space.centre());
        Err(Error::Placement {
            count: self.count,
            size: self.size,
            x: p.x,
            z: p.y,
            attempts: draws,
        })
    }
}

impl ObstacleSpec {
    /// The random layout these settings ask for (none when `random` is 0).
    pub fn random_layout(&self) -> Option<RandomLayout> {
        (self.random > 0).then_some(RandomLayout {
            count: self.random,
            size: self.size,
            every: self.replace_every,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::registry::Registry;
    use crate::scenario::{ControllerSpec, Scenario};

    /// No curvature walks the user straight into walls; a relayout found it standing 1 mm
    /// from one, where T2F's longest line grazes the wall and no step along it is allowed:
    /// every draw was refused (`Placement` at (3.84, 7.499) within 3,000,000 steps of seed 1).
    #[test]
    fn relayout_beside_a_wall_finds_a_heading() {
        let mut s = Scenario {
            controller: ControllerSpec::parts("actg", "t2f", "none"),
            steps: 3_000_000,
            ..Scenario::default()
        };
        s.obstacles.random = 3;
        let mut j = Registry::builtin().journey(&s).unwrap();
        j.run_to_stop(&mut ()).unwrap();
    }
}
