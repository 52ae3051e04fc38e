//! Quantities written as `"value unit"` strings in sensor files: the number,
//! the unit, and the factor to the twin's reading units (deg/s for rates,
//! m/s² for specific force, degrees for angles). A bare number where a unit
//! is needed is an error, so a datasheet's deg/√h can never be read as deg/s.

/// Standard gravity for units written in g (µg, mg): 9.80665 m/s², the value
/// datasheets mean (the rig's own g, 9.8062, is the local value of the memo).
pub const STANDARD_G_M_S2: f64 = 9.80665;

/// What a quantity measures (the reading unit in brackets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// Angular rate [deg/s].
    Rate,
    /// Specific force or acceleration [m/s²].
    Accel,
    /// Angle [deg].
    Angle,
    /// White-noise density of a rate [deg/s/√Hz = deg/√s].
    RateDensity,
    /// White-noise density of a specific force [m/s²/√Hz = m/s/√s].
    AccelDensity,
    /// White-noise density of an angle [deg/√Hz].
    AngleDensity,
    /// A ratio [fraction]: %, ppm.
    Ratio,
    /// Time [s].
    Time,
    /// Frequency [rad/s] (Hz converted by 2π).
    AngularFrequency,
    /// A decay rate [1/s].
    Rate1PerS,
    /// A small angle for misalignment [rad].
    SmallAngle,
    /// Rate per specific force [(deg/s)/(m/s²)].
    RatePerAccel,
}

