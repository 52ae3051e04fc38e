//! report.md and the self-contained report.html.

use super::checks::{verdict, CheckKind, CheckRow, SeedSpread};
use super::figures::{schaevitz_oscillator, schaevitz_rows, FigureSpec};
use super::incidental_fit::{IncidentalRow, Part};
use super::TrialResult;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Standard base64 (RFC 4648, with padding).
pub fn base64_encode(bytes: &[u8]) -> String {
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(B64[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const PROVENANCE: &str = "All data in this report are SIMULATED: no recording of the real rig was used. Each trial was produced by the rig's digital twin (`magic::rig::simulate`): the arm's uneven rotation, the table drive, the incidental pitch, roll and yaw of the bracket, each sensor's dynamics, calibration and noise, the data system's 6-pole 1.0 Hz Butterworth filter run at 300 Hz, sampling at 3 Hz and 16-bit quantisation, with a fixed seed per trial, so the report is reproducible byte for byte. Each trial folder was then fitted by armfit (the memo's FORTRAN arm-speed fit, writing acoeff, bcoeff, freq, align) and analysed by the example script of its sensor (examples/*.rhai, running the memo's macros expt, the sensor macro and accs). The figures plot the frames those scripts leave.";

/// Formats a number for the tables.
fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1000.0 || x.abs() < 0.001 {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

fn md_table(out: &mut String, header: &[&str], rows: &[Vec<String>]) {
    out.push_str(&format!("| {} |\n|", header.join(" | ")));
    out.push_str(&"---|".repeat(header.len()));
    out.push('\n');
    for row in rows {
        // A `|` inside a cell would end it.
        let cells: Vec<String> = row.iter().map(|c| c.replace('|', "\\|")).collect();
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
}

/// Table 1's note, its numbers from this run: the spread of the phase
/// correction and of armfit's filter delay over the trials used, and how
/// far the uncorrected and the corrected values land from the twin's.
fn incidental_note(rows: &[IncidentalRow]) -> String {
    let range = |v: &mut dyn Iterator<Item = f64>| {
        v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        })
    };
    let worst = |part: Part, corrected: bool| {
        rows.iter()
            .filter(|r| r.part == part)
            .map(|r| {
                if corrected {
                    r.corrected_error_deg()
                } else {
                    r.error_deg()
                }
                .abs()
            })
            .fold(0.0f64, f64::max)
    };
    let (plo, phi) = range(
        &mut rows
            .iter()
            .filter(|r| r.part == Part::Phase)
            .map(|r| r.correction_deg),
    );
    let (ulo, uhi) = range(
        &mut rows
            .iter()
            .filter(|r| r.part == Part::Phase)
            .map(|r| r.error_deg()),
    );
    format!(
        "Each angle is mean + amp·sin(θ − phase) in the arm angle θ (Eq. 4), fitted by linear least squares on [1, sin θ, cos θ] (`magic::paper::incidental_fit`). Roll β and pitch γ come from the gyro package's measured pitch (frame 51) and roll (52): on either table the package sees the bracket's tilt turned by the table angle φ (frame 2), which is undone exactly before the fit. The package cannot see yaw α (a turn about the vertical leaves its vertical reference alone), so α comes from the Watson rate sensor on the yawing table: its rate less the scaled encoder rate is α̇ = ω dα/dθ; divided by ω (armfit's ω0 and Eq. 6's series, frame 22) and integrated in θ it gives α's amplitude and phase (its mean is zero by the memo's definition). \"recovered\" uses only what the memo had (the channels, armfit); the columns marked ORACLE add what only the twin knows. Means carry the gyro package's vertical-reference error (up to 0.2°, drawn per trial by the twin), which no fit can separate from them; phases carry the {plo:.1}-{phi:.1}° of arm angle by which the macros' two-sample θ shift (0.667 s) exceeds armfit's filter delay at the arm frequency (a correction the memo could have made). Uncorrected, this run's means are within {:.3}° and its phases {:+.1} to {:+.1}° of the twin; the ORACLE column, corrected also by trial.toml's platform errors (the twin's hidden answers, circular by construction), agrees to {:.3}° in the means and {:.1}° in the phases.",
        worst(Part::Mean, false),
        ulo,
        uhi,
        worst(Part::Mean, true),
        worst(Part::Phase, true),
    )
}

const CHECKS_NOTE: &str = "Every number of MAGIC-NOTES §6 beside what this pipeline measures on the simulated trials. Each row is a memo claim (the memo's number against ours, where ours follows from the physics the twin simulates, not from a constant it was built with) or a twin-consistency check (we recover a constant the twin was built with from the memo: Table 1's motion, the Butterworth, the 1 % coupling, the 3.18 scale, the platform error, the Schaevitz constants fitted to the memo's calculated table); only the first kind tests the memo. The range in the second column is the one we test against, with the reason in the memo's wording; a FAIL is reported as found, with its likely cause in the last column.";

fn incidental_rows(rows: &[IncidentalRow]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| {
            let phase = r.part == Part::Phase;
            // Phases to the whole degree (the memo prints 114°, and the fit's
            // phase is good to a fraction of a degree only after correction);
            // means and amplitudes to the thousandth.
            let digits = if phase { 0 } else { 3 };
            let twin = if phase {
                format!("{:.0}°", r.simulated_deg)
            } else {
                format!(
                    "{:.4} rad = {:.3}°",
                    r.simulated_deg.to_radians(),
                    r.simulated_deg
                )
            };
            let correction = if r.correction.is_empty() {
                "–".to_string()
            } else {
                r.correction.clone()
            };
            vec![
                r.angle.to_string(),
                r.part.name().to_string(),
                r.table.to_string(),
                format!("{:.*}°", if phase { 0 } else { 2 }, r.memo_deg),
                format!("{:.*}°", digits, r.recovered_deg),
                twin,
                format!("{:+.*}°", digits + 1, r.error_deg()),
                format!("±{}°", r.part.tolerance_deg()),
                correction,
                format!("{:.*}°", digits, r.corrected_deg()),
                format!("{:+.*}°", digits + 1, r.corrected_error_deg()),
                r.source.clone(),
            ]
        })
        .collect()
}

const INCIDENTAL_HEADER: [&str; 12] = [
    "angle",
    "part",
    "table",
    "memo Table 1",
    "recovered (from the channels only)",
    "twin (built with, macro expt)",
    "recovered − twin",
    "tolerance",
    "ORACLE: correction (trial.toml, armfit)",
    "ORACLE: recovered, corrected",
    "ORACLE: corrected − twin",
    "from",
];

fn check_rows(rows: &[CheckRow]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| {
            vec![
                r.kind.name().to_string(),
                r.claim.clone(),
                r.memo.clone(),
                r.ours.clone(),
                verdict(r).to_string(),
                r.note.clone(),
            ]
        })
        .collect()
}

const CHECK_HEADER: [&str; 6] = [
    "kind",
    "claim",
    "memo (range used)",
    "ours",
    "verdict",
    "how measured",
];

/// A trial's key, its conditions and the script's returned values.
type SummaryRow = (String, String, Vec<(String, f64)>);

struct Tables {
    /// (trial, conditions, [(name, value)])
    summaries: Vec<SummaryRow>,
    schaevitz_header: Vec<&'static str>,
    schaevitz: Vec<Vec<String>>,
}

fn tables(trials: &BTreeMap<&'static str, TrialResult>) -> Result<Tables, String> {
    let mut summaries = Vec::new();
    for def in super::trials() {
        if let Some(t) = trials.get(def.key) {
            summaries.push((
                def.key.to_string(),
                format!(
                    "{} {}, arm {:.4} Hz, table {:.3} Hz, examples/{}.rhai",
                    def.sensor, def.table, def.arm_hz, def.table_hz, def.script
                ),
                t.summary.clone(),
            ));
        }
    }
    let rows = schaevitz_rows(trials)?;
    let schaevitz = rows
        .iter()
        .map(|r| {
            vec![
                format!("{:.2}", r.f_hz),
                format!("{:.3}", r.eq12_gain),
                format!("{:.3}", r.measured_gain),
                r.regress_slope.map_or("–".into(), |s| format!("{s:.3}")),
                format!("{:.2}", r.memo_gain),
                format!("{:.2}", r.memo_observed_gain),
                format!("{:.3}", r.eq13_delay_s),
                format!("{:.3}", r.measured_delay_s),
                format!("{:.2}", r.memo_delay_s),
            ]
        })
        .collect();
    Ok(Tables {
        summaries,
        schaevitz_header: vec![
            "table Hz",
            "gain Eq. 12",
            "gain, sine fit 51/40",
            "regress slope 51 on 40",
            "gain, memo calculated",
            "gain, memo observed",
            "delay Eq. 13 (s)",
            "delay, sine fit (s)",
            "delay, memo (s)",
        ],
        schaevitz,
    })
}

fn osc_note() -> String {
    let o = schaevitz_oscillator();
    format!(
        "Eqs. 12 and 13 for the simulated Schaevitz inclinometer: natural frequency {:.3} rad/s (0.5 Hz), decay rate {} 1/s. The measured gain and delay come from least-squares sine fits at the table frequency to the measured reading (frame 51) and the expected reading (frame 40) over the whole record; the regression slope is the example script's `gain_vs_expected` (it mixes in the arm-frequency part of the signal). The memo lists its calculated gains beside the gains it observed on the rig (0.94, 0.87, 0.79): the observed exceed the calculated by 0.01, 0.08 and 0.13, more the higher the frequency, so the real sensor attenuated less at 0.2-0.3 Hz than Eq. 12 with one decay rate says. The twin's sensor is that Eq. 12 oscillator, so our measured gains follow the calculated column, not the observed one; the §6 row on the observed gains shows the gap.",
        o.natural_rad_s, o.decay_per_s
    )
}

/// The spread table: per row, min / median / max over seeds 1..=N and
/// how many seeds pass.
fn spread_rows(spread: &[SeedSpread]) -> Vec<Vec<String>> {
    spread
        .iter()
        .map(|s| {
            let (lo, med, hi) = s.min_median_max();
            let f = |x: f64| {
                format!(
                    "{}{}",
                    num(x),
                    if s.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {}", s.unit)
                    }
                )
            };
            vec![
                s.kind.name().to_string(),
                s.id.to_string(),
                s.claim.clone(),
                f(lo),
                f(med),
                f(hi),
                format!("{}/{}", s.passes, s.seeds),
                s.verdict().to_string(),
            ]
        })
        .collect()
}

