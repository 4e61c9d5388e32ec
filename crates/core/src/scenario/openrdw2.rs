//! OpenRDW2's tracking-space files (omegafantasy/OpenRDW2, `TrackingSpaces/*.txt`, read there
//! by `TrackingSpaceGenerator.LoadTrackingSpacePointsFromFile`), read into a scenario of
//! several users in one room or in separate rooms (issue 25).
//!
//! The format, as that loader reads it, one item a line (`x,y` is a point, Unity's ground plane
//! x and z, so our x and z):
//!
//! ```text
//! 3                  the number of users (the loader skips it; BatchExperimentGenerator reads it)
//!                    blank lines end polygons
//! x,y ...            the virtual space's polygon, then blank-line-ended virtual obstacles
//! //                 the physical rooms follow
//! x,y ...            a room's polygon, then its obstacles, each ended by a blank line
//! /                  the room's users follow
//! x,y                four lines per user: physical position, physical direction,
//! x,y                virtual position, virtual direction (directions are normalised),
//! x,y                ended by a blank line
//! x,y
//! //                 the room ends; another room may follow
//! ```
//!
//! Where the loader skips a malformed item in silence (a polygon of one or two points, a user
//! of other than four lines, a polygon not ended by a blank line before a separator, a last
//! room without its `//`), this reader refuses it with one line naming the line. Each room
//! keeps its own file coordinates: OpenRDW2 lays separate rooms side by side at hard-coded
//! origins for its display, and those are not copied. The virtual space and the virtual
//! poses are read and kept ([`OpenRdw2File`]) but a scenario does not carry them: every
//! user's virtual walk starts at its own origin on the open plane (`Sim::new`).

use super::{FixedObstacle, RoomKind, RoomSpec, Scenario, SpaceSpec, UserStart};
use crate::error::Error;
use crate::geom::space::{MAX_OBSTACLE_CORNERS, MAX_VERTICES};
use crate::scenario::MAX_FIXED_OBSTACLES;
use crate::scenario::crowd::{MAX_SPACES, MAX_USERS};

/// The largest file read (bytes): a file at every bound below is well under it.
pub const MAX_BYTES: usize = 4 << 20;

/// A polygon as read, with the line its first corner is on.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    pub corners: Vec<[f32; 2]>,
    pub line: usize,
}

/// One user's four lines: physical position and direction, virtual position and direction
/// (directions as written; OpenRDW2 normalises them), and the line of the first.
#[derive(Clone, Debug, PartialEq)]
pub struct UserPoses {
    pub physical: [f32; 2],
    pub physical_dir: [f32; 2],
    pub virtual_pos: [f32; 2],
    pub virtual_dir: [f32; 2],
    pub line: usize,
}

impl UserPoses {
    /// The physical heading in degrees counter-clockwise from +x (the scenario's convention).
    pub fn heading_deg(&self) -> f32 {
        libm::atan2f(self.physical_dir[1], self.physical_dir[0]).to_degrees()
    }
}

/// A physical room: its outline, its obstacles and the users who start in it.
#[derive(Clone, Debug, PartialEq)]
pub struct Room {
    pub outline: Polygon,
    pub obstacles: Vec<Polygon>,
    pub users: Vec<UserPoses>,
}

/// A whole file as read.
#[derive(Clone, Debug, PartialEq)]
pub struct OpenRdw2File {
    /// The first line's user count (checked against the users the rooms list).
    pub user_count: usize,
    pub virtual_outline: Polygon,
    pub virtual_obstacles: Vec<Polygon>,
    pub rooms: Vec<Room>,
}

/// The loader's states (`TrackingSpaceGenerator.ReadStatus`).
#[derive(Clone, Copy, PartialEq, Debug)]
enum State {
    VirtualSpace,
    VirtualObstacle,
    Space,
    Obstacle,
    Avatar,
}

fn at(line: usize, msg: impl Into<String>) -> Error {
    Error::invalid(format!("openrdw2 line {line}"), msg)
}

