//! The other users a decision sees, and the rules by which two users in one room reset each
//! other (issue 25). The crowd simulation (`sim::crowd`) fills them in before each user's
//! decisions; a user walking alone sees none, and its step is the paper's.

use crate::scenario::UserRule;
use glam::Vec2;

/// Another user in the same room, as a decision sees it: where it stands and where it heads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtherUser {
    /// Its index in the crowd.
    pub id: usize,
    pub pos: Vec2,
    /// Physical heading, radians counter-clockwise from +x.
    pub heading: f32,
    /// Unit vector of `heading`.
    pub dir: Vec2,
    /// Its physical speed over its last step, m/s (a ghost ahead of it reads it).
    pub speed: f32,
}

/// OpenRDW's angular tolerance (`Resetter.toleranceAngleError`): a point counts as ahead
/// when it is less than 90 - 1 degrees off the heading.
const AHEAD_COS: f32 = 0.017_452_406; // cos(89 degrees)
/// pasumi's `RESET_DISTANCE_CHECK_VALUE` between two users, metres.
pub const PASUMI_USER_DISTANCE: f32 = 0.70;
/// OSP's body radius, metres: two bodies touch within twice it.
pub const OSP_BODY_RADIUS: f32 = 0.5;

impl UserRule {
    /// Whether the user at `p` heading `d` (unit) resets because of `other`, under this rule
    /// with OpenRDW's `user_buffer`. Each user is asked on its own; "both reset" is both
    /// answering yes.
    pub fn triggers(self, p: Vec2, d: Vec2, other: &OtherUser, user_buffer: f32) -> bool {
        let to = other.pos - p;
        let reach = self.reach(user_buffer);
        if to.length_squared() > reach * reach * 1.0001 {
            // Far: no rule looks (the margin keeps the exact test below for the edge).
            return false;
        }
        let dist = to.length();
        // Ahead: within 89 degrees of the heading (OpenRDW's `IfCollideWithPoint`).
        let ahead = to.dot(d) > AHEAD_COS * dist;
        match self {
            UserRule::Openrdw => dist <= user_buffer && ahead,
            UserRule::Pasumi => dist <= PASUMI_USER_DISTANCE && d.dot(other.dir) < 0.0 && ahead,
            UserRule::Osp => {
                dist <= 2.0 * OSP_BODY_RADIUS
                    && if d.dot(other.dir) >= 0.0 {
                        // The same way: only the one behind, whose heading the other is ahead of.
                        to.dot(d) >= 0.0
                    } else {
                        ahead
                    }
            }
        }
    }

    /// The distance within which this rule looks at another user.
    pub fn reach(self, user_buffer: f32) -> f32 {
        match self {
            UserRule::Openrdw => user_buffer,
            UserRule::Pasumi => PASUMI_USER_DISTANCE,
            UserRule::Osp => 2.0 * OSP_BODY_RADIUS,
        }
    }
}

/// Whether any of `others` makes the user at `p` heading `d` reset.
pub fn any_triggers(
    rule: UserRule,
    p: Vec2,
    d: Vec2,
    others: &[OtherUser],
    user_buffer: f32,
) -> bool {
    others.iter().any(|o| rule.triggers(p, d, o, user_buffer))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::math::dir;

    fn other(x: f32, heading_deg: f32) -> OtherUser {
        let h = heading_deg.to_radians();
        OtherUser {
            id: 1,
            pos: Vec2::new(x, 0.0),
            heading: h,
            dir: dir(h),
            speed: 1.0,
        }
    }

    #[test]
    fn openrdw_resets_only_the_user_walking_toward_the_other() {
        let r = UserRule::Openrdw;
        // 0.4 m ahead: resets; 0.6 m ahead: not yet; behind or at 89.5 degrees off: never.
        assert!(r.triggers(Vec2::ZERO, Vec2::X, &other(0.4, 0.0), 0.5));
        assert!(!r.triggers(Vec2::ZERO, Vec2::X, &other(0.6, 0.0), 0.5));
        assert!(!r.triggers(Vec2::ZERO, -Vec2::X, &other(0.4, 0.0), 0.5));
        let side = dir(89.5f32.to_radians());
        assert!(!r.triggers(Vec2::ZERO, side, &other(0.4, 0.0), 0.5));
        let near = dir(88.5f32.to_radians());
        assert!(r.triggers(Vec2::ZERO, near, &other(0.4, 0.0), 0.5));
    }

    #[test]
    fn pasumi_and_osp_rules() {
        // pasumi: facing each other within 0.7 m; walking the same way never.
        assert!(UserRule::Pasumi.triggers(Vec2::ZERO, Vec2::X, &other(0.65, 180.0), 0.5));
        assert!(!UserRule::Pasumi.triggers(Vec2::ZERO, Vec2::X, &other(0.65, 0.0), 0.5));
        assert!(!UserRule::Pasumi.triggers(Vec2::ZERO, Vec2::X, &other(0.75, 180.0), 0.5));
        // OSP: bodies of 0.5 m touch within 1 m; following, the one behind resets.
        assert!(UserRule::Osp.triggers(Vec2::ZERO, Vec2::X, &other(0.95, 0.0), 0.5));
        let behind = OtherUser {
            pos: Vec2::new(-0.95, 0.0),
            ..other(0.0, 0.0)
        };
        assert!(!UserRule::Osp.triggers(Vec2::ZERO, Vec2::X, &behind, 0.5));
        assert!(UserRule::Osp.triggers(Vec2::ZERO, Vec2::X, &other(0.95, 180.0), 0.5));
        assert!(!UserRule::Osp.triggers(Vec2::ZERO, Vec2::X, &other(1.05, 180.0), 0.5));
    }
}
