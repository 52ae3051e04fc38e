//! The fits and frequency-stability commands' entries of the command table
//! (issue 23), each with its registration beside it: `sinefit`, `polyfit`,
//! `regress` with standard errors, `curvefit` (as
//! `scipy.optimize.curve_fit`), and the allantools family `adev` … `mtie`
//! with `allan` (= `oadev` on a fixed grid). Thin bindings over the
//! `Workspace` methods of `src/frames/fits.rs`; option maps take the peers'
//! keyword names and refuse any other key.

use super::args::{self, fail, RhaiResult};
use super::command::{frame_err, Command, Group};
use super::Shared;
use crate::dsp::allan::{DataType, Estimator, Taus};
use crate::dsp::curvefit::CurveFitOptions;
use crate::dsp::polyfit::CovMode;
use crate::frames::DeviationRequest;
use rhai::{Array, Dynamic, Engine, EvalAltResult, FnPtr, Map, NativeCallContext};
use std::rc::Rc;

/// An error for a key the command does not take, listing those it does.
fn unknown_key<T>(command: &str, key: &str, keys: &str) -> RhaiResult<T> {
    fail(format!(
        "{command}: unknown option `{key}` (the options are {keys})"
    ))
}

fn boolean(command: &str, what: &str, value: &Dynamic) -> RhaiResult<bool> {
    value.as_bool().or_else(|_| {
        fail(format!(
            "{command}: {what} must be true or false, found {}",
            value.type_name()
        ))
    })
}

fn numbers(command: &str, what: &str, value: &Dynamic) -> RhaiResult<Vec<f64>> {
    let Some(array) = value.clone().try_cast::<Array>() else {
        return fail(format!(
            "{command}: {what} must be an array of numbers such as [1.0, 0.5], found {}",
            value.type_name()
        ));
    };
    array
        .iter()
        .enumerate()
        .map(|(i, v)| args::number(command, &format!("{what}[{i}]"), v))
        .collect()
}

fn matrix(rows: &[Vec<f64>]) -> Dynamic {
    let rows: Array = rows
        .iter()
        .map(|r| Dynamic::from_array(r.iter().map(|&v| Dynamic::from_float(v)).collect()))
        .collect();
    Dynamic::from_array(rows)
}

pub(super) const SINEFIT: Command = Command {
    name: "sinefit",
    signature: "sinefit(S, f_hz[, #{f0}]) -> #{amplitude, phase_deg, offset, residual_rms, f_hz, …_se}",
    group: Group::Signal,
    summary: "least-squares offset + amplitude·sin(2π f x + phase) with standard errors; f_hz = 0 fits the frequency",
    rules: "x from S's axis, so the phase is at x = 0. With f_hz = 0 the frequency is fitted \
            too: from the Hann spectrum's peak, or from `f0` (Hz) when given, refined to the \
            least residual within one bin; `f_hz` returns the frequency used. The `_se` keys \
            are standard errors from the fit's covariance s²(JᵀJ)⁻¹, s² = Σ residual²/(N − k) \
            with k = 3 parameters (4 with the frequency, which adds `f_hz_se`), as \
            scipy.optimize.curve_fit reports for the same model; `phase_deg_se` is in degrees. \
            They are `amplitude_se`, `phase_deg_se`, `offset_se` (and `f_hz_se`), left out \
            when undefined (an amplitude of 0). Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        let run = move |a: &Dynamic, f: &Dynamic, f0: Option<f64>| -> RhaiResult<Map> {
            let a = args::frame("sinefit", "the frame", a)?;
            let f = args::number("sinefit", "the frequency (Hz)", f)?;
            let (fit, f, se) = s.ws.borrow().sinefit_errors(a, f, f0).map_err(frame_err)?;
            let mut m = Map::new();
            m.insert("amplitude".into(), fit.amplitude.into());
            m.insert("phase_deg".into(), fit.phase_rad.to_degrees().into());
            m.insert("offset".into(), fit.offset.into());
            m.insert("residual_rms".into(), fit.rms_residual.into());
            m.insert("f_hz".into(), f.into());
            if let Some(se) = se {
                m.insert("amplitude_se".into(), se.amplitude.into());
                m.insert("phase_deg_se".into(), se.phase_rad.to_degrees().into());
                m.insert("offset_se".into(), se.offset.into());
                if let Some(fse) = se.f_hz {
                    m.insert("f_hz_se".into(), fse.into());
                }
            }
            Ok(m)
        };
        let run = Rc::new(run);
        let r = run.clone();
        engine.register_fn("sinefit", move |a: Dynamic, f: Dynamic| -> RhaiResult<Map> {
            r(&a, &f, None)
        });
        engine.register_fn(
            "sinefit",
            move |a: Dynamic, f: Dynamic, opts: Map| -> RhaiResult<Map> {
                let mut f0 = None;
                for (key, value) in &opts {
                    match key.as_str() {
                        "f0" => f0 = Some(args::number("sinefit", "f0", value)?),
                        other => return unknown_key("sinefit", other, "f0"),
                    }
                }
                run(&a, &f, f0)
            },
        );
    },
};