/// `x,y`: two finite numbers.
fn point(text: &str, line: usize) -> Result<[f32; 2], Error> {
    let mut parts = text.split(',');
    let (Some(a), Some(b), None) = (parts.next(), parts.next(), parts.next()) else {
        return Err(at(
            line,
            format!(
                "'{}' is not a point x,y (nor a blank line, / or //)",
                short(text)
            ),
        ));
    };
    let num = |s: &str| -> Result<f32, Error> {
        match s.trim().parse::<f32>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(at(
                line,
                format!("'{}' is not a finite number", short(s.trim())),
            )),
        }
    };
    Ok([num(a)?, num(b)?])
}

/// At most 40 characters of a line, for a message.
fn short(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push_str("...");
    }
    out
}

impl OpenRdw2File {
    /// Reads a file's text; the first problem is one line naming its line.
    pub fn parse(text: &str) -> Result<Self, Error> {
        if text.len() > MAX_BYTES {
            return Err(Error::invalid(
                "openrdw2",
                format!("{} bytes, at most {MAX_BYTES}", text.len()),
            ));
        }
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
        let (first, count) = lines
            .by_ref()
            .find(|(_, l)| !l.is_empty())
            .ok_or_else(|| Error::invalid("openrdw2", "the file is empty"))?;
        if first != 1 {
            return Err(at(first, "the user count must be the first line"));
        }
        let user_count: usize = count
            .parse()
            .map_err(|_| at(1, format!("'{}' is not the number of users", short(count))))?;
        if !(1..=MAX_USERS).contains(&user_count) {
            return Err(at(1, format!("{user_count} users: 1 to {MAX_USERS}")));
        }
        let mut state = State::VirtualSpace;
        let mut now: Vec<[f32; 2]> = Vec::new();
        let mut now_line = 0;
        let mut virtual_outline: Option<Polygon> = None;
        let mut virtual_obstacles = Vec::new();
        let mut rooms: Vec<Room> = Vec::new();
        let mut outline: Option<Polygon> = None;
        let mut obstacles: Vec<Polygon> = Vec::new();
        let mut users: Vec<UserPoses> = Vec::new();
        let mut total_users = 0;
        let mut last = 1;
        for (n, l) in lines {
            last = n;
            if l.is_empty() {
                if now.is_empty() {
                    continue;
                }
                let poly = Polygon {
                    corners: std::mem::take(&mut now),
                    line: now_line,
                };
                match state {
                    State::Avatar => {
                        if poly.corners.len() != 4 {
                            return Err(at(
                                now_line,
                                format!(
                                    "a user is 4 lines (physical position, physical direction, virtual position, virtual direction), this one {}",
                                    poly.corners.len()
                                ),
                            ));
                        }
                        total_users += 1;
                        if total_users > MAX_USERS {
                            return Err(at(now_line, format!("more than {MAX_USERS} users")));
                        }
                        let c = &poly.corners;
                        for (k, what) in [(1, "physical"), (3, "virtual")] {
                            if c[k][0] == 0.0 && c[k][1] == 0.0 {
                                return Err(at(
                                    now_line + k,
                                    format!("the {what} direction is (0, 0): it gives no heading"),
                                ));
                            }
                        }
                        users.push(UserPoses {
                            physical: c[0],
                            physical_dir: c[1],
                            virtual_pos: c[2],
                            virtual_dir: c[3],
                            line: now_line,
                        });
                    }
                    _ => {
                        if poly.corners.len() < 3 {
                            return Err(at(
                                now_line,
                                format!(
                                    "a polygon needs at least 3 corners, this one has {}",
                                    poly.corners.len()
                                ),
                            ));
                        }
                        let outline_state = matches!(state, State::VirtualSpace | State::Space);
                        let most = if outline_state {
                            MAX_VERTICES
                        } else {
                            MAX_OBSTACLE_CORNERS
                        };
                        if poly.corners.len() > most {
                            return Err(at(
                                now_line,
                                format!(
                                    "{} corners, at most {most} for {}",
                                    poly.corners.len(),
                                    if outline_state {
                                        "an outline"
                                    } else {
                                        "an obstacle"
                                    }
                                ),
                            ));
                        }
                        let list = match state {
                            State::VirtualSpace => {
                                virtual_outline = Some(poly);
                                state = State::VirtualObstacle;
                                continue;
                            }
                            State::Space => {
                                outline = Some(poly);
                                state = State::Obstacle;
                                continue;
                            }
                            State::VirtualObstacle => &mut virtual_obstacles,
                            _ => &mut obstacles,
                        };
                        if list.len() >= MAX_FIXED_OBSTACLES {
                            return Err(at(
                                poly.line,
                                format!("more than {MAX_FIXED_OBSTACLES} obstacles"),
                            ));
                        }
                        list.push(poly);
                    }
                }
                continue;
            }
            if l == "/" || l == "//" {
                if !now.is_empty() {
                    return Err(at(
                        n,
                        format!(
                            "'{l}' right after the {} started on line {now_line}: end it with a blank line first (OpenRDW2 drops it)",
                            if state == State::Avatar {
                                "user"
                            } else {
                                "polygon"
                            }
                        ),
                    ));
                }
                state = match (state, l) {
                    (State::VirtualObstacle, "//") => State::Space,
                    (State::Obstacle, "/") => State::Avatar,
                    (State::Avatar, "//") => {
                        let Some(o) = outline.take() else {
                            return Err(at(n, "a room without an outline"));
                        };
                        if rooms.len() > MAX_SPACES {
                            return Err(at(n, format!("more than {} rooms", MAX_SPACES + 1)));
                        }
                        rooms.push(Room {
                            outline: o,
                            obstacles: std::mem::take(&mut obstacles),
                            users: std::mem::take(&mut users),
                        });
                        State::Space
                    }
                    (s, _) => {
                        return Err(at(
                            n,
                            format!("'{l}' is not expected here ({})", expecting(s)),
                        ));
                    }
                };
                continue;
            }
            let p = point(l, n)?;
            if now.is_empty() {
                now_line = n;
            }
            if now.len() >= MAX_VERTICES {
                return Err(at(now_line, format!("more than {MAX_VERTICES} corners")));
            }
            now.push(p);
        }
        if !now.is_empty() || state != State::Space {
            return Err(at(
                last,
                format!(
                    "the file ends early ({}); a room ends with //",
                    expecting(state)
                ),
            ));
        }
        let virtual_outline = virtual_outline.ok_or_else(|| at(last, "no virtual space"))?;
        if rooms.is_empty() {
            return Err(at(last, "no physical room"));
        }
        if total_users != user_count {
            return Err(at(
                1,
                format!("says {user_count} users, the rooms list {total_users}"),
            ));
        }
        Ok(OpenRdw2File {
            user_count,
            virtual_outline,
            virtual_obstacles,
            rooms,
        })
    }

