//! Reading a scenario that came from outside (the page's URL). Each broken field is found by
//! its path (a value that does not parse, through serde_path_to_error; a value the core
//! refuses, through its check) and repaired there: an array element is removed, any other
//! field gets the default scenario's value at that path. Every other setting is kept, for
//! whatever fields the scenario has: nothing here names one.

use crate::assets;
use rdw_core::scenario::{FieldPath, Problem, Segment as Seg};
use rdw_core::{Error, Scenario};
use serde_json::Value;

/// What is wrong with a scenario that parses, each at its field path; empty when a walk can
/// start from it: the core's list (`Registry::problems`: the scenario's own, its path's and
/// its controller's), then, when that is empty, what building the walk finds (random
/// obstacles that do not fit).
pub fn problems(s: &Scenario) -> Vec<Problem> {
    let reg = assets::registry();
    let found = reg.problems(s);
    if !found.is_empty() {
        return found;
    }
    match build(&reg, s) {
        Ok(()) => Vec::new(),
        Err(e) => vec![Problem::from(e)],
    }
}

/// Builds the walk: one user's journey, or a crowd's (`Scenario::is_crowd`: its users'
/// starts, rooms and moving obstacles are checked there, each naming its field).
fn build(reg: &rdw_core::Registry, s: &Scenario) -> Result<(), Error> {
    if s.is_crowd() {
        reg.crowd(s).map(|_| ())
    } else {
        reg.journey(s).map(|_| ())
    }
}

/// Whether a walk can start from the scenario.
pub fn check(s: &Scenario) -> Result<(), Error> {
    build(&assets::registry(), s)
}

/// A path as the messages write it (`scenario` for the whole).
fn show(path: &[Seg]) -> String {
    if path.is_empty() {
        "scenario".into()
    } else {
        FieldPath(path.to_vec()).to_string()
    }
}

/// serde_path_to_error's path (cut at an enum or an unknown step, which name no field).
fn from_serde(p: &serde_path_to_error::Path) -> Vec<Seg> {
    use serde_path_to_error::Segment;
    p.iter()
        .map_while(|s| match s {
            Segment::Map { key } => Some(Seg::Key(key.clone())),
            Segment::Seq { index } => Some(Seg::Index(*index)),
            _ => None,
        })
        .collect()
}

/// A check's field (`obstacles.fixed[2].width`) as a path. A bare name the default scenario
/// holds one level down only (`reset`) is found there (`controller.reset`).
fn parse(field: &str, default: &Value) -> Vec<Seg> {
    let mut path = FieldPath::parse(field).0;
    if let (Some(Seg::Key(first)), Value::Object(root)) = (path.first(), default)
        && !root.contains_key(first)
    {
        let parents: Vec<&String> = root
            .iter()
            .filter(|(_, v)| v.as_object().is_some_and(|o| o.contains_key(first)))
            .map(|(k, _)| k)
            .collect();
        if let [parent] = parents[..] {
            path.insert(0, Seg::Key(parent.clone()));
        }
    }
    path
}

fn get<'a>(v: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, s| match s {
        Seg::Key(k) => v.as_object()?.get(k),
        Seg::Index(i) => v.as_array()?.get(*i),
    })
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, s| match s {
        Seg::Key(k) => v.as_object_mut()?.get_mut(k),
        Seg::Index(i) => v.as_array_mut()?.get_mut(*i),
    })
}

/// Repairs `v` at `path`: the innermost array element on it is removed; otherwise the field
/// gets the default's value there, or the default's deepest parent of it that exists (a key
/// the default leaves out is left out). What was repaired and how, or None when nothing
/// changed.
fn repair(v: &mut Value, default: &Value, path: &[Seg]) -> Option<(String, &'static str)> {
    if let Some(k) = path.iter().rposition(|s| matches!(s, Seg::Index(_))) {
        let Seg::Index(i) = path[k] else {
            unreachable!("rposition found an index")
        };
        if let Some(Value::Array(a)) = get_mut(v, &path[..k])
            && i < a.len()
        {
            a.remove(i);
            return Some((show(&path[..=k]), "removed"));
        }
    }
    for n in (1..=path.len()).rev() {
        let (at, parent) = (&path[..n], &path[..n - 1]);
        let Seg::Key(key) = &path[n - 1] else {
            continue;
        };
        let Some(Value::Object(obj)) = get_mut(v, parent) else {
            continue;
        };
        match get(default, at) {
            // Already the default (an absent key reads as null): nothing to repair here.
            Some(d) if obj.get(key).unwrap_or(&Value::Null) == d => return None,
            Some(d) => {
                obj.insert(key.clone(), d.clone());
                return Some((show(at), "using the default"));
            }
            None if get(default, parent).is_some_and(Value::is_object) => {
                return obj.remove(key).map(|_| (show(at), "left out"));
            }
            None => {}
        }
    }
    None
}