impl Dimension {
    /// The reading unit, as written in docs and error messages.
    pub fn unit(self) -> &'static str {
        match self {
            Dimension::Rate => "deg/s",
            Dimension::Accel => "m/s2",
            Dimension::Angle => "deg",
            Dimension::RateDensity => "deg/s/sqrt(Hz)",
            Dimension::AccelDensity => "m/s2/sqrt(Hz)",
            Dimension::AngleDensity => "deg/sqrt(Hz)",
            Dimension::Ratio => "fraction",
            Dimension::Time => "s",
            Dimension::AngularFrequency => "rad/s",
            Dimension::Rate1PerS => "1/s",
            Dimension::SmallAngle => "rad",
            Dimension::RatePerAccel => "(deg/s)/(m/s2)",
        }
    }

    /// The units accepted, normalised (see [`normalise`]), with their
    /// conversion to the reading unit.
    fn table(self) -> &'static [(&'static str, Conversion)] {
        use Conversion::*;
        const G: f64 = STANDARD_G_M_S2;
        match self {
            Dimension::Rate => &[
                ("deg/s", Times(1.0)),
                ("deg/h", Over(3600.0)),
                ("rad/s", Degrees),
            ],
            Dimension::Accel => &[
                ("m/s^2", Times(1.0)),
                ("g", Times(G)),
                ("mg", Times(G * 1e-3)),
                ("ug", Times(G * 1e-6)),
            ],
            Dimension::Angle => &[("deg", Times(1.0)), ("rad", Degrees)],
            Dimension::RateDensity => &[
                ("deg/sqrt(h)", Over(60.0)),
                ("deg/sqrt(s)", Times(1.0)),
                ("deg/s/sqrt(hz)", Times(1.0)),
                ("deg/h/sqrt(hz)", Over(3600.0)),
                ("rad/s/sqrt(hz)", Degrees),
            ],
            Dimension::AccelDensity => &[
                ("m/s/sqrt(h)", Over(60.0)),
                ("m/s/sqrt(s)", Times(1.0)),
                ("m/s^2/sqrt(hz)", Times(1.0)),
                ("ug/sqrt(hz)", Times(G * 1e-6)),
                ("mg/sqrt(hz)", Times(G * 1e-3)),
            ],
            Dimension::AngleDensity => &[("deg/sqrt(hz)", Times(1.0)), ("rad/sqrt(hz)", Degrees)],
            Dimension::Ratio => &[("%", Over(100.0)), ("ppm", Over(1e6))],
            Dimension::Time => &[("s", Times(1.0)), ("ms", Over(1e3))],
            Dimension::AngularFrequency => &[("hz", TwoPi), ("rad/s", Times(1.0))],
            Dimension::Rate1PerS => &[("1/s", Times(1.0))],
            Dimension::SmallAngle => &[("rad", Times(1.0)), ("mrad", Over(1e3)), ("deg", Radians)],
            Dimension::RatePerAccel => &[
                ("(deg/s)/(m/s^2)", Times(1.0)),
                ("deg/s/g", Over(G)),
                ("deg/h/g", Over(G * 3600.0)),
            ],
        }
    }

    /// The units accepted, for error messages.
    pub fn accepted(self) -> String {
        self.table()
            .iter()
            .map(|(u, _)| *u)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

#[derive(Debug, Clone, Copy)]
enum Conversion {
    Times(f64),
    Over(f64),
    /// rad → deg (`f64::to_degrees`).
    Degrees,
    /// deg → rad.
    Radians,
    /// Hz → rad/s, written 2·π·f.
    TwoPi,
}

impl Conversion {
    fn apply(self, v: f64) -> f64 {
        match self {
            Conversion::Times(k) => v * k,
            Conversion::Over(k) => v / k,
            Conversion::Degrees => v.to_degrees(),
            Conversion::Radians => v.to_radians(),
            Conversion::TwoPi => 2.0 * std::f64::consts::PI * v,
        }
    }
}

/// Spelling variants to one form: no spaces, lower case except the unit
/// letters that differ by case only in "h"/"hz" (both lower-cased: hours are
/// "h", hertz "hz"), °→deg, µ→u, √x→sqrt(x), ²→^2, s2→s^2, hr→h.
pub fn normalise(unit: &str) -> String {
    let mut u: String = unit.chars().filter(|c| !c.is_whitespace()).collect();
    u = u
        .replace('°', "deg")
        .replace(['µ', 'μ'], "u")
        .replace('²', "^2")
        .to_lowercase();
    for (from, to) in [("√hz", "sqrt(hz)"), ("√h", "sqrt(h)"), ("√s", "sqrt(s)")] {
        u = u.replace(from, to);
    }
    u = u
        .replace("/s2", "/s^2")
        .replace("/hr", "/h")
        .replace("(hr)", "(h)");
    u = u.replace("s**2", "s^2");
    u
}

/// Parses `"value unit"` as a quantity of `dim`, in its reading unit.
pub fn parse(text: &str, dim: Dimension) -> Result<f64, String> {
    let text = text.trim();
    let split = text
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '+'
                || c == '-'
                || ((c == 'e' || c == 'E')
                    && text[i + 1..]
                        .chars()
                        .next()
                        .is_some_and(|n| n.is_ascii_digit() || n == '-' || n == '+')))
        })
        .map(|(i, _)| i)
        .unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let value: f64 = number.parse().map_err(|_| {
        format!(
            "'{text}' does not start with a number (write \"value unit\", e.g. \"1.5 {}\")",
            dim.unit()
        )
    })?;
    if !value.is_finite() {
        return Err(format!("'{text}' is not a finite number"));
    }
    let unit = unit.trim();
    if unit.is_empty() {
        return Err(format!(
            "'{text}' has no unit (write \"{value} UNIT\" with one of: {})",
            dim.accepted()
        ));
    }
    let norm = normalise(unit);
    dim.table()
        .iter()
        .find(|(u, _)| *u == norm)
        .map(|(_, c)| c.apply(value))
        .ok_or_else(|| {
            format!(
                "unit '{unit}' is not a unit of {} (accepted: {})",
                dim.unit(),
                dim.accepted()
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn datasheet_units_convert() {
        // ARW: deg/√h ÷ 60 = deg/√s.
        let arw = parse("0.2 deg/sqrt(h)", Dimension::RateDensity).unwrap();
        assert!((arw - 0.2 / 60.0).abs() < 1e-18);
        assert_eq!(parse("0.2 °/√h", Dimension::RateDensity).unwrap(), arw);
        let vrw = parse("0.05 m/s/√h", Dimension::AccelDensity).unwrap();
        assert!((vrw - 0.05 / 60.0).abs() < 1e-18);
        let bi = parse("50 µg", Dimension::Accel).unwrap();
        assert!((bi - 50e-6 * 9.80665).abs() < 1e-15);
        assert_eq!(parse("5 deg/h", Dimension::Rate).unwrap(), 5.0 / 3600.0);
        assert_eq!(parse("-1e-3 %", Dimension::Ratio).unwrap(), -1e-5);
        assert!(parse("5", Dimension::Rate).unwrap_err().contains("no unit"));
        assert!(parse("5 furlongs", Dimension::Rate)
            .unwrap_err()
            .contains("not a unit"));
        assert!(parse("deg/s", Dimension::Rate).is_err());
    }
}