    /// The scenario: room 0 as `[room]` (a polygon) with its obstacles as fixed polygon
    /// obstacles, every further room as `[[spaces]]`, and each user as `[[users]]` in its
    /// room (`space`), heading along its physical direction. Everything else is the
    /// scenario's default (path, buffer, controller, stop); the caller sets those. Checked
    /// here (`Scenario::checked`, `Scenario::crowd`), a problem naming the line it is on.
    pub fn scenario(&self) -> Result<Scenario, Error> {
        let room = |r: &Room| RoomSpec {
            shape: RoomKind::Polygon,
            polygon: r.outline.corners.clone(),
            ..RoomSpec::default()
        };
        let fixed = |r: &Room| -> Vec<FixedObstacle> {
            r.obstacles
                .iter()
                .map(|o| FixedObstacle {
                    x: 0.0,
                    z: 0.0,
                    size: None,
                    width: None,
                    depth: None,
                    polygon: Some(o.corners.clone()),
                })
                .collect()
        };
        let mut s = Scenario {
            room: room(&self.rooms[0]),
            ..Scenario::default()
        };
        s.obstacles.fixed = fixed(&self.rooms[0]);
        s.spaces = self.rooms[1..]
            .iter()
            .map(|r| SpaceSpec {
                room: room(r),
                obstacles: fixed(r),
            })
            .collect();
        for (k, r) in self.rooms.iter().enumerate() {
            for u in &r.users {
                s.users.push(UserStart {
                    x: u.physical[0],
                    z: u.physical[1],
                    heading: u.heading_deg(),
                    space: k,
                });
            }
        }
        s.checked()
            .and_then(|c| s.crowd(&c.space))
            .map_err(|e| self.locate(e))?;
        Ok(s)
    }

