//! One interpreter session: the engine with every command registered, the
//! shared scope, the workspace, and the limits a run is held to.
//!
//! Rules kept here: one `Engine` per session, built once; every script and
//! macro runs in the session's one `Scope` (MAGIC's globals); the memo's
//! constants are pushed as constants and never replaced; `print`, `debug`,
//! time and operations are metered on every run.

use super::macro_call::{macro_arity, refuse_dotted_macro, register_macro_call};
use super::shared::Shared;
use super::{catalog, macros, trial, MacroDef, Sandbox, ScriptError};
use super::{Limits, SessionOptions, CONSTANTS, G, MAX_CALL_DEPTH};
use crate::frames::Workspace;
use rhai::{Dynamic, Engine, EvalAltResult, Position, Scope, AST};
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::Instant;

/// How deep Rhai's parser lets expressions and blocks nest, at a script's
/// top level and inside a function: past it a script is a syntax error
/// (with its place), long before the parser's recursion could reach the
/// end of the native stack (15 000 parentheses aborted the process when
/// nothing bounded them). The classic reader bounds its own values and
/// loops before it writes Rhai (docs/classic-syntax.md).
pub const MAX_EXPR_DEPTH: usize = 128;
pub const MAX_FUNCTION_EXPR_DEPTH: usize = 64;

/// Most bytes `print` and `debug` may write in one run: past this a
/// runaway loop of prints is stopped, as an endless loop is.
pub const MAX_PRINT_BYTES: u64 = 64 << 20;

/// One interpreter session: an engine, the shared scope, the workspace.
pub struct Session {
    engine: Engine,
    scope: Scope<'static>,
    shared: Rc<Shared>,
    macro_defs: Vec<MacroDef>,
    /// Source text by file label, for error excerpts.
    sources: HashMap<String, String>,
}

impl Session {
    /// Refuses limits no session may run with (checked before any macro
    /// folder is read, so this error comes first).
    pub fn check_limits(limits: &Limits) -> Result<(), ScriptError> {
        if limits.max_call_levels > MAX_CALL_DEPTH {
            return Err(ScriptError::plain(format!(
                "the call-depth limit (--max-call-depth) is {}, more than the {MAX_CALL_DEPTH} the native stack safely allows",
                limits.max_call_levels
            )));
        }
        Ok(())
    }