const SPREAD_HEADER: [&str; 8] = [
    "kind",
    "row",
    "claim",
    "min",
    "median",
    "max",
    "seeds passing",
    "verdict over seeds",
];

/// The constants the twin was built with: a row that recovers one of
/// these tests the pipeline, not the memo.
fn built_in_rows() -> Vec<Vec<String>> {
    use crate::memo::sensors as s;
    let osc = schaevitz_oscillator();
    vec![
        vec!["data system".into(), format!("{}-pole Butterworth at {} Hz, sampled at {} Hz", crate::memo::FILTER_ORDER, crate::memo::FILTER_CORNER_HZ, crate::memo::SAMPLE_HZ), "the memo's data system".into()],
        vec!["incidental motion".into(), "Table 1 as macro expt gives it (radians)".into(), "macro expt".into()],
        vec!["gyro package".into(), format!("platform error drawn up to {}° per trial, held constant; {} pitch-to-roll coupling", s::GYRO_VERTICAL_ERROR_DEG, s::GYRO_PITCH_TO_ROLL), "memo: \"0.2° or so off\", \"suppose ... 1%\"".into()],
        vec!["Watson".into(), format!("true scale {} °/s/V (nominal {}); leak {:e} (°/s)/(m/s²)", s::WATSON_TRUE_DEG_S_PER_V, s::WATSON_NOMINAL_DEG_S_PER_V, s::WATSON_ACCEL_LEAK_DEG_S_PER_M_S2), "memo: 3.18 found, < 1/1000".into()],
        vec!["Humphrey inclinometer".into(), format!("{} Hz, damping {}", s::HUMPHREY_INCLINOMETER_HZ, s::HUMPHREY_INCLINOMETER_DAMPING_RATIO), "maker, as the memo quotes".into()],
        vec!["Schaevitz inclinometer".into(), format!("{:.2} Hz, decay {} 1/s", osc.natural_rad_s / (2.0 * std::f64::consts::PI), osc.decay_per_s), "fitted by us to the memo's calculated table".into()],
        vec!["LSMP-2".into(), format!("true {} V/g against the nominal {} ({:+.0} %), {} Hz, damping {}", s::LSMP2_TRUE_V_PER_G, s::LSMP2_NOMINAL_V_PER_G, 100.0 * (s::LSMP2_TRUE_V_PER_G / s::LSMP2_NOMINAL_V_PER_G - 1.0), s::LSMP2_HZ, s::LSMP2_DAMPING_RATIO), "memo: \"slightly too small\"".into()],
        vec!["motors".into(), "each speed placed uniformly within half the memo's last stated digit by the seed".into(), "memo: set by voltage (Fig. 5)".into()],
    ]
}

