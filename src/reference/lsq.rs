//! Ordinary least squares with the covariance of the coefficients,
//! cov = s² (XᵀX)⁻¹, s² = Σ residual² / (N − k): the errors when the
//! residuals are white and of one size.

use nalgebra::{DMatrix, DVector};

#[derive(Debug, Clone, PartialEq)]
pub struct LsqFit {
    pub coef: Vec<f64>,
    pub cov: Vec<Vec<f64>>,
    pub rms_residual: f64,
    pub n: usize,
}

/// y ≈ Σ coef_j · columns_j. None when the columns are degenerate or N ≤ k.
pub fn lsq(columns: &[Vec<f64>], y: &[f64]) -> Option<LsqFit> {
    weighted_lsq(columns, y, None)
}

/// With weights w_i = 1/σ_i and `scaled`: the covariance (XᵀW²X)⁻¹ alone
/// (errors known) when `weights` are given, s²(XᵀX)⁻¹ otherwise.
pub fn weighted_lsq(columns: &[Vec<f64>], y: &[f64], weights: Option<&[f64]>) -> Option<LsqFit> {
    let k = columns.len();
    let n = y.len();
    if n <= k || columns.iter().any(|c| c.len() != n) {
        return None;
    }
    let mut xtx = DMatrix::<f64>::zeros(k, k);
    let mut xty = DVector::<f64>::zeros(k);
    for i in 0..n {
        let w2 = weights.map_or(1.0, |w| w[i] * w[i]);
        for a in 0..k {
            let xa = columns[a][i] * w2;
            xty[a] += xa * y[i];
            for b in a..k {
                xtx[(a, b)] += xa * columns[b][i];
            }
        }
    }
    for a in 0..k {
        for b in 0..a {
            xtx[(a, b)] = xtx[(b, a)];
        }
    }
    // Scale to unit diagonal so columns of very different size invert well.
    let d: Vec<f64> = (0..k).map(|a| xtx[(a, a)].sqrt()).collect();
    if d.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return None;
    }
    let scaled = DMatrix::from_fn(k, k, |a, b| xtx[(a, b)] / (d[a] * d[b]));
    let inv_s = scaled.try_inverse()?;
    let inv = DMatrix::from_fn(k, k, |a, b| inv_s[(a, b)] / (d[a] * d[b]));
    let coef = &inv * &xty;
    let mut ssr = 0.0;
    let mut wssr = 0.0;
    for i in 0..n {
        let fit: f64 = (0..k).map(|a| coef[a] * columns[a][i]).sum();
        let r = y[i] - fit;
        ssr += r * r;
        wssr += r * r * weights.map_or(1.0, |w| w[i] * w[i]);
    }
    // Known errors: scaled up (never down) by the Birge ratio, so a model
    // that misses the points widens its own errors.
    let s2 = if weights.is_some() {
        (wssr / (n - k) as f64).max(1.0)
    } else {
        wssr / (n - k) as f64
    };
    let cov: Vec<Vec<f64>> = (0..k)
        .map(|a| (0..k).map(|b| inv[(a, b)] * s2).collect())
        .collect();
    if coef.iter().any(|c| !c.is_finite()) {
        return None;
    }
    Some(LsqFit {
        coef: coef.iter().copied().collect(),
        cov,
        rms_residual: (ssr / n as f64).sqrt(),
        n,
    })
}