    /// Builds the engine, registers the commands and compiles the macros
    /// given, already in Rhai (`macro_dirs`: the folders they were read
    /// from, which the sandbox keeps writes out of). `Session::new`, which
    /// reads the folders first, lives in `crate::macro_sources`: reading
    /// them needs the classic reader, which sits above this layer.
    pub fn with_macros(
        options: SessionOptions,
        macro_dirs: &[PathBuf],
        macro_defs: Vec<MacroDef>,
    ) -> Result<Session, ScriptError> {
        Session::check_limits(&options.limits)?;
        let mut ws = Workspace::new();
        ws.set_max_values(options.limits.max_frame_values);
        let shared = Rc::new(Shared {
            ws: RefCell::new(ws),
            sandbox: RefCell::new(Sandbox::new(
                options.data_dir.clone(),
                options.out_dir.clone(),
                macro_dirs,
                options.allow_any_path,
            )),
            macros: RefCell::new(HashMap::new()),
            macro_depth: Cell::new(0),
            builtin_macro_depth: Cell::new(0),
            outer_call_levels: Cell::new(0),
            run_started: Cell::new(Instant::now()),
            timeout: options.limits.timeout,
            max_memory: options.limits.max_memory,
            interrupt: options.limits.interrupt,
            printed: Cell::new(0),
            trial: RefCell::new(trial::metadata(&options.data_dir)),
            print_prefix: RefCell::new(String::new()),
        });

        let mut engine = Engine::new();
        apply_limits(&mut engine, &options.limits, &shared);
        register_magic_arithmetic(&mut engine);
        catalog::register_all(&mut engine, &shared);

        let mut sources = HashMap::new();
        for def in &macro_defs {
            // Every command name, the plotting ones included: a macro
            // `save.rhai` would silently replace `save` otherwise.
            if catalog::is_command(&def.name) {
                return Err(ScriptError::plain(format!(
                    "{}: a macro cannot be named `{}`: that is a command",
                    def.origin, def.name
                )));
            }
            register_macro_call(&mut engine, &shared, def, &options.limits).map_err(|e| {
                ScriptError::plain(format!(
                    "{}: cannot define macro `{}`: {e}",
                    def.origin, def.name
                ))
            })?;
        }
        // Compile only after every macro's call syntax is known: macros call
        // macros. The built-in ones (tested to compile) wait for their
        // first call, so a script that calls none does not pay for them;
        // a user's macro is compiled now, so its errors show at once.
        for def in &macro_defs {
            sources.insert(def.origin.clone(), def.text.clone());
            if def.builtin {
                continue;
            }
            refuse_dotted_macro(&def.origin, &def.text, &macro_defs, &sources)?;
            refuse_constant_bindings(&def.origin, &def.text, &sources)?;
            let mut ast = engine.compile(&def.text).map_err(|e| {
                ScriptError::from_parse(&macro_arity(e, &macro_defs), &def.origin, &sources)
            })?;
            ast.set_source(def.origin.as_str());
            shared
                .macros
                .borrow_mut()
                .insert(def.name.clone(), Rc::new(ast));
        }

        let mut session = Session {
            engine,
            scope: Scope::new(),
            shared,
            macro_defs,
            sources,
        };
        session.push_constants();
        Ok(session)
    }

    fn push_constants(&mut self) {
        debug_assert_eq!(CONSTANTS, ["pie", "g"]);
        self.scope.push_constant("pie", std::f64::consts::PI);
        self.scope.push_constant("g", G);
        // The trial's metadata: a variable, so a script may replace it.
        let trial = self.shared.trial.borrow().clone();
        self.scope.push("trial", Dynamic::from_map(trial));
    }

    /// Forgets every frame and variable, keeping the engine and macros.
    pub fn reset(&mut self) {
        let max = self.shared.ws.borrow().max_values();
        let mut ws = Workspace::new();
        ws.set_max_values(max);
        *self.shared.ws.borrow_mut() = ws;
        self.scope.clear();
        self.push_constants();
    }

    /// Text put before every line `print` writes.
    pub fn set_print_prefix(&mut self, prefix: &str) {
        *self.shared.print_prefix.borrow_mut() = prefix.to_string();
    }

    /// Sets a script variable (`--set NAME=VALUE`).
    /// The memo's constants (`pie`, `g`) are never replaced: a library
    /// caller's attempt is ignored, as `--set` refuses it with a message.
    pub fn set_var(&mut self, name: &str, value: Dynamic) {
        if self.scope.is_constant(name) == Some(true) {
            return;
        }
        self.scope.set_or_push(name, value);
    }

    /// A script variable's value.
    pub fn var(&self, name: &str) -> Option<Dynamic> {
        self.scope.get_value(name)
    }

    /// Names of the variables in scope (for completion and `:vars`).
    pub fn var_names(&self) -> Vec<String> {
        self.scope
            .iter_raw()
            .map(|(n, _, _)| n.to_string())
            .collect()
    }

