//! trial.toml's `[sensor]` table: the true constants a trial of a sensor
//! file was simulated with, written beside its recordings (and never read
//! back by the analysis: `characterise` works from a nominal view).

use super::channel::{ChannelDef, GInput, Lag};
use super::sensor_file::SensorDef;
use super::sensors::PlatformError;
use std::collections::BTreeMap;

/// trial.toml's `[sensor]`: the sensor's true constants. A one-channel
/// sensor's keys are bare (as the memo's sensors always wrote them);
/// several channels' are prefixed `NAME.`. The platform's are bare.
pub fn sensor_constants(def: &SensorDef, platform_error: PlatformError) -> BTreeMap<String, f64> {
    let mut out = BTreeMap::new();
    let single = def.channels.len() == 1;
    for ch in &def.channels {
        let key = |k: &str| {
            if single {
                k.to_string()
            } else {
                format!("{}.{k}", ch.name)
            }
        };
        channel_constants(ch, &mut |k, v| {
            out.insert(key(k), v);
        });
    }
    if let Some(p) = &def.platform {
        platform_error.insert_constants(p.pitch_to_roll_coupling, &mut out);
    }
    out
}

fn channel_constants(ch: &ChannelDef, put: &mut dyn FnMut(&str, f64)) {
    match ch.dynamics.lag {
        Lag::SecondOrder(osc) => {
            put("natural_rad_s", osc.natural_rad_s);
            put("decay_per_s", osc.decay_per_s);
        }
        Lag::FirstOrder { tau_s } => put("tau_s", tau_s),
        Lag::None => {}
    }
    if ch.dynamics.delay_s != 0.0 {
        put("delay_s", ch.dynamics.delay_s);
    }
    if let Some(s) = &ch.scale {
        put(&format!("true_{}", s.key), s.true_value);
        put(&format!("nominal_{}", s.key), s.nominal);
    }
    if let Some((g, input)) = &ch.g_sensitivity {
        let name = match input {
            GInput::Acceleration => "accel_leak_deg_s_per_m_s2",
            GInput::SpecificForce => "g_sensitivity_deg_s_per_m_s2",
        };
        put(name, g.value);
    }
    let u = ch.senses.units().replace('/', "_");
    for (name, v) in [
        ("scale_error", ch.scale_error),
        ("misalignment_rad", ch.misalignment_rad),
        ("cross_axis", ch.cross_axis.map_or(0.0, |c| c.value)),
    ] {
        if v != 0.0 {
            put(name, v);
        }
    }
    for (name, v) in [
        (format!("bias_{u}"), ch.bias),
        (format!("bias_instability_{u}"), ch.bias_instability),
        (format!("white_density_{u}_sqrt_s"), ch.white_density),
        (format!("saturation_{u}"), ch.saturation.unwrap_or(0.0)),
    ] {
        if v != 0.0 {
            put(&name, v);
        }
    }
}
