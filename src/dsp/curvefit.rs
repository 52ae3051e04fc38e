//! General nonlinear least squares, as `scipy.optimize.curve_fit` with its
//! default method (Levenberg–Marquardt, MINPACK's `lmdif`): minimise
//! Σ ((f(xᵢ, p) − yᵢ)/σᵢ)² from p0, the Jacobian by forward differences
//! (step √ε·|pⱼ|, √ε when pⱼ = 0, as `lmdif` with `epsfcn` 0).
//!
//! The iteration is the `levenberg-marquardt` crate's (a port of MINPACK's
//! `lmder` on nalgebra) at its own tolerances (30 ε for ftol, xtol and gtol,
//! tighter than SciPy's 1.49e-8, so the NIST StRD certified values are met
//! to more digits); its "no improvement possible" ends (the tolerances met at
//! machine precision) count as converged, as MINPACK's info 6–8 are the
//! user's tolerances being too small rather than a failure.
//!
//! The covariance is SciPy's: (JᵀJ)⁻¹ at the solution, times
//! Σ r² / (N − n) unless `absolute_sigma`. `nfev` counts evaluations of the
//! whole model vector (the Jacobian's columns included), as SciPy's
//! `infodict["nfev"]`, and `maxfev` (default 200·(n + 1), SciPy's) bounds it.
//! Each evaluation of the model at one x ticks the budget's meter.
//!
//! With `bounds` (SciPy switches to trust-region-reflective then) the same
//! solver runs as an active-set method reaching the same constrained
//! optimum: the free parameters are fitted with the model seeing them
//! clamped to their bounds; one that ends on a bound is fixed there and
//! the rest refitted; a fixed one whose gradient points back inside is
//! freed again; done when no bound is crossed and every fixed one's
//! gradient points outward (the Karush–Kuhn–Tucker conditions). Forward
//! differences step inward at an upper bound, as SciPy's
//! `approx_derivative` does, and the covariance is SciPy's, from the
//! Jacobian of all the parameters at the solution.

use super::DspError;
use crate::budget::{Budget, Meter};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use std::cell::RefCell;

/// What the fit is asked to do beyond the data.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CurveFitOptions {
    /// σ of each point (the residuals are divided by it).
    pub sigma: Option<Vec<f64>>,
    /// σ is absolute: the covariance is not scaled by the residuals.
    pub absolute_sigma: bool,
    /// The most model-vector evaluations (SciPy's default when `None`).
    pub maxfev: Option<usize>,
    /// Lower and upper bounds of each parameter (±∞ for none); `None` is
    /// unbounded.
    pub bounds: Option<(Vec<f64>, Vec<f64>)>,
}

/// The fitted parameters and their covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveFit {
    pub p: Vec<f64>,
    /// `None` when the Jacobian at the solution is singular or N ≤ n
    /// (SciPy returns a matrix of inf then, with a warning).
    pub cov: Option<Vec<Vec<f64>>>,
    /// √(mean (y − f(x, p))²), unweighted.
    pub residual_rms: f64,
    pub nfev: usize,
}

/// The model at one x: `Err` carries the caller's message (a script error).
pub type ModelError = String;

/// The model a fit calls: f(x, p), or the caller's error.
pub type ModelFn<'m> = dyn FnMut(f64, &[f64]) -> Result<f64, ModelError> + 'm;

struct State<'r, 'm> {
    model: &'r mut ModelFn<'m>,
    meter: Meter,
    nfev: usize,
    maxfev: usize,
    error: Option<DspError>,
    /// The residuals at the parameters they were computed for, which the
    /// Jacobian's forward differences start from.
    last: Option<(Vec<f64>, DVector<f64>)>,
}

/// The parameters the solver moves (`free`, indices into the whole
/// vector) and where the others are held (`base`); the model sees the free
/// ones clamped to their bounds.
struct Mapping<'a> {
    base: Vec<f64>,
    free: Vec<usize>,
    lo: &'a [f64],
    hi: &'a [f64],
}

