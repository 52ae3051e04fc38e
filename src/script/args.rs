//! Converting script arguments: MAGIC scripts pass frame numbers and scalars
//! as integers or floats interchangeably (`addc(1, -360.0/limit, 1)`).

use rhai::{Dynamic, EvalAltResult, Position};

pub type RhaiResult<T> = Result<T, Box<EvalAltResult>>;

/// A runtime error carrying a message; Rhai adds the call's position.
pub fn fail<T>(message: impl Into<String>) -> RhaiResult<T> {
    Err(Box::new(EvalAltResult::ErrorRuntime(
        message.into().into(),
        Position::NONE,
    )))
}

/// A frame number: an integer, or a float with no fractional part.
pub fn frame(command: &str, what: &str, value: &Dynamic) -> RhaiResult<i64> {
    if let Ok(n) = value.as_int() {
        return Ok(n);
    }
    if let Ok(x) = value.as_float() {
        if x.fract() == 0.0 && x.abs() < 1e15 {
            return Ok(x as i64);
        }
        return fail(format!(
            "{command}: {what} must be a whole frame number, found {x}"
        ));
    }
    fail(format!(
        "{command}: {what} must be a frame number, found {}",
        value.type_name()
    ))
}

/// A scalar: any integer or float; NaN and infinity are refused.
pub fn number(command: &str, what: &str, value: &Dynamic) -> RhaiResult<f64> {
    let x = if let Ok(n) = value.as_int() {
        n as f64
    } else if let Ok(x) = value.as_float() {
        x
    } else {
        return fail(format!(
            "{command}: {what} must be a number, found {}",
            value.type_name()
        ));
    };
    if !x.is_finite() {
        return fail(format!("{command}: {what} is {x}, not a finite number"));
    }
    Ok(x)
}

/// An integer count such as a point number.
pub fn integer(command: &str, what: &str, value: &Dynamic) -> RhaiResult<i64> {
    frame(command, what, value).map_err(|_| {
        Box::new(EvalAltResult::ErrorRuntime(
            format!("{command}: {what} must be a whole number, found {value}").into(),
            Position::NONE,
        ))
    })
}

/// MAGIC's trailing degrees flag: 1 for degrees, 0 for radians.
pub fn degrees_flag(command: &str, value: &Dynamic) -> RhaiResult<bool> {
    match integer(command, "the degrees flag", value)? {
        0 => Ok(false),
        1 => Ok(true),
        other => fail(format!(
            "{command}: the degrees flag must be 1 (degrees) or 0 (radians), found {other}"
        )),
    }
}

/// A file name.
pub fn text(command: &str, what: &str, value: &Dynamic) -> RhaiResult<String> {
    if value.is_string() {
        Ok(value.clone().into_string().expect("checked"))
    } else {
        fail(format!(
            "{command}: {what} must be a string in quotes, found {}",
            value.type_name()
        ))
    }
}
