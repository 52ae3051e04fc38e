//! The calibration sheet: `calibration.csv` (channel, quantity, estimate,
//! std_error, unit, method), `calibration.md` and `calibration.html` (the
//! paper's Markdown renderer, figures inlined), a Bode figure per channel
//! whose gain was measured and an Allan figure with error bars per channel.
//! Everything is rendered in memory first, then each file written
//! atomically.

use super::{ChannelSheet, Characterisation, CharacteriseError};
use crate::plot::{Figure, Series};
use std::f64::consts::TAU;
use std::fmt::Write;
use std::path::Path;

/// A figure: its file name and PNG bytes.
pub type Png = (String, Vec<u8>);

pub const CSV_HEADER: &str = "channel,quantity,estimate,std_error,unit,method";

fn csv_field(s: &str) -> String {
    // Formula-safe and quoted when it holds a separator.
    let s = crate::batch::spreadsheet_safe(s);
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s
    }
}

/// calibration.csv's text.
pub fn csv(result: &Characterisation) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for ch in &result.channels {
        for q in &ch.quantities {
            let _ = writeln!(
                out,
                "{},{},{:e},{:e},{},{}",
                csv_field(&ch.name),
                csv_field(&q.quantity),
                q.estimate,
                q.std_error,
                csv_field(&q.unit),
                csv_field(&q.method)
            );
        }
    }
    out
}

/// A number with its error to the error's two significant digits.
pub fn pm(value: f64, err: f64) -> String {
    if err.is_nan() || err <= 0.0 || !err.is_finite() {
        return format!("{value:.6}");
    }
    let digits = (1 - err.log10().floor() as i32).clamp(0, 12) as usize;
    format!("{value:.digits$} ± {err:.digits$}")
}

fn bode_figure(ch: &ChannelSheet, sensor: &str) -> Option<crate::plot::BodeData> {
    let fit = ch.fit.as_ref()?;
    let mut pts: Vec<&super::estimate::BodeMeasure> = ch.bode.iter().collect();
    pts.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    let lo = pts.first()?.freq_hz / 2.0;
    let hi = pts.last()?.freq_hz * 1.5;
    let model_hz: Vec<f64> = (0..120)
        .map(|i| lo * (hi / lo).powf(i as f64 / 119.0))
        .collect();
    let poly = |c: &[f64], w: f64| c.iter().rev().fold(0.0, |acc, &k| acc * w + k);
    let model_gain: Vec<f64> = model_hz
        .iter()
        .map(|f| 1.0 / poly(&fit.inv_gain2, (TAU * f).powi(2)).max(1e-12).sqrt())
        .collect();
    let model_phase_deg: Vec<f64> = model_hz
        .iter()
        .map(|f| -(poly(&fit.delay_poly, (TAU * f).powi(2)) * TAU * f).to_degrees())
        .collect();
    let model_delay_ms: Vec<f64> = model_hz
        .iter()
        .map(|f| poly(&fit.delay_poly, (TAU * f).powi(2)) * 1e3)
        .collect();
    Some(crate::plot::BodeData {
        title: format!("{sensor} {}: gain and phase against the encoders' input", ch.name),
        caption: format!(
            "{} trials, each a sine fit at its frequency; curve: the weighted fits the scale and delay come from.",
            pts.len()
        ),
        measured_label: "measured (sine fits)".into(),
        measured_hz: pts.iter().map(|p| p.freq_hz).collect(),
        measured_gain: pts.iter().map(|p| p.gain.norm()).collect(),
        measured_phase_deg: pts.iter().map(|p| p.gain.arg().to_degrees()).collect(),
        model_label: "fit: 1/|G|² and −phase/ω polynomials in ω²".into(),
        model_hz,
        model_gain,
        model_phase_deg,
        marker: None,
        measured_delay_ms: pts
            .iter()
            .map(|p| -p.gain.arg() / (TAU * p.freq_hz) * 1e3)
            .collect(),
        model_delay_ms,
        references: Vec::new(),
    })
}

