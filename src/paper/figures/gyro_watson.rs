//! The gyro package's roll and lateral on the pitching table (Figures 16, 17) and the Watson rate with the accelerations it undergoes (Figures 19, 21).

use super::*;

/// Figure 16: roll of the gyro package on the pitching table against β/cos(φ+γ).
pub(super) fn figure_16(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let mut spec = compare(
            number,
            t,
            52,
            47,
            "Roll, gyro package, pitching table (calculated: the incidental roll β through the pitch, β / cos(φ + γ), frame 47 = 17 / 7)",
            "Roll (°)",
        );
        let residual: Vec<f64> = t
            .require(52)?
            .iter()
            .zip(t.require(47)?)
            .map(|(m, c)| m - c)
            .collect();
        let (_, slope, rest) = line_fit(t.require(2)?, &residual);
        let (_, _, all) = line_fit(&vec![0.0; residual.len()], &residual);
        spec.figure.caption.push_str(&format!(
            " Over the whole record measured − calculated has standard deviation {all:.3}°; regressed on the table pitch φ (frame 2) it follows {slope:.4}·φ, a {:.2} % pitch-to-roll coupling (twin built with {:.0} %, the memo's supposition, Fig. 17), and what is left has rms {rest:.3}°.",
            slope.abs() * 100.0,
            crate::memo::sensors::GYRO_PITCH_TO_ROLL * 100.0
        ));
        spec
    })
}

/// Figure 17: lateral acceleration on the pitching table, with the 1 % pitch coupling.
pub(super) fn figure_17(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        let mut f17 = compare(
            number,
            t,
            54,
            35,
            "Lateral acceleration, gyro package, pitching table",
            "Lateral acceleration (m/s²)",
        );
        let (x46, y46) = win(t, 46);
        f17.figure
            .push_series(Series::dashed("φ/585 (frame 46)", x46, y46).with_color(GREY));
        let (_, lateral_slope, lateral_rest) = line_fit(t.require(46)?, t.require(54)?);
        let coupling = crate::memo::sensors::GYRO_PITCH_TO_ROLL;
        let divisor = 1.0 / (G * coupling * std::f64::consts::PI / 180.0);
        f17.figure.caption.push_str(&format!(" Dashed: φ/585 (frame 46), the memo's pitch-coupling overlay, in m/s² with the table pitch φ in degrees: {:.0} % of pitch appearing as roll tilts g into lateral by g·{coupling}·φ·π/180 = φ/{divisor:.0} m/s² (g is inside the 585). Regressed on φ/585 over the whole record, the measured lateral (frame 54) has slope {lateral_slope:.3} (the lateral follows φ/{:.0}) and a residual rms of {lateral_rest:.4} m/s².", coupling * 100.0, 585.0 / lateral_slope));
        f17
    })
}

/// Figures 19 and 21: the Watson rate sensor, rate above and the
/// accelerations below (stacked panels).
pub(super) fn figure_19_21(
    number: u32,
    t: &TrialResult,
    _trials: &BTreeMap<&'static str, TrialResult>,
) -> Result<FigureSpec, String> {
    Ok({
        // What the sensor undergoes in its own axes: on the yawing table
        // the level frame yawed with it (27, 30); on the pitching table a
        // strapdown unit pitched ±20° feels g·sin φ in its fore-aft axis,
        // so the strapdown frames 36 and 38.
        let (accel, accel_name, vertical, vertical_name) = if number == 19 {
            (27i64, "fore-aft (27)", 30i64, "vertical − g (30 − g)")
        } else {
            (
                36,
                "fore-aft, strapdown (36)",
                38,
                "vertical − g, strapdown (38 − g)",
            )
        };
        let factor = WATSON_MEMO_SCALE_DEG_S_PER_V / WATSON_MAKER_SCALE_DEG_S_PER_V;
        let measured = win_map(t, 51, |v| v * factor);
        let mut spec = compare_xy(
            number,
            t,
            (
                measured,
                &format!("frame 51 × {WATSON_MEMO_SCALE_DEG_S_PER_V}/{WATSON_MAKER_SCALE_DEG_S_PER_V}"),
            ),
            (win(t, 9), "frame 9"),
            &format!(
                "Watson angular rate at the memo's {WATSON_MEMO_SCALE_DEG_S_PER_V} °/s/V (the example script reads it at the maker's {WATSON_MAKER_SCALE_DEG_S_PER_V} °/s/V; its regression on this trial finds {}) against the rate from the table encoder",
                t.summary
                    .iter()
                    .find(|(k, _)| k == "scale_deg_s_per_v")
                    .map_or("no scale".to_string(), |(_, v)| format!("{v:.3} °/s/V, twin built with {}", crate::memo::sensors::WATSON_TRUE_DEG_S_PER_V))
            ),
            "Rate (°/s)",
        );
        let (xv, yv) = win_map(t, vertical, |v| v - G);
        let (xa, ya) = win(t, accel);
        // The accelerations in a panel of their own under the rate,
        // sharing its time axis (the memo's double axis is hard to read).
        let fig = &mut spec.figure;
        fig.select_panel(1);
        fig.set_y_label("Acceleration (m/s²)".into());
        fig.push_series(Series::dashed(vertical_name, xv, yv).with_color(GREY));
        fig.push_series(Series::dashed(accel_name, xa, ya));
        let frame_words = if number == 19 {
            "in the level frame yawed with the sensor"
        } else {
            "in the pitched sensor's own (strapdown) axes, gravity's share g·sin φ included"
        };
        fig.caption.push_str(&format!(
            " Lower panel, dashed: the accelerations the sensor undergoes {frame_words}, vertical specific force less g (frame {vertical} − g) and fore-aft (frame {accel}); the rate does not follow them."
        ));
        spec
    })
}