pub(super) const POLYFIT: Command = Command {
    name: "polyfit",
    signature: "polyfit(S, degree[, #{x: Fx, w: Fw, cov: true | \"unscaled\"}]) -> array | #{p, cov}",
    group: Group::Signal,
    summary: "least-squares polynomial, coefficients highest power first (as numpy.polyfit); with options also weights and covariance",
    rules: "Degree 0 to 12, fewer than the points. x is S's axis, or frame `x` (one value per \
            point); `w` a frame of weights multiplying each residual (NumPy's w, 1/σ). \
            Without options it returns the coefficients; with a map it returns #{p} and, when \
            `cov` is true, `cov` (an array of rows, highest power first) scaled by \
            Σ(w·residual)²/(N − degree − 1) as numpy.polyfit(cov=True), or unscaled for \
            cov: \"unscaled\". Solved by QR on x scaled to [−1, 1], so a time axis far from 0 \
            stays accurate. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn("polyfit", move |a: Dynamic, n: Dynamic| -> RhaiResult<Array> {
            let a = args::frame("polyfit", "the frame", &a)?;
            let n = args::integer("polyfit", "the degree", &n)?;
            let c = s.ws.borrow().polyfit(a, n).map_err(frame_err)?;
            Ok(c.into_iter().map(Dynamic::from_float).collect())
        });
        let s = shared.clone();
        engine.register_fn(
            "polyfit",
            move |a: Dynamic, n: Dynamic, opts: Map| -> RhaiResult<Map> {
                const C: &str = "polyfit";
                let a = args::frame(C, "the frame", &a)?;
                let n = args::integer(C, "the degree", &n)?;
                let (mut x, mut w, mut cov) = (None, None, CovMode::None);
                for (key, value) in &opts {
                    match key.as_str() {
                        "x" => x = Some(args::frame(C, "the x frame", value)?),
                        "w" => w = Some(args::frame(C, "the weight frame", value)?),
                        "cov" => {
                            cov = if value.is_string() {
                                match value.clone().into_string().expect("checked").as_str() {
                                    "unscaled" => CovMode::Unscaled,
                                    other => {
                                        return fail(format!(
                                            "{C}: cov must be true, false or \"unscaled\", found \
                                             \"{other}\""
                                        ))
                                    }
                                }
                            } else if boolean(C, "cov", value)? {
                                CovMode::Scaled
                            } else {
                                CovMode::None
                            }
                        }
                        other => return unknown_key(C, other, "x, w, cov"),
                    }
                }
                let fit = s.ws.borrow().polyfit_with(a, n, x, w, cov).map_err(frame_err)?;
                let mut m = Map::new();
                m.insert(
                    "p".into(),
                    Dynamic::from_array(fit.p.iter().map(|&v| Dynamic::from_float(v)).collect()),
                );
                if let Some(c) = &fit.cov {
                    m.insert("cov".into(), matrix(c));
                }
                Ok(m)
            },
        );
    },
};

pub(super) const REGRESS: Command = Command {
    name: "regress",
    signature: "regress(X, Y) -> #{slope, intercept, r, n, stderr, intercept_stderr}",
    group: Group::Statistics,
    summary: "least-squares line Y = slope·X + intercept over the range, for calibration",
    rules: "`r` is the correlation coefficient; `stderr` and `intercept_stderr` are the \
            standard errors of the slope and the intercept, as scipy.stats.linregress \
            (residual variance over n − 2; both 0 for two points). A constant X is an error.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "regress",
            move |x: Dynamic, y: Dynamic| -> RhaiResult<Map> {
                let x = args::frame("regress", "the X frame", &x)?;
                let y = args::frame("regress", "the Y frame", &y)?;
                let r = s.ws.borrow().regress(x, y).map_err(frame_err)?;
                let mut m = Map::new();
                m.insert("slope".into(), r.slope.into());
                m.insert("intercept".into(), r.intercept.into());
                m.insert("r".into(), r.r.into());
                m.insert("n".into(), (r.n as i64).into());
                m.insert("stderr".into(), r.stderr.into());
                m.insert("intercept_stderr".into(), r.intercept_stderr.into());
                Ok(m)
            },
        );
    },
};

