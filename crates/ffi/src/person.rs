//! A simulated person wearing the headset, for the development head track, the tests and the
//! bench (not part of the ABI): 90 Hz, walking at 1 m/s straight ahead in the virtual world
//! (so the curvature gain bends them physically), turning in place every 8 s by up to
//! 143 degrees, and turning at 90 deg/s the way a reset's prompt shows.

/// Poses a second.
pub const HZ: f64 = 90.0;
const SPEED: f32 = 1.0;
const TURN_RATE: f32 = std::f32::consts::FRAC_PI_2;

pub struct Person {
    k: u64,
    pub x: f32,
    pub z: f32,
    pub yaw: f32,
    /// The virtual heading the person keeps.
    want: f32,
    /// A turn in place still to make (radians).
    turn_left: f32,
    rng: u64,
}

impl Default for Person {
    fn default() -> Self {
        Person {
            k: 0,
            x: 0.0,
            z: 0.0,
            yaw: std::f32::consts::FRAC_PI_2,
            want: std::f32::consts::FRAC_PI_2,
            turn_left: 0.0,
            rng: 0x2545_f491_4f6c_dd1d,
        }
    }
}

impl Person {
    /// The pose now: (t, x, z, yaw).
    pub fn pose(&self) -> (f64, f32, f32, f32) {
        (self.k as f64 / HZ, self.x, self.z, self.yaw)
    }

    fn random(&mut self) -> f32 {
        // xorshift64: a fixed stream, so the track is the same on every machine.
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Moves to the next pose, seeing the frame the last one gave: the reset's turn still to
    /// go while one is due or turning, and the world rotation.
    pub fn react(&mut self, resetting: bool, reset_turn: f32, world_rotation: f32) {
        let k = self.k;
        self.k += 1;
        let step = TURN_RATE / HZ as f32;
        if resetting {
            self.yaw += reset_turn.signum() * step.min(reset_turn.abs());
            self.want = self.yaw + world_rotation;
            return;
        }
        if self.turn_left != 0.0 {
            let d = self.turn_left.signum() * step.min(self.turn_left.abs());
            self.yaw += d;
            self.turn_left -= d;
            self.want = self.yaw + world_rotation;
            return;
        }
        if k % (8 * HZ as u64) == 8 * HZ as u64 - 1 {
            self.turn_left = (self.random() * 2.0 - 1.0) * 2.5;
            return;
        }
        let yaw = self.want - world_rotation;
        self.x += SPEED / HZ as f32 * yaw.cos();
        self.z += SPEED / HZ as f32 * yaw.sin();
        self.yaw = rdw_core::geom::math::wrap_angle(yaw);
    }
}