    /// The workspace, for dumps, plots and library callers.
    pub fn workspace(&self) -> std::cell::Ref<'_, Workspace> {
        self.shared.ws.borrow()
    }

    pub fn workspace_mut(&self) -> std::cell::RefMut<'_, Workspace> {
        self.shared.ws.borrow_mut()
    }

    /// The macros this session knows, user ones first.
    pub fn macros(&self) -> &[MacroDef] {
        &self.macro_defs
    }

    pub fn sandbox(&self) -> std::cell::Ref<'_, Sandbox> {
        self.shared.sandbox.borrow()
    }

    /// Points the session at another trial: reads resolve in `data_dir`,
    /// writes in `out_dir`; frames and variables are forgotten (`reset`).
    /// Batch workers use this to keep one engine for many trials.
    pub fn retarget(&mut self, data_dir: PathBuf, out_dir: PathBuf) {
        *self.shared.trial.borrow_mut() = trial::metadata(&data_dir);
        self.shared.sandbox.borrow_mut().retarget(data_dir, out_dir);
        self.reset();
    }

    /// Compiles a script, naming it `label` in errors.
    pub fn compile(&mut self, label: &str, text: &str) -> Result<AST, ScriptError> {
        self.sources.insert(label.to_string(), text.to_string());
        refuse_dotted_macro(label, text, &self.macro_defs, &self.sources)?;
        refuse_constant_bindings(label, text, &self.sources)?;
        let mut ast = self.engine.compile(text).map_err(|e| {
            ScriptError::from_parse(&macro_arity(e, &self.macro_defs), label, &self.sources)
        })?;
        ast.set_source(label);
        Ok(ast)
    }

    /// A script file's text, read through the macro files' bounded reader
    /// (for a front end that translates it before `compile`).
    pub fn read_script_text(&self, path: &Path) -> Result<String, ScriptError> {
        macros::read_macro_text(path).map_err(|e| ScriptError::plain(format!("script: {e}")))
    }

    /// Compiles a script file.
    pub fn compile_file(&mut self, path: &Path) -> Result<AST, ScriptError> {
        let text = crate::io::open::read_text(path, macros::MAX_MACRO_BYTES).map_err(|e| {
            ScriptError::plain(match e {
                crate::io::IoError::Read { path, source } => {
                    format!("cannot read script '{}': {source}", path.display())
                }
                other => format!("cannot read script: {other}"),
            })
        })?;
        self.compile(&path.display().to_string(), &text)
    }

    /// Runs a compiled script in the shared scope; returns its last value.
    pub fn run_ast(&mut self, ast: &AST) -> Result<Dynamic, ScriptError> {
        self.shared.run_started.set(Instant::now());
        self.shared.printed.set(0);
        let budget = self.shared.budget();
        self.shared.ws.borrow_mut().set_budget(budget);
        self.shared.macro_depth.set(0);
        self.shared.builtin_macro_depth.set(0);
        self.shared.outer_call_levels.set(0);
        let label = ast.source().unwrap_or("<script>").to_string();
        self.engine
            .eval_ast_with_scope::<Dynamic>(&mut self.scope, ast)
            .map_err(|e| ScriptError::from_eval(&e, &label, &self.sources))
    }

    /// Compiles and runs script text.
    pub fn run_source(&mut self, label: &str, text: &str) -> Result<Dynamic, ScriptError> {
        let ast = self.compile(label, text)?;
        self.run_ast(&ast)
    }

    /// The figure `plot(F1, F2, ...)` draws, not saved (for library callers
    /// that show it themselves, as a notebook does).
    pub fn plot_figure(&self, frames: &[i64]) -> Result<crate::plot::Figure, ScriptError> {
        self.shared.run_started.set(Instant::now());
        super::plotting::quick_figure(&self.shared, frames).map_err(ScriptError::plain)
    }

    /// Compiles and runs a script file.
    pub fn run_file(&mut self, path: &Path) -> Result<Dynamic, ScriptError> {
        let ast = self.compile_file(path)?;
        self.run_ast(&ast)
    }
}

