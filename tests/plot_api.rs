//! The plotting API's contract on bad input and on files: errors, not panics;
//! PNG or SVG by extension; atomic writes; deterministic bytes.

mod common;

use magic::plot::{quick_plot, DelayBar, Figure, PlotError, RefLine, Series};
use std::path::PathBuf;

fn scratch_dir(name: &str) -> PathBuf {
    common::scratch_dir("plot", name)
}

fn simple() -> Figure {
    let t: Vec<f64> = (0..30).map(|i| i as f64 / 3.0).collect();
    let y: Vec<f64> = t.iter().map(|t| (0.74 * t).sin()).collect();
    Figure::new("simple")
        .y_label("y (m)")
        .with_series(Series::line("curve", t.clone(), y.clone()))
        .with_series(Series::triangles("measured", t, y))
}

#[test]
fn nan_and_infinity_are_errors_naming_the_series() {
    let fig =
        Figure::new("bad").with_series(Series::line("pitch", vec![0.0, 1.0], vec![1.0, f64::NAN]));
    let err = fig.render_png().unwrap_err();
    assert!(
        matches!(
            err,
            PlotError::NonFinite {
                index: 1,
                axis: "y",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("'pitch'"), "{err}");
    let fig = Figure::new("bad").with_series(Series::line("t", vec![f64::INFINITY], vec![1.0]));
    assert!(matches!(
        fig.render_svg(),
        Err(PlotError::NonFinite { axis: "x", .. })
    ));
    let fig = simple().with_ref_line(RefLine::new(f64::NAN));
    assert!(matches!(
        fig.render_png(),
        Err(PlotError::NonFiniteParameter { .. })
    ));
}

#[test]
fn empty_and_ragged_series_are_errors() {
    let fig = Figure::new("empty").with_series(Series::line("nothing", vec![], vec![]));
    assert!(matches!(
        fig.render_png(),
        Err(PlotError::EmptySeries { .. })
    ));
    assert!(matches!(
        Figure::new("none").render_png(),
        Err(PlotError::NoSeries)
    ));
    let fig = Figure::new("ragged").with_series(Series::line("r", vec![0.0, 1.0], vec![1.0]));
    let err = fig.render_png().unwrap_err();
    assert!(
        err.to_string().contains("2 x values but 1 y values"),
        "{err}"
    );
}

#[test]
fn bad_ranges_sizes_and_log_data_are_errors() {
    assert!(matches!(
        simple().y_range(1.0, 1.0).render_png(),
        Err(PlotError::InvalidRange { .. })
    ));
    assert!(matches!(
        simple().size(10, 10).render_png(),
        Err(PlotError::InvalidSize { .. })
    ));
    let all_negative = Figure::new("log").log_y().with_series(Series::line(
        "neg",
        vec![0.0, 1.0],
        vec![-1.0, 0.0],
    ));
    assert!(matches!(
        all_negative.render_png(),
        Err(PlotError::NoPositiveValues { .. })
    ));
    assert!(matches!(
        simple().log_y().y_range(0.0, 1.0).render_png(),
        Err(PlotError::InvalidRange { .. })
    ));
}

#[test]
fn extension_chooses_the_format_and_others_are_refused() {
    let dir = scratch_dir("ext");
    let fig = simple();
    fig.save(dir.join("a.png")).unwrap();
    fig.save(dir.join("b.SVG")).unwrap();
    let png = std::fs::read(dir.join("a.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(dir.join("b.SVG")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
    for bad in ["c.jpg", "d"] {
        let err = fig.save(dir.join(bad)).unwrap_err();
        assert!(
            matches!(err, PlotError::UnsupportedExtension { .. }),
            "{err}"
        );
        assert!(!dir.join(bad).exists());
    }
    // Atomic write: nothing but the two outputs is left in the folder.
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["a.png", "b.SVG"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_save_reports_the_path() {
    let err = simple().save("/nonexistent-dir/x.png").unwrap_err();
    assert!(err.to_string().contains("/nonexistent-dir/x.png"), "{err}");
}

#[test]
fn output_is_byte_identical_run_to_run_and_sized_as_asked() {
    let fig = simple()
        .size(640, 480)
        .y_right_label("right")
        .with_series(Series::dashed("r", vec![0.0, 9.0], vec![5.0, 6.0]).on_right())
        .with_bar(DelayBar::new(1.0, 0.72, 0.5, "0.72 s"));
    let first = fig.render_png().unwrap();
    assert_eq!(first, fig.render_png().unwrap());
    let decoded = image::load_from_memory(&first).unwrap();
    assert_eq!((decoded.width(), decoded.height()), (640, 480));
    assert_eq!(fig.render_rgb().unwrap().len(), 640 * 480 * 3);
}

#[test]
fn quick_plot_draws_the_common_case() {
    let dir = scratch_dir("quick");
    let x: Vec<f64> = (0..100).map(|i| i as f64 / 3.0).collect();
    let a: Vec<f64> = x.iter().map(|t| t.sin()).collect();
    let b: Vec<f64> = x.iter().map(|t| t.cos()).collect();
    quick_plot(dir.join("q.png"), &x, &[("sin", &a), ("cos", &b)]).unwrap();
    assert!(std::fs::metadata(dir.join("q.png")).unwrap().len() > 1000);
    let err = quick_plot(dir.join("q.png"), &x, &[]).unwrap_err();
    assert!(matches!(err, PlotError::NoSeries));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn constant_and_single_point_series_still_draw() {
    let fig = Figure::new("flat").with_series(Series::points("one", vec![2.0], vec![7.0]));
    assert!(fig.render_png().is_ok());
    let fig = Figure::new("flat").with_series(Series::line("zero", vec![0.0, 1.0], vec![0.0, 0.0]));
    assert!(fig.render_png().is_ok());
}
