//! The figure as plain data: series, axes, annotations, size. Nothing here
//! knows about plotters; `render` turns a validated `Figure` into pixels.

use super::PlotError;

/// How a series is drawn. The memo draws measured values as triangles and
/// calculated values as a solid curve (Figs. 7-30).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Solid curve: calculated values.
    #[default]
    Line,
    /// Dashed curve: accelerations (Fig. 19), true values (Figs. 29-30).
    Dashed,
    /// Open triangles, one per sample: measured values.
    Triangles,
    /// Small filled dots, one per sample.
    Points,
}

/// Which y axis a series, reference line or bar is drawn against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AxisSide {
    #[default]
    Left,
    /// A second y axis with its own range and label (Fig. 19: rate left, accelerations right).
    Right,
}

/// Linear or base-10 logarithmic axis (log for spectra, Figs. 5, 10, 20).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    #[default]
    Linear,
    Log,
}

/// An sRGB colour. The memo's figures are black on white, hence the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    pub const BLACK: Rgb = Rgb(0, 0, 0);
}

/// The colours a script may name, with matplotlib's "tab" values so that
/// figures look familiar; the quick `plot` cycles through them after black.
pub const NAMED_COLOURS: &[(&str, Rgb)] = &[
    ("black", Rgb(0, 0, 0)),
    ("blue", Rgb(0x1f, 0x77, 0xb4)),
    ("orange", Rgb(0xff, 0x7f, 0x0e)),
    ("green", Rgb(0x2c, 0xa0, 0x2c)),
    ("red", Rgb(0xd6, 0x27, 0x28)),
    ("purple", Rgb(0x94, 0x67, 0xbd)),
    ("brown", Rgb(0x8c, 0x56, 0x4b)),
    ("pink", Rgb(0xe3, 0x77, 0xc2)),
    ("grey", Rgb(0x7f, 0x7f, 0x7f)),
    ("olive", Rgb(0xbc, 0xbd, 0x22)),
    ("cyan", Rgb(0x17, 0xbe, 0xcf)),
];

/// The names of [`NAMED_COLOURS`], for error messages.
pub const COLOUR_NAMES: [&str; 11] = [
    "black", "blue", "orange", "green", "red", "purple", "brown", "pink", "grey", "olive", "cyan",
];

/// A colour by name (`"gray"` too), case-insensitively.
pub fn named_colour(name: &str) -> Option<Rgb> {
    let name = name.trim().to_ascii_lowercase();
    let name = if name == "gray" {
        "grey".to_string()
    } else {
        name
    };
    NAMED_COLOURS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, c)| *c)
}

/// The n-th colour of the cycle (black first, as on the memo's plots).
pub fn cycle_colour(n: usize) -> Rgb {
    NAMED_COLOURS[n % NAMED_COLOURS.len()].1
}

/// Most stacked panels one figure holds.
pub const MAX_PANELS: usize = 8;

impl Default for Rgb {
    fn default() -> Self {
        Rgb::BLACK
    }
}

/// One plotted series: y against x (x in seconds for time plots, Hz for spectra).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub style: Style,
    pub side: AxisSide,
    pub color: Rgb,
    /// Line width in pixels (`None`: the house width).
    pub width_px: Option<u32>,
    /// Marker half-width (triangles) or radius (points) in pixels.
    pub marker_px: Option<u32>,
    /// Stacked panel, 0 = top.
    pub panel: usize,
}

impl Series {
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, style: Style) -> Self {
        Series {
            label: label.into(),
            x,
            y,
            style,
            side: AxisSide::Left,
            color: Rgb::BLACK,
            width_px: None,
            marker_px: None,
            panel: 0,
        }
    }
    /// Solid curve (calculated values).
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(label, x, y, Style::Line)
    }
    /// Dashed curve.
    pub fn dashed(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(label, x, y, Style::Dashed)
    }
    /// Triangles (measured values).
    pub fn triangles(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(label, x, y, Style::Triangles)
    }
    /// Dots.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series::new(label, x, y, Style::Points)
    }
    /// Draws this series against the right-hand y axis.
    pub fn on_right(mut self) -> Self {
        self.side = AxisSide::Right;
        self
    }
    pub fn with_color(mut self, color: Rgb) -> Self {
        self.color = color;
        self
    }
}

