//! Golden-image tests: every figure kind `magic paper` draws, rendered from
//! fixed-seed simulated trials (the rig twin, armfit and the real example
//! scripts, through `magic::paper::run_trial`) by the same figure builder
//! `magic paper` uses (`magic::paper::figures::build_figure`), compared by
//! decoded pixels with `tests/golden/<name>.png`.
//!
//! On a mismatch the test writes `target/golden/<name>.new.png` and
//! `<name>.diff.png` and prints their paths. `UPDATE_GOLDEN=1 cargo test
//! --test golden` rewrites the goldens (look at them before committing).

use image::RgbImage;
use magic::paper::figures::{build_figure, figure_trials};
use magic::paper::{run_trial, trials, TrialResult};
use magic::plot::Figure;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Pass thresholds, in one place; a golden passes only if both hold.
///
/// Measured with image-compare 0.3.1 `rgb_hybrid_compare` (1.0 = identical)
/// at 1000x700 (`a_one_percent_change_fails` prints them):
/// - untouched build: score 1.000000 and 0 changed pixels (the trials are
///   simulated with fixed seeds and the output is byte-identical run to run);
/// - the plotted frame of each figure scaled by 1.01 (score / pixels
///   changed, with our own glyph drawing, `src/plot/text.rs`): fig05
///   (frame 2, whose PSD then moves by 2 %) 0.998705 / 0.043 %, fig07 (56)
///   0.778322 / 9.299 % (its caption's measured numbers change and reflow),
///   fig10 (54) 0.990646 / 0.457 %, fig17 (54) 0.964629 / 1.753 %, fig19
///   (51) 0.986726 / 1.277 %, fig20 (51) 0.998661 / 0.040 %, fig24 (51)
///   0.972174 / 1.472 %.
///
/// The spectra are the closest calls: a 1 % change of a signal is a 2 %
/// change of its PSD, 0.009 decade on a log axis, under a pixel, so only the
/// anti-aliased edges of the curve move (fig20: 0.040 % of pixels, four
/// times the threshold).
///
/// So the thresholds sit far above a 1% change yet leave a little room for
/// anti-aliasing noise from a future plotters or ab_glyph patch release.
const MIN_HYBRID_SCORE: f64 = 0.9999;
/// Largest fraction of pixels allowed to differ at all (0.01 % = 70 pixels).
const MAX_CHANGED_PIXEL_FRACTION: f64 = 0.0001;

/// The figure kinds of `src/paper/figures/`, one golden each: (golden
/// name, memo figure, the frame that a 1 % change is applied to).
const GOLDENS: [(&str, u32, i64); 7] = [
    // One PSD on a log axis, its peaks named.
    ("fig05_spectrum", 5, 2),
    // Measured triangles over a calculated curve.
    ("fig07_triangles_over_curve", 7, 56),
    // Two PSDs, solid and dashed, on a log axis.
    ("fig10_two_spectra", 10, 54),
    // Triangles and curve plus a dashed overlay (φ/585).
    ("fig17_dashed_overlay", 17, 54),
    // Stacked panels sharing the time axis: rate above, accelerations below.
    ("fig19_stacked_panels", 19, 51),
    // Log spectra on both axes, the rate ×1000 below 0.132 Hz.
    ("fig20_log_spectrum", 20, 51),
    // Dashed bounds of the true pitch and the Eq. 13 delay bar.
    ("fig24_bounds_and_delay_bar", 24, 51),
];

fn output_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
    target.join("golden")
}

