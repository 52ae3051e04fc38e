//! `magic characterise`: a sensor's calibration sheet from rig trials, each
//! number with its standard error (docs/characterise.md).
//!
//! Rules kept here:
//! - the estimates come from the recordings and the rig's own encoders
//!   alone: trial.toml's `[spec]`, `[data_system]` and calibrations,
//!   `roti.mg2`, `phi.mg2`, the sensor's channels; never `truth.csv`,
//!   trial.toml's `[sensor]`, or the file's `true =` values (the nominal
//!   view of the file drops them and its misalignments before anything is
//!   measured, `nominal_view`);
//! - everything is computed before anything is written; then the output
//!   folder is locked (batch's lock), the planned trials written whole and
//!   the sheet written atomically, so a failure leaves nothing half;
//! - trials run and are measured in parallel (rayon, `jobs`).
//!
//! The files, each one job: `options.rs` (what it is given, how it fails),
//! `plan.rs` (the programme), `recording.rs` (a trial as read),
//! `reference.rs` (what a channel should read, from the encoders),
//! `lsq.rs` (least squares with covariance), `estimate.rs` (one trial's
//! measures of one channel), `uncertainty.rs` (estimates and their
//! errors), `sheet.rs` (calibration.csv, .md, .html and the figures); the
//! flow is here.

pub mod estimate;
pub mod options;
pub mod plan;
pub mod sheet;
pub mod uncertainty;

pub use options::{CharacteriseError, CharacteriseOptions, TableChoice};
pub use uncertainty::Quantity;

pub use crate::reference::nominal_view;
use crate::reference::{Recording, RigModel};
use estimate::{measure, TrialMeasures};
use rayon::prelude::*;
use std::f64::consts::TAU;
use std::path::Path;

/// A planned trial simulated: as read, and as it will be written.
type Simulated = (Recording, (String, crate::rig::Trial));

/// One channel's results.
#[derive(Debug, Clone)]
pub struct ChannelSheet {
    pub name: String,
    pub unit: String,
    pub quantities: Vec<Quantity>,
    /// (quantity, the file's stated value) for the sheet's "nominal" column.
    pub nominal: Vec<(String, f64)>,
    pub bode: Vec<estimate::BodeMeasure>,
    pub fit: Option<uncertainty::FrequencyFit>,
    pub allan: Option<uncertainty::AllanResult>,
    pub notes: Vec<String>,
}

/// The finished characterisation.
#[derive(Debug, Clone)]
pub struct Characterisation {
    pub sensor: String,
    pub sensor_path: String,
    pub trials: Vec<String>,
    pub channels: Vec<ChannelSheet>,
    /// Simulated trials to write under `out/trials/` (planned programme).
    pub simulated: Vec<(String, crate::rig::Trial)>,
}

