//! The figures of issue 12 (speed), each the median of repeated runs:
//!
//! 1. the 40-frame CSV dump of a 2048-point Watson trial, in process
//!    (`writecsv` of frames 1-40 after examples/watson.rhai);
//! 2. `accs` at 2048 points in process (the Rhai macro, as `magic run`
//!    calls it);
//! 3. a frame expression at 1 M points: `calc(26, "f20*cosd(f5) -
//!    f24*sind(f5)")`, the same as five commands, and NumPy's whole-array
//!    form (benches/numpy_calc.py, when python3 with NumPy is installed);
//! 4. whole processes of the release binary (target/release/magic, built
//!    by `cargo build --release`): `--version`, an empty script,
//!    examples/watson.rhai, and with `--dump 1-40`.
//!
//!     cargo build --release && cargo bench --bench speed

mod common;

use common::time;
use magic::rig::{SensorKind, TableKind, TrialSpec};
use magic::script::{Session, SessionOptions};
use std::path::{Path, PathBuf};
use std::process::Command;

fn trial(root: &Path) -> PathBuf {
    let dir = root.join("trial");
    if !dir.join("freq").is_file() {
        let _ = std::fs::remove_dir_all(&dir);
        let spec = TrialSpec::new(SensorKind::Watson, TableKind::Horiz, 0.1, 0.05);
        magic::rig::simulate(&spec, &dir, false).expect("simulate");
        magic::armfit::armfit_folder(&dir).expect("armfit");
    }
    dir
}

