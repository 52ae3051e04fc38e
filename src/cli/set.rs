//! `--set NAME=VALUE`, as `run`, `batch` and `compare` take it.

use crate::script::{ScriptValue, CONSTANTS, G};

/// `NAME=VALUE`: VALUE as an integer, a float, `true`/`false`, else text
/// (one pair of surrounding quotes removed: they are the shell user's).
pub(crate) fn parse_assignment(text: &str) -> Result<(String, ScriptValue), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("--set expects NAME=VALUE, found '{text}'"))?;
    let name = name.trim();
    if name.is_empty()
        || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || name.starts_with(|c: char| c.is_ascii_digit())
    {
        return Err(format!("--set: '{name}' is not a valid variable name"));
    }
    if CONSTANTS.contains(&name) {
        return Err(format!(
            "--set {name}: `{name}` is one of the memo's constants (pie = π, g = {G} m/s²) and cannot be changed"
        ));
    }
    let value = value.trim();
    let parsed = if let Ok(i) = value.parse::<i64>() {
        ScriptValue::Int(i)
    } else if let Ok(x) = value.parse::<f64>() {
        if !x.is_finite() {
            return Err(format!("--set {name}: {x} is not a finite number"));
        }
        ScriptValue::Float(x)
    } else if let Ok(b) = value.parse::<bool>() {
        ScriptValue::Bool(b)
    } else {
        let unquoted = ['"', '\'']
            .iter()
            .find_map(|&q| value.strip_prefix(q).and_then(|v| v.strip_suffix(q)))
            .unwrap_or(value);
        ScriptValue::Text(unquoted.to_string())
    };
    Ok((name.to_string(), parsed))
}

/// Every `--set` of a command line, parsed; the first bad one is the error.
pub(crate) fn parse_all(assignments: &[String]) -> Result<Vec<(String, ScriptValue)>, String> {
    assignments.iter().map(|a| parse_assignment(a)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_take_the_narrowest_type_and_lose_shell_quotes() {
        let parse = |t: &str| parse_assignment(t).unwrap().1;
        assert_eq!(parse("plate=0"), ScriptValue::Int(0));
        assert_eq!(parse("f = 0.16"), ScriptValue::Float(0.16));
        assert_eq!(parse("png=true"), ScriptValue::Bool(true));
        assert_eq!(parse("name=\"a b\""), ScriptValue::Text("a b".into()));
        assert_eq!(parse("name=a=b"), ScriptValue::Text("a=b".into()));
    }

    #[test]
    fn bad_assignments_say_what_is_wrong() {
        let err = |t: &str| parse_assignment(t).unwrap_err();
        assert!(err("plate").contains("NAME=VALUE"));
        assert!(err("9x=1").contains("not a valid variable name"));
        assert!(err("g=9.81").contains("memo's constants"));
        assert!(err("x=inf").contains("not a finite number"));
        assert!(err("x=NaN").contains("not a finite number"));
    }
}
