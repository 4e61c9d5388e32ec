//! Angles and directions on the ground plane.
//!
//! Convention used everywhere: the plane is (x, z) stored in a `Vec2` as (x, y); seen from above,
//! x points right and z points up; headings are radians counter-clockwise from +x. Transcendental
//! functions go through `libm` so native and wasm32 builds give the same bits.

use glam::Vec2;
use std::f32::consts::{PI, TAU};

/// Wraps an angle to (-pi, pi].
#[inline]
pub fn wrap_angle(a: f32) -> f32 {
    let mut a = a % TAU;
    if a > PI {
        a -= TAU;
    } else if a <= -PI {
        a += TAU;
    }
    a
}

/// Wraps an angle in degrees to [0, 360).
#[inline]
pub fn wrap_deg_360(d: f32) -> f32 {
    let d = d % 360.0;
    if d < 0.0 { d + 360.0 } else { d }
}

/// Unit vector of a heading.
#[inline]
pub fn dir(angle: f32) -> Vec2 {
    Vec2::new(libm::cosf(angle), libm::sinf(angle))
}

/// Heading of a vector (atan2), 0 for the zero vector.
#[inline]
pub fn angle_of(v: Vec2) -> f32 {
    libm::atan2f(v.y, v.x)
}

/// Signed angle that turns `from` onto `to`, in (-pi, pi]; positive is counter-clockwise.
#[inline]
pub fn signed_angle(from: Vec2, to: Vec2) -> f32 {
    libm::atan2f(from.perp_dot(to), from.dot(to))
}

/// Rotates a vector counter-clockwise by `angle`.
#[inline]
pub fn rotate(v: Vec2, angle: f32) -> Vec2 {
    let (s, c) = (libm::sinf(angle), libm::cosf(angle));
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_keeps_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-6);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-7);
        assert_eq!(wrap_deg_360(-90.0), 270.0);
        assert_eq!(wrap_deg_360(360.0), 0.0);
    }

    #[test]
    fn signed_angle_is_ccw_positive() {
        let a = signed_angle(Vec2::X, Vec2::Y);
        assert!((a - PI / 2.0).abs() < 1e-6);
        assert!((signed_angle(Vec2::Y, Vec2::X) + PI / 2.0).abs() < 1e-6);
    }
}