impl Mapping<'_> {
    /// The whole parameter vector for the solver's `q`.
    fn full(&self, q: &[f64]) -> Vec<f64> {
        let mut p = self.base.clone();
        for (k, &j) in self.free.iter().enumerate() {
            p[j] = q[k].clamp(self.lo[j], self.hi[j]);
        }
        p
    }
}

struct Problem<'a, 'r, 'm> {
    x: &'a [f64],
    y: &'a [f64],
    sigma: Option<&'a [f64]>,
    map: Mapping<'a>,
    p: DVector<f64>,
    state: RefCell<State<'r, 'm>>,
}

impl Problem<'_, '_, '_> {
    /// The weighted residual vector at the solver's `q`, counted as one
    /// evaluation.
    fn eval(&self, q: &[f64], count: bool) -> Option<DVector<f64>> {
        let full = self.map.full(q);
        let p = full.as_slice();
        let mut st = self.state.borrow_mut();
        if st.error.is_some() {
            return None;
        }
        if count {
            if st.nfev >= st.maxfev {
                let maxfev = st.maxfev;
                st.error = Some(DspError::Argument(format!(
                    "optimal parameters not found: the number of calls to the model has \
                     reached maxfev = {maxfev} (raise maxfev, or start nearer the solution)"
                )));
                return None;
            }
            st.nfev += 1;
        }
        let mut r = DVector::<f64>::zeros(self.x.len());
        for (i, (&xi, &yi)) in self.x.iter().zip(self.y).enumerate() {
            if let Err(e) = st.meter.tick(64) {
                st.error = Some(e.into());
                return None;
            }
            match (st.model)(xi, p) {
                Ok(v) => {
                    let d = v - yi;
                    r[i] = self.sigma.map_or(d, |s| d / s[i]);
                }
                Err(message) => {
                    st.error = Some(DspError::Argument(message));
                    return None;
                }
            }
        }
        Some(r)
    }

    fn jacobian_at(&self, p: &[f64], count: bool) -> Option<DMatrix<f64>> {
        let base = {
            let st = self.state.borrow();
            match &st.last {
                Some((q, r)) if q.as_slice() == p => Some(r.clone()),
                _ => None,
            }
        };
        let base = match base {
            Some(r) => r,
            None => self.eval(p, count)?,
        };
        let eps = f64::EPSILON.sqrt();
        let mut j = DMatrix::<f64>::zeros(self.x.len(), p.len());
        let mut q = p.to_vec();
        for c in 0..p.len() {
            let h = if p[c] == 0.0 { eps } else { eps * p[c].abs() };
            // Inward at an upper bound (SciPy's two-point scheme).
            let h = if p[c] + h > self.map.hi[self.map.free[c]] {
                -h
            } else {
                h
            };
            q[c] = p[c] + h;
            let r = self.eval(&q, count)?;
            q[c] = p[c];
            let h = (p[c] + h) - p[c];
            for i in 0..self.x.len() {
                j[(i, c)] = (r[i] - base[i]) / h;
            }
        }
        Some(j)
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, '_, '_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, p: &DVector<f64>) {
        self.p.copy_from(p);
    }

    fn params(&self) -> DVector<f64> {
        self.p.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let p: Vec<f64> = self.p.iter().copied().collect();
        let r = self.eval(&p, true)?;
        self.state.borrow_mut().last = Some((p, r.clone()));
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let p: Vec<f64> = self.p.iter().copied().collect();
        self.jacobian_at(&p, true)
    }
}