/// The default start (the room's centre) is covered: the fixed obstacles over it go.
fn clear_start(v: &mut Value, s: &Scenario) -> bool {
    let Ok(space) = (Scenario {
        obstacles: Default::default(),
        ..s.clone()
    })
    .space() else {
        return false;
    };
    let (c, m, size) = (space.centre(), s.reset_buffer + 0.2, s.obstacles.size);
    let covers = |o: &rdw_core::scenario::FixedObstacle| {
        let (w, d) = o.dims(size);
        (o.x - c.x).abs() <= w / 2.0 + m && (o.z - c.y).abs() <= d / 2.0 + m
    };
    let Some(Value::Array(fixed)) = v.pointer_mut("/obstacles/fixed") else {
        return false;
    };
    let before = fixed.len();
    let mut keep = s.obstacles.fixed.iter().map(|o| !covers(o));
    fixed.retain(|_| keep.next().unwrap_or(true));
    fixed.len() < before
}

/// The scenario with each broken field repaired, and one line per repair, naming the field.
pub fn lenient(text: &str) -> (Scenario, Vec<String>) {
    let defaults = |why: String| (Scenario::default(), vec![why]);
    let mut v = match serde_json::from_str::<Value>(text) {
        Ok(v @ Value::Object(_)) => v,
        Ok(_) => return defaults("scenario: not a JSON object; using the defaults".into()),
        Err(e) => {
            return defaults(format!(
                "scenario: not readable JSON ({e}); using the defaults"
            ));
        }
    };
    let mut default = serde_json::to_value(Scenario::default()).unwrap_or_default();
    // The default scenario writes no `[crowd]` (one user); its fields' defaults are still the
    // values a broken one is repaired to (else a bad `crowd.count` lost the whole table).
    if let Value::Object(m) = &mut default
        && let Ok(c) = serde_json::to_value(rdw_core::scenario::CrowdSpec::default())
    {
        m.entry("crowd").or_insert(c);
    }
    let mut said = Vec::new();
    // Each round repairs one field; a scenario has far fewer than this many.
    for _ in 0..64 {
        let (path, message, parsed) = match serde_path_to_error::deserialize::<_, Scenario>(&v) {
            Err(e) => (from_serde(e.path()), e.inner().to_string(), None),
            Ok(s) => match problems(&s).into_iter().next() {
                None => return (s, said),
                Some(p) => (parse(&p.field, &default), p.message, Some(s)),
            },
        };
        let field = show(&path);
        match repair(&mut v, &default, &path) {
            Some((at, how)) if at == field => said.push(format!("{field}: {message}; {how}")),
            Some((at, how)) => said.push(format!("{field}: {message}; {at} {how}")),
            None if path == [Seg::Key("start".into())]
                && parsed.as_ref().is_some_and(|s| clear_start(&mut v, s)) =>
            {
                said.push(format!(
                    "start: {message}; the fixed obstacles over the room's centre removed"
                ));
            }
            None => break,
        }
    }
    said.push("scenario: using the defaults".into());
    (Scenario::default(), said)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broken_parts_are_named_and_the_rest_kept() {
        let (s, p) = lenient(
            r#"{"seed": 7, "room": {"shape": "hexagon"}, "path": "office", "obstacles": {"fixed": [{"x": 0, "z": 3, "size": 1}, {"x": 40, "z": 0, "size": 2}]}}"#,
        );
        assert_eq!(s.seed, 7);
        assert_eq!(s.path, "office");
        assert_eq!(s.room, Scenario::default().room);
        assert_eq!(s.obstacles.fixed.len(), 1);
        assert!(p.iter().any(|m| m.contains("room.shape")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("obstacles.fixed[1]")), "{p:?}");
        let (s, p) = lenient("{\"seed\": \"x\", \"oops\": 1}");
        assert_eq!(s, Scenario::default());
        assert_eq!(p.len(), 2, "{p:?}");
        // Obstacles covering the room centre (the default start) are dropped, the rest kept.
        let (s, p) = lenient(
            r#"{"obstacles": {"fixed": [{"x": 0.2, "z": 0, "size": 1}, {"x": 4, "z": 4, "size": 1}]}}"#,
        );
        assert_eq!(s.obstacles.fixed.len(), 1, "{p:?}");
        assert_eq!(s.obstacles.fixed[0].x, 4.0);
        let (_, p) = lenient("not json");
        assert!(p[0].starts_with("scenario:"));
        // A link of a newer format keeps its settings, with a word about the format.
        let (s, p) = lenient(r#"{"format": 9, "seed": 4}"#);
        assert_eq!((s.seed, s.format), (4, rdw_core::scenario::FORMAT));
        assert!(p.iter().any(|m| m.starts_with("format:")), "{p:?}");
        // A virtual layout walks only the random path; an unknown layout or a bad turning
        // speed is named and replaced, the rest kept.
        let (s, p) = lenient(r#"{"virtual": "maze", "path": "office", "turn_speed": 90}"#);
        assert_eq!(
            s.virtual_world,
            rdw_core::scenario::VirtualSpec::Preset("maze".into())
        );
        assert_eq!((s.path.as_str(), s.turn_speed), ("random", Some(90.0)));
        assert!(p.iter().any(|m| m.contains("path")), "{p:?}");
        let (s, p) = lenient(r#"{"virtual": "moon", "turn_speed": -1, "seed": 3}"#);
        assert!(s.virtual_world.is_open() && s.turn_speed.is_none() && s.seed == 3);
        assert!(p.iter().any(|m| m.contains("virtual")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("turn_speed")), "{p:?}");
    }

    /// A link whose every setting differs from the default.
    fn link(fixed: &str, extra: &str) -> String {
        format!(
            r#"{{"seed": 9, "path": "office", "reset_buffer": 0.3, "room": {{"shape": "rect", "width": 12, "depth": 10}},
               "controller": {{"translation": "none", "reset": "t2c", "curvature": "s2o"}},
               "obstacles": {{"fixed": [{fixed}]}}{extra}}}"#
        )
    }

    fn kept(s: &Scenario) {
        assert_eq!(
            (s.seed, s.path.as_str(), s.reset_buffer),
            (9, "office", 0.3)
        );
        assert_eq!((s.room.width, s.room.depth), (12.0, 10.0));
        let c = &s.controller;
        assert_eq!(
            (
                c.translation.as_str(),
                c.reset.as_str(),
                c.curvature.as_str()
            ),
            ("none", "t2c", "s2o")
        );
    }

    #[test]
    fn a_negative_obstacle_width_loses_that_obstacle_only() {
        let good =
            r#"{"x": -3, "z": -3, "size": 1}, {"x": 2.5, "z": -3, "width": 1, "depth": 0.5}"#;
        let (s, p) = lenient(&link(good, ""));
        assert!(p.is_empty(), "{p:?}");
        kept(&s);
        let bad = r#"{"x": -3, "z": -3, "size": 1}, {"x": -3, "z": 2, "width": -1, "depth": 1}, {"x": 2.5, "z": -3, "width": 1, "depth": 0.5}"#;
        let (s, p) = lenient(&link(bad, ""));
        kept(&s);
        let xs: Vec<(f32, f32)> = s.obstacles.fixed.iter().map(|o| (o.x, o.z)).collect();
        assert_eq!(xs, [(-3.0, -3.0), (2.5, -3.0)]);
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(p[0].contains("obstacles.fixed[1]"), "{p:?}");
        // One that does not parse at all (a width that is text) goes the same way.
        let (s, p) = lenient(&link(&bad.replace("-1", "\"wide\""), ""));
        kept(&s);
        assert_eq!(s.obstacles.fixed.len(), 2);
        assert!(p[0].starts_with("obstacles.fixed[1].width:"), "{p:?}");
    }

    #[test]
    fn a_field_of_a_newer_build_is_left_out_and_the_rest_kept() {
        let one = r#"{"x": -3, "z": -3, "size": 1}"#;
        let (s, p) = lenient(&link(one, r#", "weather": {"wind": 3}"#));
        kept(&s);
        assert_eq!(s.obstacles.fixed.len(), 1);
        assert_eq!(p.len(), 1, "{p:?}");
        assert!(
            p[0].starts_with("weather:") && p[0].ends_with("left out"),
            "{p:?}"
        );
        // In the crowd's table: that key only; a bad count gets the default, the rule stays.
        let (s, p) = lenient(&link(
            one,
            r#", "crowd": {"count": 20, "rule": "osp", "users": 3}"#,
        ));
        kept(&s);
        assert_eq!(
            (s.crowd.count, s.crowd.rule),
            (1, rdw_core::scenario::UserRule::Osp)
        );
        assert!(
            p.iter()
                .any(|m| m.starts_with("crowd.users:") && m.ends_with("left out")),
            "{p:?}"
        );
        assert!(
            p.iter()
                .any(|m| m.starts_with("crowd.count:") && m.ends_with("using the default")),
            "{p:?}"
        );
        // Inside a table too, and a bad value beside it is repaired on its own.
        let text = link(one, "").replace(r#""depth": 10"#, r#""depth": 10, "height": 3"#);
        let (s, p) = lenient(&text.replace("0.3", "-2"));
        assert_eq!(s.reset_buffer, 0.0);
        assert_eq!((s.room.width, s.room.depth, s.seed), (12.0, 10.0, 9));
        assert!(p.iter().any(|m| m.starts_with("room.height:")), "{p:?}");
        assert!(p.iter().any(|m| m.starts_with("reset_buffer:")), "{p:?}");
        // A part name the core reports bare is repaired in the controller.
        let (s, p) = lenient(&link(one, "").replace("t2c", "nonesuch"));
        assert_eq!(s.controller.reset, "t2f");
        assert_eq!(s.controller.curvature, "s2o");
        assert!(p.iter().any(|m| m.contains("nonesuch")), "{p:?}");
    }
}