/// A short horizontal bar with a label, e.g. the predicted inclinometer delay
/// "0.72 s" of Figs. 24-26: from `x0` to `x0 + length` at height `y`.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayBar {
    pub x0: f64,
    pub length: f64,
    pub y: f64,
    pub label: String,
    pub side: AxisSide,
    /// Stacked panel, 0 = top.
    pub panel: usize,
}

impl DelayBar {
    pub fn new(x0: f64, length: f64, y: f64, label: impl Into<String>) -> Self {
        DelayBar {
            x0,
            length,
            y,
            label: label.into(),
            side: AxisSide::Left,
            panel: 0,
        }
    }
}

/// A dashed horizontal line across the whole plot, e.g. the amplitude bounds
/// of the true pitch in Figs. 22-26. A label puts it in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    pub y: f64,
    pub label: Option<String>,
    pub side: AxisSide,
    /// Stacked panel, 0 = top.
    pub panel: usize,
}

impl RefLine {
    pub fn new(y: f64) -> Self {
        RefLine {
            y,
            label: None,
            side: AxisSide::Left,
            panel: 0,
        }
    }
    pub fn labelled(y: f64, label: impl Into<String>) -> Self {
        RefLine {
            y,
            label: Some(label.into()),
            side: AxisSide::Left,
            panel: 0,
        }
    }
}

/// A short text at a data point, centred above it: the name of a spectral
/// peak ("ω", "ν+ω"), drawn against the left axis of its panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    pub x: f64,
    pub y: f64,
    pub text: String,
    /// Stacked panel, 0 = top.
    pub panel: usize,
    /// Where the text sits relative to its point.
    pub place: NotePlace,
}

/// Where a note's text sits relative to its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NotePlace {
    /// Centred above the point (a peak's name); beside it, on the right,
    /// when there is no room above it inside the frame.
    #[default]
    Above,
    /// Ending just left of the point, level with it: for a point with a
    /// line or a boundary just to its right.
    Left,
}

impl Note {
    pub fn new(x: f64, y: f64, text: impl Into<String>) -> Self {
        Note {
            x,
            y,
            text: text.into(),
            panel: 0,
            place: NotePlace::Above,
        }
    }

    /// The note with its text left of the point.
    pub fn left_of(mut self) -> Self {
        self.place = NotePlace::Left;
        self
    }
}

/// One axis: its label (with units), scale and an optional fixed range
/// (`None` = automatic from the data, with a small margin).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn new(label: impl Into<String>) -> Self {
        Axis {
            label: label.into(),
            ..Axis::default()
        }
    }
}

/// Default pixel size, the 1000 x 700.
pub const DEFAULT_SIZE: (u32, u32) = (1000, 700);
/// Smallest and largest accepted side, in pixels.
pub const SIZE_LIMITS: (u32, u32) = (200, 8000);

/// A complete figure: build it, then `save` it as PNG or SVG.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    /// Text under the plot, wrapped to the figure's width.
    pub caption: String,
    pub x_axis: Axis,
    pub y_left: Axis,
    pub y_right: Axis,
    pub series: Vec<Series>,
    pub bars: Vec<DelayBar>,
    pub ref_lines: Vec<RefLine>,
    pub notes: Vec<Note>,
    pub show_legend: bool,
    pub width: u32,
    pub height: u32,
    /// Light grid lines at the major ticks.
    pub grid: bool,
    /// The left y axes of stacked panels 1, 2, … (panel 0's is `y_left`).
    pub panel_axes: Vec<Axis>,
    /// The panel that `push_series` and friends add to.
    pub current_panel: usize,
}