/// The trials the goldens need, simulated once per test run (fixed seeds
/// from `magic::paper::trials()`), two at a time.
fn simulated() -> &'static BTreeMap<&'static str, TrialResult> {
    static TRIALS: OnceLock<BTreeMap<&'static str, TrialResult>> = OnceLock::new();
    TRIALS.get_or_init(|| {
        let mut keys: Vec<&str> = GOLDENS
            .iter()
            .flat_map(|(_, n, _)| figure_trials(*n).expect("a memo figure").iter().copied())
            .collect();
        keys.sort();
        keys.dedup();
        let defs: Vec<_> = trials()
            .into_iter()
            .filter(|d| keys.contains(&d.key))
            .collect();
        assert_eq!(defs.len(), keys.len(), "every golden's trial is defined");
        let dir = output_dir().join("trials");
        let results: Vec<TrialResult> = std::thread::scope(|scope| {
            let handles: Vec<_> = defs
                .chunks(defs.len().div_ceil(2))
                .map(|chunk| {
                    let dir = &dir;
                    scope.spawn(move || {
                        chunk
                            .iter()
                            .map(|d| run_trial(d, dir).unwrap_or_else(|e| panic!("{e}")))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("simulation thread"))
                .collect()
        });
        results.into_iter().map(|r| (r.def.key, r)).collect()
    })
}

/// Figure `number` as `magic paper` draws it, optionally with one frame of
/// its trial scaled.
fn figure(number: u32, scaled: Option<(i64, f64)>) -> Figure {
    let trials = simulated();
    let spec = match scaled {
        None => build_figure(number, trials),
        Some((frame, factor)) => {
            let mut changed = trials.clone();
            for key in figure_trials(number).unwrap() {
                let t = changed.get_mut(key).expect("simulated");
                let values = t.frames.get_mut(&frame).expect("the frame is kept");
                values.iter_mut().for_each(|v| *v *= factor);
            }
            build_figure(number, &changed)
        }
    };
    spec.unwrap_or_else(|e| panic!("Figure {number}: {e}"))
        .figure
}

// ---- comparison machinery ----

struct Outcome {
    score: f64,
    changed_fraction: f64,
    diff: image::DynamicImage,
}

impl Outcome {
    fn passes(&self) -> bool {
        self.score >= MIN_HYBRID_SCORE && self.changed_fraction <= MAX_CHANGED_PIXEL_FRACTION
    }
}

fn compare(expected: &RgbImage, actual: &RgbImage) -> Result<Outcome, String> {
    if expected.dimensions() != actual.dimensions() {
        return Err(format!(
            "size differs: golden {:?}, rendered {:?}",
            expected.dimensions(),
            actual.dimensions()
        ));
    }
    let similarity =
        image_compare::rgb_hybrid_compare(expected, actual).map_err(|e| e.to_string())?;
    let changed = expected
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .count();
    Ok(Outcome {
        score: similarity.score,
        changed_fraction: changed as f64 / (expected.width() * expected.height()) as f64,
        diff: similarity.image.to_color_map(),
    })
}

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

fn render(figure: &Figure) -> RgbImage {
    let png = figure
        .render_png()
        .unwrap_or_else(|e| panic!("render failed: {e}"));
    image::load_from_memory(&png)
        .expect("own PNG decodes")
        .to_rgb8()
}

fn load_golden(name: &str) -> RgbImage {
    let path = golden_path(name);
    image::open(&path)
        .unwrap_or_else(|e| {
            panic!(
                "cannot read golden '{}': {e}; run UPDATE_GOLDEN=1 cargo test --test golden",
                path.display()
            )
        })
        .to_rgb8()
}

fn check_golden(name: &str, figure: &Figure) {
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v != "0") {
        let path = golden_path(name);
        figure.save(&path).expect("write golden");
        eprintln!("rewrote {}", path.display());
        return;
    }
    check_golden_image(name, &render(figure));
}

/// Compares an image with its golden (or, with UPDATE_GOLDEN, rewrites it).
fn check_golden_image(name: &str, actual: &RgbImage) {
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v != "0") {
        let path = golden_path(name);
        actual.save(&path).expect("write golden");
        eprintln!("rewrote {}", path.display());
        return;
    }
    let outcome = compare(&load_golden(name), actual).unwrap_or_else(|e| panic!("{name}: {e}"));
    if !outcome.passes() {
        let dir = output_dir();
        std::fs::create_dir_all(&dir).expect("create target/golden");
        let new = dir.join(format!("{name}.new.png"));
        let diff = dir.join(format!("{name}.diff.png"));
        actual.save(&new).expect("write .new.png");
        outcome.diff.to_rgb8().save(&diff).expect("write .diff.png");
        panic!(
            "{name}: score {:.6} (need >= {MIN_HYBRID_SCORE}), {:.4}% pixels changed \
             (allowed {:.4}%)\n  new:  {}\n  diff: {}\n  accept with UPDATE_GOLDEN=1 cargo test --test golden",
            outcome.score,
            100.0 * outcome.changed_fraction,
            100.0 * MAX_CHANGED_PIXEL_FRACTION,
            new.display(),
            diff.display()
        );
    }
}

fn check(name: &str) {
    let (_, number, _) = GOLDENS.iter().find(|g| g.0 == name).expect("a golden");
    check_golden(name, &figure(*number, None));
}

#[test]
fn fig05_spectrum() {
    check("fig05_spectrum");
}

#[test]
fn fig07_triangles_over_curve() {
    check("fig07_triangles_over_curve");
}

#[test]
fn fig10_two_spectra() {
    check("fig10_two_spectra");
}

#[test]
fn fig17_dashed_overlay() {
    check("fig17_dashed_overlay");
}

#[test]
fn fig19_stacked_panels() {
    check("fig19_stacked_panels");
}

#[test]
fn fig20_log_spectrum() {
    check("fig20_log_spectrum");
}

#[test]
fn fig24_bounds_and_delay_bar() {
    check("fig24_bounds_and_delay_bar");
}

/// The thresholds must catch a 1% change in the plotted frame of every kind.
#[test]
fn a_one_percent_change_fails() {
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        return;
    }
    for (name, number, frame) in GOLDENS {
        let outcome = compare(
            &load_golden(name),
            &render(&figure(number, Some((frame, 1.01)))),
        )
        .expect("same size");
        eprintln!(
            "{name} with frame {frame} x1.01: score {:.6}, {:.4}% pixels changed",
            outcome.score,
            100.0 * outcome.changed_fraction
        );
        assert!(
            !outcome.passes(),
            "{name}: a 1% change of frame {frame} was not detected"
        );
    }
}

