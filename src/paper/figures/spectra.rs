//! The spectra: Welch PSDs of a frame, the peaks named by the combination of ω and ν they fall on, and Figures 5, 10 and 20.

use super::*;

/// Welch segment length for the figures' spectra, samples: 1024 of the
/// 2048-sample record (341 s, resolution 0.0029 Hz, fine enough to part ν−ω
/// = 0.0154 Hz from DC), half overlapping: three segments averaged.
pub const WELCH_SEGMENT: usize = 1024;
pub const WELCH_OVERLAP: usize = 512;

/// The figures' PSD of a frame: Welch-averaged Hann segments.
pub fn spectrum_of(t: &TrialResult, n: i64) -> Result<Spectrum, String> {
    // The mean removed first: its power sits at 0 Hz, but the Hann window
    // leaks it into the lowest bins, where it drew a spike that is no
    // motion (a channel's offset, g in a vertical).
    let v = t.frame(n);
    let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
    let centred: Vec<f64> = v.iter().map(|x| x - mean).collect();
    welch_spectrum(
        &centred,
        1.0 / SAMPLE_HZ,
        Window::Hann,
        WELCH_SEGMENT,
        WELCH_OVERLAP,
    )
    .map_err(|e| format!("spectrum of frame {n} of {}: {e}", t.def.key))
}

/// PSD bins up to `max_hz`, with positive values only (log axis).
pub(super) fn psd_series(s: &Spectrum, max_hz: f64) -> (Vec<f64>, Vec<f64>) {
    s.frequency_hz
        .iter()
        .zip(&s.psd)
        .filter(|(f, p)| **f <= max_hz && **f > 0.0 && **p > 0.0)
        .map(|(f, p)| (*f, *p))
        .unzip()
}

/// The combinations of arm (ω) and table (ν) frequency a peak is named by,
/// as (name, arm multiple, table multiple).
pub(super) const COMBINATIONS: [(&str, f64, f64); 10] = [
    ("ω", 1.0, 0.0),
    ("ν", 0.0, 1.0),
    ("ν−ω", -1.0, 1.0),
    ("ω−ν", 1.0, -1.0),
    ("ν+ω", 1.0, 1.0),
    ("2ω", 2.0, 0.0),
    ("2ν", 0.0, 2.0),
    ("2ω−ν", 2.0, -1.0),
    ("2ω+ν", 2.0, 1.0),
    ("2ν−ω", -1.0, 2.0),
];

/// The combination of `arm_hz` and `table_hz` nearest `f_hz`, if within
/// `tolerance_hz`.
pub fn name_peak(f_hz: f64, arm_hz: f64, table_hz: f64, tolerance_hz: f64) -> Option<&'static str> {
    COMBINATIONS
        .iter()
        .map(|(name, a, b)| (*name, (a * arm_hz + b * table_hz - f_hz).abs()))
        .filter(|(_, d)| *d <= tolerance_hz)
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .map(|(name, _)| name)
}

/// Peaks found on a spectrum (within 3 decades of the largest, up to six,
/// at least 4 bins apart), each named by the combination of the measured
/// arm and table frequencies it falls on within two bins.
pub fn named_peaks(s: &Spectrum, t: &TrialResult) -> Vec<(f64, f64, Option<&'static str>)> {
    let (arm, table) = (arm_hz_measured(t), table_hz_measured(t));
    let tol = 2.0 * s.resolution_hz();
    s.peaks(1e-3, 6, 4)
        .into_iter()
        .filter(|p| p.frequency_hz <= 1.0)
        .map(|p| {
            (
                p.frequency_hz,
                p.psd,
                name_peak(p.frequency_hz, arm, table, tol),
            )
        })
        .collect()
}

/// Puts each named peak's name above it on the figure (the PSD multiplied
/// by `scale(f)`, as drawn).
pub(super) fn label_peaks(
    fig: &mut Figure,
    peaks: &[(f64, f64, Option<&str>)],
    scale: impl Fn(f64) -> f64,
) {
    for (f, psd, name) in peaks {
        if let Some(name) = name {
            fig.push_note(Note::new(*f, psd * scale(*f), *name));
        }
    }
}