    /// A scenario check's error with its field mapped to the line it came from.
    fn locate(&self, e: Error) -> Error {
        let Error::Invalid { field, message } = e else {
            return e;
        };
        let index = |rest: &str| -> Option<(usize, String)> {
            let rest = rest.strip_prefix('[')?;
            let end = rest.find(']')?;
            Some((rest[..end].parse().ok()?, rest[end + 1..].to_string()))
        };
        // An obstacle's own line, else (a problem of all of a room's obstacles) its room's.
        let room_line = |room: usize| self.rooms.get(room).map(|r| r.outline.line);
        let obstacle = |room: usize, rest: &str| -> Option<usize> {
            index(rest)
                .and_then(|(i, _)| Some(self.rooms.get(room)?.obstacles.get(i)?.line))
                .or_else(|| room_line(room))
        };
        let line = if let Some(rest) = field.strip_prefix("obstacles.fixed") {
            obstacle(0, rest)
        } else if field.starts_with("room") {
            room_line(0)
        } else if let Some(rest) = field.strip_prefix("spaces") {
            index(rest).and_then(|(k, tail)| match tail.strip_prefix(".obstacles") {
                Some(t) => obstacle(k + 1, t),
                None => room_line(k + 1),
            })
        } else if let Some(rest) = field.strip_prefix("users") {
            index(rest).and_then(|(i, _)| {
                self.rooms
                    .iter()
                    .flat_map(|r| &r.users)
                    .nth(i)
                    .map(|u| u.line)
            })
        } else {
            None
        };
        match line {
            Some(n) => at(n, message),
            // A problem of the whole file: on the first line, with the scenario's field.
            None => at(1, format!("{message} ({field})")),
        }
    }
}

/// What a state reads next, for a message.
fn expecting(s: State) -> &'static str {
    match s {
        State::VirtualSpace => "reading the virtual space's outline",
        State::VirtualObstacle => "reading virtual obstacles, or // before the first room",
        State::Space => "reading a room's outline",
        State::Obstacle => "reading a room's obstacles, or / before its users",
        State::Avatar => "reading a room's users, 4 lines each, or // to end the room",
    }
}