#[test]
fn simulation_and_rendering_are_deterministic() {
    // A second, independent simulation of the same fixed-seed trial gives
    // the same frames, and a figure renders to the same bytes twice.
    let def = trials().into_iter().find(|d| d.key == "gyro_h").unwrap();
    let again = run_trial(&def, &output_dir().join("trials-again")).unwrap();
    let first = &simulated()["gyro_h"];
    assert_eq!(again.x, first.x);
    assert_eq!(again.frames, first.frames);
    let figure = figure(19, None);
    assert_eq!(figure.render_png().unwrap(), figure.render_png().unwrap());
    assert_eq!(figure.render_svg().unwrap(), figure.render_svg().unwrap());
}

/// Every golden in tests/golden/ is one this file checks (none left over).
#[test]
fn no_stale_goldens() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for entry in std::fs::read_dir(&dir).expect("tests/golden") {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let stem = name.trim_end_matches(".png");
        assert!(
            GOLDENS.iter().any(|g| g.0 == stem) || TEXT_GOLDENS.iter().any(|g| g.0 == stem),
            "tests/golden/{name} is not used by tests/golden.rs"
        );
    }
}

/// Time plots span at least the memo's ~100 s and, where the arm and table
/// beat, at least 1.5 beat periods 1/|ν − ω| (from the trial definitions,
/// independent of what the figure builder measures).
#[test]
fn time_plots_show_100_s_and_one_and_a_half_beats() {
    for number in [7, 17, 19] {
        let f = figure(number, None);
        let def = &simulated()[figure_trials(number).unwrap()[0]].def;
        let beat = 1.0 / (def.table_hz - def.arm_hz).abs();
        for s in &f.series {
            let span = s.x.last().unwrap() - s.x.first().unwrap();
            assert!(span >= 99.6, "Figure {number}, {}: {span} s", s.label);
            assert!(
                span >= 1.5 * beat - 0.4,
                "Figure {number}: {span} s, beat {beat} s"
            );
        }
    }
}

/// Figs. 24-26 are zoomed on a zero crossing so that their lag of a
/// fraction of a second is visible: the x range is 2.5 table periods, the
/// series lie inside it, and the bar spans the crossing of 40 to that of 51
/// (lag within 0.1 s of the sine fits' 0.70 s at 0.11 Hz: the arm-frequency
/// term moves a single crossing by up to that).
#[test]
fn fig24_is_zoomed_on_its_delay_bar() {
    let f = figure(24, None);
    let def = &simulated()["schinc_011"].def;
    let (lo, hi) = f.x_axis.range.expect("a zoomed x range");
    assert!(((hi - lo) - 2.5 / def.table_hz).abs() < 1e-9, "{lo}-{hi}");
    for s in &f.series {
        assert!(s.x.iter().all(|x| (lo..=hi).contains(x)), "{}", s.label);
    }
    let bar = f.bars.first().expect("the delay bar");
    assert!(bar.x0 > lo && bar.x0 + bar.length < hi);
    assert!((bar.length - 0.704).abs() < 0.1, "lag {} s", bar.length);
    assert_eq!(bar.y, 0.0, "drawn on the zero crossing");
}

/// Figs. 19 and 21 draw the rate at the memo's 3.18 °/s/V: frame 51 (read at
/// the maker's 3 °/s/V) times 1.06, and the caption says so.
#[test]
fn watson_figure_uses_the_memo_scale() {
    let f = figure(19, None);
    let t = &simulated()["watson_h"];
    let measured = f
        .series
        .iter()
        .find(|s| s.label.starts_with("measured"))
        .expect("a measured series");
    let first = t.x.iter().position(|x| *x == measured.x[0]).unwrap();
    for (k, y) in measured.y.iter().enumerate() {
        let want = t.frames[&51][first + k] * 1.06;
        assert!(
            (y - want).abs() < 1e-9 * want.abs().max(1.0),
            "{y} vs {want}"
        );
    }
    assert!(f.caption.contains("3.18 °/s/V"), "{}", f.caption);
}

/// Fig. 10's caption names the peaks found on the spectrum: the memo's sum
/// and difference frequencies, and no peak at the arm frequency alone.
#[test]
fn fig10_caption_names_measured_peaks() {
    let f = figure(10, None);
    assert!(
        f.caption.contains("(ν−ω)") && f.caption.contains("(ν+ω)"),
        "{}",
        f.caption
    );
    assert!(!f.caption.contains("Hz (ω)"), "{}", f.caption);
}