fn allan_figure(ch: &ChannelSheet, sensor: &str) -> Option<Figure> {
    let a = ch.allan.as_ref()?;
    let curve: Vec<&(f64, f64, f64)> = a.curve.iter().filter(|c| c.1 > 0.0).collect();
    if curve.len() < 2 {
        return None;
    }
    let tau: Vec<f64> = curve.iter().map(|c| c.0).collect();
    let model: Vec<f64> = tau
        .iter()
        .map(|t| (a.n.0 * a.n.0 / t + a.floor.0 * a.floor.0).sqrt())
        .collect();
    let mut fig = Figure::new(format!("{sensor} {}: Allan deviation of the static record", ch.name))
        .x_label("τ (s)")
        .y_label(format!("σ(τ) ({})", ch.unit))
        .caption(format!(
            "Overlapping Allan deviation with ±1σ bounds (dashed); line: σ² = N²/τ + F², N = {}, F = {} (B = F/0.664).",
            pm(a.n.0, a.n.1),
            pm(a.floor.0, a.floor.1)
        ))
        .log_y()
        .with_series(Series::triangles("measured", tau.clone(), curve.iter().map(|c| c.1).collect()))
        .with_series(Series::dashed("+1σ", tau.clone(), curve.iter().map(|c| c.1 + c.2).collect()))
        .with_series(Series::dashed(
            "−1σ",
            tau.clone(),
            curve.iter().map(|c| (c.1 - c.2).max(c.1 * 0.05)).collect(),
        ))
        .with_series(Series::line("fit", tau, model));
    fig.x_axis.scale = crate::plot::Scale::Log;
    Some(fig)
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// calibration.md and the figures (file name, PNG bytes).
pub fn markdown(result: &Characterisation) -> Result<(String, Vec<Png>), CharacteriseError> {
    let mut md = String::new();
    let mut figures = Vec::new();
    let _ = writeln!(md, "# Calibration sheet: {}\n", result.sensor);
    let _ = writeln!(
        md,
        "Sensor file `{}`; {} trials. Every estimate is measured from the recordings and the rig's encoders (never the sensor's true parameters); ± is one standard error. The file's column is what the sensor file states (nominal or datasheet); sensor files carry no tolerances, so no pass/fail verdict is given.\n",
        result.sensor_path,
        result.trials.len()
    );
    for ch in &result.channels {
        let _ = writeln!(md, "## Channel `{}` ({})\n", ch.name, ch.unit);
        let _ = writeln!(
            md,
            "| quantity | estimate ± error | unit | file states | method |\n|---|---|---|---|---|"
        );
        for q in &ch.quantities {
            let nominal = ch
                .nominal
                .iter()
                .find(|(n, _)| *n == q.quantity)
                .map_or("—".to_string(), |(_, v)| format!("{v:.6}"));
            let _ = writeln!(
                md,
                "| `{}` | {} | {} | {} | {} |",
                q.quantity,
                pm(q.estimate, q.std_error),
                md_cell(&q.unit),
                nominal,
                md_cell(&q.method)
            );
        }
        md.push('\n');
        for n in &ch.notes {
            let _ = writeln!(md, "Note: {n}\n");
        }
        if let Some(b) = bode_figure(ch, &result.sensor) {
            let name = format!("bode-{}.png", ch.name);
            let png = b
                .render_png()
                .map_err(|e| CharacteriseError::Plot(e.to_string()))?;
            let _ = writeln!(md, "![Bode of {}]({name})\n\n{}\n", ch.name, b.caption);
            figures.push((name, png));
        }
        if let Some(f) = allan_figure(ch, &result.sensor) {
            let name = format!("allan-{}.png", ch.name);
            let png = f
                .render_png()
                .map_err(|e| CharacteriseError::Plot(e.to_string()))?;
            let _ = writeln!(md, "![Allan deviation of {}]({name})\n", ch.name);
            figures.push((name, png));
        }
    }
    Ok((md, figures))
}

/// calibration.html: the Markdown rendered with pulldown-cmark (tables on)
/// as the paper renders its report, each figure inlined as a data URI so
/// the page stands alone.
pub fn html(md: &str, figures: &[(String, Vec<u8>)]) -> String {
    use pulldown_cmark::{html, Options, Parser};
    let mut body = String::new();
    html::push_html(&mut body, Parser::new_ext(md, Options::ENABLE_TABLES));
    for (name, png) in figures {
        body = body.replace(
            &format!("src=\"{name}\""),
            &format!(
                "src=\"data:image/png;base64,{}\"",
                crate::paper::base64_encode(png)
            ),
        );
    }
    let title = md
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# "))
        .unwrap_or("calibration");
    let title = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>{title}</title>\n<style>{STYLE}</style>\n</head><body>\n{body}</body></html>\n"
    )
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1040px;margin:2em auto;line-height:1.4}img{max-width:100%;border:1px solid #ccc}table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #999;padding:3px 6px;vertical-align:top}code{background:#f3f3f3}";

/// Renders everything, then writes it.
pub fn write_all(result: &Characterisation, out: &Path) -> Result<(), CharacteriseError> {
    let csv = csv(result);
    let (md, figures) = markdown(result)?;
    let page = html(&md, &figures);
    for (name, png) in &figures {
        crate::io::atomic::write(&out.join(name), png)?;
    }
    crate::io::atomic::write(&out.join("calibration.md"), md.as_bytes())?;
    crate::io::atomic::write(&out.join("calibration.html"), page.as_bytes())?;
    // The table last: its presence says the sheet is whole.
    crate::io::atomic::write(&out.join("calibration.csv"), csv.as_bytes())?;
    Ok(())
}
