//! Time to render one 1000x700 figure with 2 x 2048 points to PNG bytes
//! (plain `Instant` timing; run with `cargo bench --bench plot`).

use magic::plot::{Figure, Series};
use std::time::Instant;

const POINTS: usize = 2048;
const RUNS: usize = 20;

fn figure() -> Figure {
    let t: Vec<f64> = (0..POINTS).map(|i| i as f64 / 3.0).collect();
    let calculated: Vec<f64> = t.iter().map(|t| -0.41 * (0.74 * t).cos()).collect();
    let measured: Vec<f64> = t
        .iter()
        .map(|t| -0.41 * (0.74 * t).cos() + 0.01 * (5.8 * t).sin())
        .collect();
    Figure::new("benchmark: 2 x 2048 points")
        .y_label("Vertical acceleration (m/s²)")
        .caption("Triangles over a curve, as in Fig. 7.")
        .with_series(Series::line("calculated", t.clone(), calculated))
        .with_series(Series::triangles("measured", t, measured))
}

fn main() {
    let fig = figure();
    // Warm-up: font registration and first-touch allocations.
    let bytes = fig.render_png().expect("benchmark figure renders");
    let mut times_ms: Vec<f64> = (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            let png = fig.render_png().expect("renders");
            std::hint::black_box(png);
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times_ms.sort_by(f64::total_cmp);
    println!(
        "render 1000x700 PNG, 2x{POINTS} points ({} bytes): median {:.2} ms, min {:.2} ms, max {:.2} ms over {RUNS} runs",
        bytes.len(),
        times_ms[RUNS / 2],
        times_ms[0],
        times_ms[RUNS - 1]
    );
}
