//! Where a frame's points sit: the frame and point limits, the point range
//! and the x axes (the trial clock, `setto`'s labelling, a frame's own).

/// Highest frame number (MAGIC's macros use 1 to 64).
pub const MAX_FRAMES: usize = 256;

/// The rate of a trial's recordings (the memo's data system samples at
/// 3 Hz): `readi2` and `read` label their frames with it before any `setto`.
pub const TRIAL_SAMPLE_HZ: f64 = 3.0;

/// The trial's own clock, the one `truth.csv` and the loggers use: sample k
/// of a record (point p = k + 1) was taken at k/3 s, so point 1 is at 0 s.
/// `readi2` and `read` label their frames with it before any `setto`.
pub const TRIAL_AXIS: XAxis = XAxis {
    first: 1,
    x_first: 0.0,
    step: 1.0 / TRIAL_SAMPLE_HZ,
    unit: "s",
};

/// Largest point number a range may reach: a guard against runaway memory.
pub const MAX_POINTS: usize = 1 << 24;

/// An inclusive, 1-based range of points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PointRange {
    pub first: usize,
    pub last: usize,
}

impl PointRange {
    pub fn len(&self) -> usize {
        self.last - self.first + 1
    }
    pub fn is_empty(&self) -> bool {
        false
    }
    /// The range as 0-based indices into a frame's values.
    pub(super) fn indices(&self) -> std::ops::Range<usize> {
        self.first - 1..self.last
    }
}

impl std::fmt::Display for PointRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{}", self.first, self.last)
    }
}

/// A frame's x axis: point `first` is at `x_first`, and each point is
/// `step` further (linear in both directions), in `unit` ("" for points).
/// `setto` gives every frame one; `setscale` gives one frame its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct XAxis {
    pub first: usize,
    pub x_first: f64,
    pub step: f64,
    pub unit: &'static str,
}

impl XAxis {
    /// Unlabelled frames count in points.
    pub const POINTS: XAxis = XAxis {
        first: 1,
        x_first: 1.0,
        step: 1.0,
        unit: "",
    };

    /// Point 1 at `x0`, one `dx` per point.
    pub fn uniform(x0: f64, dx: f64, unit: &'static str) -> XAxis {
        XAxis {
            first: 1,
            x_first: x0,
            step: dx,
            unit,
        }
    }

    /// A spectrum's axis: 0 Hz at point 1, `df` per point.
    pub fn hz(df: f64) -> XAxis {
        XAxis::uniform(0.0, df, "Hz")
    }

    /// The x step from one point to the next.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The same start (x at point 1) and unit with another step.
    pub fn restep(&self, dx: f64) -> XAxis {
        XAxis::uniform(self.x(1), dx, self.unit)
    }

    /// The x value of a point.
    pub fn x(&self, point: usize) -> f64 {
        self.x_first + (point as f64 - self.first as f64) * self.step
    }

    /// Whether two axes label every point alike (same unit, steps within
    /// 1e-9 of each other, point 1 within 1e-9 of a step): `setto(2/3,
    /// (num-1)/3)` over points 3..num is the trial's clock, though its
    /// anchor point and rounding differ from [`TRIAL_AXIS`]'s.
    pub fn same_as(&self, other: &XAxis) -> bool {
        let scale = self.step.abs().max(other.step.abs());
        self.unit == other.unit
            && (self.step - other.step).abs() <= 1e-9 * scale
            && (self.x(1) - other.x(1)).abs() <= 1e-9 * scale.max(f64::MIN_POSITIVE)
    }
}

/// Whether `axis` is a frame's own under the global labelling `global`: it
/// labels points unlike the global axis and, before any `setto` (the global
/// axis still counts points), unlike the trial clock too.
pub(super) fn own_axis(global: XAxis, axis: XAxis) -> bool {
    !(axis.same_as(&global) || (global == XAxis::POINTS && axis.same_as(&TRIAL_AXIS)))
}
