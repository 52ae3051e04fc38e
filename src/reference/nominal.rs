//! A sensor file read as its datasheet: what a measurement may know of the
//! channels (their kind, nominal axis and scale, recording, mounting) and
//! nothing of the twin's true constants.

use super::ReferenceError;

/// The file as its nominal description: each channel's sense axis as
/// written (its `misalignment` not applied) and its scale's `true` set to
/// its `nominal`, so nothing the measurement uses comes from the sensor's
/// true parameters. A file whose `true =` values were deleted is read with
/// the nominal in their place.
pub fn nominal_view(text: &str, path: &str) -> Result<crate::rig::SensorDef, ReferenceError> {
    let parsed = crate::rig::SensorDef::parse(text, path).or_else(|first| {
        let patched: String = text
            .lines()
            .map(|line| patch_scale_line(line).unwrap_or_else(|| line.to_string()) + "\n")
            .collect();
        crate::rig::SensorDef::parse(&patched, path).map_err(|_| first)
    });
    let mut def = parsed.map_err(|e| ReferenceError::Input(e.to_string()))?;
    let doc: toml::Table = text
        .parse()
        .map_err(|e| ReferenceError::Input(format!("{path}: {e}")))?;
    let raw = doc.get("channels").and_then(|v| v.as_array());
    for (i, ch) in def.channels.iter_mut().enumerate() {
        if let Some(s) = ch.scale.as_mut() {
            s.true_value = s.nominal;
        }
        if ch.misalignment_rad != 0.0 {
            let axis = raw.and_then(|r| r.get(i)).and_then(|c| c.get("axis"));
            let vec = |v: Option<&toml::Value>| -> Option<nalgebra::Vector3<f64>> {
                let a = v?.as_array()?;
                let x: Vec<f64> = a
                    .iter()
                    .map(|e| e.as_float().or_else(|| e.as_integer().map(|i| i as f64)))
                    .collect::<Option<_>>()?;
                (x.len() == 3).then(|| nalgebra::Vector3::new(x[0], x[1], x[2]).normalize())
            };
            let written = match axis {
                Some(toml::Value::Table(t)) => vec(t.get("horiz")).zip(vec(t.get("vert"))),
                other => vec(other).map(|a| (a, a)),
            };
            let (h, v) = written.ok_or_else(|| {
                ReferenceError::Input(format!(
                    "{path}: channel {}: its axis cannot be read",
                    ch.name
                ))
            })?;
            ch.axis = [h, v];
            ch.misalignment_rad = 0.0;
        }
    }
    Ok(def)
}

/// `scale = { nominal = X, … }` without `true`: `true = X` added.
fn patch_scale_line(line: &str) -> Option<String> {
    let t = line.trim_start();
    if !t.starts_with("scale") || line.contains("true") {
        return None;
    }
    let brace = line.find('{')?;
    let rest = &line[line.find("nominal")?..];
    let value = rest.split('=').nth(1)?.split([',', '}']).next()?.trim();
    Some(format!(
        "{} true = {value},{}",
        &line[..=brace],
        &line[brace + 1..]
    ))
}
