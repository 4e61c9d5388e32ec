//! Room files (the CLI's `--room-file`, the page's room import and export): a scenario file,
//! usually just `reset_buffer`, `[room]` and `[[obstacles.fixed]]`, merged key by key.

use super::{RoomKind, Scenario, VirtualLayoutSpec};
use crate::error::Error;

/// The keys of a room file that a virtual layout reads or may ignore: its room and fixed
/// obstacles (and their default size), the format, and the tracked room's reset buffer
/// (every room file written by `room_file` holds one; a layout has no buffer).
const LAYOUT_KEYS: [&str; 4] = ["format", "reset_buffer", "room", "obstacles"];
/// The keys of a room file's `[obstacles]` a layout reads.
const LAYOUT_OBSTACLE_KEYS: [&str; 2] = ["fixed", "size"];

impl VirtualLayoutSpec {
    /// A room file read as a virtual layout (the CLI's `--virtual FILE`): its room and its
    /// fixed obstacles, each with its size written out (`FixedObstacle::sized`, under the
    /// file's `obstacles.size`). Any key a layout cannot hold (`steps`, `seed`, `path`,
    /// `obstacles.random`, ...) is refused, naming it: it was dropped, so the file did not do
    /// what it said. Errors name the field `virtual`.
    pub fn from_room_file(text: &str) -> Result<Self, Error> {
        let field = "virtual";
        let s = Scenario::from_toml(text).map_err(|e| Error::invalid(field, e.to_string()))?;
        let file: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            Error::invalid(field, e.to_string().replace('\n', " "))
        })?;
        let obstacles = match file.get("obstacles") {
            Some(toml::Value::Table(t)) => t.keys().map(|k| format!("obstacles.{k}")).collect(),
            _ => Vec::new(),
        };
        let keys = file.keys().filter(|k| *k != "obstacles").cloned();
        let stray = keys.chain(obstacles).find(|k| {
            !(LAYOUT_KEYS.contains(&k.as_str())
                || k.strip_prefix("obstacles.")
                    .is_some_and(|k| LAYOUT_OBSTACLE_KEYS.contains(&k)))
        });
        if let Some(k) = stray {
            return Err(Error::invalid(
                field,
                format!(
                    "`{k}` is not part of a virtual layout (a layout file holds a room and fixed obstacles): remove it"
                ),
            ));
        }
        let size = s.obstacles.size;
        Ok(VirtualLayoutSpec {
            room: s.room,
            obstacles: s.obstacles.fixed.iter().map(|f| f.sized(size)).collect(),
        })
    }
}

impl Scenario {
    /// Reads a room file (the CLI's `--room-file`, the page's room import): a scenario file,
    /// usually just `reset_buffer`, `[room]` and `[[obstacles.fixed]]`, but any key of a
    /// scenario. Every key it holds replaces that key of `self` (descending into tables; arrays
    /// are replaced whole), and only those. Errors name the field `room file`.
    pub fn with_room_file(&self, text: &str) -> Result<Scenario, Error> {
        let field = "room file";
        // Checked as a scenario on its own first, so errors name its own keys and lines.
        Scenario::from_toml(text).map_err(|e| Error::invalid(field, e.to_string()))?;
        let file: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            Error::invalid(field, e.to_string().replace('\n', " "))
        })?;
        let mut merged =
            toml::Table::try_from(self).map_err(|e| Error::invalid(field, e.to_string()))?;
        merge_tables(&mut merged, file);
        let text = toml::to_string(&merged).map_err(|e| Error::invalid(field, e.to_string()))?;
        Scenario::from_toml(&text).map_err(|e| Error::invalid(field, e.to_string()))
    }

    /// The whole scenario as a scenario file that reads back to it bit for bit (f32s are
    /// written as their f64 values; the driven session's log keeps its scenario so).
    pub fn to_toml(&self) -> Result<String, Error> {
        toml::to_string(self).map_err(|e| Error::invalid("scenario", e.to_string()))
    }

    /// This scenario's room as a room file (what `with_room_file` and `--room-file` read):
    /// `format`, `reset_buffer`, `[room]` and `[[obstacles.fixed]]`, and its crowd's
    /// `[[users]]`, `[crowd]`, `[[spaces]]` and `[[obstacles.moving]]` if it has them, each number written as
    /// its shortest f32 decimal (2.35, not 2.3499999046), so the file reads back bit for bit.
    pub fn room_file(&self) -> Result<String, Error> {
        use toml::Value;
        let num = |v: f32| Value::Float(v.to_string().parse::<f64>().unwrap_or(v as f64));
        let mut room = toml::Table::new();
        room.insert("shape".into(), Value::String(self.room.shape.name()));
        if self.room.shape == RoomKind::Polygon {
            let pts = self.room.polygon.iter();
            let pts = pts.map(|p| Value::Array(vec![num(p[0]), num(p[1])]));
            room.insert("polygon".into(), Value::Array(pts.collect()));
        } else {
            room.insert("width".into(), num(self.room.width));
            room.insert("depth".into(), num(self.room.depth));
            room.insert("size".into(), num(self.room.size));
        }
        let fixed = self.obstacles.fixed.iter().map(|f| {
            let mut t = toml::Table::new();
            t.insert("x".into(), num(f.x));
            t.insert("z".into(), num(f.z));
            for (k, v) in [("size", f.size), ("width", f.width), ("depth", f.depth)] {
                if let Some(v) = v {
                    t.insert(k.into(), num(v));
                }
            }
            if let Some(p) = &f.polygon {
                let pts = p.iter().map(|c| Value::Array(vec![num(c[0]), num(c[1])]));
                t.insert("polygon".into(), Value::Array(pts.collect()));
            }
            Value::Table(t)
        });
        let mut obstacles = toml::Table::new();
        obstacles.insert("fixed".into(), Value::Array(fixed.collect()));
        let mut file = toml::Table::new();
        file.insert("format".into(), Value::Integer(self.format.into()));
        file.insert("reset_buffer".into(), num(self.reset_buffer));
        file.insert("room".into(), Value::Table(room));
        // The crowd (issue 25), when the scenario has one: `rdw eval --room-file` then walks
        // the crowd the page walks.
        if !self.obstacles.moving.is_empty() {
            obstacles.insert("moving".into(), value(&self.obstacles.moving)?);
        }
        file.insert("obstacles".into(), Value::Table(obstacles));
        if !self.users.is_empty() {
            file.insert("users".into(), value(&self.users)?);
        }
        if !self.crowd.is_default() {
            file.insert("crowd".into(), value(&self.crowd)?);
        }
        if !self.spaces.is_empty() {
            file.insert("spaces".into(), value(&self.spaces)?);
        }
        toml::to_string(&file).map_err(|e| Error::invalid("room file", e.to_string()))
    }
}