/// No drawn pixel of a series lies outside the plotting rectangle (the
/// clipping fault: spectra drew segments below the x axis, Figs. 5 and 20).
/// Each series is recoloured to a colour nothing else uses; every pixel of
/// that colour above the footer (whose legend shows the colour on purpose)
/// must fall inside the rectangle plotters reports for the plotting area.
#[test]
fn no_series_pixel_lies_outside_the_plot_area() {
    use magic::plot::Rgb;
    for number in [5, 10, 19, 20, 24] {
        let mut f = figure(number, None);
        for s in &mut f.series {
            s.color = Rgb(255, 0, 0);
        }
        let (pixels, layout) = f.render_rgb_with_layout().unwrap();
        let width = f.width as i32;
        let mut outside = Vec::new();
        for y in 0..layout.footer_top {
            for x in 0..width {
                let i = 3 * (y * width + x) as usize;
                let (r, g, b) = (pixels[i], pixels[i + 1], pixels[i + 2]);
                let reddish = r > 150 && g < 100 && b < 100;
                if reddish && !(layout.plot_x.contains(&x) && layout.plot_y.contains(&y)) {
                    outside.push((x, y));
                }
            }
        }
        assert!(
            outside.is_empty(),
            "Figure {number}: {} series pixels outside the plot area {:?} x {:?}, e.g. {:?}",
            outside.len(),
            layout.plot_x,
            layout.plot_y,
            &outside[..outside.len().min(8)]
        );
    }
}

/// `magic paper --residuals`: Fig. 7 with measured − calculated under it.
/// The residual is recomputed here from the trial's frames 56 and 30 over
/// the figure's window, and the legend's rms and max are checked against it.
#[test]
fn a_residual_panel_shows_measured_less_calculated_with_its_rms() {
    let trials = simulated();
    let spec = build_figure(7, trials).unwrap();
    let with = spec
        .with_residual_panel()
        .expect("Fig. 7 compares two curves");
    assert_eq!(with.figure.panel_count(), 2);
    let residual = with
        .figure
        .series
        .iter()
        .find(|s| s.panel == 1)
        .expect("a residual series");
    let t = &trials[figure_trials(7).unwrap()[0]];
    let (m, c) = (&t.frames[&56], &t.frames[&30]);
    // The window's samples: each residual x is one of the trial's times.
    let expected: Vec<f64> = residual
        .x
        .iter()
        .map(|x| {
            let i = t.x.iter().position(|tx| tx == x).expect("a trial time");
            m[i] - c[i]
        })
        .collect();
    for (got, want) in residual.y.iter().zip(&expected) {
        assert!((got - want).abs() < 1e-12, "{got} against {want}");
    }
    let rms = (expected.iter().map(|r| r * r).sum::<f64>() / expected.len() as f64).sqrt();
    // The legend gives it to three significant figures.
    let shown: f64 = residual.label["measured − calculated (rms ".len()..]
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (shown / rms - 1.0).abs() < 0.005,
        "{} (rms {rms})",
        residual.label
    );
    // It renders; spectra have no measured-and-calculated pair.
    assert!(with.figure.render_png().is_ok());
    assert!(build_figure(5, trials)
        .unwrap()
        .with_residual_panel()
        .is_none());
}

// ---- text: glyph placement (issue 11 item 3) ----

/// The line every text check draws: a full stop between digits, and a word
/// whose letters plotters 0.3.7 spaced unevenly ("calcul ated").
const TEXT_LINE: &str = "0.16 Hz calculated";
/// Text goldens: (name, size in px, turned as a left y-axis label?).
const TEXT_GOLDENS: [(&str, f64, bool); 2] = [
    ("text_line", 15.0, false),
    ("text_line_rotated", 18.0, true),
];
/// The house sizes: tick and legend labels, axis labels, titles.
const TEXT_SIZES: [f64; 3] = [15.0, 18.0, 24.0];
/// The font, read here on its own so the expectations come from the font
/// file through ab_glyph, not from `magic::plot`.
static DEJAVU: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

fn text_rgb(size: f64, rotated: bool) -> RgbImage {
    use plotters::style::FontTransform;
    let turn = if rotated {
        FontTransform::Rotate270
    } else {
        FontTransform::None
    };
    let (pixels, (w, h)) =
        magic::plot::text_image(TEXT_LINE, size, turn).unwrap_or_else(|e| panic!("{e}"));
    RgbImage::from_raw(w, h, pixels).expect("w × h × 3 bytes")
}

