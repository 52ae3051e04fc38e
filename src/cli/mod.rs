//! The command line: parses arguments (clap) and dispatches to the library.
//! Nothing here computes; every subcommand is a thin call into a module.

mod batch;
mod characterise;
mod classic;
mod error;
mod paper;
mod repl;
mod run;
mod set;
mod sweep;
mod trial;

use clap::{Args, Parser, Subcommand};
use error::CliResult;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "magic", version, disable_help_subcommand = true, about = "MAGIC reborn: analyse Ferris-wheel sensor-rig trials the way DREP TM 90-14 did", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a script (and the macros it calls) on one trial folder.
    Run(run::RunArgs),
    /// Run one script over many trial folders in parallel, with summary.csv.
    Batch(batch::BatchArgs),
    /// An interactive prompt: commands, macros and frames kept between lines.
    Repl(repl::ReplArgs),
    /// Simulate a trial on the rig's digital twin and write its folder.
    Simulate(trial::SimulateArgs),
    /// Fit the arm's speed (the memo's FORTRAN step): writes acoeff, bcoeff, freq.
    Armfit(trial::ArmfitArgs),
    /// Simulate the memo's trials and draw Figures 5, 7-17 and 19-30 with a report.
    Paper(paper::PaperArgs),
    /// List the built-in and user macros with a one-line summary each.
    Macros(MacroArgs),
    /// List every script command, or show one in full.
    Help(HelpArgs),
    /// Print (or write) the Rhai equivalent of a MAGIC line-syntax file (.mac).
    Translate(classic::TranslateArgs),
    /// Run two scripts or macros (either syntax) on one trial; report each frame's largest difference.
    Compare(classic::CompareArgs),
    /// A Bode sweep on the twin: one trial per table frequency, gain and phase against the model, bode.csv and bode.png.
    Sweep(sweep::SweepArgs),
    /// A sensor's calibration sheet from rig trials (planned on the twin, or recorded), each estimate with its standard error.
    Characterise(characterise::CharacteriseArgs),
    /// List the shipped sensor files (for --sensor NAME): name, channels, description.
    Sensors,
}

#[derive(Args)]
struct MacroArgs {
    /// Extra macro folder, searched before the built-ins (repeatable).
    #[arg(long = "macros", value_name = "DIR")]
    macro_dirs: Vec<PathBuf>,
}

#[derive(Args)]
struct HelpArgs {
    /// A command name, for its full rules.
    command: Option<String>,
    /// Print the whole command reference as Markdown (docs/commands.md).
    #[arg(long)]
    markdown: bool,
}

/// Entry point of the binary: never lets a panic's backtrace reach a user.
pub fn main() -> ExitCode {
    // A closed standard output (`magic run … | head`) ends magic quietly, as
    // it ends any Unix filter, instead of a panic in `println!`.
    #[cfg(unix)]
    // SAFETY: restoring the default action of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    std::panic::set_hook(Box::new(|info| {
        eprintln!("magic: internal error: {info}\nThis is a bug in magic; please report it with the command you ran.");
    }));
    let cli = Cli::parse();
    let result = dispatch(cli.command);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("{message}");
            ExitCode::FAILURE
        }
    }
}