fn session(data: &Path, out: &Path) -> Session {
    Session::new(SessionOptions {
        data_dir: data.to_path_buf(),
        out_dir: out.to_path_buf(),
        ..SessionOptions::default()
    })
    .expect("session")
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/speed-bench");
    let out = root.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let data = trial(&root);
    let watson = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/watson.rhai");

    // 0. Start-up in process: the engine, the command table, the macros
    // loaded and compiled (what every `magic run` does before the script).
    let startup = time(30, || {
        std::hint::black_box(session(&data, &out));
    });
    let compile_macros = time(30, || {
        let mut s = session(&data, &out);
        for (name, text) in magic::script::macros::BUILTIN {
            std::hint::black_box(s.compile(name, text).expect(name));
        }
    }) - startup;
    println!("startup: Session::new in process {startup:.3} ms (compiling the built-in macros again: {compile_macros:.3} ms)");

    // 1. The dump.
    let mut s = session(&data, &out);
    let ast = s.compile_file(&watson).expect("compile");
    let _ = s.run_ast(&ast).expect("watson");
    let frames: Vec<i64> = (1..=40).collect();
    let csv = out.join("dump.csv");
    let dump = time(30, || s.workspace().writecsv(&csv, &frames).expect("dump"));
    let bytes = std::fs::metadata(&csv).unwrap().len();
    let mut text: Vec<u8> = Vec::with_capacity(bytes as usize);
    let formatting = time(30, || {
        text.clear();
        s.workspace()
            .write_table_to("bench", &frames, |fill| {
                fill(&mut text).map_err(|e| magic::frames::FrameError::Invalid {
                    command: "bench",
                    message: e.to_string(),
                })
            })
            .expect("dump");
    });
    println!("dump: 40 frames x 2048 points to CSV in process: {dump:.3} ms to a file ({bytes} bytes), {formatting:.3} ms of it formatting (into memory)");

    // 2. accs in process: the macro as a script calls it, on the frames
    // watson() left (accs rewrites its own frames every time).
    let accs = s.compile("bench.rhai", "accs(freq);").expect("compile");
    let freq = s
        .run_source("f.rhai", "point(1, 1); examine(60).mean")
        .unwrap();
    s.set_var("freq", freq);
    let accs_ms = time(50, || {
        let _ = s.run_ast(&accs).expect("accs");
    });
    println!("accs: 2048 points, in process (Rhai macro): {accs_ms:.3} ms");

    // 3. calc against commands and NumPy at 1 M points.
    let n = 1_000_000usize;
    let s = session(&data, &out);
    {
        let mut ws = s.workspace_mut();
        ws.set_max_values(64 * n);
        let f = |g: &dyn Fn(f64) -> f64| (0..n).map(|i| g(i as f64)).collect::<Vec<f64>>();
        ws.set_frame("bench", 5, f(&|i| (i * 0.137) % 360.0 - 180.0))
            .unwrap();
        ws.set_frame("bench", 20, f(&|i| (i * 0.001).sin() * 0.3))
            .unwrap();
        ws.set_frame("bench", 24, f(&|i| (i * 0.0007).cos() * 0.2))
            .unwrap();
        ws.point(1, n as i64).unwrap();
    }
    let formula = "f20*cosd(f5) - f24*sind(f5)";
    let calc_ms = time(15, || s.workspace_mut().calc(26, formula).expect("calc"));
    let commands_ms = time(15, || {
        let mut ws = s.workspace_mut();
        ws.sincosfr(5, 8, 9, true).unwrap();
        ws.mult(20, 9, 27).unwrap();
        ws.mult(24, 8, 28).unwrap();
        ws.sub(27, 28, 28).unwrap();
    });
    let (sum, worst) = {
        let ws = s.workspace();
        let (a, b) = (ws.values("b", 26).unwrap(), ws.values("b", 28).unwrap());
        let worst = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        (a.iter().sum::<f64>(), worst)
    };
    assert!(worst == 0.0, "calc and the commands differ by {worst}");
    println!("calc: {formula} at {n} points: {calc_ms:.2} ms; as commands (sincosfr, mult, mult, sub): {commands_ms:.2} ms; sum {sum:.12e}");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/numpy_calc.py");
    match Command::new("python3")
        .arg(&script)
        .arg(n.to_string())
        .output()
    {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            let ms: Option<f64> = text.split_whitespace().nth(1).and_then(|v| v.parse().ok());
            match ms {
                Some(ms) => println!(
                    "numpy: the same whole-array at {n} points: {ms:.2} ms; ratio NumPy/calc {:.2} ({})",
                    ms / calc_ms,
                    text.trim()
                ),
                None => println!("numpy: unexpected output {text}"),
            }
        }
        _ => println!("numpy: python3 with NumPy not found, skipped (pip install numpy)"),
    }

    // 4. Whole processes.
    let bin = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/release/magic");
    if !bin.is_file() {
        println!(
            "process: {} missing: cargo build --release first",
            bin.display()
        );
        return;
    }
    let empty = out.join("empty.rhai");
    std::fs::write(&empty, "").unwrap();
    let dump_csv = out.join("process-dump.csv");
    // Wall time moves with the machine's load; the child's own CPU time
    // (user + system, from getrusage of the reaped children) much less.
    let cpu_runs = |runs: usize, args: &[&std::ffi::OsStr]| {
        let mut wall = Vec::new();
        let mut cpu = Vec::new();
        for i in 0..=runs {
            let before = children_cpu_ms();
            let t = std::time::Instant::now();
            let o = Command::new(&bin).args(args).output().expect("spawn");
            let ms = t.elapsed().as_secs_f64() * 1e3;
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            if i > 0 {
                wall.push(ms);
                cpu.push(children_cpu_ms() - before);
            }
        }
        (common::median(wall), common::median(cpu))
    };
    let run = |args: &[&std::ffi::OsStr]| {
        let (wall, cpu) = cpu_runs(20, args);
        println!("  {:?}: {wall:.2} ms wall, {cpu:.2} ms CPU", args.first());
        wall
    };
    let (d, o) = (data.as_os_str(), out.as_os_str());
    let version = run(&["--version".as_ref()]);
    let empty_ms = run(&[
        "run".as_ref(),
        empty.as_os_str(),
        "--data".as_ref(),
        d,
        "--out".as_ref(),
        o,
    ]);
    let watson_ms = run(&[
        "run".as_ref(),
        watson.as_os_str(),
        "--data".as_ref(),
        d,
        "--out".as_ref(),
        o,
    ]);
    let dump_ms = run(&[
        "run".as_ref(),
        watson.as_os_str(),
        "--data".as_ref(),
        d,
        "--out".as_ref(),
        o,
        "--dump".as_ref(),
        "1-40".as_ref(),
        "--dump-csv".as_ref(),
        dump_csv.as_os_str(),
    ]);
    println!(
        "process: --version {version:.2} ms; empty script {empty_ms:.2} ms; watson.rhai {watson_ms:.2} ms; with --dump 1-40 {dump_ms:.2} ms"
    );

    // 5. The twin against the analysis of its trial (issue 28): `magic
    // simulate` of a 2048-point Watson trial, whole process, beside the
    // watson.rhai run above.
    let sim_out = root.join("simulated");
    let (sim_wall, sim_cpu) = cpu_runs(
        5,
        &[
            "simulate".as_ref(),
            "--sensor".as_ref(),
            "watson".as_ref(),
            "--table".as_ref(),
            "horiz".as_ref(),
            "--arm-hz".as_ref(),
            "0.1".as_ref(),
            "--table-hz".as_ref(),
            "0.05".as_ref(),
            "--overwrite".as_ref(),
            "--out".as_ref(),
            sim_out.as_os_str(),
        ],
    );
    let (watson_wall, watson_cpu) = cpu_runs(
        20,
        &[
            "run".as_ref(),
            watson.as_os_str(),
            "--data".as_ref(),
            d,
            "--out".as_ref(),
            o,
        ],
    );
    // The simulation's kinematics run beside its arm and sensor passes (two
    // threads), so its wall and CPU ratios differ: both are printed.
    println!(
        "process: simulate 2048 points {sim_wall:.1} ms wall, {sim_cpu:.1} ms CPU: {:.1}x the watson.rhai run's wall ({watson_wall:.2} ms), {:.1}x its CPU ({watson_cpu:.2} ms; goal <= 4x)",
        sim_wall / watson_wall,
        sim_cpu / watson_cpu
    );
}

/// CPU time (user + system, ms) of every child reaped so far.
#[cfg(not(unix))]
fn children_cpu_ms() -> f64 {
    f64::NAN
}

/// CPU time (user + system, ms) of every child reaped so far.
#[cfg(unix)]
fn children_cpu_ms() -> f64 {
    // SAFETY: getrusage writes the struct it is given and nothing else.
    let usage = unsafe {
        let mut usage: libc::rusage = std::mem::zeroed();
        libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage);
        usage
    };
    let ms = |t: libc::timeval| t.tv_sec as f64 * 1e3 + t.tv_usec as f64 / 1e3;
    ms(usage.ru_utime) + ms(usage.ru_stime)
}