/// The same line drawn by plotters' own ab_glyph glue (a plain
/// `BitMapBackend`), at the same place: what the figures had before.
fn plotters_text_rgb(size: f64) -> RgbImage {
    use plotters::prelude::*;
    magic::plot::ensure_font_registered().expect("font");
    let m = magic::plot::TEXT_IMAGE_MARGIN as i32;
    let (w, h) = (30 * size as u32, 2 * size as u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).expect("fill");
        let style = (magic::plot::FONT_FAMILY, size).into_font().color(&BLACK);
        root.draw(&Text::new(TEXT_LINE, (m, m), style))
            .expect("draw");
    }
    RgbImage::from_raw(w, h, buf).expect("buffer")
}

/// Coverage of a pixel of black text on white: 0 (paper) to 1 (ink).
fn ink(img: &RgbImage, x: u32, y: u32) -> f64 {
    let p = img.get_pixel(x, y).0;
    1.0 - f64::from(*p.iter().min().expect("three channels")) / 255.0
}

/// One glyph's ink as measured on the image: its coverage centroid and its
/// lowest row at least half covered.
#[derive(Debug)]
struct InkGlyph {
    centroid_x: f64,
    lowest_row: u32,
    /// The bottom edge of the ink, in px from the image's top: the lowest
    /// inked row plus its coverage relative to the row above in the same
    /// column (a flat bottom edge at y covers row floor(y) by its fraction
    /// of what the column's ink covers above; the ratio takes out a narrow
    /// glyph's partial horizontal coverage).
    bottom_edge: f64,
}

/// The ink of a one-line image, glyph by glyph: the columns between the
/// middles of the font's gaps (`bounds`: each glyph's exact ink extent)
/// belong to that glyph. At small sizes neighbouring glyphs share faint
/// anti-aliased columns, so blank columns cannot split them.
fn ink_glyphs(img: &RgbImage, bounds: &[(f64, f64)]) -> Vec<InkGlyph> {
    let cut = |i: usize| -> f64 {
        if i == 0 {
            f64::NEG_INFINITY
        } else if i == bounds.len() {
            f64::INFINITY
        } else {
            (bounds[i - 1].1 + bounds[i].0) / 2.0
        }
    };
    (0..bounds.len())
        .map(|i| {
            let (lo, hi) = (cut(i), cut(i + 1));
            let (mut sum, mut moment, mut lowest) = (0.0, 0.0, 0);
            let mut bottom = (0, 0.0);
            let columns = || (0..img.width()).filter(|&x| (lo..hi).contains(&(f64::from(x) + 0.5)));
            for x in columns() {
                for y in 0..img.height() {
                    let c = ink(img, x, y);
                    sum += c;
                    moment += c * (f64::from(x) + 0.5);
                    if c >= 0.5 {
                        lowest = lowest.max(y);
                    }
                    if c > 0.0 && y > bottom.0 {
                        bottom = (y, 0.0);
                    }
                }
            }
            for x in columns() {
                let (c, above) = (ink(img, x, bottom.0), ink(img, x, bottom.0 - 1));
                if above > 0.0 {
                    bottom.1 = f64::max(bottom.1, (c / above).min(1.0));
                }
            }
            InkGlyph {
                centroid_x: moment / sum,
                lowest_row: lowest,
                bottom_edge: f64::from(bottom.0) + bottom.1,
            }
        })
        .collect()
}

/// What the font says, with no rounding: each visible glyph's coverage
/// centroid when drawn at its exact pen position (advances and kerning
/// summed from `x0`) and its exact ink extent.
fn font_glyphs(size: f64, x0: f32) -> Vec<(f64, (f64, f64))> {
    use ab_glyph::{point, Font, FontRef, ScaleFont};
    let font = FontRef::try_from_slice(DEJAVU).expect("DejaVu Sans parses");
    let scaled = font.as_scaled(size as f32);
    let (mut pen, mut prev) = (x0, None);
    let mut out = Vec::new();
    for c in TEXT_LINE.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(size as f32, point(pen, 50.0));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (mut sum, mut moment) = (0.0, 0.0);
            outline.draw(|x, _, c| {
                sum += f64::from(c);
                moment += f64::from(c) * (f64::from(b.min.x) + f64::from(x) + 0.5);
            });
            // The outline's exact extent: font units, scaled.
            let ob = font
                .outline(id)
                .expect("an outlined glyph has an outline")
                .bounds;
            let sf = scaled.h_scale_factor();
            let extent = (
                f64::from(pen + ob.min.x * sf),
                f64::from(pen + ob.max.x * sf),
            );
            out.push((moment / sum, extent));
        }
        pen += scaled.h_advance(id);
        prev = Some(id);
    }
    out
}

/// What the measurements of one rendering came to.
#[derive(Debug)]
struct TextMeasure {
    /// Lowest half-covered row of the full stop less that of the "1" beside it.
    full_stop_drop: i64,
    /// The same from the ink's sub-pixel bottom edges, in px.
    full_stop_drop_px: f64,
    /// Largest |measured − font| centroid of any glyph, in px.
    worst_centroid_px: f64,
    /// Largest |measured − font| gap between successive letters of "calculated".
    worst_gap_px: f64,
    /// Measured ink width less the font's ink width, in px.
    ink_width_error_px: f64,
}