/// Runs the characterisation (nothing written: see [`write`]).
pub fn run(options: &CharacteriseOptions) -> Result<Characterisation, CharacteriseError> {
    let nominal = nominal_view(&options.sensor_text, &options.sensor_path)
        .map_err(|e| CharacteriseError::Input(e.to_string()))?;
    if options.jobs > crate::batch::MAX_JOBS {
        return Err(CharacteriseError::Input(format!(
            "--jobs {}: at most {}",
            options.jobs,
            crate::batch::MAX_JOBS
        )));
    }
    if options.seeds == 0 || options.seeds > 1000 {
        return Err(CharacteriseError::Input(format!(
            "--seeds {}: give 1 to 1000",
            options.seeds
        )));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs)
        .build()?;
    let budget = options.budget;
    let (recordings, simulated) = if options.trials.is_empty() {
        let real = crate::rig::SensorDef::parse(&options.sensor_text, &options.sensor_path)
            .map_err(|e| CharacteriseError::Input(e.to_string()))?;
        let planned = plan::plan(&real, options);
        for p in &planned {
            p.spec.validate()?;
        }
        let done: Vec<Result<Simulated, CharacteriseError>> = pool.install(|| {
            planned
                .par_iter()
                .map(|p| {
                    budget.check_time()?;
                    let trial = crate::rig::engine::run_within(&p.spec, &budget)?;
                    let rec = Recording::from_trial(&p.name, &trial, &nominal)?;
                    Ok((rec, (p.name.clone(), trial)))
                })
                .collect()
        });
        let mut recs = Vec::new();
        let mut trials = Vec::new();
        for d in done {
            let (r, t) = d?;
            recs.push(r);
            trials.push(t);
        }
        (recs, trials)
    } else {
        let recs: Vec<Result<Recording, CharacteriseError>> = pool.install(|| {
            options
                .trials
                .par_iter()
                .map(|dir| Ok(Recording::read(dir, &nominal)?))
                .collect()
        });
        (recs.into_iter().collect::<Result<Vec<_>, _>>()?, Vec::new())
    };
    let from_trials = !options.trials.is_empty();

    // Every (recording, channel) measured, in parallel over recordings.
    let measured: Vec<Result<Vec<TrialMeasures>, CharacteriseError>> = pool.install(|| {
        recordings
            .par_iter()
            .map(|rec| {
                budget.check_time()?;
                let model = RigModel::new(rec, &nominal)?;
                let logged = nominal.channels.iter().find(|c| c.is_logged());
                let states = match (logged, rec.table_hz != 0.0) {
                    (Some(c), true) => {
                        Some(estimate::logger_states(&model, &rec.channels[&c.name]))
                    }
                    _ => None,
                };
                nominal
                    .channels
                    .iter()
                    .map(|ch| measure(rec, &model, ch, ch, states.as_deref()))
                    .collect()
            })
            .collect()
    });
    let measured: Vec<Vec<TrialMeasures>> = measured.into_iter().collect::<Result<_, _>>()?;

    // A given trial that moves the table but excites no channel is a mistake.
    if from_trials {
        for (rec, m) in recordings.iter().zip(&measured) {
            if rec.table_hz != 0.0 && m.iter().all(|t| t.bode.is_none() && t.pickup.is_none()) {
                return Err(CharacteriseError::Input(format!(
                    "trial {} (table {}, {} Hz) excites no channel of {}: {}",
                    rec.name,
                    rec.table.name(),
                    rec.table_hz,
                    nominal.name,
                    m.iter()
                        .zip(&nominal.channels)
                        .filter_map(|(t, c)| t
                            .unexcited
                            .as_ref()
                            .map(|u| format!("{}: {u}", c.name)))
                        .next()
                        .unwrap_or_default()
                )));
            }
        }
    }
    if !recordings.iter().any(|r| r.table_hz == 0.0) {
        return Err(CharacteriseError::Input(
            "no static record (a trial with the table and the arm still, `magic simulate --static`): noise_density and bias_instability need one".into(),
        ));
    }

    let mut channels = Vec::new();
    let mut problems = Vec::new();
    for (ci, ch) in nominal.channels.iter().enumerate() {
        let ms: Vec<&TrialMeasures> = measured.iter().map(|m| &m[ci]).collect();
        match channel_sheet(ch, &ms, &budget, from_trials) {
            Ok(sheet) => channels.push(sheet),
            Err(e) => problems.push(format!("channel {}: {e}", ch.name)),
        }
    }
    if !problems.is_empty() {
        return Err(CharacteriseError::Input(format!(
            "{} cannot be characterised from {}:\n  {}",
            nominal.name,
            if from_trials {
                "these trials"
            } else {
                "this programme"
            },
            problems.join("\n  ")
        )));
    }
    Ok(Characterisation {
        sensor: nominal.name.clone(),
        sensor_path: options.sensor_path.clone(),
        trials: recordings.iter().map(|r| r.name.clone()).collect(),
        channels,
        simulated,
    })
}

