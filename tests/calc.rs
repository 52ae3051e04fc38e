//! Frame expressions against the commands they replace: the ported `accs`
//! (examples/watson.rhai) and its expression form (examples/accs_calc.rhai)
//! on simulated trials give the same 40 frames; `calc` through the real
//! binary reports errors by formula column.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn magic() -> Command {
    common::magic()
}

fn temp_dir(name: &str) -> PathBuf {
    common::scratch_dir("calc", name)
}

/// Runs an example on a trial with `--dump 1-41` and reads the dump back:
/// the header and one column of numbers per header field.
fn dump(example: &str, data: &Path, out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let csv = out.join(format!("{example}.csv"));
    let script = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(example);
    let status = magic()
        .arg("run")
        .arg(&script)
        .arg("--data")
        .arg(data)
        .arg("--out")
        .arg(out)
        .args(["--dump", "1-41", "--dump-csv"])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{example}: {}",
        String::from_utf8_lossy(&status.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut columns = vec![Vec::new(); header.len()];
    for line in lines {
        for (c, cell) in columns.iter_mut().zip(line.split(',')) {
            c.push(cell.parse::<f64>().unwrap());
        }
    }
    (header, columns)
}

#[test]
fn the_expression_form_of_accs_gives_the_same_40_frames() {
    use magic::rig::{SensorKind, TableKind, TrialSpec};
    let dir = temp_dir("accs");
    // Both tables, uneven arm speeds (armfit's coefficients are not zero).
    for (i, (table, arm_hz, table_hz)) in [
        (TableKind::Horiz, 0.12, 0.17),
        (TableKind::Vert, 0.09, 0.23),
    ]
    .into_iter()
    .enumerate()
    {
        let data = dir.join(format!("trial{i}"));
        let out = dir.join(format!("out{i}"));
        std::fs::create_dir_all(&out).unwrap();
        let spec = TrialSpec {
            points: 1024,
            ..TrialSpec::new(SensorKind::Watson, table, arm_hz, table_hz)
        };
        magic::rig::simulate(&spec, &data, false).unwrap();
        magic::armfit::armfit_folder(&data).unwrap();
        let (h1, commands) = dump("watson.rhai", &data, &out);
        let (h2, expressions) = dump("accs_calc.rhai", &data, &out);
        assert_eq!(h1, h2);
        // Frames 1 to 41 (41 is accs's scratch) and the x column.
        assert_eq!(h1.len(), 2 + 41, "{h1:?}");
        assert_eq!(commands[0].len(), expressions[0].len());
        for (name, (a, b)) in h1.iter().zip(commands.iter().zip(&expressions)).skip(1) {
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = a
                .iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f64, f64::max);
            assert!(
                worst <= 1e-12 * scale,
                "trial {i}, {name}: differs by {worst:e} (largest value {scale:e})"
            );
            // Not a vacuous comparison: every frame of accs holds values.
            assert!(
                scale > 0.0 || name == "f41",
                "trial {i}, {name} is all zero"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn calc_errors_through_the_binary_name_the_column() {
    let dir = temp_dir("errors");
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    let script = dir.join("bad.rhai");
    std::fs::write(
        &script,
        "point(1, 3); frame(1, [1.0, 2.0, 3.0]); calc(2, \"f1 * (2 + sind(f1)\");",
    )
    .unwrap();
    let out = magic()
        .arg("run")
        .arg(&script)
        .arg("--data")
        .arg(&data)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("calc: column 19 of the formula: expected ')'"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