fn measure_text(img: &RgbImage, size: f64) -> TextMeasure {
    let m = magic::plot::TEXT_IMAGE_MARGIN as f32;
    let expected = font_glyphs(size, m);
    let bounds: Vec<_> = expected.iter().map(|e| e.1).collect();
    let font: Vec<f64> = expected.iter().map(|e| e.0).collect();
    let extent = (bounds[0].0, bounds[bounds.len() - 1].1);
    let glyphs = ink_glyphs(img, &bounds);
    assert_eq!(glyphs.len(), 16, "visible glyphs of {TEXT_LINE:?}");
    // "0", ".", "1", "6", "H", "z", then "calculated".
    let full_stop_drop = i64::from(glyphs[1].lowest_row) - i64::from(glyphs[2].lowest_row);
    let full_stop_drop_px = glyphs[1].bottom_edge - glyphs[2].bottom_edge;
    let worst_centroid_px = glyphs
        .iter()
        .zip(&font)
        .map(|(g, f)| (g.centroid_x - f).abs())
        .fold(0.0, f64::max);
    let word = 6..16;
    let worst_gap_px = word
        .clone()
        .zip(word.skip(1))
        .map(|(a, b)| {
            let measured = glyphs[b].centroid_x - glyphs[a].centroid_x;
            (measured - (font[b] - font[a])).abs()
        })
        .fold(0.0, f64::max);
    // The ink's extent at half coverage: an edge at x half-covers column
    // round(x), so this width is the exact one within a pixel.
    let half = |x: u32| (0..img.height()).any(|y| ink(img, x, y) >= 0.5);
    let left = (0..img.width()).find(|&x| half(x)).expect("ink");
    let right = (0..img.width()).rev().find(|&x| half(x)).expect("ink") + 1;
    let ink_width_error_px = f64::from(right - left) - (extent.1 - extent.0);
    TextMeasure {
        full_stop_drop,
        full_stop_drop_px,
        worst_centroid_px,
        worst_gap_px,
        ink_width_error_px,
    }
}

#[test]
fn text_line() {
    let (name, size, rotated) = TEXT_GOLDENS[0];
    check_golden_image(name, &text_rgb(size, rotated));
}

#[test]
fn text_line_rotated() {
    let (name, size, rotated) = TEXT_GOLDENS[1];
    check_golden_image(name, &text_rgb(size, rotated));
}

/// At every house size, the glyphs sit where the font puts them: the full
/// stop on the digits' baseline, each glyph's ink centroid within 0.6 px of
/// its exact (unrounded) place (rounding the origin to a whole pixel moves
/// it at most 0.5 px), the gaps of "calculated" as the font's advances and
/// kerning say within 1 px, and the ink as wide as the font's within 1 px.
#[test]
fn text_sits_on_its_baseline_with_the_fonts_spacing() {
    for size in TEXT_SIZES {
        let m = measure_text(&text_rgb(size, false), size);
        eprintln!("ours at {size} px: {m:?}");
        assert!(m.full_stop_drop.abs() <= 1, "{size} px: {m:?}");
        // One baseline row for every glyph: the full stop's and the "1"'s
        // flat bottoms are the same edge, to the anti-aliasing's resolution.
        assert!(m.full_stop_drop_px.abs() <= 0.05, "{size} px: {m:?}");
        assert!(m.worst_centroid_px <= 0.6, "{size} px: {m:?}");
        assert!(m.worst_gap_px <= 1.0, "{size} px: {m:?}");
        assert!(m.ink_width_error_px.abs() <= 1.0, "{size} px: {m:?}");
    }
}

/// The same measurements catch plotters' own text drawing (a plain
/// `BitMapBackend`), which these checks exist to keep out.
#[test]
fn the_text_checks_catch_plotters_own_glyph_placement() {
    for size in TEXT_SIZES {
        let m = measure_text(&plotters_text_rgb(size), size);
        eprintln!("plotters at {size} px: {m:?}");
        assert!(
            m.full_stop_drop.abs() > 1 || m.worst_centroid_px > 0.6 || m.worst_gap_px > 1.0,
            "{size} px: {m:?}"
        );
    }
}

