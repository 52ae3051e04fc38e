//! What the filter commands read from a script and give back: option
//! maps, corners and band types, pad options, second-order sections and
//! design maps, windows and designs for `freqz` (the argument side of
//! `filters.rs` and `rates.rs`).

use super::args::{self, fail, RhaiResult};
use super::sigproc::numbers;
use crate::dsp::filter::{Band, Section};
use crate::dsp::filtfilt::PadType;
use crate::dsp::fir::Window;
use crate::dsp::freqz::Design;
use crate::dsp::iir_design::{self, BandType, FilterKind, Zpk};
use rhai::{Array, Dynamic, Map};

/// The options map of `command`: each key checked against `allowed`.
pub(super) fn options(command: &str, value: &Dynamic, allowed: &[&str]) -> RhaiResult<Map> {
    if !value.is_map() {
        return fail(format!(
            "{command}: the options must be a map such as #{{{}: …}}, found {}",
            allowed[0],
            value.type_name()
        ));
    }
    let map = value.clone().cast::<Map>();
    for key in map.keys() {
        if !allowed.contains(&key.as_str()) {
            return fail(format!(
                "{command}: no option named '{}'; the options are {}",
                key.escape_debug(),
                allowed.join(", ")
            ));
        }
    }
    Ok(map)
}

pub(super) fn boolean(command: &str, what: &str, value: &Dynamic) -> RhaiResult<bool> {
    value.as_bool().or_else(|_| {
        fail(format!(
            "{command}: {what} must be true or false, found {}",
            value.type_name()
        ))
    })
}

/// The corners: one number, or a pair for band types.
pub(super) fn corners(command: &str, fc: &Dynamic) -> RhaiResult<Vec<f64>> {
    if fc.is_array() {
        numbers(command, "the band edges (Hz)", fc)
    } else {
        Ok(vec![args::number(
            command,
            "the corner frequency (Hz)",
            fc,
        )?])
    }
}

pub(super) fn band_type(command: &str, kind: &Dynamic) -> RhaiResult<BandType> {
    let kind = args::text(command, "the filter type", kind)?;
    BandType::parse(&kind).ok_or_else(|| {
        args::fail::<()>(format!(
            "{command}: the filter type must be \"low\", \"high\", \"band\" or \"stop\" (or \
             lowpass, highpass, bandpass, bandstop), found \"{}\"",
            kind.escape_debug()
        ))
        .unwrap_err()
    })
}

/// The band of `butter`/`filtfilt` from the corner argument and type.
pub(super) fn band(command: &str, fc: &Dynamic, kind: &Dynamic) -> RhaiResult<Band> {
    let t = band_type(command, kind)?;
    let wn = corners(command, fc)?;
    match (t, wn.as_slice()) {
        (BandType::Low, [f]) => Ok(Band::Low(*f)),
        (BandType::High, [f]) => Ok(Band::High(*f)),
        (BandType::Pass, [f1, f2]) => Ok(Band::Pass(*f1, *f2)),
        (BandType::Stop, [f1, f2]) => Ok(Band::Stop(*f1, *f2)),
        (BandType::Low | BandType::High, _) => fail(format!(
            "{command}: a low or high filter takes one corner frequency, found {} numbers",
            wn.len()
        )),
        _ => fail(format!(
            "{command}: a band or stop filter takes its two edges as [f1, f2], found {} numbers",
            wn.len()
        )),
    }
}
/// `padtype` and `padlen` of a zero-phase filter's options.
pub(super) fn pad_options(command: &str, m: &Map) -> RhaiResult<(PadType, Option<usize>)> {
    let pad = match m.get("padtype") {
        None => PadType::Odd,
        Some(v) if v.is_unit() => PadType::None,
        Some(v) => {
            let t = args::text(command, "the padtype", v)?;
            PadType::parse(&t).ok_or_else(|| {
                args::fail::<()>(format!(
                    "{command}: the padtype must be \"odd\", \"even\", \"constant\" or \"none\", \
                     found \"{}\"",
                    t.escape_debug()
                ))
                .unwrap_err()
            })?
        }
    };
    let padlen = match m.get("padlen") {
        None => None,
        Some(v) => {
            let n = args::integer(command, "padlen", v)?;
            Some(
                usize::try_from(n)
                    .or_else(|_| fail(format!("{command}: padlen is {n}: it must be 0 or more")))?,
            )
        }
    };
    Ok((pad, padlen))
}