/// "N memo claims checked, M agree; K twin-consistency checks (L recover
/// what the twin was built with)".
pub fn check_summary(checks: &[CheckRow]) -> String {
    let count = |kind: CheckKind, pass_only: bool| {
        checks
            .iter()
            .filter(|c| c.kind == kind && (c.pass || !pass_only))
            .count()
    };
    format!(
        "{} memo claims checked, {} agree; {} twin-consistency checks ({} recover what the twin was built with)",
        count(CheckKind::MemoClaim, false),
        count(CheckKind::MemoClaim, true),
        count(CheckKind::TwinConsistency, false),
        count(CheckKind::TwinConsistency, true),
    )
}

const HTML_STYLE: &str = "body{font-family:sans-serif;max-width:1040px;margin:2em auto;line-height:1.4}img{max-width:100%;border:1px solid #ccc}table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #999;padding:3px 6px;vertical-align:top}code{background:#f3f3f3}";

/// report.html from report.md: rendered by pulldown-cmark (tables on), with
/// every `![…](figNN.png)` replaced by the PNG as a base64 data URI (marked
/// by an `<!-- figNN.png -->` comment), so the page stands alone.
pub fn markdown_to_html(md: &str, specs: &[FigureSpec], images: &[Vec<u8>]) -> String {
    use pulldown_cmark::{html, CowStr, Event, Options, Parser, Tag};
    let uri: BTreeMap<String, String> = specs
        .iter()
        .zip(images)
        .map(|(s, png)| {
            (
                format!("fig{:02}.png", s.number),
                format!("data:image/png;base64,{}", base64_encode(png)),
            )
        })
        .collect();
    let events = Parser::new_ext(md, Options::ENABLE_TABLES).flat_map(|event| match event {
        Event::Start(Tag::Image {
            link_type,
            dest_url,
            title,
            id,
        }) => match uri.get(dest_url.as_ref()) {
            Some(data) => vec![
                Event::Html(CowStr::from(format!("<!-- {dest_url} -->"))),
                Event::Start(Tag::Image {
                    link_type,
                    dest_url: CowStr::from(data.clone()),
                    title,
                    id,
                }),
            ],
            None => vec![Event::Start(Tag::Image {
                link_type,
                dest_url,
                title,
                id,
            })],
        },
        other => vec![other],
    });
    let mut body = String::new();
    html::push_html(&mut body, events);
    let title = md
        .lines()
        .next()
        .and_then(|l| l.strip_prefix("# "))
        .unwrap_or("report");
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>{}</title>\n<style>{HTML_STYLE}</style>\n</head><body>\n{body}</body></html>\n",
        html_escape(title)
    )
}

