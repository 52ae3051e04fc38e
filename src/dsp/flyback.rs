//! Mending arm-angle samples caught in the encoder's fly-back (360 → 0 in
//! about 20 ms): used by armfit on the raw counts and by the engine's
//! `flyback` command in the sensor macros.

use super::delay::wrap_deg_180;
use super::median;

/// Finds and repairs fly-back samples from the arm-angle sequence itself:
/// repeatedly takes the sample furthest from its neighbours' prediction and,
/// while that misfit exceeds 2° + 10 × the median misfit (the arm's own
/// curvature), replaces it by the prediction. Returns the repaired indices.
pub fn repair_flybacks(angle_deg: &mut [f64]) -> Vec<usize> {
    let n = angle_deg.len();
    let mut misfits: Vec<f64> = (0..n).map(|i| misfit_deg(angle_deg, i)).collect();
    let threshold = 2.0 + 10.0 * median(&misfits);
    let mut repaired = Vec::new();
    while repaired.len() < n / 10 {
        let (worst, &largest) = misfits
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .expect("n ≥ 64");
        if largest <= threshold {
            break;
        }
        if let Some(p) = predicted_deg(angle_deg, worst) {
            angle_deg[worst] = p.rem_euclid(360.0);
        }
        repaired.push(worst);
        let nearby = worst.saturating_sub(2)..(worst + 3).min(n);
        for (j, misfit) in misfits
            .iter_mut()
            .enumerate()
            .take(nearby.end)
            .skip(nearby.start)
        {
            *misfit = misfit_deg(angle_deg, j);
        }
    }
    repaired.sort_unstable();
    repaired
}

/// How far sample `i` lies from what its neighbours predict, degrees
/// (midpoint inside, linear extrapolation at the ends).
fn misfit_deg(angle_deg: &[f64], i: usize) -> f64 {
    let n = angle_deg.len();
    predicted_deg(angle_deg, i).map_or(0.0, |p| wrap_deg_180(angle_deg[i] - p).abs())
        * if n >= 3 { 1.0 } else { 0.0 }
}

fn predicted_deg(angle_deg: &[f64], i: usize) -> Option<f64> {
    let n = angle_deg.len();
    if n < 3 {
        return None;
    }
    Some(if i == 0 {
        angle_deg[1] - wrap_deg_180(angle_deg[2] - angle_deg[1])
    } else if i == n - 1 {
        angle_deg[n - 2] + wrap_deg_180(angle_deg[n - 2] - angle_deg[n - 3])
    } else {
        angle_deg[i - 1] + 0.5 * wrap_deg_180(angle_deg[i + 1] - angle_deg[i - 1])
    })
}
