//! Script plot styling (`color`, `linewidth`, `markersize`, style strings,
//! `panel`, `grid`) and the quick `plot`'s colours: checked on the pixels
//! of the PNG written, and every misuse an error naming its command.

mod common;

use magic::script::{Session, SessionOptions};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    common::scratch_dir("plotstyle", name)
}

fn session(out: &Path) -> Session {
    Session::new(SessionOptions {
        data_dir: out.to_path_buf(),
        out_dir: out.to_path_buf(),
        ..SessionOptions::default()
    })
    .unwrap()
}

/// Two sines: frame 3 = sin, frame 4 = 0.5 cos, over 300 points at 3 Hz.
const FRAMES: &str = "point(1, 300); setto(0, 99.6667); ramp(1, 300); multc(1, 0.1, 2); \
                      sinfr(2, 3); cosfr(2, 4); multc(4, 0.5, 4);";

/// Rows (top to bottom) where a pixel of exactly `rgb` occurs.
fn rows_with(png: &Path, rgb: [u8; 3]) -> Vec<u32> {
    let img = image::open(png).unwrap().to_rgb8();
    (0..img.height())
        .filter(|&y| (0..img.width()).any(|x| img.get_pixel(x, y).0 == rgb))
        .collect()
}

/// Runs a script that must succeed.
fn run(s: &mut Session, script: &str) {
    if let Err(e) = s.run_source("style.rhai", script) {
        panic!("{script}: {}", e.message);
    }
}

fn count(png: &Path, rgb: [u8; 3]) -> usize {
    let img = image::open(png).unwrap().to_rgb8();
    img.pixels().filter(|p| p.0 == rgb).count()
}

const RED: [u8; 3] = [0xd6, 0x27, 0x28];
const BLUE: [u8; 3] = [0x1f, 0x77, 0xb4];
const ORANGE: [u8; 3] = [0xff, 0x7f, 0x0e];

#[test]
fn stacked_panels_put_each_series_in_its_own_band() {
    let out = scratch("panels");
    let mut s = session(&out);
    let script = format!(
        "{FRAMES} let f = figure(\"\"); caption(f, \"\"); series(f, 3, \"line:red\", \"sin\"); \
         panel(f, 2); series(f, 4, \"line:blue\", \"cos\"); save(f, \"p.png\");"
    );
    run(&mut s, &script);
    let png = out.join("p.png");
    let red = rows_with(&png, RED);
    let blue = rows_with(&png, BLUE);
    assert!(!red.is_empty() && !blue.is_empty());
    // The legend (below both panels) holds a swatch of each: leave it out.
    let legend_top = *blue.iter().rev().find(|&&y| !red.contains(&y)).unwrap();
    let red_plot: Vec<u32> = red
        .iter()
        .copied()
        .filter(|&y| y < legend_top - 40)
        .collect();
    let blue_plot: Vec<u32> = blue
        .iter()
        .copied()
        .filter(|&y| y < legend_top - 40)
        .collect();
    let (red_max, blue_min) = (
        *red_plot.iter().max().unwrap(),
        *blue_plot.iter().min().unwrap(),
    );
    assert!(
        red_max < blue_min,
        "the top panel's curve reaches row {red_max}, the bottom's starts at {blue_min}"
    );
    // Each curve fills most of its band: a sine over the full y range of a
    // panel of about (700 - footer) / 2 rows.
    let red_span = red_max - red_plot.iter().min().unwrap();
    let blue_span = blue_plot.iter().max().unwrap() - blue_min;
    assert!(red_span > 150 && blue_span > 150, "{red_span} {blue_span}");
}

#[test]
fn style_strings_colour_and_size_series_and_setters_change_them() {
    let out = scratch("styles");
    let mut s = session(&out);
    let base = format!("{FRAMES} let f = figure(\"t\"); series(f, 3, \"line:red:1\", \"thin\");");
    run(&mut s, &format!("{base} save(f, \"thin.png\");"));
    run(
        &mut s,
        &format!("{base} linewidth(f, \"thin\", 6); save(f, \"thick.png\");"),
    );
    let (thin, thick) = (
        count(&out.join("thin.png"), RED),
        count(&out.join("thick.png"), RED),
    );
    // Width 6 against width 1: several times the inked pixels.
    assert!(thick > 3 * thin, "thin {thin}, thick {thick}");
    run(
        &mut s,
        &format!("{base} color(f, 1, \"#ff7f0e\"); save(f, \"orange.png\");"),
    );
    assert!(count(&out.join("orange.png"), ORANGE) > 100);
    // Only the legend swatch would be red if anything were left of it.
    assert!(count(&out.join("orange.png"), RED) == 0);
    // Marker size: triangles of half-width 10 ink more than of 3.
    for (n, px) in [("small", 3), ("big", 10)] {
        run(&mut s, &format!(
                "{FRAMES} point(1, 30); let f = figure(\"\"); series(f, 3, \"triangles:blue\", \"m\"); \
                 markersize(f, 1, {px}); save(f, \"{n}.png\");"
            ));
    }
    let (small, big) = (
        count(&out.join("small.png"), BLUE),
        count(&out.join("big.png"), BLUE),
    );
    assert!(big > 2 * small, "small {small}, big {big}");
}