pub(super) const ALLAN: Command = Command {
    name: "allan",
    signature: "allan(S, Dadev, Dtau) -> count",
    group: Group::Signal,
    summary: "overlapping Allan deviation (IEEE Std 952) of S into Dadev, its τ (s) into Dtau",
    rules: "S is a rate (frequency) signal. τ = m·xstep(S) for m = 1, 2, 4, … up to a tenth of \
            the record; returns how many. The same numbers as `oadev(S, Dadev, Dtau, \
            #{data_type: \"freq\"})` on that grid. White noise of density N falls as N/√τ, a \
            rate random walk K rises as K·√(τ/3). Draw with `series_xy(fig, Dtau, Dadev, …)`, \
            `logx`, `logy`. Whole frames.",
    register: |engine, shared| {
        let s = shared.clone();
        engine.register_fn(
            "allan",
            move |a: Dynamic, d: Dynamic, t: Dynamic| -> RhaiResult<i64> {
                let a = args::frame("allan", "the source frame", &a)?;
                let d = args::frame("allan", "the deviation frame", &d)?;
                let t = args::frame("allan", "the τ frame", &t)?;
                Ok(s.ws.borrow_mut().allan(a, d, t).map_err(frame_err)? as i64)
            },
        );
    },
};

/// The options the family shares, for messages.
const DEV_OPTIONS: &str = "data_type, rate, taus, err";

fn deviation_request(
    command: &'static str,
    s: &Dynamic,
    d: &Dynamic,
    t: &Dynamic,
    opts: &Map,
) -> RhaiResult<DeviationRequest> {
    let mut req = DeviationRequest {
        src: args::frame(command, "the source frame", s)?,
        ddev: args::frame(command, "the deviation frame", d)?,
        dtau: args::frame(command, "the τ frame", t)?,
        derr: None,
        data_type: DataType::Phase,
        rate: None,
        taus: Taus::Octave,
    };
    for (key, value) in opts {
        match key.as_str() {
            "data_type" => {
                req.data_type = match args::text(command, "data_type", value)?.as_str() {
                    "phase" => DataType::Phase,
                    "freq" => DataType::Freq,
                    other => {
                        return fail(format!(
                            "{command}: data_type must be \"phase\" or \"freq\", found \"{other}\""
                        ))
                    }
                }
            }
            "rate" => req.rate = Some(args::number(command, "the rate (Hz)", value)?),
            "err" => req.derr = Some(args::frame(command, "the error frame", value)?),
            "taus" => {
                req.taus = if value.is_string() {
                    match value.clone().into_string().expect("checked").as_str() {
                        "octave" => Taus::Octave,
                        "decade" => Taus::Decade,
                        "all" => Taus::All,
                        other => {
                            return fail(format!(
                                "{command}: taus must be \"octave\", \"decade\", \"all\" or an \
                                 array of τ in seconds, found \"{other}\""
                            ))
                        }
                    }
                } else {
                    let list = numbers(command, "taus", value)?;
                    if list.is_empty() {
                        Taus::Octave // allantools: an empty list means the octave grid
                    } else {
                        Taus::List(list)
                    }
                }
            }
            other => return unknown_key(command, other, DEV_OPTIONS),
        }
    }
    Ok(req)
}

fn register_deviation(engine: &mut Engine, shared: &Rc<Shared>, est: Estimator) {
    let command = est.name();
    let s = shared.clone();
    engine.register_fn(
        command,
        move |a: Dynamic, d: Dynamic, t: Dynamic| -> RhaiResult<i64> {
            let req = deviation_request(command, &a, &d, &t, &Map::new())?;
            Ok(s.ws.borrow_mut().deviation(est, &req).map_err(frame_err)? as i64)
        },
    );
    let s = shared.clone();
    engine.register_fn(
        command,
        move |a: Dynamic, d: Dynamic, t: Dynamic, opts: Map| -> RhaiResult<i64> {
            let req = deviation_request(command, &a, &d, &t, &opts)?;
            Ok(s.ws.borrow_mut().deviation(est, &req).map_err(frame_err)? as i64)
        },
    );
}

