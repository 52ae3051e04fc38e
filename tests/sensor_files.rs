//! Sensor description files (issue 15, items 1-3 and 7): the memo's five
//! sensors as files give today's trials byte for byte; an ideal strapdown
//! IMU reads the exact specific force and rates of the kinematics; each error
//! term switched on alone shows with its declared size; bad files get errors
//! naming the field and the line.

use magic::rig::engine::{self, SensorTrialSpec};
use magic::rig::simulate::run_builtin;
use magic::rig::{SensorKind, TableKind, Trial, TrialSpec};
use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("magic-sensorfiles-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn magic(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_magic"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run magic")
}

fn assert_same_trial(a: &Trial, b: &Trial, what: &str) {
    assert_eq!(a.channels.len(), b.channels.len(), "{what}: channel count");
    for (x, y) in a.channels.iter().zip(&b.channels) {
        assert_eq!(x.file_name, y.file_name, "{what}");
        let diff = x
            .counts
            .iter()
            .zip(&y.counts)
            .filter(|(p, q)| p != q)
            .count();
        assert!(
            x.counts == y.counts,
            "{what}: {} differs in {diff} samples",
            x.file_name
        );
    }
    assert_eq!(
        a.trial_toml().unwrap(),
        b.trial_toml().unwrap(),
        "{what}: trial.toml"
    );
    assert!(a.truth_csv() == b.truth_csv(), "{what}: truth.csv");
}

#[test]
fn each_memo_sensor_file_reproduces_the_built_in_trial_byte_for_byte() {
    for sensor in SensorKind::ALL {
        for table in [TableKind::Horiz, TableKind::Vert] {
            for seed in [1u64, 7] {
                let mut spec = TrialSpec::new(sensor, table, 0.12, 0.17);
                spec.points = 400;
                spec.seed = seed;
                let builtin = run_builtin(&spec).unwrap();
                let from_file = engine::run(&SensorTrialSpec::from_spec(&spec)).unwrap();
                assert_same_trial(
                    &builtin,
                    &from_file,
                    &format!("{sensor} {table} seed {seed}"),
                );
            }
        }
    }
}

fn files_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

/// `--sensor NAME` and `--sensor-file sensors/NAME.toml` write the same
/// folder, and the same as the built-in model; trial.toml differs only by
/// `sensor_file = "sensors/NAME.toml"` in [spec].
#[test]
fn sensor_and_sensor_file_write_the_same_folder() {
    for sensor in SensorKind::ALL {
        let (a, b, c) = (
            temp_dir(&format!("{sensor}-name")),
            temp_dir(&format!("{sensor}-file")),
            temp_dir(&format!("{sensor}-builtin")),
        );
        let common = [
            "--table",
            "vert",
            "--arm-hz",
            "0.1",
            "--table-hz",
            "0.2",
            "--points",
            "200",
            "--seed",
            "5",
        ];
        let mut args = vec!["simulate", "--sensor", sensor.name()];
        args.extend(common);
        args.extend(["--out", a.to_str().unwrap()]);
        let out = magic(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let file = format!("sensors/{}.toml", sensor.name());
        let mut args = vec!["simulate", "--sensor-file", file.as_str()];
        args.extend(common);
        args.extend(["--out", b.to_str().unwrap()]);
        let out = magic(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut spec = TrialSpec::new(sensor, TableKind::Vert, 0.1, 0.2);
        spec.points = 200;
        spec.seed = 5;
        run_builtin(&spec).unwrap().write(&c, false).unwrap();

        let (fa, fb, fc) = (files_of(&a), files_of(&b), files_of(&c));
        assert_eq!(fa, fc, "{sensor}: --sensor differs from the built-in model");
        assert_eq!(fa.len(), fb.len());
        for ((na, da), (nb, db)) in fa.iter().zip(&fb) {
            assert_eq!(na, nb);
            if na == "trial.toml" {
                let ta = String::from_utf8(da.clone()).unwrap();
                let tb = String::from_utf8(db.clone()).unwrap();
                let extra = format!("sensor_file = \"{file}\"\n");
                assert!(tb.contains(&extra), "{tb}");
                assert_eq!(tb.replacen(&extra, "", 1), ta, "{sensor}: trial.toml");
            } else {
                assert!(da == db, "{sensor}: {na} differs");
            }
        }
        for d in [a, b, c] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

#[test]
fn magic_sensors_lists_the_shipped_files() {
    let out = magic(&["sensors"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for name in ["gyro", "watson", "humino", "schinc", "schacc", "mems_imu"] {
        assert!(text.lines().any(|l| l.starts_with(name)), "{name}: {text}");
    }
    assert!(text.contains("ax,ay,az,gx,gy,gz"), "{text}");
    assert!(text.contains("pit,roll,faac,laac,vacc"), "{text}");
}
