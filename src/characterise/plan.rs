//! The rig programme planned for a sensor file: a static record long
//! enough for the Allan floor, and table sweeps across the band the data
//! system can see (the memo's Table 1 frequencies, 0.11, 0.21 and 0.31 Hz,
//! among them), on each table asked for, with the arm still; each trial
//! its own seed, so records are independent (the bias's scatter needs it).

pub use super::options::Programme;
use super::options::{CharacteriseOptions, TableChoice};
use crate::rig::{SensorDef, SensorTrialSpec, TableKind};

/// One planned trial: its folder name and spec.
#[derive(Debug, Clone)]
pub struct PlannedTrial {
    pub name: String,
    pub spec: SensorTrialSpec,
}

pub fn tables(choice: TableChoice) -> Vec<TableKind> {
    match choice {
        TableChoice::Vert => vec![TableKind::Vert],
        TableChoice::Horiz => vec![TableKind::Horiz],
        TableChoice::Both => vec![TableKind::Vert, TableKind::Horiz],
    }
}

/// Every trial of `seeds` repetitions of the programme.
pub fn plan(sensor: &SensorDef, options: &CharacteriseOptions) -> Vec<PlannedTrial> {
    let programme = if options.quick {
        Programme::quick()
    } else {
        Programme::full()
    };
    let tables = tables(options.table);
    let mut out = Vec::new();
    for rep in 0..options.seeds.max(1) {
        let mut index = 0u64;
        let mut seed = || {
            index += 1;
            options.seed.wrapping_add(rep as u64 * 1000 + index) & (i64::MAX as u64)
        };
        let mut spec = SensorTrialSpec::at_rest(sensor.clone(), tables[0], programme.static_s);
        spec.seed = seed();
        spec.sensor_file = Some(options.sensor_path.clone());
        out.push(PlannedTrial {
            name: format!("s{}-static-{}", rep + 1, tables[0].name()),
            spec,
        });
        for &table in &tables {
            for &f in &programme.sweep_hz {
                let spec = SensorTrialSpec {
                    sensor_file: Some(options.sensor_path.clone()),
                    amplitude_deg: programme.amplitude_deg,
                    points: programme.sweep_points,
                    seed: seed(),
                    ..SensorTrialSpec::new(sensor.clone(), table, 0.0, f)
                };
                out.push(PlannedTrial {
                    name: format!("s{}-{}-f{f:.3}", rep + 1, table.name()),
                    spec,
                });
            }
        }
    }
    out
}