/// The rules every member of the family shares.
macro_rules! deviation_command {
    ($const:ident, $est:expr, $name:literal, $summary:literal, $rules:literal) => {
        pub(super) const $const: Command = Command {
            name: $name,
            signature: concat!(
                $name,
                "(S, Ddev, Dtau[, #{data_type, rate, taus, err: Ferr}]) -> count"
            ),
            group: Group::Signal,
            summary: $summary,
            rules: concat!(
                $rules,
                " As allantools.",
                $name,
                " (2024.6): S is phase (s) unless data_type is \"freq\" (fractional frequency, \
                 turned into phase as allantools' frequency2phase, N + 1 points); rate (Hz) \
                 defaults to 1/xstep(S). taus: \"octave\" (τ0·2^k up to the record, the \
                 default), \"decade\" (τ0·1, 2, 4 × 10^k), \"all\" (every m), or an array of τ \
                 (s), each rounded to m = round(τ·rate) half to even, duplicates dropped, sorted; \
                 m must lie in 1 … len(phase) − 1 and leave at least two terms (fewer are \
                 dropped, as allantools' remove_small_ns; none left is an error). Dtau gets the \
                 τ kept (m/rate), Ddev the deviations, `err` a frame for allantools' error bars \
                 (deviation/√terms). Returns how many τ. Whole frames."
            ),
            register: |engine, shared| register_deviation(engine, shared, $est),
        };
    };
}

deviation_command!(
    ADEV,
    Estimator::Adev,
    "adev",
    "Allan deviation (non-overlapping), NIST SP 1065 eq. 7",
    "σ² = Σ (x[i+2m] − 2x[i+m] + x[i])² / (2 n τ²) over i = 0, m, 2m, …."
);
deviation_command!(
    OADEV,
    Estimator::Oadev,
    "oadev",
    "overlapping Allan deviation, NIST SP 1065 eq. 11",
    "σ² = Σ (x[i+2m] − 2x[i+m] + x[i])² / (2 n τ²) over every i, n = N − 2m."
);
deviation_command!(
    MDEV,
    Estimator::Mdev,
    "mdev",
    "modified Allan deviation, NIST SP 1065 eq. 14",
    "σ² = Σ_j (Σ_{i=j}^{j+m−1} x[i+2m] − 2x[i+m] + x[i])² / (2 m² τ² n), n = N − 3m + 1."
);
deviation_command!(
    TDEV,
    Estimator::Tdev,
    "tdev",
    "time deviation τ·MDEV/√3 (s), NIST SP 1065 eq. 15",
    "TDEV = τ · MDEV(τ) / √3, its error TDEV/√n with MDEV's n."
);
deviation_command!(
    HDEV,
    Estimator::Hdev,
    "hdev",
    "Hadamard deviation (non-overlapping), NIST SP 1065 eq. 17",
    "σ² = Σ (x[i+3m] − 3x[i+2m] + 3x[i+m] − x[i])² / (6 n τ²) over i = 0, m, 2m, …."
);
deviation_command!(
    OHDEV,
    Estimator::Ohdev,
    "ohdev",
    "overlapping Hadamard deviation, NIST SP 1065 eq. 18",
    "σ² = Σ (x[i+3m] − 3x[i+2m] + 3x[i+m] − x[i])² / (6 n τ²) over every i, n = N − 3m."
);
deviation_command!(
    TOTDEV,
    Estimator::Totdev,
    "totdev",
    "total deviation (doubly reflected phase), NIST SP 1065 eq. 25",
    "The phase is reflected about both ends (2x[0] − x[k] before, 2x[N−1] − x[N−1−k] after) \
     and σ² = Σ_{i=1}^{N−2} (x*[i−m] − 2x[i] + x*[i+m])² / (2 τ² (N − 2)); n = N − 2."
);
deviation_command!(
    MTIE,
    Estimator::Mtie,
    "mtie",
    "maximum time interval error: the largest peak-to-peak phase in any window of τ",
    "MTIE(τ) = max over windows of m + 1 points of (max x − min x); n = N − m."
);