/// Second-order sections from `[[b0, b1, b2, a0, a1, a2], …]` or a design
/// map holding `sos`.
pub(super) fn sos_arg(command: &str, value: &Dynamic) -> RhaiResult<Vec<Section>> {
    let value = if value.is_map() {
        let m = value.clone().cast::<Map>();
        match m.get("sos") {
            Some(v) => v.clone(),
            None => {
                return fail(format!(
                    "{command}: the design map holds no sos; make it with iirfilter(…, \
                     #{{output: \"sos\"}})"
                ))
            }
        }
    } else {
        value.clone()
    };
    if !value.is_array() {
        return fail(format!(
            "{command}: sos must be an array of sections [b0, b1, b2, a0, a1, a2], found {}",
            value.type_name()
        ));
    }
    let rows: Array = value.into_array().expect("checked");
    let mut out = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let v = numbers(command, &format!("section {i}"), r)?;
        let row: [f64; 6] = v.as_slice().try_into().or_else(|_| {
            fail(format!(
                "{command}: section {i} holds {} numbers: each section is [b0, b1, b2, a0, a1, a2]",
                v.len()
            ))
        })?;
        out.push(row);
    }
    crate::dsp::filtfilt::validate_sos(&out).or_else(|e| fail(format!("{command}: {e}")))
}

pub(super) fn sos_value(sos: &[Section]) -> Dynamic {
    let rows: Array = sos
        .iter()
        .map(|s| {
            let r: Array =
                s.b.iter()
                    .chain(&s.a)
                    .map(|&v| Dynamic::from_float(v))
                    .collect();
            Dynamic::from_array(r)
        })
        .collect();
    Dynamic::from_array(rows)
}

pub(super) fn floats(v: &[f64]) -> Dynamic {
    Dynamic::from_array(v.iter().map(|&x| Dynamic::from_float(x)).collect())
}

pub(super) fn complexes(v: &[rustfft::num_complex::Complex<f64>]) -> Dynamic {
    Dynamic::from_array(
        v.iter()
            .map(|c| {
                Dynamic::from_array(vec![Dynamic::from_float(c.re), Dynamic::from_float(c.im)])
            })
            .collect(),
    )
}

/// The filter family and output form of `iirfilter`'s options.
pub(super) fn iir_options(
    command: &str,
    opts: Option<&Dynamic>,
) -> RhaiResult<(FilterKind, String)> {
    let mut ftype = "butter".to_string();
    let (mut rp, mut rs) = (None, None);
    let mut output = "sos".to_string();
    if let Some(o) = opts {
        let m = options(command, o, &["ftype", "rp", "rs", "output"])?;
        if let Some(v) = m.get("ftype") {
            ftype = args::text(command, "ftype", v)?.to_ascii_lowercase();
        }
        if let Some(v) = m.get("rp") {
            rp = Some(args::number(command, "rp (dB)", v)?);
        }
        if let Some(v) = m.get("rs") {
            rs = Some(args::number(command, "rs (dB)", v)?);
        }
        if let Some(v) = m.get("output") {
            output = args::text(command, "output", v)?.to_ascii_lowercase();
        }
    }
    let need = |v: Option<f64>, what: &str| {
        v.ok_or_else(|| {
            args::fail::<()>(format!(
                "{command}: a {ftype} design needs {what} in the options"
            ))
            .unwrap_err()
        })
    };
    let kind = match ftype.as_str() {
        "butter" | "butterworth" => FilterKind::Butter,
        "cheby1" | "chebyshev1" => FilterKind::Cheby1(need(rp, "rp (the pass-band ripple, dB)")?),
        "cheby2" | "chebyshev2" => {
            FilterKind::Cheby2(need(rs, "rs (the stop-band attenuation, dB)")?)
        }
        "ellip" | "elliptic" | "cauer" => FilterKind::Ellip(
            need(rp, "rp (the pass-band ripple, dB)")?,
            need(rs, "rs (the stop-band attenuation, dB)")?,
        ),
        "bessel" => FilterKind::Bessel,
        other => {
            return fail(format!(
                "{command}: ftype must be \"butter\", \"cheby1\", \"cheby2\", \"ellip\" or \
                 \"bessel\", found \"{}\"",
                other.escape_debug()
            ))
        }
    };
    if !["sos", "ba", "zpk"].contains(&output.as_str()) {
        return fail(format!(
            "{command}: output must be \"sos\", \"ba\" or \"zpk\", found \"{}\"",
            output.escape_debug()
        ));
    }
    Ok((kind, output))
}

