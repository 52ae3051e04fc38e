//! The option maps of the spectra, correlation, smoothing and
//! interpolation commands: the map itself, and its keys read as flags,
//! counts and choices, an unknown key an error listing the known.

use super::args::{self, fail, RhaiResult};
use rhai::{Dynamic, Map};

/// The map argument, or the error saying what it must be.
pub(super) fn options_map(command: &str, value: &Dynamic, example: &str) -> RhaiResult<Map> {
    if value.is_map() {
        Ok(value.clone().cast::<Map>())
    } else {
        fail(format!(
            "{command}: the options must be a map such as {example}, found {}",
            value.type_name()
        ))
    }
}

pub(super) fn unknown<T>(command: &str, key: &str, known: &str) -> RhaiResult<T> {
    fail(format!(
        "{command}: no option named '{}'; the options are {known}",
        key.escape_debug()
    ))
}

pub(super) fn flag(command: &str, key: &str, value: &Dynamic) -> RhaiResult<bool> {
    value.as_bool().or_else(|_| {
        fail(format!(
            "{command}: {key} must be true or false, found {}",
            value.type_name()
        ))
    })
}

pub(super) fn count(command: &str, key: &str, value: &Dynamic) -> RhaiResult<usize> {
    let n = args::integer(command, key, value)?;
    usize::try_from(n)
        .or_else(|_| fail(format!("{command}: {key} is {n}: it must not be negative")))
}

pub(super) fn choice<'a>(
    command: &str,
    key: &str,
    value: &Dynamic,
    allowed: &[&'a str],
) -> RhaiResult<&'a str> {
    let text = args::text(command, key, value)?;
    allowed
        .iter()
        .find(|a| a.eq_ignore_ascii_case(&text))
        .copied()
        .ok_or_else(|| {
            let list = allowed
                .iter()
                .map(|a| format!("\"{a}\""))
                .collect::<Vec<_>>()
                .join(", ");
            args::fail::<()>(format!(
                "{command}: {key} must be one of {list}, found \"{}\"",
                text.escape_debug()
            ))
            .unwrap_err()
        })
}