fn apply_limits(engine: &mut Engine, limits: &Limits, shared: &Rc<Shared>) {
    engine.set_max_operations(limits.max_operations);
    engine.set_max_call_levels(limits.max_call_levels);
    engine.set_max_expr_depths(MAX_EXPR_DEPTH, MAX_FUNCTION_EXPR_DEPTH);
    refuse_constant_definitions(engine);
    engine.set_max_string_size(limits.max_string_size);
    engine.set_max_array_size(limits.max_array_size);
    engine.set_max_map_size(1 << 16);
    // `eval` compiles and runs text at run time: each level costs native
    // stack that the call-depth limit does not see (a self-evaluating string
    // aborted the process), and scripts never need it.
    engine.disable_symbol("eval");
    // `import` would read and run any `.rhai` file, outside the sandbox and
    // without the macro loader's checks: macros are the way to share code.
    engine.set_module_resolver(NoImports);
    {
        use std::io::Write;
        let (out, err) = (shared.clone(), shared.clone());
        let count = |shared: &Shared, text: &str| {
            let total = shared.printed.get().saturating_add(text.len() as u64 + 1);
            shared.printed.set(total);
            total <= MAX_PRINT_BYTES
        };
        engine.on_print(move |text| {
            if count(&out, text) {
                // A closed stdout is the reader's choice, not a script error.
                let prefix = out.print_prefix.borrow();
                let _ = writeln!(std::io::stdout().lock(), "{prefix}{text}");
            }
        });
        engine.on_debug(move |text, source, pos| {
            if count(&err, text) {
                let place = match (source, pos.line()) {
                    (Some(s), Some(l)) => format!("{s}:{l}: "),
                    (None, Some(l)) => format!("line {l}: "),
                    _ => String::new(),
                };
                let _ = writeln!(std::io::stderr().lock(), "{place}{text}");
            }
        });
    }
    let shared = shared.clone();
    let timeout = limits.timeout;
    // Checked every 256 operations: one operation may be a slow native
    // command, so 4096 of them could run far past the limit.
    engine.on_progress(move |ops| {
        if shared.printed.get() > MAX_PRINT_BYTES {
            return Some(
                format!(
                    "it printed more than {} MB (the print and debug output limit)",
                    MAX_PRINT_BYTES >> 20
                )
                .into(),
            );
        }
        if ops % 256 == 0
            && shared
                .interrupt
                .is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
        {
            return Some(crate::budget::BudgetError::Interrupted.to_string().into());
        }
        if ops % 256 == 0 && shared.run_started.get().elapsed() > timeout {
            Some(
                format!(
                    "it ran longer than the time limit of {} s (--timeout)",
                    timeout.as_secs_f64()
                )
                .into(),
            )
        } else {
            None
        }
    });
}

/// `let g = …` or `const pie = …` would hide the memo's constant from
/// every macro run after it (`accs` reads g): refused where Rhai defines
/// the variable, at compile time, with the place.
fn refuse_constant_definitions(engine: &mut Engine) {
    #[allow(deprecated)] // volatile in Rhai's terms, stable in 1.x
    // `Ok(false)` keeps Rhai's place for the error; `script::error` words it.
    engine.on_def_var(|_runtime, info, _context| Ok(!CONSTANTS.contains(&info.name())));
}

/// A `for` variable, function parameter or closure parameter named like a
/// constant hides it inside its block, where Rhai has no definition hook:
/// found on the source text (strings and comments skipped).
pub(super) fn refuse_constant_bindings(
    label: &str,
    text: &str,
    sources: &HashMap<String, String>,
) -> Result<(), ScriptError> {
    match super::scan::find_binding(text, &CONSTANTS) {
        None => Ok(()),
        Some((line, column, name)) => Err(ScriptError::syntax_at(
            super::error::constant_message(&name),
            label,
            line,
            column,
            sources,
        )),
    }
}