/// Fits `model(x, p)` to (x, y) from `p0`.
pub fn curvefit_within(
    model: &mut ModelFn<'_>,
    x: &[f64],
    y: &[f64],
    p0: &[f64],
    options: &CurveFitOptions,
    budget: &Budget,
) -> Result<CurveFit, DspError> {
    let (m, n) = (y.len(), p0.len());
    if n == 0 {
        return Err(DspError::Argument(
            "p0 is empty: give a starting value for each parameter".into(),
        ));
    }
    if x.len() != m {
        return Err(DspError::Argument(format!(
            "{} x values for {m} y values",
            x.len()
        )));
    }
    if m < n {
        return Err(DspError::Argument(format!(
            "{n} parameters cannot be fitted to {m} points: give at least as many points as \
             parameters (as scipy's lm)"
        )));
    }
    if let Some(i) = p0.iter().position(|v| !v.is_finite()) {
        return Err(DspError::Argument(format!(
            "p0[{i}] is {}: starting values must be finite",
            p0[i]
        )));
    }
    if let Some(s) = &options.sigma {
        if s.len() != m {
            return Err(DspError::Argument(format!(
                "{} σ values for {m} points",
                s.len()
            )));
        }
    }
    let maxfev = options.maxfev.unwrap_or(200 * (n + 1));
    if maxfev == 0 {
        return Err(DspError::Argument(
            "maxfev is 0: allow at least one evaluation".into(),
        ));
    }
    let (lo, hi) = match &options.bounds {
        Some((lo, hi)) => {
            check_bounds(lo, hi, p0)?;
            (lo.clone(), hi.clone())
        }
        None => (vec![f64::NEG_INFINITY; n], vec![f64::INFINITY; n]),
    };
    // The Jacobian (m × n), the QR work of the solver (about as much again)
    // and a few residual vectors.
    budget.check_items::<f64>(
        "the fit's Jacobian",
        (m as u64).saturating_mul(2 * n as u64 + 6),
    )?;
    let sigma = options.sigma.as_deref();
    let mut nfev = 0;
    let mut p = p0.to_vec();
    if options.bounds.is_none() {
        p = solve(
            model,
            x,
            y,
            sigma,
            Mapping {
                base: p,
                free: (0..n).collect(),
                lo: &lo,
                hi: &hi,
            },
            &mut nfev,
            maxfev,
            budget,
        )?;
    } else {
        let mut fixed = vec![false; n];
        // Each round fixes or frees at least one parameter; the rounds are
        // bounded so a fit that cycles between two sets ends.
        for _round in 0..=4 * n + 4 {
            let free: Vec<usize> = (0..n).filter(|&j| !fixed[j]).collect();
            if !free.is_empty() {
                p = solve(
                    &mut *model,
                    x,
                    y,
                    sigma,
                    Mapping {
                        base: p,
                        free: free.clone(),
                        lo: &lo,
                        hi: &hi,
                    },
                    &mut nfev,
                    maxfev,
                    budget,
                )?;
            }
            let mut crossed = false;
            for &j in &free {
                if p[j] <= lo[j] || p[j] >= hi[j] {
                    p[j] = p[j].clamp(lo[j], hi[j]);
                    fixed[j] = true;
                    crossed = true;
                }
            }
            if crossed {
                continue;
            }
            // The gradient Jᵀr of the held ones: one that points inside
            // (the cost falls going in) is freed.
            let (r, j) = at_solution(&mut *model, x, y, sigma, &p, &lo, &hi, budget)?;
            let mut freed = false;
            for k in 0..n {
                if !fixed[k] {
                    continue;
                }
                let g: f64 = (0..m).map(|i| j[(i, k)] * r[i]).sum();
                if (p[k] == lo[k] && g < 0.0) || (p[k] == hi[k] && g > 0.0) {
                    fixed[k] = false;
                    freed = true;
                }
            }
            if !freed {
                break;
            }
        }
    }
    if let Some(i) = p.iter().position(|v| !v.is_finite()) {
        return Err(DspError::Argument(format!(
            "the fit diverged: p[{i}] would be {}",
            p[i]
        )));
    }
    // The residuals and the Jacobian at the solution, not counted in nfev
    // (SciPy's covariance comes from the fit's last Jacobian).
    let (r, j) = at_solution(model, x, y, sigma, &p, &lo, &hi, budget)?;
    if let Some(i) = r.iter().position(|v| !v.is_finite()) {
        return Err(DspError::Argument(format!(
            "the model is not finite at the solution (point {})",
            i + 1
        )));
    }
    let cost: f64 = r.iter().map(|v| v * v).sum();
    let rms = {
        let s: f64 = r
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let d = options.sigma.as_ref().map_or(*v, |s| v * s[i]);
                d * d
            })
            .sum();
        (s / m as f64).sqrt()
    };
    if !(rms.is_finite() && cost.is_finite()) {
        return Err(DspError::Argument(
            "the residuals overflow at the solution (values too large to square)".into(),
        ));
    }
    let cov = covariance(&j, cost, m, n, options.absolute_sigma);
    Ok(CurveFit {
        p,
        cov,
        residual_rms: rms,
        nfev,
    })
}

