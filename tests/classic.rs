//! MAGIC's line syntax end to end: `.mac` macro folders written here (a
//! lab's own files, not the memo's listing), run by the real binary and by
//! the library, checked against values computed independently in Rust,
//! against a Rhai port, against their own translation, and broken on
//! purpose for the error cases.

mod common;

use magic::classic;
use magic::script::{Session, SessionOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn magic() -> Command {
    common::magic()
}

fn temp_dir(name: &str) -> PathBuf {
    common::scratch_dir("classic", name)
}

const N: usize = 40;
const LIMIT: f64 = 4000.0;
const A: [f64; 8] = [0.02, -0.01, 0.005, 0.0, 0.0, 0.0, 0.0, 0.001];
const B: [f64; 8] = [0.01, 0.0, 0.0, -0.002, 0.0, 0.0, 0.0, 0.0];

/// Counts of the three channels (table, arm, tilt sensor), point k from 0.
fn counts(k: usize) -> (i16, i16, i16) {
    let k = k as f64;
    let table = 1200.0 + 300.0 * (0.4 * k).sin();
    let arm = (k * 97.0) % LIMIT;
    let tilt = -150.0 + 80.0 * (0.4 * k - 0.3).cos();
    (
        table.round() as i16,
        arm.round() as i16,
        tilt.round() as i16,
    )
}

fn write_trial(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    let (mut t, mut a, mut s) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..N {
        let (x, y, z) = counts(k);
        t.push(x);
        a.push(y);
        s.push(z);
    }
    magic::io::mg2::write_i2(&dir.join("table.mg2"), &t).unwrap();
    magic::io::mg2::write_i2(&dir.join("arm.mg2"), &a).unwrap();
    magic::io::mg2::write_i2(&dir.join("tilt.mg2"), &s).unwrap();
    std::fs::write(dir.join("limfr"), format!("{LIMIT}\n")).unwrap();
    let lines = |c: &[f64]| c.iter().map(|v| format!("{v}\n")).collect::<String>();
    std::fs::write(dir.join("acoeff"), lines(&A)).unwrap();
    std::fs::write(dir.join("bcoeff"), lines(&B)).unwrap();
}

/// The lab's classic macros: a tilt sensor, a harmonic sum and a helper.
const LAB_MAC: &str = "\
! Tilt-sensor trials of our lab (written for these tests).
macro tilt gain
! Table angle, arm angle and the tilt sensor, counts to degrees.
point 1 1000 1 1
readi2,2,'table.mg2'
examine, 2, , , , , num
num = num - 2
point 1 num 1 1
addc 2 -1200 2
multc 2 1/50 2                 ! 50 counts a degree
read, 60, 'limfr'
point 1 1
examine 60 limit
point 1 num
readi2 1 'arm.mg2'
MULTC 1 -360/limit 1
addc 1 360 1
shift 1 2 1 1
readi2,51,'tilt.mg2'
addc 51 150 51
multc 51 gain 51
read 63 'acoeff'
read 64 'bcoeff'
point 1 8
frar 63 a
frar 64 b
point 3 num
setto 1 num/3
pretty
end tilt

macro harm th work out
! out = sum of a(n) cos(n th) - n b(n) sin(n th), th in degrees.
multc th 0 out
do 20 n 1 8
multc th n work
cosfr work work+1 1
multc work+1 a(n) work+1
add work+1 out out
sinfr work work+2 1
multc work+2 -1*n*b(n) work+2
20: add work+2 out out
end harm
";

/// A Rhai macro beside them: the folder holds both kinds.
const SCALE_RHAI: &str = "// macro rscale f k\n// Multiply frame f by k (Rhai, called from a .mac script).\nmultc(f, k, f);\n";

/// The drive script a lab runs.
const DRIVE_MAC: &str = "\
! Drive one tilt trial.
tilt 0.0125
harm 1 20 30
move 51 40
rscale 40 2
sub 40 51 41
";

fn gain() -> f64 {
    0.0125
}

/// The frames the drive script should leave, computed here from the
/// counts with the rules of docs/commands.md, not by the engine.
fn expected() -> Vec<(usize, Vec<f64>)> {
    let num = N - 2;
    let c: Vec<(i16, i16, i16)> = (0..N).map(counts).collect();
    let f2: Vec<f64> = (0..num).map(|k| (c[k].0 as f64 - 1200.0) / 50.0).collect();
    let theta: Vec<f64> = (0..num)
        .map(|k| 360.0 - 360.0 * c[k].1 as f64 / LIMIT)
        .collect();
    // shift 1 2 1: D[i] = S[i-2]; the first two points keep their values.
    let f1: Vec<f64> = (0..num)
        .map(|k| if k < 2 { theta[k] } else { theta[k - 2] })
        .collect();
    let f51: Vec<f64> = (0..num).map(|k| (c[k].2 as f64 + 150.0) * gain()).collect();
    // harm over points 3..num (the range the macro leaves).
    let mut f30 = vec![0.0; num];
    for k in 2..num {
        let th = f1[k].to_radians();
        f30[k] = (1..=8)
            .map(|n| {
                let nf = n as f64;
                A[n - 1] * (nf * th).cos() - nf * B[n - 1] * (nf * th).sin()
            })
            .sum();
    }
    let f40: Vec<f64> = (0..num)
        .map(|k| if k < 2 { 0.0 } else { 2.0 * f51[k] })
        .collect();
    let f41: Vec<f64> = (0..num).map(|k| if k < 2 { 0.0 } else { f51[k] }).collect();
    vec![(1, f1), (2, f2), (30, f30), (40, f40), (41, f41), (51, f51)]
}

fn lab(dir: &Path) -> PathBuf {
    let lab = dir.join("lab");
    std::fs::create_dir_all(&lab).unwrap();
    std::fs::write(lab.join("sensors.mac"), LAB_MAC).unwrap();
    std::fs::write(lab.join("rscale.rhai"), SCALE_RHAI).unwrap();
    // A drive script kept in the folder defines no macro and is not loaded.
    std::fs::write(lab.join("drive.mac"), DRIVE_MAC).unwrap();
    lab
}

/// point,x,f… rows of a dump.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// A scratch folder `name` holding a trial (`trial/`) and the lab's macro
/// folder: the set-up of the port, translation and compare tests.
fn lab_and_trial(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = temp_dir(name);
    let trial = dir.join("trial");
    write_trial(&trial);
    let lab = lab(&dir);
    (dir, trial, lab)
}

/// The run succeeded, or its stderr says why not.
fn succeeded(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Two written files hold the same text.
fn same_text(a: &Path, b: &Path) {
    assert_eq!(
        std::fs::read_to_string(a).unwrap(),
        std::fs::read_to_string(b).unwrap()
    );
}

fn run_dump(script: &Path, data: &Path, macros: &Path, csv: &Path) -> std::process::Output {
    magic()
        .arg("run")
        .arg(script)
        .arg("--data")
        .arg(data)
        .arg("--macros")
        .arg(macros)
        .arg("--out")
        .arg(csv.parent().unwrap().join("out"))
        .args(["--dump", "1,2,30,40,41,51"])
        .arg("--dump-csv")
        .arg(csv)
        .output()
        .unwrap()
}

#[test]
fn a_lab_folder_runs_as_written_and_matches_an_independent_evaluation() {
    let (dir, trial, lab) = lab_and_trial("lab");
    let csv = dir.join("f.csv");
    let out = run_dump(&lab.join("drive.mac"), &trial, &lab, &csv);
    succeeded(&out);
    let (header, rows) = read_csv(&csv);
    assert_eq!(
        header,
        ["point", "x", "f1", "f2", "f30", "f40", "f41", "f51"]
    );
    // The dump covers the range the macros leave: points 3 to num.
    let num = N - 2;
    assert_eq!(rows.len(), num - 2);
    assert_eq!(rows[0][0], 3.0);
    for (col, (frame, want)) in expected().iter().enumerate() {
        for row in &rows {
            let k = row[0] as usize - 1;
            let got = row[2 + col];
            assert!(
                (got - want[k]).abs() <= 1e-12 * want[k].abs().max(1.0),
                "frame {frame} point {}: {got} vs {}",
                k + 1,
                want[k]
            );
        }
    }
    // setto 1 num/3 over points 3..num: real division, x at the last point is 38/3.
    let last = rows.last().unwrap();
    assert_eq!(last[0], num as f64);
    assert!((last[1] - 38.0 / 3.0).abs() < 1e-12, "{}", last[1]);
    assert!((rows[0][1] - 1.0).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The same macros ported to Rhai by hand, in the project's style.
const TILT_RHAI: &str = "// macro tilt gain
// Tilt sensor, ported to Rhai.
point(1, 1000);
readi2(2, \"table.mg2\");
let num = examine(2).n;
num = num - 2;
point(1, num);
addc(2, -1200, 2);
multc(2, 1.0 / 50.0, 2);
read(60, \"limfr\");
point(1, 1);
let limit = examine(60).mean;
point(1, num);
readi2(1, \"arm.mg2\");
multc(1, -360.0 / limit, 1);
addc(1, 360, 1);
shift(1, SHIFT, 1);
readi2(51, \"tilt.mg2\");
addc(51, 150, 51);
multc(51, gain, 51);
read(63, \"acoeff\");
read(64, \"bcoeff\");
point(1, 8);
let a = frar(63);
let b = frar(64);
point(3, num);
setto(1, num / 3.0);
";

const HARM_RHAI: &str = "// macro harm th work out
// Harmonic sum, ported to Rhai.
multc(th, 0, out);
for n in 1..=8 {
    multc(th, n, work);
    cosfr(work, work + 1, 1);
    multc(work + 1, a[n - 1], work + 1);
    add(work + 1, out, out);
    sinfr(work, work + 2, 1);
    multc(work + 2, -1 * n * b[n - 1], work + 2);
    add(work + 2, out, out);
}
";

const DRIVE_RHAI: &str =
    "// Drive one tilt trial.\ntilt(0.0125);\nharm(1, 20, 30);\nmove(51, 40);\nrscale(40, 2);\nsub(40, 51, 41);\n";

/// The port's macro folder and its drive script (kept outside the folder).
fn rhai_port(dir: &Path, shift: &str) -> (PathBuf, PathBuf) {
    let port = dir.join(format!("port-{}", shift.replace('.', "_")));
    std::fs::create_dir_all(&port).unwrap();
    let drive = dir.join(format!("drive-{}.rhai", shift.replace('.', "_")));
    std::fs::write(port.join("tilt.rhai"), TILT_RHAI.replace("SHIFT", shift)).unwrap();
    std::fs::write(port.join("harm.rhai"), HARM_RHAI).unwrap();
    std::fs::write(port.join("rscale.rhai"), SCALE_RHAI).unwrap();
    std::fs::write(&drive, DRIVE_RHAI).unwrap();
    (port, drive)
}

#[test]
fn the_classic_macros_and_their_rhai_port_give_identical_frames() {
    let (dir, trial, lab) = lab_and_trial("port");
    let (port, drive) = rhai_port(&dir, "2");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    let out = run_dump(&lab.join("drive.mac"), &trial, &lab, &a);
    succeeded(&out);
    let out = run_dump(&drive, &trial, &port, &b);
    succeeded(&out);
    same_text(&a, &b);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_translation_runs_to_the_same_frames_as_its_input() {
    let (dir, trial, lab) = lab_and_trial("translate");
    let translated = dir.join("translated");
    let out = magic()
        .arg("translate")
        .arg(lab.join("sensors.mac"))
        .arg("--out-dir")
        .arg(&translated)
        .output()
        .unwrap();
    succeeded(&out);
    // The drive script apart: a macro folder holds only macros.
    let script = dir.join("script");
    let out = magic()
        .arg("translate")
        .arg(lab.join("drive.mac"))
        .arg("--macros")
        .arg(&lab)
        .arg("--out-dir")
        .arg(&script)
        .output()
        .unwrap();
    succeeded(&out);
    let harm = std::fs::read_to_string(translated.join("harm.rhai")).unwrap();
    assert!(
        harm.starts_with("// macro harm th work out\n// out = sum"),
        "{harm}"
    );
    assert!(harm.contains("for n in 1..=8 {"), "{harm}");
    // a(n), checked: an array, n from 1 to its length.
    assert!(
        harm.contains("multc(work + 1, { let _i = n; if type_of(a) != \"array\""),
        "{harm}"
    );
    assert!(harm.contains("a[_i - 1] }, work + 1);"), "{harm}");
    let tilt = std::fs::read_to_string(translated.join("tilt.rhai")).unwrap();
    assert!(
        tilt.contains("multc(2, 1 / 50.0, 2); // 50 counts a degree"),
        "{tilt}"
    );
    assert!(tilt.contains("setto(1, num / 3.0);"), "{tilt}");
    assert!(tilt.contains("let num = examine(2).n;"), "{tilt}");
    assert!(tilt.contains("// pretty: no effect here"), "{tilt}");
    std::fs::write(translated.join("rscale.rhai"), SCALE_RHAI).unwrap();
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    let out = run_dump(&lab.join("drive.mac"), &trial, &lab, &a);
    succeeded(&out);
    // A script goes to DIR/scripts: DIR itself stays a macro folder.
    let out = run_dump(
        &script.join("scripts").join("drive.rhai"),
        &trial,
        &translated,
        &b,
    );
    succeeded(&out);
    same_text(&a, &b);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_lists_where_a_port_departs() {
    let (dir, trial, lab) = lab_and_trial("compare");
    // A port that delays the arm angle 2.5 points instead of 2.
    let (port, drive) = rhai_port(&dir, "2.5");
    let out = magic()
        .arg("compare")
        .arg(lab.join("drive.mac"))
        .arg(&drive)
        .arg("--data")
        .arg(&trial)
        .arg("--macros-a")
        .arg(&lab)
        .arg("--macros-b")
        .arg(&port)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    succeeded(&out);
    let row = |frame: usize| -> String {
        stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(&frame.to_string()))
            .unwrap_or_else(|| panic!("no row for frame {frame}:\n{stdout}"))
            .to_string()
    };
    // Only the arm angle and what is computed from it depart.
    for frame in [1, 30] {
        assert!(row(frame).contains("DEPARTS"), "{stdout}");
    }
    for frame in [2, 40, 41, 51, 60, 63, 64] {
        assert!(row(frame).ends_with("same"), "{frame}: {stdout}");
    }
    // The port with the listing's delay agrees everywhere.
    let (port2, drive2) = rhai_port(&dir, "2");
    let out = magic()
        .arg("compare")
        .arg(lab.join("drive.mac"))
        .arg(&drive2)
        .arg("--data")
        .arg(&trial)
        .arg("--macros-a")
        .arg(&lab)
        .arg("--macros-b")
        .arg(&port2)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    succeeded(&out);
    assert!(stdout.contains("\n0 of "), "{stdout}");
    // --check fails when a frame departs, and only then.
    let check = |drive: &Path, port: &Path| {
        magic()
            .arg("compare")
            .arg(lab.join("drive.mac"))
            .arg(drive)
            .arg("--data")
            .arg(&trial)
            .arg("--macros-a")
            .arg(&lab)
            .arg("--macros-b")
            .arg(port)
            .arg("--out")
            .arg(dir.join("out"))
            .arg("--check")
            .output()
            .unwrap()
    };
    assert!(check(&drive2, &port2).status.success());
    let out = check(&drive, &port);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("frames depart (--check)"), "{stderr}");
    // Without the lab's folder the classic script's `tilt` is unknown, named at its line.
    let out = magic()
        .arg("compare")
        .arg(lab.join("drive.mac"))
        .arg(&drive)
        .arg("--data")
        .arg(&trial)
        .arg("--out")
        .arg(dir.join("out2"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("drive.mac:2:1"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn session(macros: &Path, data: &Path) -> Session {
    Session::new(SessionOptions {
        data_dir: data.to_path_buf(),
        out_dir: data.join("out"),
        macro_dirs: vec![macros.to_path_buf()],
        ..SessionOptions::default()
    })
    .unwrap()
}

fn run_mac(s: &mut Session, dir: &Path, name: &str, text: &str) -> Result<(), String> {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let ast = classic::compile_file(s, &path, None).map_err(|e| e.rendered)?;
    s.run_ast(&ast).map(|_| ()).map_err(|e| e.rendered)
}

fn num(s: &Session, name: &str) -> f64 {
    let v = s.var(name).unwrap_or_else(|| panic!("no variable {name}"));
    v.as_float()
        .or_else(|_| v.as_int().map(|i| i as f64))
        .unwrap()
}

#[test]
fn every_form_of_the_line_syntax() {
    let dir = temp_dir("forms");
    let data = dir.join("data");
    std::fs::create_dir_all(&data).unwrap();
    std::fs::write(data.join("four"), "1\n2\n3\n4\n").unwrap();
    let macros = dir.join("m");
    std::fs::create_dir_all(&macros).unwrap();
    std::fs::write(
        macros.join("forms.mac"),
        "\
! Arithmetic ifs, loops with a step, exits and a backward jump.
macro sign x
if x neg zer pos
neg: s = -1
exit
zer: s = 0
if 1 exit exit exit
pos: s = 1
end sign
macro steps
total = 0
do 5 k 10 1 -3
total = total + k
5: continue
end steps
macro fact n
! n! by a backward jump
f = 1
again: if n-1 done done more
more: f = f*n
n = n - 1
if 0 x again x
x: exit
done: continue
end fact
Macro Upper P
u = p*2
END upper
",
    )
    .unwrap();
    // A Rhai macro beside them, calling a classic one.
    std::fs::write(
        macros.join("twice.rhai"),
        "// macro twice k\n// Twice k factorial, through the classic fact.\nfact(k);\nlet f2 = f * 2;\n",
    )
    .unwrap();
    let mut s = session(&macros, &data);
    // Classic script -> Rhai macro -> classic macro: 2 * 3! = 12.
    run_mac(&mut s, &dir, "t.mac", "twice 3\n").unwrap();
    assert_eq!(num(&s, "f2"), 12.0);
    // (script, variable, value after it): signs negative, zero, positive;
    // `do` with a negative step, 10 + 7 + 4 + 1; a loop made of jumps,
    // 5! = 120; case-insensitive names, the parameter as written in the
    // macro line.
    let cases = [
        ("sign -2.5\n", "s", -1.0),
        ("sign 0\n", "s", 0.0),
        ("sign 7\n", "s", 1.0),
        ("steps\n", "total", 22.0),
        ("fact 5\n", "f", 120.0),
        ("UPPER 4\n", "u", 8.0),
    ];
    for (i, (script, var, want)) in cases.into_iter().enumerate() {
        run_mac(&mut s, &dir, &format!("case{i}.mac"), script).unwrap();
        assert_eq!(num(&s, var), want, "{script:?}");
    }
    // examine's slots: mean, min, max, sample std, points; a(n) from frar;
    // `*` and `/` before `+` and `-`; real division; both comma forms.
    run_mac(
        &mut s,
        &dir,
        "e.mac",
        "\
point 1 4
read,1,'four'
examine 1 m lo hi sd n
examine, 1, , , , , count
frar 1 arr
y=arr(2)+arr(4)*3-6/4
z = 7/2
w = -1*arr(1)/2 + 2*3
",
    )
    .unwrap();
    for (var, want) in [
        ("m", 2.5),
        ("lo", 1.0),
        ("hi", 4.0),
        ("n", 4.0),
        ("count", 4.0),
        ("y", 2.0 + 12.0 - 1.5),
        ("z", 3.5),
        ("w", 5.5),
    ] {
        assert_eq!(num(&s, var), want, "{var}");
    }
    assert!((num(&s, "sd") - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    // A Rhai script calls a classic macro and sees what it set.
    let _ = s.run_source("r.rhai", "fact(4); let g4 = f * 2;").unwrap();
    assert_eq!(num(&s, "g4"), 48.0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `magic run` on a `.mac` script (with a macro folder) and returns stderr.
fn run_error(dir: &Path, script: &str, macro_file: Option<&str>) -> String {
    let macros = dir.join("m");
    let _ = std::fs::remove_dir_all(&macros);
    std::fs::create_dir_all(&macros).unwrap();
    if let Some(text) = macro_file {
        std::fs::write(macros.join("lab.mac"), text).unwrap();
    }
    let path = dir.join("s.mac");
    std::fs::write(&path, script).unwrap();
    let out = magic()
        .arg("run")
        .arg(&path)
        .arg("--data")
        .arg(dir)
        .arg("--macros")
        .arg(&macros)
        .arg("--out")
        .arg(dir.with_extension("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("internal error"), "{stderr}");
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "{stderr}"
    );
    stderr
}

#[test]
fn errors_name_the_mac_file_line_and_column_with_a_caret() {
    let dir = temp_dir("errors");
    let s = dir.join("s.mac").display().to_string();
    let m = dir.join("m").join("lab.mac").display().to_string();
    // (script, the macro folder's lab.mac, what the one error must hold):
    // `{s}` stands for the script's path, `{m}` for lab.mac's.
    let cases: &[(&str, Option<&str>, &[&str])] = &[
        // An unknown command suggests the nearest name.
        (
            "point 1 4\nmulto 1 2 3\n",
            None,
            &[
                "no command or macro `multo`",
                "(did you mean `mult` or `multc`?)",
                "--> {s}:2:1",
                "2 | multo 1 2 3\n  | ^",
            ],
        ),
        // An `if` to a missing label, at load, at the label.
        (
            "x = 1\n",
            Some("macro m\nif x a b c\na: continue\nb: continue\nend m\n"),
            &["no line is labelled `c:`", "--> {m}:2:10"],
        ),
        // A macro without its end, and a wrong end.
        (
            "x = 1\n",
            Some("macro m\nx = 1\n"),
            &["macro m has no `end m`", "--> {m}:1:1"],
        ),
        (
            "x = 1\n",
            Some("macro m\nx = 1\nend other\n"),
            &["must read `end m`"],
        ),
        // No blanks inside an argument's arithmetic.
        (
            "addc 1 2 *3 4\n",
            None,
            &["`*` cannot start a value", "--> {s}:1:10"],
        ),
        // A runtime error inside a classic macro: the macro's line, and
        // where it was called.
        (
            "! drive\npoint 1 3\nbad 2\n",
            Some("macro bad f\n! reads a frame never written\naddc f 1 3\nend bad\n"),
            &[
                "frame 2",
                "--> {m}:3:1",
                "3 | addc f 1 3",
                "= in macro bad, called at {s}:3:5",
            ],
        ),
        // An unknown variable in an argument points at it.
        (
            "point 1 2\naddc 1 -1*nope 2\n",
            None,
            &["nope", "--> {s}:2:11"],
        ),
        // A macro called with the wrong number of arguments.
        (
            "m 1 2\n",
            Some("macro m a\nx = a\nend m\n"),
            &["macro m takes 1 argument (a), found 2"],
        ),
        // A jump into a loop.
        (
            "x = 1\n",
            Some("macro m\nif 1 in in in\ndo 9 k 1 2\nin: x = k\n9: continue\nend m\n"),
            &["may not enter or leave a loop"],
        ),
        // A script may not define macros.
        ("macro m\nend m\n", None, &["a script cannot define macros"]),
    ];
    for (script, macro_file, wanted) in cases {
        let e = run_error(&dir, script, *macro_file);
        for want in *wanted {
            let want = want.replace("{s}", &s).replace("{m}", &m);
            assert!(e.contains(&want), "{script:?}: no {want:?} in\n{e}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mutated classic files never panic the reader or the translator, and
/// whatever translates compiles as Rhai: every mistake is the reader's own
/// located error, never a confusing one from the Rhai parser.
#[test]
fn mutated_files_give_located_errors_and_translations_that_compile() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(14);
    let mut session = Session::new(SessionOptions::default()).unwrap();
    let known = classic::signatures(session.macros());
    let seeds = [
        LAB_MAC,
        DRIVE_MAC,
        "macro f n\nx = 1\nagain: if n-1 d d m\nm: x = x*n\nn = n-1\nif 0 e again e\ne: exit\nd: continue\nend f\n",
        "macro s\ndo 5 k 10 1 -3\ntotal = total + k\nif k-4 5 q 5\nq: exit\n5: continue\nend s\n",
        "point 1 4\nread,1,'four'\nexamine 1 m lo hi sd n\nfrar 1 arr\ny=arr(2)+arr(4)*3-6/4\n",
    ];
    let alphabet: Vec<char> = " \t,'!:()*/+-=.0123456789aenxz\n".chars().collect();
    let (mut translated, mut refused) = (0, 0);
    for round in 0..3000 {
        let mut text: Vec<char> = seeds[round % seeds.len()].chars().collect();
        for _ in 0..rng.gen_range(1..4) {
            let at = rng.gen_range(0..text.len());
            match rng.gen_range(0..3) {
                0 => {
                    text.remove(at);
                }
                1 => text.insert(at, alphabet[rng.gen_range(0..alphabet.len())]),
                _ => text[at] = alphabet[rng.gen_range(0..alphabet.len())],
            }
        }
        let text: String = text.into_iter().collect();
        match classic::translate_file("m.mac", "m", &text, &known) {
            Err(e) => {
                refused += 1;
                let loc = e
                    .location
                    .as_ref()
                    .unwrap_or_else(|| panic!("{text:?}: {e}"));
                assert_eq!(loc.file, "m.mac");
                assert!(e.rendered.contains(" | "), "no excerpt: {}", e.rendered);
            }
            Ok(files) => {
                translated += 1;
                for (name, rhai) in files {
                    if let Err(e) = session.compile(&name, &rhai) {
                        panic!("{text:?} translated to Rhai that does not compile:\n{rhai}\n{e}");
                    }
                }
            }
        }
    }
    assert!(
        translated > 300 && refused > 300,
        "{translated} / {refused}"
    );
}

#[test]
fn batch_and_syntax_magic_take_classic_scripts() {
    let dir = temp_dir("batch");
    let lab = lab(&dir);
    for t in ["t1", "t2"] {
        write_trial(&dir.join("trials").join(t));
    }
    let out = magic()
        .arg("batch")
        .arg("--script")
        .arg(lab.join("drive.mac"))
        .arg("--macros")
        .arg(&lab)
        .arg("--out")
        .arg(dir.join("out"))
        .arg(dir.join("trials").join("t1"))
        .arg(dir.join("trials").join("t2"))
        .output()
        .unwrap();
    succeeded(&out);
    let summary = std::fs::read_to_string(dir.join("out").join("summary.csv")).unwrap();
    assert_eq!(
        summary.lines().filter(|l| l.contains(",ok,")).count(),
        2,
        "{summary}"
    );
    // Any file name, read as MAGIC's syntax when asked.
    let script = dir.join("drive.txt");
    std::fs::write(&script, "point 1 2\nx = 7/2\nexit\nx = 0\n").unwrap();
    let run = |syntax: Option<&str>| {
        let mut c = magic();
        c.arg("run").arg(&script).arg("--data").arg(&dir);
        c.arg("--out").arg(dir.with_extension("o"));
        if let Some(s) = syntax {
            c.args(["--syntax", s]);
        }
        c.output().unwrap()
    };
    let out = run(Some("magic"));
    succeeded(&out);
    let out = run(None);
    assert!(
        !out.status.success(),
        "read as Rhai it is not a valid script"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_huge_or_binary_macro_file_is_refused_naming_it() {
    let dir = temp_dir("huge");
    let macros = dir.join("m");
    std::fs::create_dir_all(&macros).unwrap();
    let huge = macros.join("huge.mac");
    // Sparse: the reader refuses it from its length, unread.
    let f = std::fs::File::create(&huge).unwrap();
    f.set_len(magic::script::macros::MAX_MACRO_BYTES + 1)
        .unwrap();
    drop(f);
    let err = magic::macro_sources::load(std::slice::from_ref(&macros))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("huge.mac") && err.contains("more than the limit"),
        "{err}"
    );
    std::fs::remove_file(&huge).unwrap();
    std::fs::write(macros.join("bin.mac"), b"macro b\n\xff\xfe\nend b\n").unwrap();
    let err = magic::macro_sources::load(std::slice::from_ref(&macros))
        .unwrap_err()
        .to_string();
    assert!(err.contains("bin.mac") && err.contains("line 2"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_repl_runs_a_mac_file() {
    use std::io::Write;
    let (dir, trial, lab) = lab_and_trial("repl");
    let mut child = magic()
        .arg("repl")
        .arg("--data")
        .arg(&trial)
        .arg("--macros")
        .arg(&lab)
        .arg("--out")
        .arg(dir.join("out"))
        .env("MAGIC_CONFIG_DIR", dir.join("config"))
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let script = lab.join("drive.mac").display().to_string();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(format!(":run {script}\nnum\nexamine(41).max\n").as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    succeeded(&out);
    assert!(
        stdout.lines().any(|l| l.trim() == (N - 2).to_string()),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_docs_list_every_commands_classic_form() {
    let docs = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/classic-syntax.md"
    ))
    .unwrap();
    let table = classic::command_forms_markdown();
    assert!(
        docs.contains(&table),
        "docs/classic-syntax.md is out of step; the table should read:\n{table}"
    );
    // Every command name translates (none is unknown to the classic reader).
    let known = classic::signatures(Session::new(SessionOptions::default()).unwrap().macros());
    for name in magic::script::catalog::command_names() {
        let line = format!("{name} 1 2 3\n");
        if let Err(e) = classic::translate_file("c.mac", "c", &line, &known) {
            assert!(!e.message.contains("no command or macro"), "{name}: {e}");
        }
    }
}