/// Arithmetic as MAGIC did it: MAGIC computed in floating point, so `/` of
/// two integers is a float (`1/200` is 0.005, `num/3` is 682.67 for 2048),
/// `/=` on an integer variable makes it a float, and every float maths
/// function of Rhai takes integers (`sqrt(2)`). Integer `%`, `+`, `-`, `*`
/// and comparisons stay integer; `idiv(a, b)` is the integer quotient.
///
/// Rhai's fast operators run the built-in integer `/` before any registered
/// one, so they are turned off: an operator then looks for an overload first
/// (measured in docs/performance.md: a few per cent on macro-heavy runs,
/// whose time is in the native commands).
fn register_magic_arithmetic(engine: &mut Engine) {
    use rhai::{FLOAT, INT};
    engine.set_fast_operators(false);
    let divide = |a: INT, b: INT| -> Result<FLOAT, Box<EvalAltResult>> {
        if b == 0 {
            // As Rhai's integer division did: an error, never an infinity
            // that would surface far from here.
            return Err(format!("division by zero: {a} / 0").into());
        }
        Ok(a as FLOAT / b as FLOAT)
    };
    engine.register_fn("/", divide);
    // `x /= n` on an integer x finds Rhai's built-in integer `/=` before
    // falling back to `/`, so it has its own overload; the target is taken
    // as a Dynamic so that it can become a float, as `x = x / n` does.
    engine.register_fn(
        "/=",
        move |x: &mut Dynamic, b: INT| -> Result<(), Box<EvalAltResult>> {
            let quotient = if let Ok(a) = x.as_int() {
                Dynamic::from_float(divide(a, b)?)
            } else if let Ok(a) = x.as_float() {
                Dynamic::from_float(a / b as FLOAT)
            } else {
                return Err(format!("cannot divide a {} by an integer", x.type_name()).into());
            };
            *x = quotient;
            Ok(())
        },
    );
    engine.register_fn(
        "idiv",
        |a: INT, b: INT| -> Result<INT, Box<EvalAltResult>> {
            a.checked_div(b).ok_or_else(|| {
                if b == 0 {
                    format!("idiv: division by zero: idiv({a}, 0)").into()
                } else {
                    format!("idiv: idiv({a}, {b}) overflows").into()
                }
            })
        },
    );

    // Every float function of Rhai's maths package, for integer arguments.
    macro_rules! unary {
        ($($name:literal => $f:expr),* $(,)?) => {$(
            engine.register_fn($name, |x: INT| -> FLOAT { let f: fn(FLOAT) -> FLOAT = $f; f(x as FLOAT) });
        )*};
    }
    unary!(
        "sin" => FLOAT::sin, "cos" => FLOAT::cos, "tan" => FLOAT::tan,
        "sinh" => FLOAT::sinh, "cosh" => FLOAT::cosh, "tanh" => FLOAT::tanh,
        "asin" => FLOAT::asin, "acos" => FLOAT::acos, "atan" => FLOAT::atan,
        "asinh" => FLOAT::asinh, "acosh" => FLOAT::acosh, "atanh" => FLOAT::atanh,
        "sqrt" => FLOAT::sqrt, "exp" => FLOAT::exp, "ln" => FLOAT::ln,
        "log" => FLOAT::log10, "to_radians" => FLOAT::to_radians,
        "to_degrees" => FLOAT::to_degrees, "floor" => FLOAT::floor,
        "ceiling" => FLOAT::ceil, "round" => FLOAT::round, "int" => FLOAT::trunc,
        "fraction" => FLOAT::fract,
    );
    // Two-argument ones, for every mix of integer and float arguments.
    macro_rules! binary {
        ($($name:literal => $f:expr),* $(,)?) => {$(
            engine.register_fn($name, |x: INT, y: INT| -> FLOAT { let f: fn(FLOAT, FLOAT) -> FLOAT = $f; f(x as FLOAT, y as FLOAT) });
            engine.register_fn($name, |x: INT, y: FLOAT| -> FLOAT { let f: fn(FLOAT, FLOAT) -> FLOAT = $f; f(x as FLOAT, y) });
            engine.register_fn($name, |x: FLOAT, y: INT| -> FLOAT { let f: fn(FLOAT, FLOAT) -> FLOAT = $f; f(x, y as FLOAT) });
        )*};
    }
    // Rhai's `atan(x, y)` is `x.atan2(y)`, and `log(x, base)` is `x.log(base)`.
    binary!(
        "atan" => FLOAT::atan2, "hypot" => FLOAT::hypot, "log" => FLOAT::log,
    );
}