/// SciPy's checks of `bounds`: one pair per parameter, each lower below
/// its upper, p0 inside.
fn check_bounds(lo: &[f64], hi: &[f64], p0: &[f64]) -> Result<(), DspError> {
    let n = p0.len();
    if lo.len() != n || hi.len() != n {
        return Err(DspError::Argument(format!(
            "bounds hold {} lower and {} upper values for {n} parameters",
            lo.len(),
            hi.len()
        )));
    }
    for j in 0..n {
        if lo[j].is_nan() || hi[j].is_nan() || lo[j] >= hi[j] {
            return Err(DspError::Argument(format!(
                "the bounds of p[{j}] are {} … {}: each lower bound must be below its upper",
                super::num(lo[j]),
                super::num(hi[j])
            )));
        }
        if !(lo[j] <= p0[j] && p0[j] <= hi[j]) {
            return Err(DspError::Argument(format!(
                "p0[{j}] = {} lies outside its bounds {} … {} (p0 must be feasible)",
                super::num(p0[j]),
                super::num(lo[j]),
                super::num(hi[j])
            )));
        }
    }
    Ok(())
}

/// One Levenberg–Marquardt solve of the free parameters of `map`, adding
/// its evaluations to `nfev` (the whole fit's count, `maxfev` its limit);
/// the whole parameter vector at its end.
#[allow(clippy::too_many_arguments)]
fn solve(
    model: &mut ModelFn<'_>,
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    map: Mapping<'_>,
    nfev: &mut usize,
    maxfev: usize,
    budget: &Budget,
) -> Result<Vec<f64>, DspError> {
    let q0: Vec<f64> = map.free.iter().map(|&j| map.base[j]).collect();
    let problem = Problem {
        x,
        y,
        sigma,
        map,
        p: DVector::from_column_slice(&q0),
        state: RefCell::new(State {
            model,
            meter: budget.meter(),
            nfev: *nfev,
            maxfev,
            error: None,
            last: None,
        }),
    };
    let solver = LevenbergMarquardt::new().with_patience(maxfev + 1);
    let (problem, report) = solver.minimize(problem);
    if let Some(e) = problem.state.borrow_mut().error.take() {
        return Err(e);
    }
    match report.termination {
        TerminationReason::ResidualsZero
        | TerminationReason::Orthogonal
        | TerminationReason::Converged { .. }
        | TerminationReason::NoImprovementPossible(_) => {}
        TerminationReason::LostPatience => {
            return Err(DspError::Argument(format!(
                "optimal parameters not found: the number of calls to the model has reached \
                 maxfev = {maxfev}"
            )))
        }
        TerminationReason::Numerical(what) => {
            return Err(DspError::Argument(format!(
                "the fit broke down: {what} is not finite (the model overflows, or returns NaN, \
                 at p0 or along the way; start nearer the solution)"
            )))
        }
        other => {
            return Err(DspError::Argument(format!("the fit stopped: {other:?}")));
        }
    }
    *nfev = problem.state.borrow().nfev;
    let q: Vec<f64> = problem.p.iter().copied().collect();
    if let Some(i) = q.iter().position(|v| !v.is_finite()) {
        return Err(DspError::Argument(format!(
            "the fit diverged: p[{}] would be {}",
            problem.map.free[i], q[i]
        )));
    }
    Ok(problem.map.full(&q))
}

/// The error a model left in `problem`, or a general one.
fn failed(problem: &Problem<'_, '_, '_>) -> DspError {
    problem
        .state
        .borrow_mut()
        .error
        .take()
        .unwrap_or_else(|| DspError::Argument("the model failed at the solution".into()))
}

