//! armfit on simulated trials: it must recover the arm-speed law the rig
//! used (ω0 to 1e-5 relative, every a_n, b_n to 3e-4) and find every planted
//! fly-back sample from the arm-angle data alone; and fail cleanly on bad input.

mod common;

use magic::armfit::{armfit_folder, fit_folder, ArmfitError};
use magic::rig::{simulate, SensorKind, TableKind, TrialRecord, TrialSpec};
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    common::scratch_path("armfit", name)
}

fn check_recovery(arm_hz: f64, seed: u64) {
    let dir = temp_dir(&format!("recovery-{seed}"));
    let mut spec = TrialSpec::new(SensorKind::Watson, TableKind::Horiz, arm_hz, 0.17);
    spec.seed = seed;
    simulate(&spec, &dir, false).unwrap();
    let roti_before = std::fs::read(dir.join("roti.mg2")).unwrap();
    let record: TrialRecord =
        toml::from_str(&std::fs::read_to_string(dir.join("trial.toml")).unwrap()).unwrap();

    let report = armfit_folder(&dir).unwrap();
    let relative = (report.omega0_rad_s - record.arm.omega0_rad_s).abs() / record.arm.omega0_rad_s;
    assert!(relative < 1e-5, "ω0 off by {relative:e} relative\n{report}");
    for n in 0..8 {
        let (da, db) = (
            (report.a[n] - record.arm.a[n]).abs(),
            (report.b[n] - record.arm.b[n]).abs(),
        );
        // Measured errors are ~1e-4 at most; 3e-4 is well under the smallest
        // harmonic the twin draws (1e-3 would be 40 % of it).
        assert!(
            da < 3e-4 && db < 3e-4,
            "n={}: a off {da:e}, b off {db:e}\n{report}",
            n + 1
        );
    }
    assert!(!record.flyback.indices.is_empty());
    assert_eq!(report.repaired, record.flyback.indices, "\n{report}");
    // Quantisation alone: 360/4092/sqrt(12) = 0.025° rms.
    assert!(report.residual_deg < 0.05, "{report}");
    assert!((0.61..0.67).contains(&report.filter_delay_s));

    // Outputs written, recordings untouched.
    let acoeff = magic::io::ascii::read_numbers(&dir.join("acoeff")).unwrap();
    assert_eq!(acoeff, report.a.to_vec());
    assert_eq!(
        magic::io::ascii::read_numbers(&dir.join("bcoeff"))
            .unwrap()
            .len(),
        8
    );
    assert_eq!(
        magic::io::ascii::read_numbers(&dir.join("freq")).unwrap(),
        vec![report.omega0_rad_s]
    );
    assert_eq!(
        magic::io::ascii::read_numbers(&dir.join("align")).unwrap(),
        vec![report.filter_delay_s]
    );
    assert_eq!(std::fs::read(dir.join("roti.mg2")).unwrap(), roti_before);
    eprintln!("{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn recovers_the_arm_law_and_the_flybacks_at_0_12_hz() {
    check_recovery(0.12, 7);
}

#[test]
fn recovers_the_arm_law_at_a_slow_arm() {
    // Period 14 s, the slow end of the rig's 7 to 16 s.
    check_recovery(1.0 / 14.0, 11);
}

#[test]
fn errors_name_the_file() {
    let dir = temp_dir("errors");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("limfr"), "4092\n").unwrap();
    let message = fit_folder(&dir).unwrap_err().to_string();
    assert!(message.contains("roti.mg2"), "{message}");

    std::fs::write(dir.join("roti.mg2"), [1u8, 2, 3]).unwrap();
    let err = fit_folder(&dir).unwrap_err();
    assert!(
        matches!(err, ArmfitError::Io(_)) && err.to_string().contains("3 bytes"),
        "{err}"
    );

    magic::io::mg2::write_i2(&dir.join("roti.mg2"), &[100; 10]).unwrap();
    let err = fit_folder(&dir).unwrap_err();
    assert!(
        matches!(err, ArmfitError::TooFewPoints { found: 10, .. }),
        "{err}"
    );

    magic::io::mg2::write_i2(&dir.join("roti.mg2"), &[100; 500]).unwrap();
    let err = fit_folder(&dir).unwrap_err();
    assert!(matches!(err, ArmfitError::NoRotation { .. }), "{err}");
    assert!(err.to_string().contains("roti.mg2"));

    std::fs::remove_file(dir.join("limfr")).unwrap();
    let message = fit_folder(&dir).unwrap_err().to_string();
    assert!(message.contains("limfr"), "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}
