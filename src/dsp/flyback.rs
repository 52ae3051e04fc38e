//! Mending arm-angle samples caught in the encoder's fly-back (360 → 0 in
//! about 20 ms): used by armfit on the raw counts and by the engine's
//! `flyback` command in the sensor macros.

use super::delay::wrap_deg_180;
use super::median;

/// Finds and repairs fly-back samples from the arm-angle sequence itself:
/// repeatedly takes the sample furthest from its neighbours' prediction and,
/// while that misfit exceeds 2° + 10 × the median misfit (the arm's own
/// curvature), replaces it by the prediction. Returns the repaired indices.
///
/// The worst sample comes from a max-heap whose stale entries are skipped
/// (each sample carries a version, bumped when a repair nearby changes its
/// misfit), so a record with many bad samples costs O(n log n), not O(n²);
/// among equal misfits the later sample goes first, as a linear scan would.
pub fn repair_flybacks(angle_deg: &mut [f64]) -> Vec<usize> {
    use std::cmp::Ordering;
    use std::collections::BinaryHeap;

    #[derive(PartialEq)]
    struct Entry {
        misfit: f64,
        index: usize,
        version: u32,
    }
    impl Eq for Entry {}
    impl PartialOrd for Entry {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Entry {
        fn cmp(&self, other: &Self) -> Ordering {
            self.misfit
                .total_cmp(&other.misfit)
                .then(self.index.cmp(&other.index))
        }
    }

    let n = angle_deg.len();
    let misfits: Vec<f64> = (0..n).map(|i| misfit_deg(angle_deg, i)).collect();
    let threshold = 2.0 + 10.0 * median(&misfits);
    let mut versions = vec![0u32; n];
    // Only samples over the threshold can be repaired; one below it enters
    // the heap when a repair nearby raises its misfit.
    let mut heap: BinaryHeap<Entry> = misfits
        .iter()
        .enumerate()
        .filter(|(_, &misfit)| misfit > threshold)
        .map(|(index, &misfit)| Entry {
            misfit,
            index,
            version: 0,
        })
        .collect();
    let mut repaired = Vec::new();
    while repaired.len() < n / 10 {
        let Some(top) = heap.pop() else { break };
        if top.version != versions[top.index] {
            continue;
        }
        if top.misfit <= threshold {
            break;
        }
        let worst = top.index;
        if let Some(p) = predicted_deg(angle_deg, worst) {
            angle_deg[worst] = p.rem_euclid(360.0);
        }
        repaired.push(worst);
        let nearby = worst.saturating_sub(2)..(worst + 3).min(n);
        for (j, version) in versions[nearby.clone()].iter_mut().enumerate() {
            let j = nearby.start + j;
            *version += 1;
            heap.push(Entry {
                misfit: misfit_deg(angle_deg, j),
                index: j,
                version: *version,
            });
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