/// The rotated label (a left y axis: read bottom to top) is the flat line
/// turned a quarter counter-clockwise, pixel for pixel: flat (u, v) lands on
/// (v, 2m + w − 1 − u), w the layout width and m the margin, which is the
/// whole image turned.
#[test]
fn a_rotated_label_is_the_flat_line_turned() {
    let size = TEXT_GOLDENS[1].1;
    let (flat, turned) = (text_rgb(size, false), text_rgb(size, true));
    assert_eq!(flat.width(), turned.height());
    assert_eq!(flat.height(), turned.width());
    let m = magic::plot::TEXT_IMAGE_MARGIN;
    let w = flat.width() - 2 * m;
    let (mut inked, mut turned_inked) = (0, 0);
    for (u, v, p) in flat.enumerate_pixels() {
        if p.0 != [255, 255, 255] {
            inked += 1;
            let (x, y) = (v, 2 * m + w - 1 - u);
            assert_eq!(
                turned.get_pixel(x, y),
                p,
                "flat ({u}, {v}) → turned ({x}, {y})"
            );
        }
    }
    for p in turned.pixels() {
        if p.0 != [255, 255, 255] {
            turned_inked += 1;
        }
    }
    assert!(inked > 100, "the line has ink");
    assert_eq!(
        inked, turned_inked,
        "no ink in the turned label but the line's"
    );
    // Bottom to top: the first glyph ("0") is at the bottom.
    let lowest_ink_row = (0..turned.height())
        .rev()
        .find(|&y| (0..turned.width()).any(|x| turned.get_pixel(x, y).0 != [255, 255, 255]))
        .expect("ink");
    assert!(lowest_ink_row > turned.height() - 2 * m, "{lowest_ink_row}");
}

// ---- print scale (issue 11 item 4) ----

/// Mean absolute difference, in grey levels (0-255) per channel, between an
/// image at scale `k` box-filtered down by `k` and the image at scale 1;
/// `shift` moves the scale-1 image right by that many pixels (a control).
fn scale_mad(scaled: &[u8], (w, h): (u32, u32), k: u32, base: &[u8], shift: u32) -> f64 {
    let (bw, bh) = (w / k, h / k);
    let mut total = 0.0;
    let mut n = 0usize;
    for y in 0..bh {
        for x in shift..bw {
            for c in 0..3 {
                let mut sum = 0.0;
                for dy in 0..k {
                    for dx in 0..k {
                        let i = (((y * k + dy) * w + x * k + dx) * 3 + c) as usize;
                        sum += f64::from(scaled[i]);
                    }
                }
                let mean = sum / f64::from(k * k);
                let j = ((y * bw + x - shift) * 3 + c) as usize;
                total += (mean - f64::from(base[j])).abs();
                n += 1;
            }
        }
    }
    total / n as f64
}

/// Largest mean absolute difference allowed between a figure at scale k,
/// box-filtered down by k, and the same figure at scale 1, in grey levels
/// per channel: (k, limit). Measured on the seven golden figures: 1.20
/// (fig05) to 3.72 (fig19) at scale 2, 1.23 to 4.59 at scale 3. What is
/// left is rasterisation: a polygon edge, a jagged slope or a glyph's
/// anti-aliasing drawn at the finer grid averages to slightly different
/// greys, largest where curves are dense. Moving the scale-1 image one
/// pixel to the right gives 5.0 (fig05) to 16.0 (fig19), at least four
/// times each figure's own difference, and the test checks that control.
const MAX_SCALE_MAD: [(u32, f64); 2] = [(2, 4.5), (3, 5.5)];

#[test]
fn a_figure_at_scale_2_is_the_same_picture_at_twice_the_resolution() {
    for (name, number, _) in GOLDENS {
        let fig = figure(number, None);
        let (base, (w1, h1), _) = fig.render_rgb_scaled(1.0).expect("scale 1");
        assert_eq!((w1, h1), (fig.width, fig.height));
        for (k, limit) in MAX_SCALE_MAD {
            let (big, (w, h), _) = fig.render_rgb_scaled(f64::from(k)).expect("scaled");
            assert_eq!((w, h), (k * w1, k * h1), "{name} at scale {k}");
            let mad = scale_mad(&big, (w, h), k, &base, 0);
            let shifted = scale_mad(&big, (w, h), k, &base, 1);
            eprintln!("{name} scale {k}: MAD {mad:.3}, against a 1 px shift {shifted:.3}");
            assert!(mad <= limit, "{name} at scale {k}: MAD {mad:.3}");
            assert!(
                shifted > 3.0 * mad,
                "{name}: a one-pixel shift must stand out ({shifted:.3})"
            );
        }
    }
}

/// A scaled PNG records 96 × scale dpi (pHYs, pixels per metre).
#[test]
fn a_scaled_png_records_its_resolution() {
    let fig = figure(7, None);
    for (scale, ppm) in [(1.0, 3780u32), (2.0, 7559), (3.0, 11339)] {
        let png = fig.render_png_scaled(scale).expect("png");
        let at = png
            .windows(4)
            .position(|w| w == b"pHYs")
            .expect("a pHYs chunk");
        let x = u32::from_be_bytes(png[at + 4..at + 8].try_into().unwrap());
        let y = u32::from_be_bytes(png[at + 8..at + 12].try_into().unwrap());
        assert_eq!((x, y, png[at + 12]), (ppm, ppm, 1), "scale {scale}");
        let decoded = image::load_from_memory(&png).expect("decodes").to_rgb8();
        let k = scale as u32;
        assert_eq!(decoded.dimensions(), (1000 * k, 700 * k));
    }
}

