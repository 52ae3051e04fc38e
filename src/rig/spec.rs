//! What a user asks the rig for: which sensor, which table orientation, the
//! two drive frequencies, the length of the record and the seed.

use super::RigError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The sensor under test (one macro of Appendix A each).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorKind {
    /// Humphrey SA09-0101-1 gyro-stabilised package (macro readrig).
    Gyro,
    /// Watson ARS-C121-1A angular-rate sensor (macro watson).
    Watson,
    /// Humphrey CP17-0601-1 pendulum inclinometer (macro humino).
    Humino,
    /// Schaevitz Accustar inclinometer (macro schinc).
    Schinc,
    /// Schaevitz LSMP-2 force-balance accelerometer (macro schacc).
    Schacc,
}

/// How the sensor table is mounted on the bracket.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TableKind {
    /// Horizontal table: φ is yaw about the sensor's z axis.
    Horiz,
    /// Vertical table: φ is pitch about the sensor's x (lateral) axis.
    Vert,
}

impl SensorKind {
    pub const ALL: [SensorKind; 5] = [
        SensorKind::Gyro,
        SensorKind::Watson,
        SensorKind::Humino,
        SensorKind::Schinc,
        SensorKind::Schacc,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SensorKind::Gyro => "gyro",
            SensorKind::Watson => "watson",
            SensorKind::Humino => "humino",
            SensorKind::Schinc => "schinc",
            SensorKind::Schacc => "schacc",
        }
    }

    /// The gyro package is large; the others are "small units" (macro expt).
    pub fn is_gyro_package(self) -> bool {
        self == SensorKind::Gyro
    }
}

impl TableKind {
    pub fn name(self) -> &'static str {
        match self {
            TableKind::Horiz => "horiz",
            TableKind::Vert => "vert",
        }
    }
    /// Column of the two-column tables of macro expt (horizontal first).
    pub(crate) fn column(self) -> usize {
        match self {
            TableKind::Horiz => 0,
            TableKind::Vert => 1,
        }
    }
}

impl fmt::Display for SensorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for TableKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SensorKind {
    type Err = RigError;
    fn from_str(text: &str) -> Result<Self, RigError> {
        SensorKind::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(text.trim()))
            .ok_or_else(|| RigError::UnknownSensor(text.to_string()))
    }
}

impl FromStr for TableKind {
    type Err = RigError;
    fn from_str(text: &str) -> Result<Self, RigError> {
        match text.trim().to_ascii_lowercase().as_str() {
            "horiz" => Ok(TableKind::Horiz),
            "vert" => Ok(TableKind::Vert),
            _ => Err(RigError::UnknownTable(text.to_string())),
        }
    }
}

