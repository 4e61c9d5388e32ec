//! Room files (the CLI's `--room-file`, the page's room import and export): a scenario file,
//! usually just `reset_buffer`, `[room]` and `[[obstacles.fixed]]`, merged key by key.

use super::{RoomKind, Scenario};
use crate::error::Error;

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

    /// This scenario's room as a room file (what `with_room_file` and `--room-file` read):
    /// `format`, `reset_buffer`, `[room]` and `[[obstacles.fixed]]`, each number written as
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
        file.insert("obstacles".into(), Value::Table(obstacles));
        toml::to_string(&file).map_err(|e| Error::invalid("room file", e.to_string()))
    }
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