/// The goldens detect change; this checks they show the right data: every
/// time-plot series whose label names a frame ("measured (frame 51)",
/// "fore-aft (27)", "frame 51 × 3.18/3") carries exactly that frame's
/// values (times the named factor) at the same instants of its trial.
#[test]
fn golden_time_plots_draw_the_frames_they_name() {
    let trials = simulated();
    for number in [7u32, 17, 19, 24] {
        let figure = figure(number, None);
        let key = figure_trials(number).unwrap()[0];
        let t = &trials[key];
        let mut checked = 0;
        for s in &figure.series {
            let Some(inner) = s
                .label
                .rsplit_once('(')
                .and_then(|(_, r)| r.strip_suffix(')'))
            else {
                continue;
            };
            let inner = inner.trim_start_matches("frame ");
            let (frame, factor) = match inner.split_once(" × ") {
                Some((f, ratio)) => {
                    let (a, b) = ratio.split_once('/').expect("a ratio a/b");
                    (f, a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap())
                }
                None => (inner, 1.0),
            };
            let Ok(frame) = frame.parse::<i64>() else {
                continue;
            };
            let values = t.frame(frame);
            assert!(!values.is_empty(), "Figure {number}: frame {frame} kept");
            assert!(!s.x.is_empty(), "Figure {number}: '{}' is empty", s.label);
            for (x, y) in s.x.iter().zip(&s.y) {
                let k =
                    t.x.iter()
                        .position(|tx| tx == x)
                        .expect("an instant of the trial");
                assert!(
                    (y - factor * values[k]).abs() <= 1e-12 * (1.0 + y.abs()),
                    "Figure {number}: '{}' at {x} s is {y}, frame {frame} × {factor} is {}",
                    s.label,
                    factor * values[k]
                );
            }
            checked += 1;
        }
        assert!(
            checked >= 2,
            "Figure {number}: only {checked} series named a frame"
        );
    }
}

/// A peak's name stays inside the frame: at the top edge (Fig. 20's ν) it
/// goes beside the peak, on the right, and a note placed `left_of` (Fig.
/// 20's ω, with the magnification boundary just right of it) ends left of
/// its point. Checked on the pixels: the note is the only black drawn
/// inside the frame (the series is red), the frame line itself excepted.
#[test]
fn a_note_with_no_room_above_goes_beside_its_point_inside_the_frame() {
    use magic::plot::{Note, Rgb, Series};
    let x: Vec<f64> = (0..=100).map(f64::from).collect();
    let y: Vec<f64> = x
        .iter()
        .map(|v| 1.0 - ((v - 50.0) / 50.0).powi(2))
        .collect();
    for (note, right_of_point) in [
        (Note::new(50.0, 1.0, "peak"), true),
        (Note::new(50.0, 1.0, "peak").left_of(), false),
    ] {
        let mut series = Series::line("curve", x.clone(), y.clone());
        series.color = Rgb(255, 0, 0);
        // The peak 0.5 % of the span below the frame's top: no room above.
        let mut f = Figure::new("").with_series(series).y_range(0.0, 1.005);
        f.show_legend = false;
        f.push_note(note);
        let (pixels, layout) = f.render_rgb_with_layout().unwrap();
        let width = f.width as i32;
        let dark = |x: i32, y: i32| {
            let i = 3 * (y * width + x) as usize;
            pixels[i] < 100 && pixels[i + 1] < 100 && pixels[i + 2] < 100
        };
        // The point's column: x = 50 of an axis from about 0 to 100.
        let (x0, x1) = (layout.plot_x.start, layout.plot_x.end);
        let point_px = x0 + (x1 - x0) / 2;
        let inner_x = x0 + 3..x1 - 3;
        let inner_y = layout.plot_y.start + 3..layout.plot_y.end - 3;
        let inside: Vec<(i32, i32)> = inner_y
            .clone()
            .flat_map(|py| inner_x.clone().map(move |px| (px, py)))
            .filter(|&(px, py)| dark(px, py))
            .collect();
        assert!(!inside.is_empty(), "the note is drawn inside the frame");
        let wrong_side = inside
            .iter()
            .filter(|(px, _)| (*px > point_px) != right_of_point)
            .count();
        assert_eq!(wrong_side, 0, "every text pixel on its side of the point");
        let above: usize = (0..layout.plot_y.start - 1)
            .flat_map(|py| inner_x.clone().map(move |px| (px, py)))
            .filter(|&(px, py)| dark(px, py))
            .count();
        assert_eq!(above, 0, "nothing drawn above the frame");
    }
}