impl Default for Figure {
    fn default() -> Self {
        Figure {
            title: String::new(),
            caption: String::new(),
            x_axis: Axis::new("Time (s)"),
            y_left: Axis::default(),
            y_right: Axis::default(),
            series: Vec::new(),
            bars: Vec::new(),
            ref_lines: Vec::new(),
            notes: Vec::new(),
            show_legend: true,
            width: DEFAULT_SIZE.0,
            height: DEFAULT_SIZE.1,
            grid: false,
            panel_axes: Vec::new(),
            current_panel: 0,
        }
    }
}

impl Figure {
    /// An empty figure with the given title, an x axis "Time (s)" and the default size.
    pub fn new(title: impl Into<String>) -> Self {
        Figure {
            title: title.into(),
            ..Figure::default()
        }
    }
    pub fn caption(mut self, text: impl Into<String>) -> Self {
        self.caption = text.into();
        self
    }
    pub fn x_label(mut self, label: impl Into<String>) -> Self {
        self.x_axis.label = label.into();
        self
    }
    pub fn y_label(mut self, label: impl Into<String>) -> Self {
        self.y_left.label = label.into();
        self
    }
    pub fn y_right_label(mut self, label: impl Into<String>) -> Self {
        self.y_right.label = label.into();
        self
    }
    pub fn x_range(mut self, min: f64, max: f64) -> Self {
        self.x_axis.range = Some((min, max));
        self
    }
    pub fn y_range(mut self, min: f64, max: f64) -> Self {
        self.y_left.range = Some((min, max));
        self
    }
    pub fn y_right_range(mut self, min: f64, max: f64) -> Self {
        self.y_right.range = Some((min, max));
        self
    }
    /// Logarithmic left y axis (spectra).
    pub fn log_y(mut self) -> Self {
        self.y_left.scale = Scale::Log;
        self
    }
    /// Logarithmic right y axis.
    pub fn log_y_right(mut self) -> Self {
        self.y_right.scale = Scale::Log;
        self
    }
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }
    pub fn legend(mut self, show: bool) -> Self {
        self.show_legend = show;
        self
    }
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }
    pub fn with_bar(mut self, bar: DelayBar) -> Self {
        self.bars.push(bar);
        self
    }
    pub fn with_ref_line(mut self, line: RefLine) -> Self {
        self.ref_lines.push(line);
        self
    }
    /// Adds a series in place (for callers that build figures
    /// incrementally), in the current panel.
    pub fn push_series(&mut self, mut series: Series) -> &mut Self {
        series.panel = self.current_panel;
        self.series.push(series);
        self
    }
    /// Adds a reference line in the current panel.
    pub fn push_ref_line(&mut self, mut line: RefLine) -> &mut Self {
        line.panel = self.current_panel;
        self.ref_lines.push(line);
        self
    }
    /// Adds a note in the current panel.
    pub fn push_note(&mut self, mut note: Note) -> &mut Self {
        note.panel = self.current_panel;
        self.notes.push(note);
        self
    }
    /// Adds a delay bar in the current panel.
    pub fn push_bar(&mut self, mut bar: DelayBar) -> &mut Self {
        bar.panel = self.current_panel;
        self.bars.push(bar);
        self
    }
    /// Makes `panel` (0 = top, below [`MAX_PANELS`]) the current one.
    pub fn select_panel(&mut self, panel: usize) {
        self.current_panel = panel.min(MAX_PANELS - 1);
        while self.panel_axes.len() < self.current_panel {
            self.panel_axes.push(Axis::default());
        }
    }
    /// The left y axis of `panel`.
    pub fn panel_axis(&self, panel: usize) -> &Axis {
        match panel {
            0 => &self.y_left,
            n => self.panel_axes.get(n - 1).unwrap_or(&self.y_left),
        }
    }
    fn current_axis_mut(&mut self) -> &mut Axis {
        match self.current_panel {
            0 => &mut self.y_left,
            n => &mut self.panel_axes[n - 1],
        }
    }
    /// The current panel's left y-axis title.
    pub fn set_y_label(&mut self, label: String) {
        self.current_axis_mut().label = label;
    }
    /// The current panel's left y range.
    pub fn set_y_range(&mut self, range: Option<(f64, f64)>) {
        self.current_axis_mut().range = range;
    }
    /// A log left y axis on the current panel.
    pub fn set_log_y(&mut self) {
        self.current_axis_mut().scale = Scale::Log;
    }
    /// Stacked panels in use (1 when none was asked for).
    pub fn panel_count(&self) -> usize {
        1 + self.series.iter().map(|s| s.panel).max().unwrap_or(0)
    }
    /// Panel `panel` as a figure of its own: its series, lines and bars,
    /// its y axis; the shared x axis, no title or caption.
    pub fn panel_view(&self, panel: usize) -> Figure {
        Figure {
            title: String::new(),
            caption: String::new(),
            x_axis: self.x_axis.clone(),
            y_left: self.panel_axis(panel).clone(),
            y_right: Axis::default(),
            series: self
                .series
                .iter()
                .filter(|s| s.panel == panel)
                .cloned()
                .collect(),
            bars: self
                .bars
                .iter()
                .filter(|b| b.panel == panel)
                .cloned()
                .collect(),
            ref_lines: self
                .ref_lines
                .iter()
                .filter(|r| r.panel == panel)
                .cloned()
                .collect(),
            notes: self
                .notes
                .iter()
                .filter(|n| n.panel == panel)
                .cloned()
                .collect(),
            show_legend: false,
            width: self.width,
            height: self.height,
            grid: self.grid,
            panel_axes: Vec::new(),
            current_panel: 0,
        }
    }

    /// True when anything is drawn against the right-hand axis.
    pub fn uses_right_axis(&self) -> bool {
        self.series.iter().any(|s| s.side == AxisSide::Right)
            || self.bars.iter().any(|b| b.side == AxisSide::Right)
            || self.ref_lines.iter().any(|r| r.side == AxisSide::Right)
    }

    /// Checks everything that could make drawing fail or mislead: empty or
    /// ragged series, NaN/inf anywhere, a bad size.
    pub fn validate(&self) -> Result<(), PlotError> {
        let (min, max) = SIZE_LIMITS;
        if !(min..=max).contains(&self.width) || !(min..=max).contains(&self.height) {
            return Err(PlotError::InvalidSize {
                width: self.width,
                height: self.height,
                min,
                max,
            });
        }
        if self.series.is_empty() {
            return Err(PlotError::NoSeries);
        }
        let panels = self.panel_count();
        if panels > 1 {
            if let Some(empty) = (0..panels).find(|p| !self.series.iter().any(|s| s.panel == *p)) {
                return Err(PlotError::EmptyPanel {
                    panel: empty + 1,
                    panels,
                });
            }
            if self.uses_right_axis() {
                return Err(PlotError::RightAxisInPanels);
            }
        }
        for s in &self.series {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    series: s.label.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
            if s.x.is_empty() {
                return Err(PlotError::EmptySeries {
                    series: s.label.clone(),
                });
            }
            for (axis, values) in [("x", &s.x), ("y", &s.y)] {
                if let Some((index, &value)) =
                    values.iter().enumerate().find(|(_, v)| !v.is_finite())
                {
                    return Err(PlotError::NonFinite {
                        series: s.label.clone(),
                        axis,
                        index,
                        value,
                    });
                }
            }
        }
        for (i, b) in self.bars.iter().enumerate() {
            for (name, value) in [("x0", b.x0), ("length", b.length), ("y", b.y)] {
                check_parameter(&format!("delay bar {i} '{}' {name}", b.label), value)?;
            }
        }
        for (i, r) in self.ref_lines.iter().enumerate() {
            check_parameter(&format!("reference line {i} y"), r.y)?;
        }
        for (i, n) in self.notes.iter().enumerate() {
            check_parameter(&format!("note {i} '{}' x", n.text), n.x)?;
            check_parameter(&format!("note {i} '{}' y", n.text), n.y)?;
        }
        Ok(())
    }
}

fn check_parameter(what: &str, value: f64) -> Result<(), PlotError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlotError::NonFiniteParameter {
            what: what.to_string(),
            value,
        })
    }
}