pub(super) fn design_map(zpk: &Zpk, output: &str) -> RhaiResult<Map> {
    const C: &str = "iirfilter";
    let mut m = Map::new();
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    match output {
        "sos" => {
            let sos = iir_design::zpk2sos(zpk).or_else(|e| fail(format!("{C}: {e}")))?;
            if !sos.iter().all(|s| finite(&s.b) && finite(&s.a)) {
                return fail(format!("{C}: the sections overflowed"));
            }
            m.insert("sos".into(), sos_value(&sos));
        }
        "ba" => {
            let (b, a) = iir_design::zpk2tf(zpk);
            if !(finite(&b) && finite(&a)) {
                return fail(format!(
                    "{C}: the polynomial coefficients overflowed at this order: use output \"sos\""
                ));
            }
            m.insert("b".into(), floats(&b));
            m.insert("a".into(), floats(&a));
        }
        _ => {
            m.insert("z".into(), complexes(&zpk.z));
            m.insert("p".into(), complexes(&zpk.p));
            m.insert("k".into(), Dynamic::from_float(zpk.k));
        }
    }
    Ok(m)
}

pub(super) fn window_arg(command: &str, v: &Dynamic) -> RhaiResult<Window> {
    let (name, param) = if v.is_array() {
        let arr: Array = v.clone().into_array().expect("checked");
        match arr.as_slice() {
            [n, p] => (
                args::text(command, "the window's name", n)?,
                Some(args::number(command, "the window's parameter", p)?),
            ),
            _ => {
                return fail(format!(
                    "{command}: a window with a parameter is [name, value], such as \
                     [\"kaiser\", 8.6]"
                ))
            }
        }
    } else {
        (args::text(command, "the window", v)?, None)
    };
    Window::parse(&name, param).or_else(|e| fail(format!("{command}: {e}")))
}

pub(super) fn design_arg(command: &str, v: &Dynamic) -> RhaiResult<Design> {
    if v.is_array() {
        let arr: Array = v.clone().into_array().expect("checked");
        if arr.first().is_some_and(|x| x.is_array()) {
            return Ok(Design::Sos(sos_arg(command, v)?));
        }
        return Ok(Design::Ba(numbers(command, "the taps", v)?, vec![1.0]));
    }
    if v.is_map() {
        let m = v.clone().cast::<Map>();
        if m.contains_key("sos") {
            return Ok(Design::Sos(sos_arg(command, v)?));
        }
        if let (Some(b), Some(a)) = (m.get("b"), m.get("a")) {
            return Ok(Design::Ba(
                numbers(command, "b", b)?,
                numbers(command, "a", a)?,
            ));
        }
    }
    fail(format!(
        "{command}: the filter must be a design map from iirfilter (#{{sos}} or #{{b, a}}), an \
         array of sections, or FIR taps, found {}",
        v.type_name()
    ))
}