impl Scenario {
    /// A scenario from an OpenRDW2 tracking-space file (`OpenRdw2File::parse`, then
    /// `OpenRdw2File::scenario`).
    pub fn from_openrdw2(text: &str) -> Result<Scenario, Error> {
        OpenRdw2File::parse(text)?.scenario()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    const ONE: &str = "1\n\n-100,-100\n100,-100\n100,100\n-100,100\n\n//\n\n-5,-5\n5,-5\n5,5\n-5,5\n\n/\n\n0,0\n-1,0\n0,0\n-1,0\n\n//\n";

    #[test]
    fn a_minimal_file_reads() {
        let f = OpenRdw2File::parse(ONE).unwrap();
        assert_eq!(f.user_count, 1);
        assert_eq!(f.virtual_outline.corners.len(), 4);
        assert_eq!(f.virtual_outline.line, 3);
        assert_eq!(f.rooms.len(), 1);
        assert_eq!(f.rooms[0].outline.line, 10);
        let u = &f.rooms[0].users[0];
        assert_eq!(
            (u.physical, u.physical_dir, u.line),
            ([0.0, 0.0], [-1.0, 0.0], 17)
        );
        assert_eq!(u.heading_deg(), 180.0);
        let s = f.scenario().unwrap();
        assert_eq!(s.users.len(), 1);
        assert!(s.spaces.is_empty() && s.obstacles.fixed.is_empty());
        // Windows line ends read the same.
        assert_eq!(OpenRdw2File::parse(&ONE.replace('\n', "\r\n")).unwrap(), f);
    }

    /// Every malformed input is one line naming the line at fault.
    #[test]
    fn malformed_files_name_the_line() {
        let cases: &[(String, &str, &str)] = &[
            (String::new(), "openrdw2", "empty"),
            (ONE.replacen('1', "x", 1), "line 1", "number of users"),
            (ONE.replacen('1', "9", 1), "line 1", "1 to 8"),
            (ONE.replacen('1', "2", 1), "line 1", "the rooms list 1"),
            (ONE.replace("5,5\n", "5;5\n"), "line 12", "not a point"),
            (ONE.replace("5,5\n", "5,nan\n"), "line 12", "finite"),
            (ONE.replace("5,5\n", "5,5,1\n"), "line 12", "not a point"),
            // A user of three lines.
            (ONE.replace("0,0\n-1,0\n\n", "\n\n"), "line 17", "4 lines"),
            // A zero direction.
            (
                ONE.replacen("-1,0\n0,0", "0,0\n0,0", 1),
                "line 18",
                "direction",
            ),
            // A two-corner outline.
            (ONE.replace("5,5\n-5,5\n", ""), "line 10", "at least 3"),
            // A separator right after a polygon (OpenRDW2 drops the polygon).
            (ONE.replace("-5,5\n\n/", "-5,5\n/"), "line 14", "blank line"),
            // The last room without its //.
            (
                ONE.trim_end_matches("//\n").to_string(),
                "line",
                "ends early",
            ),
            // A / where a // belongs.
            (ONE.replacen("//", "/", 1), "line 8", "not expected"),
            // A user outside its room.
            (
                ONE.replace("0,0\n-1,0\n0,0", "9,0\n-1,0\n0,0"),
                "line 17",
                "outside room",
            ),
            // A self-intersecting room.
            (
                ONE.replace("5,5\n-5,5", "-5,5\n5,5"),
                "line 10",
                "self-intersecting",
            ),
        ];
        for (text, line, what) in cases {
            let e = Scenario::from_openrdw2(text).unwrap_err().to_string();
            assert!(
                e.contains(line) && e.contains(what) && !e.contains('\n'),
                "{e} (wanted {line}, {what})"
            );
        }
        // Nine users in rooms: refused at the ninth.
        let mut t =
            String::from("8\n\n-9,-9\n9,-9\n9,9\n-9,9\n\n//\n\n-5,-5\n5,-5\n5,5\n-5,5\n\n/\n\n");
        for i in 0..9 {
            t.push_str(&format!("{},{}\n1,0\n0,0\n1,0\n\n", i as f32 - 4.0, 0));
        }
        t.push_str("//\n");
        let e = Scenario::from_openrdw2(&t).unwrap_err().to_string();
        assert!(e.contains("more than 8 users"), "{e}");
        // Nine rooms.
        let mut t = String::from("1\n\n-9,-9\n9,-9\n9,9\n-9,9\n\n//\n\n");
        for k in 0..9 {
            t.push_str("-5,-5\n5,-5\n5,5\n-5,5\n\n/\n\n");
            if k == 0 {
                t.push_str("0,0\n1,0\n0,0\n1,0\n\n");
            }
            t.push_str("//\n\n");
        }
        let e = Scenario::from_openrdw2(&t).unwrap_err().to_string();
        assert!(e.contains("more than 8 rooms"), "{e}");
        // 40 obstacles of 256 corners: more than the 10,000 corners a room's obstacles may
        // have in all, a problem of the room, named on its outline's line.
        let mut t =
            String::from("1\n\n-9,-9\n9,-9\n9,9\n-9,9\n\n//\n\n-50,-50\n50,-50\n50,50\n-50,50\n\n");
        for k in 0..40 {
            let c = Vec2::new((k % 8) as f32 * 5.0 - 20.0, (k / 8) as f32 * 5.0 + 10.0);
            for j in 0..256 {
                let p = c + 0.5 * crate::geom::math::dir(std::f32::consts::TAU * j as f32 / 256.0);
                t.push_str(&format!("{},{}\n", p.x, p.y));
            }
            t.push('\n');
        }
        t.push_str("/\n\n0,0\n1,0\n0,0\n1,0\n\n//\n");
        let e = Scenario::from_openrdw2(&t).unwrap_err().to_string();
        assert!(
            e.starts_with("openrdw2 line 10:") && e.contains("10240 polygon corners"),
            "{e}"
        );
    }
}