fn fmt_hz(f: f64) -> String {
    let s = format!("{f:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn channel_sheet(
    ch: &crate::rig::channel::ChannelDef,
    ms: &[&TrialMeasures],
    budget: &crate::budget::Budget,
    from_trials: bool,
) -> Result<ChannelSheet, String> {
    let unit = ch.senses.units().to_string();
    let q =
        |quantity: &str, (estimate, std_error): (f64, f64), unit: &str, method: &str| Quantity {
            quantity: quantity.to_string(),
            estimate,
            std_error,
            unit: unit.to_string(),
            method: method.to_string(),
        };
    let mut quantities = Vec::new();
    let mut notes = Vec::new();
    let bode: Vec<estimate::BodeMeasure> = ms.iter().filter_map(|m| m.bode.clone()).collect();
    let pickups: Vec<estimate::PickupMeasure> =
        ms.iter().filter_map(|m| m.pickup.clone()).collect();
    let never = bode.is_empty() && pickups.is_empty() && ms.iter().any(|m| m.unexcited.is_some());
    if never && !from_trials {
        // The planned programme keeps the arm still: a levelled platform's
        // accelerometers see no motion at all. Said, not hidden.
        notes.push(
            "no planned trial moves its input (the arm still, the table turning the case about right or down): scale, delay and misalignment need arm runs; measured here are bias and noise only".to_string(),
        );
    } else if never {
        let why = ms
            .iter()
            .find_map(|m| m.unexcited.clone())
            .unwrap_or_default();
        return Err(format!(
            "no trial excites its input ({why}); scale, delay and misalignment need a table that turns it (--table both, or a trial on the other table)"
        ));
    }
    let against = match ch.senses {
        crate::rig::channel::Senses::AngularRate => "the table rate from phi.mg2",
        crate::rig::channel::Senses::SpecificForce | crate::rig::channel::Senses::PlatformForce => {
            "accs: gravity and the table's motion from the encoders"
        }
        _ => "the table angle from phi.mg2",
    };
    let mut gain = (1.0, 0.0);
    let mut fit = None;
    if bode.is_empty() && !never {
        notes.push(format!(
            "scale and delay: no trial excites the input (the tables turn the case about right and down; {} needs its axis along one of them)",
            ch.name
        ));
    } else if !bode.is_empty() {
        let f = uncertainty::frequency_fit(&bode)?;
        gain = f.gain;
        let (est, unit_s) = match &ch.scale {
            Some(s) if s.volts_per_unit => {
                ((s.nominal * f.gain.0, s.nominal * f.gain.1), s.unit.clone())
            }
            Some(s) => (
                (
                    s.nominal / f.gain.0,
                    s.nominal * f.gain.1 / (f.gain.0 * f.gain.0),
                ),
                s.unit.clone(),
            ),
            None => (f.gain, "1".to_string()),
        };
        let method = format!(
            "sweep: fit of 1/|G|² over {} points, G = reading / {against}",
            bode.len()
        );
        quantities.push(q("scale", est, &unit_s, &method));
        quantities.push(q(
            "delay_s",
            f.delay_s,
            "s",
            &format!(
                "sweep: low-frequency limit of −phase/ω over {} points, against {against}",
                bode.len()
            ),
        ));
        if let Some(bw) = f.bandwidth_hz {
            quantities.push(q(
                "bandwidth_hz",
                bw,
                "Hz",
                "sweep: half-power frequency of the gain fit",
            ));
        }
        let mut at: Vec<&estimate::BodeMeasure> = bode.iter().filter(|b| b.harmonic == 1).collect();
        at.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
        let mut seen: Vec<f64> = Vec::new();
        for b in at {
            if seen.iter().any(|s| (s - b.freq_hz).abs() < 1e-9) {
                continue;
            }
            // Several trials at one frequency (seeds): their weighted mean.
            let same: Vec<&estimate::BodeMeasure> = bode
                .iter()
                .filter(|x| x.harmonic == 1 && (x.freq_hz - b.freq_hz).abs() < 1e-9)
                .collect();
            let (mut sw, mut g) = (0.0, rustfft::num_complex::Complex64::new(0.0, 0.0));
            for x in &same {
                let w = 1.0 / (x.sigma * x.sigma);
                sw += w;
                g += x.gain * w;
            }
            let g = g / sw;
            let s = (1.0 / sw).sqrt();
            seen.push(b.freq_hz);
            let name = fmt_hz(b.freq_hz);
            quantities.push(q(
                &format!("gain_at_{name}_hz"),
                (g.norm(), s),
                "1",
                "sine fit against the encoders' input",
            ));
            quantities.push(q(
                &format!("phase_at_{name}_hz"),
                (g.arg().to_degrees(), (s / g.norm()).to_degrees()),
                "deg",
                "sine fit against the encoders' input",
            ));
            // The memo's Table 1 prints delays: −phase/ω.
            let w = TAU * b.freq_hz;
            quantities.push(q(
                &format!("delay_at_{name}_hz"),
                (-g.arg() / w, s / g.norm() / w),
                "s",
                "sine fit against the encoders' input, −phase/ω",
            ));
        }
        fit = Some(f);
    }
    if let Some((m, s, how)) = uncertainty::misalignment(&pickups) {
        quantities.push(q("misalignment_deg", (m, s), "deg", &how));
    }
    let offsets: Vec<estimate::OffsetMeasure> =
        ms.iter().filter_map(|m| m.offset.clone()).collect();
    if let Some((b, s, how)) = uncertainty::bias(&offsets, gain) {
        quantities.push(q(
            "bias",
            (b, s),
            &unit,
            &format!("mean reading less scale × accs input, {how}"),
        ));
    }
    let statics: Vec<(Vec<f64>, f64)> = ms.iter().filter_map(|m| m.residual.clone()).collect();
    let filtered = !ch.is_logged();
    let allan = uncertainty::allan_floor(&statics, filtered, budget)?;
    let method = format!(
        "Allan fit σ² = N²/τ + F² on {} static segments, error their scatter{}",
        allan.segments,
        if filtered {
            " (includes the A/D's white noise)"
        } else {
            ""
        }
    );
    quantities.push(q(
        "noise_density",
        allan.n,
        &format!("{unit}/sqrt(Hz)"),
        &method,
    ));
    quantities.push(q(
        "bias_instability",
        (allan.floor.0 / 0.664, allan.floor.1 / 0.664),
        &unit,
        &format!("{method}; B = floor/0.664"),
    ));
    let lowf = 1e-3;
    let model_delay = -ch.dynamics.response(lowf).arg() / (TAU * lowf);
    let mut nominal = vec![
        (
            "scale".to_string(),
            ch.scale.as_ref().map_or(1.0, |s| s.nominal),
        ),
        ("delay_s".to_string(), model_delay),
        ("bias".to_string(), ch.bias),
        ("noise_density".to_string(), ch.white_density),
        ("bias_instability".to_string(), ch.bias_instability),
        ("misalignment_deg".to_string(), 0.0),
    ];
    for qq in &quantities {
        if let Some(f) = qq
            .quantity
            .strip_prefix("gain_at_")
            .and_then(|s| s.strip_suffix("_hz"))
        {
            if let Ok(f) = f.parse::<f64>() {
                nominal.push((qq.quantity.clone(), ch.response(f).norm()));
                nominal.push((
                    format!("phase_at_{}_hz", fmt_hz(f)),
                    ch.response(f).arg().to_degrees(),
                ));
                nominal.push((
                    format!("delay_at_{}_hz", fmt_hz(f)),
                    -ch.response(f).arg() / (TAU * f),
                ));
            }
        }
    }
    Ok(ChannelSheet {
        name: ch.name.clone(),
        unit,
        quantities,
        nominal,
        bode,
        fit,
        allan: Some(allan),
        notes,
    })
}

/// Writes the characterisation into `out`: the planned trials under
/// `out/trials/`, then calibration.csv, .md, .html and the figures.
pub fn write(result: &Characterisation, out: &Path) -> Result<(), CharacteriseError> {
    if out.join("trial.toml").exists() {
        return Err(CharacteriseError::Input(format!(
            "--out {}: it is a trial folder (it holds trial.toml)",
            out.display()
        )));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| CharacteriseError::Input(format!("cannot create {}: {e}", out.display())))?;
    let _lock = crate::batch::lock_out_dir(out)?;
    crate::batch::remove_stale_temporaries(out);
    for (name, trial) in &result.simulated {
        trial.write(&out.join("trials").join(name), true)?;
    }
    sheet::write_all(result, out)
}
