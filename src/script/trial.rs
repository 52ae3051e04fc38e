//! The trial's own metadata for scripts: the `trial` map (the folder's
//! name, and `trial.toml` when the folder has one) and `table_plate`, which
//! takes MAGIC's `plate` switch from `--set plate` or else from the trial, so
//! a vertical-table trial is never analysed with the yawing table's
//! formulas by omission.

use rhai::{Dynamic, Map};
use std::path::Path;

/// The longest `trial.toml` read (the twin writes about 2 KB).
const MAX_TRIAL_TOML_BYTES: u64 = 1 << 20;

/// The `trial` map for the trial folder `dir`: `name` (the folder's name),
/// `table` and `sensor` (from trial.toml's `[spec]`, when present), and every
/// section of trial.toml as a nested map. A folder without trial.toml gives
/// just the name; an unreadable one adds `toml_error` with the reason.
pub fn metadata(dir: &Path) -> Map {
    let mut map = Map::new();
    let name = std::fs::canonicalize(dir)
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());
    map.insert("name".into(), name.into());
    let path = dir.join("trial.toml");
    if std::fs::symlink_metadata(&path).is_err() {
        return map;
    }
    let parsed = crate::io::open::read_text(&path, MAX_TRIAL_TOML_BYTES)
        .map_err(|e| e.to_string())
        .and_then(|text| {
            text.parse::<toml::Table>()
                .map_err(|e| syntax_error(&path, &text, &e))
        });
    match parsed {
        Ok(table) => {
            for (key, value) in &table {
                map.insert(key.as_str().into(), to_dynamic(value));
            }
            if let Some(spec) = table.get("spec").and_then(|s| s.as_table()) {
                for key in ["table", "sensor"] {
                    if let Some(v) = spec.get(key) {
                        map.insert(key.into(), to_dynamic(v));
                    }
                }
            }
        }
        Err(e) => {
            map.insert("toml_error".into(), e.into());
        }
    }
    map
}

/// A TOML error as one line naming the file and line: "'T/trial.toml',
/// line 3: syntax error in trial.toml: expected `=`".
fn syntax_error(path: &Path, text: &str, e: &toml::de::Error) -> String {
    let line = e
        .span()
        .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
    let message = e.message().trim().replace('\n', " ");
    format!(
        "'{}'{}: syntax error in trial.toml: {}",
        crate::io::shown(path),
        line.map(|l| format!(", line {l}")).unwrap_or_default(),
        message.escape_debug()
    )
}

fn to_dynamic(value: &toml::Value) -> Dynamic {
    match value {
        toml::Value::String(s) => s.clone().into(),
        toml::Value::Integer(i) => (*i).into(),
        toml::Value::Float(x) => (*x).into(),
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::Datetime(d) => d.to_string().into(),
        toml::Value::Array(a) => Dynamic::from_array(a.iter().map(to_dynamic).collect()),
        toml::Value::Table(t) => {
            let mut m = Map::new();
            for (k, v) in t {
                m.insert(k.as_str().into(), to_dynamic(v));
            }
            Dynamic::from_map(m)
        }
    }
}

/// MAGIC's `plate` for a trial: `given` (from `--set plate`) when it is 0
/// or 1, else the trial's table (`vert` → 0, the pitching table; `horiz` →
/// 1, the yawing table). Returns the plate and a warning when `given`
/// contradicts the trial; an error when neither says.
pub fn table_plate(given: Option<i64>, trial: &Map) -> Result<(i64, Option<String>), String> {
    let table = trial
        .get("table")
        .and_then(|t| t.clone().into_string().ok());
    let from_trial = match table.as_deref() {
        Some("vert") => Some(0),
        Some("horiz") => Some(1),
        _ => None,
    };
    match given {
        Some(p @ (0 | 1)) => {
            let warning = match (from_trial, &table) {
                (Some(t), Some(name)) if t != p => Some(format!(
                    "warning: plate = {p} ({}) but trial.toml says table = \"{name}\"; analysing as plate {p}",
                    describe(p)
                )),
                _ => None,
            };
            Ok((p, warning))
        }
        Some(other) => Err(format!(
            "table_plate: plate is {other}; it must be 0 (pitching table) or 1 (yawing table)"
        )),
        None => from_trial.map(|p| (p, None)).ok_or_else(|| {
            if let Some(e) = trial.get("toml_error") {
                return format!(
                    "table_plate: {e}; fix it, or give --set plate=0 (pitching table) or --set plate=1 (yawing table)"
                );
            }
            format!(
                "table_plate: the trial does not say which table it was on{}; give --set plate=0 (pitching table) or --set plate=1 (yawing table)",
                match &table {
                    Some(t) => format!(" (trial.toml has table = \"{t}\")"),
                    None => " (no trial.toml with [spec] table)".to_string(),
                }
            )
        }),
    }
}

fn describe(plate: i64) -> &'static str {
    if plate == 0 {
        "the pitching table"
    } else {
        "the yawing table"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(table: Option<&str>) -> Map {
        let mut m = Map::new();
        m.insert("name".into(), "t".into());
        if let Some(t) = table {
            m.insert("table".into(), t.into());
        }
        m
    }

    #[test]
    fn the_table_decides_when_no_plate_is_given() {
        assert_eq!(table_plate(None, &trial(Some("vert"))).unwrap(), (0, None));
        assert_eq!(table_plate(None, &trial(Some("horiz"))).unwrap(), (1, None));
        let e = table_plate(None, &trial(None)).unwrap_err();
        assert!(e.contains("--set plate=0"), "{e}");
    }

    #[test]
    fn a_contradicting_plate_is_kept_with_a_warning() {
        let (p, w) = table_plate(Some(1), &trial(Some("vert"))).unwrap();
        assert_eq!(p, 1);
        assert!(w.unwrap().contains("table = \"vert\""));
        assert_eq!(
            table_plate(Some(0), &trial(Some("vert"))).unwrap(),
            (0, None)
        );
        assert!(table_plate(Some(2), &trial(Some("vert"))).is_err());
    }

    #[test]
    fn a_simulated_trial_toml_becomes_a_map() {
        let dir = std::env::temp_dir().join(format!("magic-trialmeta-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        crate::io::atomic::write(
            &dir.join("trial.toml"),
            "format = \"magic-trial-1\"\n[spec]\nsensor = \"gyro\"\ntable = \"vert\"\narm_hz = 0.12\n".as_bytes(),
        )
        .unwrap();
        let m = metadata(&dir);
        assert_eq!(m["table"].clone().into_string().unwrap(), "vert");
        assert_eq!(m["sensor"].clone().into_string().unwrap(), "gyro");
        let spec = m["spec"].clone().cast::<Map>();
        assert_eq!(spec["arm_hz"].as_float().unwrap(), 0.12);
        assert!(m["name"]
            .clone()
            .into_string()
            .unwrap()
            .starts_with("magic-trialmeta"));
        std::fs::write(dir.join("trial.toml"), "[spec\n").unwrap();
        assert!(metadata(&dir).contains_key("toml_error"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