pub(super) const CURVEFIT: Command = Command {
    name: "curvefit",
    signature: "curvefit(|x, p| model, S, p0[, #{sigma, absolute_sigma, bounds, maxfev, x}]) -> #{p, cov, …}",
    group: Group::Signal,
    summary: "nonlinear least squares of a model closure to S, as scipy.optimize.curve_fit (Levenberg–Marquardt)",
    rules: "The model is a closure called with x (S's axis, a float) and p (an array of the \
            parameters) that returns a float, e.g. `|x, p| p[0] * exp(-p[1] * x)`; p0 the \
            starting values; `x: Fx` takes x from frame Fx instead (irregular x, one per \
            point). Minimises Σ ((model − S)/σ)², σ from frame `sigma` (one positive \
            value per point) or 1, by Levenberg–Marquardt (MINPACK's, Jacobian by forward \
            differences as scipy's default lm). `cov` is (JᵀJ)⁻¹ at the solution, scaled by \
            Σ r²/(N − len(p)) unless absolute_sigma is true; it is left out when the Jacobian \
            is singular or N = len(p) (scipy gives inf there). `residual_rms` is √mean((S − \
            model)²); `nfev` the model-vector evaluations (one model call per point each), at \
            most `maxfev` (default 200·(len(p) + 1), scipy's), else an error. `bounds: [lower, \
            upper]`, each a number for every parameter or an array of one per parameter (±inf \
            for none; p0 must lie inside): scipy switches to trust-region-reflective there; \
            curvefit reaches the same constrained optimum by an active-set use of the same \
            solver (a parameter that ends on a bound is held there and the others refitted, \
            freed again if its gradient points inside), and `cov` is scipy's, from the \
            Jacobian of every parameter at the solution. Model calls count against --timeout \
            and --max-operations.",
    register: |engine, shared| {
        let s = shared.clone();
        let run = move |ctx: &NativeCallContext,
                        f: &FnPtr,
                        a: &Dynamic,
                        p0: &Dynamic,
                        opts: &Map|
              -> RhaiResult<Map> {
            const C: &str = "curvefit";
            let a = args::frame(C, "the frame", a)?;
            let p0 = numbers(C, "p0", p0)?;
            let mut options = CurveFitOptions::default();
            let (mut sigma, mut xf) = (None, None);
            for (key, value) in opts {
                match key.as_str() {
                    "x" => xf = Some(args::frame(C, "the x frame", value)?),
                    "sigma" => sigma = Some(args::frame(C, "the sigma frame", value)?),
                    "absolute_sigma" => options.absolute_sigma = boolean(C, "absolute_sigma", value)?,
                    "maxfev" => {
                        let n = args::integer(C, "maxfev", value)?;
                        if n < 1 {
                            return fail(format!("{C}: maxfev must be at least 1, found {n}"));
                        }
                        options.maxfev = Some(n as usize);
                    }
                    "bounds" => options.bounds = parse_bounds(value, p0.len())?,
                    other => {
                        return unknown_key(C, other, "sigma, absolute_sigma, bounds, maxfev, x")
                    }
                }
            }
            // The data are copied out so the model may itself read frames.
            let (x, y, sig) = s.ws.borrow().curvefit_data(a, xf, sigma).map_err(frame_err)?;
            options.sigma = sig;
            let budget = s.budget();
            let mut model = |xv: f64, p: &[f64]| -> Result<f64, String> {
                let parr: Array = p.iter().map(|&v| Dynamic::from_float(v)).collect();
                match f.call_within_context::<Dynamic>(ctx, (xv, parr)) {
                    Ok(v) => {
                        if let Ok(i) = v.as_int() {
                            Ok(i as f64)
                        } else if let Ok(v) = v.as_float() {
                            Ok(v)
                        } else {
                            Err(format!(
                                "{C}: the model returned {} at x = {xv}: it must return a number",
                                v.type_name()
                            ))
                        }
                    }
                    Err(e) => {
                        let message = match &*e {
                            EvalAltResult::ErrorTerminated(token, _) => format!("{C}: {token}"),
                            EvalAltResult::ErrorTooManyOperations(_) => format!(
                                "{C}: the model calls exceeded the operation limit \
                                 (--max-operations)"
                            ),
                            other => format!("{C}: the model failed at x = {xv}: {other}"),
                        };
                        Err(message)
                    }
                }
            };
            let fit = crate::dsp::curvefit::curvefit_within(&mut model, &x, &y, &p0, &options, &budget);
            let fit = match fit {
                Ok(fit) => fit,
                Err(crate::dsp::DspError::Argument(m)) if m.starts_with("curvefit: ") => {
                    return fail(m);
                }
                Err(e) => {
                    let m = match e {
                        crate::dsp::DspError::Argument(m) | crate::dsp::DspError::Design(m) => m,
                        crate::dsp::DspError::Budget(b) => b.to_string(),
                    };
                    return fail(format!("{C}: {m}"));
                }
            };
            for (i, v) in fit.p.iter().enumerate() {
                if !v.is_finite() {
                    return fail(format!("{C}: p[{i}] would be {v}: the fit diverged"));
                }
            }
            let mut m = Map::new();
            m.insert(
                "p".into(),
                Dynamic::from_array(fit.p.iter().map(|&v| Dynamic::from_float(v)).collect()),
            );
            match &fit.cov {
                Some(c) => {
                    m.insert("cov".into(), matrix(c));
                }
                None => eprintln!(
                    "note: curvefit: the covariance of the parameters could not be estimated \
                     (a singular Jacobian at the solution, or no more points than parameters)"
                ),
            }
            if !fit.residual_rms.is_finite() {
                return fail(format!("{C}: the residual rms overflowed"));
            }
            m.insert("residual_rms".into(), fit.residual_rms.into());
            m.insert("nfev".into(), (fit.nfev as i64).into());
            Ok(m)
        };
        let run = Rc::new(run);
        let r = run.clone();
        // Dynamic arguments, so a call with the wrong types gets curvefit's
        // own message rather than Rhai's "cannot take".
        fn model_of(f: &Dynamic) -> RhaiResult<FnPtr> {
            f.clone().try_cast::<FnPtr>().map_or_else(
                || {
                    fail(format!(
                        "curvefit: the model must be a closure such as |x, p| p[0] * x, found {}",
                        f.type_name()
                    ))
                },
                Ok,
            )
        }
        engine.register_fn(
            "curvefit",
            move |ctx: NativeCallContext, f: Dynamic, a: Dynamic, p0: Dynamic| -> RhaiResult<Map> {
                r(&ctx, &model_of(&f)?, &a, &p0, &Map::new())
            },
        );
        engine.register_fn(
            "curvefit",
            move |ctx: NativeCallContext,
                  f: Dynamic,
                  a: Dynamic,
                  p0: Dynamic,
                  opts: Dynamic|
                  -> RhaiResult<Map> {
                let Some(opts) = opts.clone().try_cast::<Map>() else {
                    return fail(format!(
                        "curvefit: the options must be a map such as #{{maxfev: 1000}}, found {}",
                        opts.type_name()
                    ));
                };
                run(&ctx, &model_of(&f)?, &a, &p0, &opts)
            },
        );
    },
};