pub(super) fn peaks_note(peaks: &[(f64, f64, Option<&str>)]) -> String {
    let mut sorted = peaks.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    sorted
        .iter()
        .map(|(f, _, name)| match name {
            Some(n) => format!("{f:.4} Hz ({n})"),
            None => format!("{f:.4} Hz (unnamed)"),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Figure 5: spectrum of the table-angle channel.
pub(super) fn figure_05(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let s = spectrum_of(t, 2)?;
        let peaks = named_peaks(&s, t);
        let (f, p) = psd_series(&s, 1.0);
        let mut spec = FigureSpec {
            number,
            trials: vec![t.def.key],
            figure: Figure::new("Figure 5")
                .x_label("Frequency (Hz)")
                .y_label("PSD (°²/Hz)")
                .log_y()
                .with_series(Series::line("table angle φ (frame 2)", f, p))
                .caption(format!(
                    "Power spectrum of the table-angle channel, frame 2, over the whole record (one-sided; Welch average of three half-overlapping 1024-sample Hann segments). Peaks found within three decades of the largest: {}; the table drive was set to {:.4} Hz. {}",
                    peaks_note(&peaks),
                    t.def.table_hz,
                    conditions(t)
                )),
        };
        label_peaks(&mut spec.figure, &peaks, |_| 1.0);
        spec
    })
}

/// Figure 10: spectrum of lateral acceleration.
pub(super) fn figure_10(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let sm = spectrum_of(t, 54)?;
        let peaks = named_peaks(&sm, t);
        let sc = spectrum_of(t, 26)?;
        let (fm, pm) = psd_series(&sm, 1.0);
        let (fc, pc) = psd_series(&sc, 1.0);
        let mut spec = FigureSpec {
            number,
            trials: vec![t.def.key],
            figure: Figure::new("Figure 10")
                .x_label("Frequency (Hz)")
                .y_label("PSD ((m/s²)²/Hz)")
                .log_y()
                // Calculated first, so the measured is drawn over it.
                .with_series(Series::dashed("calculated lateral (frame 26)", fc, pc).with_color(GREY))
                .with_series(Series::line("measured lateral (frame 54)", fm, pm))
                .caption(format!(
                    "Power spectra (Welch, three half-overlapping 1024-sample Hann segments) of lateral acceleration, gyro package on the yawing table, measured (solid, frame 54, drawn over) and calculated (dashed, frame 26). Peaks found on the measured spectrum within three decades of the largest, named by the arm frequency ω = {:.4} Hz (armfit) and the table frequency ν = {:.4} Hz (spectrum of frame 2): {}. The memo: \"almost entirely the sum and difference frequencies, plus contributions from the primary frequencies due to the lesser terms\". {}",
                    arm_hz_measured(t),
                    table_hz_measured(t),
                    peaks_note(&peaks),
                    conditions(t)
                )),
        };
        label_peaks(&mut spec.figure, &peaks, |_| 1.0);
        spec
    })
}