/// The module resolver: refuses every `import` with a message saying why.
struct NoImports;

impl rhai::ModuleResolver for NoImports {
    fn resolve(
        &self,
        _engine: &Engine,
        _source: Option<&str>,
        path: &str,
        pos: Position,
    ) -> Result<rhai::Shared<rhai::Module>, Box<EvalAltResult>> {
        Err(Box::new(EvalAltResult::ErrorRuntime(
            format!(
                "import \"{}\": modules are disabled (a module could be read from anywhere); put shared code in a macro in a --macros folder",
                path.escape_debug()
            )
            .into(),
            pos,
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::script::Location;

    #[test]
    fn every_built_in_macro_compiles_and_passes_the_load_checks() {
        // Built-in macros are compiled at their first call, so check here
        // what loading checks for a user's macro.
        let s = Session::new(SessionOptions::default()).unwrap();
        let builtins: Vec<&MacroDef> = s.macro_defs.iter().filter(|d| d.builtin).collect();
        assert!(builtins.len() >= 9, "{} built-in macros", builtins.len());
        for def in builtins {
            refuse_dotted_macro(&def.origin, &def.text, &s.macro_defs, &s.sources)
                .unwrap_or_else(|e| panic!("{}: {}", def.name, e.message));
            s.engine
                .compile(&def.text)
                .unwrap_or_else(|e| panic!("{} does not compile: {e}", def.name));
        }
    }

    #[test]
    fn a_macro_after_a_dot_is_a_syntax_error_not_a_parser_panic() {
        let mut s = Session::new(SessionOptions::default()).unwrap();
        let err = s
            .run_source("t.rhai", "let x = 1;\nx.accs(1).y;\n")
            .unwrap_err();
        assert_eq!(
            err.location,
            Some(Location {
                file: "t.rhai".into(),
                line: 2,
                column: 2
            })
        );
        assert!(
            err.message
                .starts_with("syntax error: macro `accs` cannot follow a `.`"),
            "{}",
            err.message
        );
    }

    #[test]
    fn a_call_depth_limit_the_stack_cannot_hold_is_refused() {
        let mut options = SessionOptions::default();
        options.limits.max_call_levels = MAX_CALL_DEPTH + 1;
        let err = Session::new(options).err().expect("refused");
        assert!(err.message.contains("--max-call-depth"), "{}", err.message);
        let mut options = SessionOptions::default();
        options.limits.max_call_levels = MAX_CALL_DEPTH;
        assert!(Session::new(options).is_ok());
    }

    #[test]
    fn a_function_and_a_macro_calling_each_other_stop_at_the_call_depth() {
        // Before the macro call counted its callers' levels, each macro level
        // allowed a fresh 64 function levels and this overflowed the stack.
        let dir = std::env::temp_dir().join(format!("script-mutual-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        crate::io::atomic::write(
            &dir.join("pingpong.rhai"),
            "// macro pingpong n\n// recursion through a function\n\
             fn bounce(k, m) { if k > 0 { bounce(k - 1, m) } else { pingpong(m + 1) } }\n\
             bounce(20, n);\n"
                .as_bytes(),
        )
        .unwrap();
        let macro_dir = dir.clone();
        // The binary's main thread has 8 MiB; give the test the same.
        let message = std::thread::Builder::new()
            .stack_size(8 << 20)
            .spawn(move || {
                let mut s = Session::new(SessionOptions {
                    macro_dirs: vec![macro_dir],
                    ..SessionOptions::default()
                })
                .unwrap();
                s.run_source("t.rhai", "pingpong(1);").unwrap_err().message
            })
            .unwrap()
            .join()
            .unwrap();
        assert!(
            message.contains("nested more than 64 deep (--max-call-depth)"),
            "{message}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn eval(text: &str) -> Dynamic {
        let mut s = Session::new(SessionOptions::default()).unwrap();
        s.run_source("t.rhai", text)
            .unwrap_or_else(|e| panic!("{text}: {}", e.message))
    }

    fn float(text: &str) -> f64 {
        let v = eval(text);
        v.as_float()
            .unwrap_or_else(|_| panic!("{text} gave a {}, not a float", v.type_name()))
    }

    #[test]
    fn integer_division_is_floating_point_as_in_magic() {
        assert_eq!(float("1/200"), 0.005);
        assert_eq!(float("let num = 2048; num / 3"), 2048.0 / 3.0);
        assert_eq!(float("let num = 2048; num/3 - 682"), 2048.0 / 3.0 - 682.0);
        assert_eq!(float("-7 / 2"), -3.5);
        assert_eq!(float("let x = 10; x /= 4; x"), 2.5);
        // A literal folded by the optimiser takes the same overload.
        assert_eq!(float("const K = 1 / 8; K"), 0.125);
        // Mixed operands were floats already.
        assert_eq!(float("1 / 4.0"), 0.25);
        assert_eq!(float("1.0 / 4"), 0.25);
        let err = Session::new(SessionOptions::default())
            .unwrap()
            .run_source("t.rhai", "let z = 0; 1 / z")
            .unwrap_err();
        assert!(err.message.contains("division by zero"), "{}", err.message);
    }

    #[test]
    fn integer_remainder_comparison_and_quotient_stay_integer() {
        assert_eq!(eval("7 % 3").as_int().unwrap(), 1);
        assert_eq!(eval("-7 % 3").as_int().unwrap(), -1);
        assert_eq!(eval("2 * 3 + 4 - 1").as_int().unwrap(), 9);
        assert!(eval("7 > 3 && 3 == 3 && 2 < 2.5").as_bool().unwrap());
        assert_eq!(eval("idiv(7, 2)").as_int().unwrap(), 3);
        assert_eq!(eval("idiv(-7, 2)").as_int().unwrap(), -3);
        assert_eq!(eval("(7 / 2).floor().to_int()").as_int().unwrap(), 3);
        // A loop counter stays an integer: ranges and indexing still work.
        assert_eq!(
            eval("let a = [10, 20, 30]; let s = 0; for i in 0..3 { s += a[i]; } s")
                .as_int()
                .unwrap(),
            60
        );
        let err = Session::new(SessionOptions::default())
            .unwrap()
            .run_source("t.rhai", "idiv(1, 0)")
            .unwrap_err();
        assert!(
            err.message.contains("idiv: division by zero"),
            "{}",
            err.message
        );
    }

    #[test]
    fn maths_functions_take_integers() {
        assert_eq!(float("sqrt(2)"), 2f64.sqrt());
        assert_eq!(float("sin(1)"), 1f64.sin());
        assert_eq!(float("cos(0)"), 1.0);
        assert_eq!(float("exp(1)"), std::f64::consts::E);
        assert_eq!(float("ln(1)"), 0.0);
        assert_eq!(float("log(1000)"), 3.0);
        assert_eq!(float("log(8, 2)"), 3.0);
        assert_eq!(float("atan(1)"), std::f64::consts::FRAC_PI_4);
        assert_eq!(float("atan(1, 1)"), std::f64::consts::FRAC_PI_4);
        assert_eq!(float("atan(1.0, 1)"), std::f64::consts::FRAC_PI_4);
        assert_eq!(float("hypot(3, 4)"), 5.0);
        assert_eq!(float("to_degrees(1) / 180"), 1.0 / std::f64::consts::PI);
        assert_eq!(eval("abs(-3)").as_int().unwrap(), 3);
        assert_eq!(float("floor(7)"), 7.0);
    }
}