/// Writes both reports; returns their paths.
pub fn write(
    out: &Path,
    specs: &[FigureSpec],
    images: &[Vec<u8>],
    trials: &BTreeMap<&'static str, TrialResult>,
    incidental: &[IncidentalRow],
    checks: &[CheckRow],
    spread: &[SeedSpread],
) -> Result<(PathBuf, PathBuf), String> {
    let inc_rows = incidental_rows(incidental);
    let chk_rows = check_rows(checks);
    let summary = check_summary(checks);
    let t = tables(trials)?;

    // Markdown.
    let mut md = String::from("# DREP TM 90-14 figures, reproduced from simulated trials\n\n");
    md.push_str(PROVENANCE);
    md.push_str("\n\nGenerated by `magic paper`.\n\n## Figures\n\n");
    for s in specs {
        md.push_str(&format!(
            "### Figure {n}\n\n![Figure {n}](fig{n:02}.png)\n\n**Figure {n}.** {}\n\n",
            s.figure.caption,
            n = s.number
        ));
    }
    md.push_str("## Summary numbers returned by the example scripts\n\n| trial | conditions | returned values |\n|---|---|---|\n");
    for (key, cond, values) in &t.summaries {
        let vals: Vec<String> = values
            .iter()
            .map(|(k, v)| format!("{k} = {}", num(*v)))
            .collect();
        md.push_str(&format!("| {key} | {cond} | {} |\n", vals.join("<br>")));
    }
    md.push_str("\n## Schaevitz inclinometer: gain and delay (Eqs. 12 and 13)\n\n");
    md.push_str(&osc_note());
    md.push_str("\n\n| ");
    md.push_str(&t.schaevitz_header.join(" | "));
    md.push_str(" |\n|");
    md.push_str(&"---|".repeat(t.schaevitz_header.len()));
    md.push('\n');
    for row in &t.schaevitz {
        md.push_str(&format!("| {} |\n", row.join(" | ")));
    }
    md.push_str("\n## Table 1: incidental motion recovered from the simulated trials\n\n");
    md.push_str(&incidental_note(incidental));
    md.push_str("\n\n");
    md_table(&mut md, &INCIDENTAL_HEADER, &inc_rows);
    md.push_str(&format!("\n## MAGIC-NOTES §6: {summary}\n\n"));
    md.push_str(CHECKS_NOTE);
    md.push_str("\n\n");
    md_table(&mut md, &CHECK_HEADER, &chk_rows);
    if let Some(n) = spread.first().map(|s| s.seeds).filter(|n| *n > 0) {
        md.push_str(&format!("\n## Every row over seeds 1-{n}\n\nThe table above is one run (the figures' seeds). Here every trial was run again under each of seeds 1 to {n} (its draws and its motors' speeds within the stated figures) and each row measured the same way: min, median and max of the row's leading number, and on how many seeds it passes. PASS or FAIL here means on every seed; SPLIT, that the verdict depends on the seed.\n\n"));
        md_table(&mut md, &SPREAD_HEADER, &spread_rows(spread));
    }
    md.push_str("\n## What the twin was built with\n\nA row that recovers one of these constants (marked \"twin built with\" where it prints one) tests the pipeline, not the memo.\n\n");
    md_table(
        &mut md,
        &["part", "built-in constant", "from"],
        &built_in_rows(),
    );
    let md_path = out.join("report.md");
    crate::io::atomic::write(&md_path, md.as_bytes())
        .map_err(|e| format!("writing report.md: {e}"))?;

    // HTML: report.md rendered by pulldown-cmark, each figure inlined.
    let html = markdown_to_html(&md, specs, images);
    let html_path = out.join("report.html");
    crate::io::atomic::write(&html_path, html.as_bytes())
        .map_err(|e| format!("writing report.html: {e}"))?;
    Ok((md_path, html_path))
}

#[cfg(test)]
mod tests {
    use super::{base64_encode, markdown_to_html};
    use crate::paper::figures::FigureSpec;
    use crate::plot::Figure;

    #[test]
    fn html_is_rendered_markdown_with_figures_inlined() {
        let md = "# Title here\n\nPlain `code` intro.\n\n![Figure 5](fig05.png)\n\n| a | b |\n|---|---|\n| 1 | 2 |\n";
        let spec = FigureSpec {
            number: 5,
            trials: vec![],
            figure: Figure::new("x"),
        };
        let html = markdown_to_html(md, &[spec], &[b"PNG".to_vec()]);
        assert!(html.contains("<title>Title here</title>"));
        assert!(html.contains("<h1>Title here</h1>"));
        assert!(html.contains("<code>code</code>") && !html.contains('`'));
        assert!(html.contains("<p>Plain") && !html.contains("<strong>Plain"));
        assert!(html.contains("<!-- fig05.png -->"));
        assert!(
            html.contains("src=\"data:image/png;base64,UE5H\""),
            "{html}"
        );
        assert!(!html.contains("src=\"fig05.png\""));
        assert!(html.contains("<table>") && html.contains("<td>1</td>"));
    }

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64_encode(input.as_bytes()), want);
        }
    }
}