/// `bounds`: scipy's (lower, upper) pair, each a number for every
/// parameter or one per parameter; `None` when they bound nothing (all
/// infinite: scipy fits by Levenberg–Marquardt then too).
fn parse_bounds(value: &Dynamic, n: usize) -> RhaiResult<Option<(Vec<f64>, Vec<f64>)>> {
    const C: &str = "curvefit";
    let Some(pair) = value.clone().try_cast::<Array>() else {
        return fail(format!(
            "{C}: bounds must be [lower, upper], found {}",
            value.type_name()
        ));
    };
    if pair.len() != 2 {
        return fail(format!(
            "{C}: bounds must be [lower, upper], found {} items",
            pair.len()
        ));
    }
    let mut sides = Vec::with_capacity(2);
    for (side, v) in pair.iter().enumerate() {
        let name = if side == 0 { "lower" } else { "upper" };
        let values: Vec<Dynamic> = match v.clone().try_cast::<Array>() {
            Some(a) if a.len() == n => a,
            Some(a) => {
                return fail(format!(
                    "{C}: the {name} bounds hold {} values for {n} parameters",
                    a.len()
                ))
            }
            None => vec![v.clone(); n],
        };
        let mut out = Vec::with_capacity(n);
        for v in values {
            let x = if let Ok(i) = v.as_int() {
                i as f64
            } else if let Ok(x) = v.as_float() {
                x
            } else {
                return fail(format!("{C}: bounds hold {}, not numbers", v.type_name()));
            };
            if x.is_nan() {
                return fail(format!("{C}: a {name} bound is NaN"));
            }
            out.push(x);
        }
        sides.push(out);
    }
    let hi = sides.pop().expect("two sides");
    let lo = sides.pop().expect("two sides");
    let unbounded =
        lo.iter().all(|&v| v == f64::NEG_INFINITY) && hi.iter().all(|&v| v == f64::INFINITY);
    Ok((!unbounded).then_some((lo, hi)))
}
