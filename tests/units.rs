//! Frame units through scripts: the ported macros name what they leave, the
//! quick `plot` titles its y axis with a unit its frames agree on, and a
//! frame written again forgets its unit.

mod common;

use magic::rig::{SensorKind, TableKind};
use magic::script::{Session, SessionOptions};

fn svg_after(script: &str) -> String {
    static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let run = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let root = common::Scratch::new("units", &run.to_string());
    let data = root.join("trial");
    common::simulated_trial(&data, SensorKind::Watson, TableKind::Horiz, 300);
    magic::armfit::armfit_folder(&data).unwrap();
    let out = root.join("out");
    let mut s = Session::new(SessionOptions {
        data_dir: data,
        out_dir: out.clone(),
        ..SessionOptions::default()
    })
    .unwrap();
    let _ = s.run_source("t.rhai", script).unwrap();
    std::fs::read_to_string(out.join("p.svg")).unwrap()
}

/// The y-axis title: the text of the SVG's one rotated `<text>` element.
fn y_title(svg: &str) -> Option<String> {
    let start = svg.find("rotate(270")?;
    let open = svg[start..].find('>')? + start + 1;
    let close = svg[open..].find("</text>")? + open;
    let text = svg[open..close].trim();
    (!text.is_empty()).then(|| text.to_string())
}

#[test]
fn plot_titles_the_y_axis_with_the_frames_common_unit() {
    // accs names frame 30 (vertical specific force) and 56 is the
    // sensor's; the watson macro names its rate frame 51 °/s.
    let svg = svg_after(
        "expt(1, 0); watson(); read(60, \"freq\"); let freq = examine(60).mean; accs(freq);\n\
         plot(26, 27, \"p.svg\");",
    );
    assert_eq!(y_title(&svg).as_deref(), Some("m/s²"), "accs's 26 and 27");
    let svg = svg_after("expt(1, 0); watson(); plot(51, \"p.svg\");");
    assert_eq!(y_title(&svg).as_deref(), Some("°/s"), "watson's rate");
}

#[test]
fn frames_of_different_or_forgotten_units_get_no_y_title() {
    let svg = svg_after(
        "expt(1, 0); watson(); read(60, \"freq\"); let freq = examine(60).mean; accs(freq);\n\
         plot(27, 28, \"p.svg\");",
    );
    assert_eq!(y_title(&svg), None, "m/s² and ° together");
    // Written again, frame 51 no longer holds °/s.
    let svg = svg_after("expt(1, 0); watson(); multc(51, 0.5, 51); plot(51, \"p.svg\");");
    assert_eq!(y_title(&svg), None);
    let svg = svg_after(
        "expt(1, 0); watson(); multc(51, 0.5, 51); unit(51, \"rad/s\"); plot(51, \"p.svg\");",
    );
    assert_eq!(y_title(&svg).as_deref(), Some("rad/s"));
}