/// Declares a spec struct with the programme's fields (what the rig is asked
/// to run, whatever the sensor) between its own, so that each of these fields
/// is written once for the three specs of the trial's flow: [`TrialSpec`]
/// here, `engine::SensorTrialSpec` and `record::RecordedSpec` (trial.toml's
/// `[spec]`). The structs stay flat, so `Spec { seed, ..Spec::new(…) }` and
/// trial.toml's keys (in declaration order: the struct's own fields before
/// `..programme..`, the programme's, then the rest) are as before. Each gets
/// `programme()` and `from_programme(own fields…, programme, rest…)`.
macro_rules! with_programme {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[$hm:meta])* $hvis:vis $hf:ident : $ht:ty, )*
            ..programme..
            $( $(#[$tm:meta])* $tvis:vis $tf:ident : $tt:ty, )*
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $(#[$hm])* $hvis $hf: $ht, )*
            pub table: $crate::rig::spec::TableKind,
            /// Mean arm rotation frequency ω0/2π, Hz (the rig: 0.06 to 0.15 Hz; 0 = arm still).
            pub arm_hz: f64,
            /// Table drive frequency, Hz (0 = table still).
            pub table_hz: f64,
            /// Table oscillation amplitude, degrees (default 20).
            pub amplitude_deg: f64,
            /// Samples per rig channel at 3 Hz (default 2048, as `point 1 2048`).
            pub points: usize,
            pub seed: u64,
            /// Multiplies every noise (the A/D's; a sensor file's white noise
            /// and bias instability): 0 = noise-free, still quantised.
            pub noise_scale: f64,
            $( $(#[$tm])* $tvis $tf: $tt, )*
        }

        impl $name {
            /// The programme's fields of this spec.
            pub fn programme(&self) -> $crate::rig::spec::Programme {
                $crate::rig::spec::Programme {
                    table: self.table,
                    arm_hz: self.arm_hz,
                    table_hz: self.table_hz,
                    amplitude_deg: self.amplitude_deg,
                    points: self.points,
                    seed: self.seed,
                    noise_scale: self.noise_scale,
                }
            }

            /// The spec of these fields and this programme.
            #[allow(clippy::too_many_arguments)]
            pub fn from_programme(
                $( $hf: $ht, )*
                programme: $crate::rig::spec::Programme,
                $( $tf: $tt, )*
            ) -> Self {
                $name {
                    $( $hf, )*
                    table: programme.table,
                    arm_hz: programme.arm_hz,
                    table_hz: programme.table_hz,
                    amplitude_deg: programme.amplitude_deg,
                    points: programme.points,
                    seed: programme.seed,
                    noise_scale: programme.noise_scale,
                    $( $tf, )*
                }
            }
        }
    };
}
pub(crate) use with_programme;

with_programme! {
    /// The programme alone: what the rig runs, for any sensor. Its checks
    /// are every spec's.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Programme {
        ..programme..
    }
}

impl Programme {
    /// The programme with `magic simulate`'s defaults: 20° amplitude, 2048
    /// points, seed 1, noise ×1.
    pub fn new(table: TableKind, arm_hz: f64, table_hz: f64) -> Self {
        Programme {
            table,
            arm_hz,
            table_hz,
            amplitude_deg: 20.0,
            points: 2048,
            seed: 1,
            noise_scale: 1.0,
        }
    }

    /// Checks the ranges the rig and the 3 Hz data system can honour.
    pub fn validate(&self) -> Result<(), RigError> {
        let bad = |what: String| Err(RigError::InvalidSpec(what));
        if !(self.arm_hz.is_finite() && (0.0..=1.0).contains(&self.arm_hz)) {
            return bad(format!(
                "arm_hz = {} must lie in 0..=1 Hz (the rig turns at 0.06 to 0.15 Hz)",
                self.arm_hz
            ));
        }
        if !(self.table_hz.is_finite() && (0.0..=1.4).contains(&self.table_hz)) {
            return bad(format!(
                "table_hz = {} must lie in 0..=1.4 Hz (below the 1.5 Hz Nyquist frequency)",
                self.table_hz
            ));
        }
        if !(self.amplitude_deg.is_finite() && (0.0..=45.0).contains(&self.amplitude_deg)) {
            return bad(format!(
                "amplitude_deg = {} must lie in 0..=45",
                self.amplitude_deg
            ));
        }
        if !(16..=1_000_000).contains(&self.points) {
            return bad(format!("points = {} must lie in 16..=1000000", self.points));
        }
        if !(self.noise_scale.is_finite() && self.noise_scale >= 0.0 && self.noise_scale <= 100.0) {
            return bad(format!(
                "noise_scale = {} must lie in 0..=100",
                self.noise_scale
            ));
        }
        Ok(())
    }
}

with_programme! {
    /// The parameters of one simulated trial of a memo sensor.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct TrialSpec {
        pub sensor: SensorKind,
        ..programme..
    }
}

impl TrialSpec {
    /// A spec with the defaults: 20° amplitude, 2048 points, seed 1, noise ×1.
    pub fn new(sensor: SensorKind, table: TableKind, arm_hz: f64, table_hz: f64) -> Self {
        TrialSpec::from_programme(sensor, Programme::new(table, arm_hz, table_hz))
    }

    /// Checks the ranges the rig and the 3 Hz data system can honour.
    pub fn validate(&self) -> Result<(), RigError> {
        self.programme().validate()
    }
}