#[test]
fn the_quick_plot_draws_each_frame_in_its_own_colour() {
    let out = scratch("quick");
    let mut s = session(&out);
    run(&mut s, &format!("{FRAMES} plot(3, 4, 3);"));
    let png = out.join("plot_3_4_3.png");
    // Second frame blue, third orange (the cycle after black).
    assert!(count(&png, BLUE) > 100);
    assert!(count(&png, ORANGE) > 100);
}

#[test]
fn grid_lines_are_drawn_only_when_asked() {
    let out = scratch("grid");
    let mut s = session(&out);
    let grey = [0xdd, 0xdd, 0xdd];
    for (name, extra) in [("plain", ""), ("grid", "grid(f);")] {
        run(&mut s, &format!(
                "{FRAMES} let f = figure(\"\"); series(f, 3, \"line\", \"s\"); {extra} save(f, \"{name}.png\");"
            ));
    }
    // Anti-aliased text has a few pixels of that grey; ten-odd vertical and
    // eight-odd horizontal lines across ~800 × 500 pixels have thousands.
    let (plain, grid) = (
        count(&out.join("plain.png"), grey),
        count(&out.join("grid.png"), grey),
    );
    assert!(
        plain < 200 && grid > plain + 5000,
        "plain {plain}, grid {grid}"
    );
}

#[test]
fn misuse_is_an_error_naming_the_command() {
    let out = scratch("misuse");
    let mut s = session(&out);
    let cases = [
        ("panel(f, 0);", "panel: the panel number must lie in 1..=8"),
        ("panel(f, 9);", "panel: the panel number must lie in 1..=8"),
        (
            "color(f, \"nope\", \"red\");",
            "color: no series is labelled \"nope\"",
        ),
        ("color(f, 2, \"red\");", "color: series 2 does not exist"),
        (
            "color(f, 1, \"mauve\");",
            "color: colour must be \"#rrggbb\" or one of",
        ),
        ("color(f, 1, \"#12345g\");", "color: colour must be"),
        (
            "linewidth(f, 1, 0);",
            "linewidth: the width must lie in 1..=10",
        ),
        (
            "markersize(f, 1, 21);",
            "markersize: the size must lie in 1..=20",
        ),
        (
            "series(f, 3, \"line:red:0\", \"x\");",
            "series: the size after the second colon",
        ),
        (
            "series(f, 3, \"line:red:2:3\", \"x\");",
            "series: a style has at most three parts",
        ),
        ("series(f, 3, \"wiggly\", \"x\");", "series: style must be"),
        (
            "panel(f, 3); series(f, 4, \"line\", \"c\"); save(f, \"x.png\");",
            "panel 2 of 3 holds no series",
        ),
        (
            "panel(f, 2); series_right(f, 4, \"line\", \"c\"); save(f, \"x.png\");",
            "no right-hand axis",
        ),
    ];
    for (call, expected) in cases {
        let script =
            format!("{FRAMES} let f = figure(\"\"); series(f, 3, \"line\", \"s\"); {call}");
        let err = s.run_source("bad.rhai", &script).unwrap_err();
        assert!(
            err.message.contains(expected),
            "{call}: expected `{expected}` in: {}",
            err.message
        );
    }
    assert!(!out.join("x.png").exists(), "a refused figure left a file");
}

/// `save(fig, file, scale)` writes the same figure at scale times the
/// pixels; a scale out of 1..=8 or not a number is refused, no file left.
#[test]
fn save_takes_a_print_scale() {
    let out = scratch("scale");
    let mut s = session(&out);
    let script = format!(
        "{FRAMES} let f = figure(\"scaled\"); series(f, 3, \"line:red\", \"sin\"); \
         save(f, \"one.png\"); save(f, \"two.png\", 2); save(f, \"half.png\", 2.5);"
    );
    run(&mut s, &script);
    let size = |name: &str| image::open(out.join(name)).unwrap().to_rgb8().dimensions();
    let (w, h) = size("one.png");
    assert_eq!(size("two.png"), (2 * w, 2 * h));
    assert_eq!(size("half.png"), ((w * 5).div_ceil(2), (h * 5).div_ceil(2)));
    // The red curve covers about four times the pixels at twice the size.
    let (one, two) = (
        count(&out.join("one.png"), RED),
        count(&out.join("two.png"), RED),
    );
    assert!(
        (3.0..5.0).contains(&(two as f64 / one as f64)),
        "red pixels: {one} at scale 1, {two} at scale 2"
    );
    for bad in ["0.5", "9", "1e9", "-1"] {
        let script = format!(
            "{FRAMES} let f = figure(\"\"); series(f, 3, \"line\", \"s\"); save(f, \"bad.png\", {bad});"
        );
        let err = s.run_source("bad.rhai", &script).unwrap_err();
        assert!(
            err.message.contains("save: print scale") && err.message.contains("from 1 to 8"),
            "{bad}: {}",
            err.message
        );
    }
    let err = s
        .run_source(
            "bad.rhai",
            &format!("{FRAMES} let f = figure(\"\"); series(f, 3, \"line\", \"s\"); save(f, \"bad.png\", \"big\");"),
        )
        .unwrap_err();
    assert!(err.message.contains("print scale"), "{}", err.message);
    assert!(!out.join("bad.png").exists(), "a refused scale left a file");
}