/// A scenario field as a TOML value, every float written as its f32's shortest decimal (0.3,
/// not 0.30000001192092896; it reads back to the same f32).
fn value<T: serde::Serialize>(v: &T) -> Result<toml::Value, Error> {
    fn shortest(v: toml::Value) -> toml::Value {
        use toml::Value;
        match v {
            Value::Float(f) => Value::Float((f as f32).to_string().parse::<f64>().unwrap_or(f)),
            Value::Array(a) => Value::Array(a.into_iter().map(shortest).collect()),
            Value::Table(t) => Value::Table(t.into_iter().map(|(k, v)| (k, shortest(v))).collect()),
            v => v,
        }
    }
    toml::Value::try_from(v)
        .map(shortest)
        .map_err(|e| Error::invalid("room file", e.to_string()))
}

/// Puts every key of `over` into `base`, descending into tables (arrays are replaced whole).
fn merge_tables(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A room file read as a virtual layout dropped every key but the room and obstacles:
    /// `steps = 500` in a layout file walked the scenario's own length. Refused, naming it.
    #[test]
    fn a_layout_file_refuses_what_a_layout_cannot_hold() {
        let room = "[room]\nwidth = 12.0\ndepth = 9.0\n\n[[obstacles.fixed]]\nx = 1.0\nz = 1.0\n";
        for (extra, key) in [
            ("steps = 500\n", "`steps`"),
            ("seed = 3\n", "`seed`"),
            ("path = \"office\"\n", "`path`"),
            ("[obstacles]\nrandom = 2\n", "`obstacles.random`"),
            ("[controller]\nreset = \"t2c\"\n", "`controller`"),
        ] {
            let e = VirtualLayoutSpec::from_room_file(&format!("{extra}{room}"))
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("virtual: ") && e.contains(key), "{e}");
        }
        // The repository's room files are layouts; the buffer of the room they were written
        // for is no error, and an obstacle without a size keeps the file's default size.
        let text = format!("format = 1\nreset_buffer = 0.5\n{room}");
        let l = VirtualLayoutSpec::from_room_file(&text).unwrap();
        assert_eq!((l.room.width, l.room.depth), (12.0, 9.0));
        assert_eq!(l.obstacles[0].dims(1.0), (2.5, 2.5));
        let sized = "[obstacles]\nsize = 0.5\n";
        let l = VirtualLayoutSpec::from_room_file(&format!("{sized}{room}")).unwrap();
        assert_eq!(l.obstacles[0].dims(1.0), (0.5, 0.5));
        let e = VirtualLayoutSpec::from_room_file("[room]\ncolour = 1").unwrap_err();
        assert!(e.to_string().starts_with("virtual: ") && e.to_string().contains("colour"));
    }
}