fn dispatch(command: Command) -> CliResult {
    match command {
        Command::Run(args) => run::run(args),
        Command::Batch(args) => batch::batch(args),
        Command::Repl(args) => repl::repl(args),
        Command::Simulate(args) => trial::simulate(args),
        Command::Armfit(args) => trial::armfit(args),
        Command::Paper(args) => paper::paper(args),
        Command::Macros(args) => list_macros(args),
        Command::Help(args) => help(args),
        Command::Translate(args) => classic::translate(args),
        Command::Compare(args) => classic::compare(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Characterise(args) => characterise::characterise(args),
        Command::Sensors => trial::sensors(),
    }
}

/// For library callers (the Python package's `simulate` and `sweep`): one
/// command line, without the program's name, parsed and run as the binary
/// runs it: the same defaults, checks and files, and the same lines on
/// standard output. The error is the text the binary would print.
pub fn run_command(args: &[std::ffi::OsString]) -> Result<(), String> {
    let argv = std::iter::once(std::ffi::OsString::from("magic")).chain(args.iter().cloned());
    let cli = Cli::try_parse_from(argv).map_err(|e| e.to_string().trim_end().to_string())?;
    dispatch(cli.command).map_err(|e| e.to_string())
}

/// `text` broken at spaces into lines of at most `width` characters, the
/// lines after the first starting with `indent`.
fn wrap(text: &str, width: usize, indent: &str) -> String {
    let mut out = String::new();
    let mut line = 0;
    for word in text.split_whitespace() {
        let len = word.chars().count();
        if line > 0 && line + 1 + len > width {
            out.push('\n');
            out.push_str(indent);
            line = 0;
        } else if line > 0 {
            out.push(' ');
            line += 1;
        }
        out.push_str(word);
        line += len;
    }
    out
}

/// Says on stderr which built-in macros a user folder replaces (from
/// `--macros` or, easily forgotten, `MAGIC_MACROS`), given the macros a
/// session loaded. Nothing when none.
pub(crate) fn note_shadowed_macros(defs: &[crate::script::MacroDef]) {
    for (name, origin) in crate::script::macros::shadowed_builtins(defs) {
        eprintln!("note: macro `{name}` from {origin} replaces the built-in `{name}`");
    }
}

/// For fuzzing: parses `args` as the command line and, for `run`, returns
/// the `--dump` frame list its checks accept (None when anything refuses).
/// Runs nothing and writes nothing.
pub fn checked_dump_list(args: &[&str]) -> Option<Vec<i64>> {
    let cli = Cli::try_parse_from(args).ok()?;
    match cli.command {
        Command::Run(run) => {
            run.limits.limits().ok()?;
            run::parse_frame_list(run.dump.as_deref()?).ok()
        }
        Command::Batch(batch) => {
            batch.limits.limits().ok()?;
            None
        }
        _ => None,
    }
}

fn list_macros(args: MacroArgs) -> CliResult {
    let mut dirs = args.macro_dirs;
    dirs.extend(crate::script::macros::env_dirs());
    let defs = crate::macro_sources::load(&dirs)?;
    let width = defs
        .iter()
        .map(|d| d.name.len() + d.params.join(" ").len() + 1)
        .max()
        .unwrap_or(0);
    for def in defs {
        let call = printable(&format!("{} {}", def.name, def.params.join(" ")));
        let origin = if def.builtin {
            "built in".to_string()
        } else {
            printable(&def.origin)
        };
        println!("{call:width$}  {}  [{origin}]", printable(&def.summary));
    }
    Ok(())
}

/// Text from a user's file made safe for the terminal: control characters
/// (an escape sequence in a macro's summary could move the cursor, retitle
/// the window or hide text) shown escaped, as `\u{1b}`.
pub(crate) fn printable(text: &str) -> String {
    if text.chars().any(char::is_control) {
        text.chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_debug().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect()
    } else {
        text.to_string()
    }
}

fn help(args: HelpArgs) -> CliResult {
    if args.markdown {
        print!("{}", crate::script::catalog::markdown());
        return Ok(());
    }
    print!("{}", help_text(args.command.as_deref())?);
    Ok(())
}

/// `magic help [COMMAND]` and the REPL's `:help [COMMAND]`.
pub(crate) fn help_text(command: Option<&str>) -> Result<String, String> {
    use crate::script::catalog;
    use std::fmt::Write;
    let mut out = String::new();
    match command {
        Some(name) => {
            if let Some(c) = catalog::find(name) {
                let _ = writeln!(
                    out,
                    "{}\n\n  {}\n\n  {}",
                    c.signature,
                    wrap(c.summary, 76, "  "),
                    wrap(c.rules, 76, "  ")
                );
                return Ok(out);
            }
            // A macro: its header, parameters and the file it came from.
            let mut dirs = Vec::new();
            dirs.extend(crate::script::macros::env_dirs());
            let defs = crate::macro_sources::load(&dirs).unwrap_or_default();
            if let Some(def) = defs.iter().find(|d| d.name == name) {
                let origin = printable(&if def.builtin {
                    format!("built in, {}", def.origin)
                } else {
                    def.origin.clone()
                });
                let _ = writeln!(
                    out,
                    "macro {}({})\n\n  {}\n\n  from {origin}; `magic macros` lists them all",
                    printable(&def.name),
                    printable(&def.params.join(", ")),
                    wrap(&printable(&def.summary), 76, "  ")
                );
                if def.builtin && def.name == "accs" {
                    let _ = write!(
                        out,
                        "\n{}\n  {}\n",
                        catalog::accs_frames_text(),
                        wrap(catalog::ACCS_RATE_NOTE, 76, "  ")
                    );
                }
                return Ok(out);
            }
            let names: Vec<String> = catalog::command_names()
                .map(str::to_string)
                .chain(defs.iter().map(|d| d.name.clone()))
                .collect();
            let near: Vec<&str> = names
                .iter()
                .map(String::as_str)
                .filter(|n| strsim::levenshtein(n, name) <= 2)
                .take(3)
                .collect();
            return Err(if near.is_empty() {
                format!("no command or macro named `{name}`; `magic help` lists them")
            } else {
                format!(
                    "no command or macro named `{name}` (did you mean {}?); `magic help` lists them",
                    near.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(" or ")
                )
            });
        }
        None => {
            let width = catalog::COMMANDS
                .iter()
                .map(|c| c.signature.chars().count())
                .max()
                .unwrap_or(0);
            let mut group = None;
            for c in catalog::COMMANDS {
                if group != Some(c.group) {
                    group = Some(c.group);
                    let _ = writeln!(out, "\n{}:", c.group.title());
                }
                // Long signatures get the summary on the next line, so no
                // line is wider than about 100 columns.
                if width <= 40 || c.signature.chars().count() <= 40 {
                    let pad = width.min(40).saturating_sub(c.signature.chars().count());
                    let indent = " ".repeat(4 + width.min(40));
                    let _ = writeln!(
                        out,
                        "  {}{}  {}",
                        c.signature,
                        " ".repeat(pad),
                        wrap(c.summary, 96 - width.min(40), &indent)
                    );
                } else {
                    let _ = writeln!(
                        out,
                        "  {}\n      {}",
                        c.signature,
                        wrap(c.summary, 90, "      ")
                    );
                }
            }
            let _ = writeln!(
                out,
                "\nMacros are listed by `magic macros`; `magic help COMMAND` shows the full rules."
            );
        }
    }
    Ok(out)
}