/// Figure 20: spectrum of the Watson rate, ×1000 below 0.132 Hz (the memo's boundary).
pub(super) fn figure_20(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        // Peaks are found on the rate spectrum as measured (unmagnified).
        let rate = spectrum_of(t, 51)?;
        let rate_peaks = named_peaks(&rate, t);
        let sr = rate
            .scaled_below(0.132, 1000.0)
            .map_err(|e| format!("Figure 20: {e}"))?;
        let sa = spectrum_of(t, 27)?;
        let (fr, pr) = psd_series(&sr, 1.0);
        let (fa, pa) = psd_series(&sa, 1.0);
        // The ×1000 boundary, from the rate spectrum's top to 12 decades
        // under it, past the foot of the log axis (clipping trims it).
        let top = pr.iter().fold(0.0f64, |m, v| m.max(*v));
        let boundary = Series::dashed(
            "0.132 Hz: rate ×1000 below",
            vec![0.132, 0.132],
            vec![top, top * 1e-12],
        )
        .with_color(GREY);
        // What the rate holds at the arm frequency ω, and its two parts:
        // the incidental yaw rate α̇ (real motion, amplitude ω0 × α's) and
        // the acceleration leak (the twin's leak times the fore-aft
        // acceleration's amplitude at ω).
        let key = t.def.key;
        let theta = t.require(1)?;
        let r51 = t.require(51)?;
        let at_arm = crate::paper::incidental_fit::fit_theta_sinusoid(theta, r51)
            .map_err(|e| format!("{key}: {e}"))?;
        let start = t.x.first().copied().unwrap_or(0.0);
        let at_table = fit_sine(r51, SAMPLE_HZ, start, t.def.table_hz)
            .map_err(|e| format!("{key}: sine fit: {e}"))?;
        let yaw = crate::paper::incidental_fit::watson_yaw_fit(t)?;
        // As frame 51 reads them (the maker's scale: yaw.scale per true °/s).
        let yaw_rate = yaw.scale * t.omega0_rad_s * yaw.yaw.amp;
        let fore = crate::paper::incidental_fit::fit_theta_sinusoid(theta, t.require(27)?)
            .map_err(|e| format!("{key}: {e}"))?;
        let leak = yaw.scale * crate::memo::sensors::WATSON_ACCEL_LEAK_DEG_S_PER_M_S2 * fore.amp;
        let ratio = at_arm.amp / at_table.amplitude;
        let w_hz = arm_hz_measured(t);
        let at_w = fr
            .iter()
            .zip(&pr)
            .min_by(|a, b| (a.0 - w_hz).abs().total_cmp(&(b.0 - w_hz).abs()))
            .map_or(f64::NAN, |(_, p)| *p);
        let mut fig = Figure::new("Figure 20")
            .x_label("Frequency (Hz)")
            .y_label("Rate, (°/s)²/Hz")
            .log_y()
            .with_series(boundary)
            .with_series(Series::line(
                "measured rate (51), ×1000 below 0.132 Hz",
                fr,
                pr,
            ));
        // Left of the peak: the magnification's boundary runs just right of it.
        fig.push_note(Note::new(w_hz, at_w, format!("ω {:.2} °/s", at_arm.amp)).left_of());
        // The acceleration in a panel of its own: on one log axis with the
        // rate its ω peak sat under the rate's, unlabelled.
        fig.select_panel(1);
        fig.set_y_label("Accel., (m/s²)²/Hz".into());
        fig.set_log_y();
        fig.push_series(Series::dashed("fore-aft acceleration (27)", fa, pa));
        fig.select_panel(0);
        let mut spec = FigureSpec {
            number,
            trials: vec![t.def.key],
            figure: fig.caption(format!(
                "Power spectra (Welch, three half-overlapping 1024-sample Hann segments). Upper panel: the Watson rate, multiplied by 1000 below 0.132 Hz as in the memo (the boundary a grey dashed vertical line), so that any response at the arm frequency ω = {w_hz:.4} Hz shows; its ω peak is {at_w:.3e} (°/s)²/Hz as drawn. Lower panel: the fore-aft acceleration (dashed). Peaks found on the rate spectrum (unmagnified, within three decades of the largest): {}; on the acceleration spectrum: {}. At ω the rate's amplitude (a θ-sinusoid fit) is {:.3} °/s against {:.2} °/s at the table drive ν: {ratio:.2e} in amplitude, {:.2e} in power. Of it, the incidental yaw rate α̇ (ω0 × the recovered yaw amplitude {:.3}°) is {yaw_rate:.3} °/s, real motion the encoder does not see; the acceleration leak, {:.0e} (°/s)/(m/s²) (twin built with) times the fore-aft amplitude {:.3} m/s² at ω, is {leak:.2e} °/s, {:.1e} of the table-drive amplitude (both as frame 51 reads them, at the maker's scale; they add with their phases, not their sizes). {}",
                peaks_note(&rate_peaks),
                peaks_note(&named_peaks(&sa, t)),
                at_arm.amp,
                at_table.amplitude,
                ratio * ratio,
                yaw.yaw.amp,
                crate::memo::sensors::WATSON_ACCEL_LEAK_DEG_S_PER_M_S2,
                fore.amp,
                leak / at_table.amplitude,
                conditions(t)
            )),
        };
        // Named where drawn: the rate is magnified below the boundary.
        let magnified = |f: f64| if f < 0.132 { 1000.0 } else { 1.0 };
        label_peaks(&mut spec.figure, &rate_peaks, magnified);
        spec
    })
}