/// The weighted residuals and the Jacobian of every parameter at `p`
/// (not counted in nfev).
#[allow(clippy::too_many_arguments)]
fn at_solution(
    model: &mut ModelFn<'_>,
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    p: &[f64],
    lo: &[f64],
    hi: &[f64],
    budget: &Budget,
) -> Result<(DVector<f64>, DMatrix<f64>), DspError> {
    let problem = Problem {
        x,
        y,
        sigma,
        map: Mapping {
            base: p.to_vec(),
            free: (0..p.len()).collect(),
            lo,
            hi,
        },
        p: DVector::from_column_slice(p),
        state: RefCell::new(State {
            model,
            meter: budget.meter(),
            nfev: 0,
            maxfev: usize::MAX,
            error: None,
            last: None,
        }),
    };
    let r = problem.eval(p, false).ok_or_else(|| failed(&problem))?;
    problem.state.borrow_mut().last = Some((p.to_vec(), r.clone()));
    let j = problem
        .jacobian_at(p, false)
        .ok_or_else(|| failed(&problem))?;
    Ok((r, j))
}

/// (JᵀJ)⁻¹ by the SVD of J (so a rank-deficient J is seen, not inverted),
/// scaled by cost / (m − n) unless σ is absolute.
fn covariance(
    j: &DMatrix<f64>,
    cost: f64,
    m: usize,
    n: usize,
    absolute: bool,
) -> Option<Vec<Vec<f64>>> {
    if !absolute && m <= n {
        return None;
    }
    let svd = j.clone().svd(false, true);
    let s = &svd.singular_values;
    let smax = s.max();
    if smax.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || s.min() <= smax * f64::EPSILON * m.max(n) as f64
    {
        return None;
    }
    let v_t = svd.v_t?;
    let fac = if absolute { 1.0 } else { cost / (m - n) as f64 };
    let cov: Vec<Vec<f64>> = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    (0..n)
                        .map(|k| v_t[(k, a)] * v_t[(k, b)] / (s[k] * s[k]))
                        .sum::<f64>()
                        * fac
                })
                .collect()
        })
        .collect();
    cov.iter().flatten().all(|v| v.is_finite()).then_some(cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exponential_decay_is_recovered_with_its_linear_covariance() {
        // y = 3 e^(−0.5 x) exactly: p = (3, 0.5), residuals 0, so the scaled
        // covariance is 0; absolute σ = 1 gives (JᵀJ)⁻¹, positive.
        let x: Vec<f64> = (0..30).map(|i| i as f64 * 0.2).collect();
        let y: Vec<f64> = x.iter().map(|x| 3.0 * (-0.5 * x).exp()).collect();
        let mut model = |x: f64, p: &[f64]| Ok(p[0] * (-p[1] * x).exp());
        let fit = curvefit_within(
            &mut model,
            &x,
            &y,
            &[1.0, 1.0],
            &CurveFitOptions::default(),
            &Budget::unlimited(),
        )
        .unwrap();
        assert!(
            (fit.p[0] - 3.0).abs() < 1e-10 && (fit.p[1] - 0.5).abs() < 1e-10,
            "{fit:?}"
        );
        assert!(fit.residual_rms < 1e-10 && fit.nfev > 3);
        let opts = CurveFitOptions {
            absolute_sigma: true,
            ..Default::default()
        };
        let fit =
            curvefit_within(&mut model, &x, &y, &[1.0, 1.0], &opts, &Budget::unlimited()).unwrap();
        let c = fit.cov.unwrap();
        assert!(c[0][0] > 0.0 && c[1][1] > 0.0 && (c[0][1] - c[1][0]).abs() < 1e-12);
    }

    #[test]
    fn maxfev_and_model_errors_end_the_fit_with_their_message() {
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 2.7, 7.4, 20.1];
        let mut model = |x: f64, p: &[f64]| Ok(p[0] * (p[1] * x).exp());
        let opts = CurveFitOptions {
            maxfev: Some(2),
            ..Default::default()
        };
        let e = curvefit_within(&mut model, &x, &y, &[0.1, 0.1], &opts, &Budget::unlimited())
            .unwrap_err()
            .to_string();
        assert!(e.contains("maxfev = 2"), "{e}");
        let mut bad = |_x: f64, _p: &[f64]| Err("the model said no".to_string());
        let e = curvefit_within(
            &mut bad,
            &x,
            &y,
            &[1.0],
            &CurveFitOptions::default(),
            &Budget::unlimited(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("the model said no"), "{e}");
    }
}
