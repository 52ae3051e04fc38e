//! The Rhai layer: a thin binding of the frame engine for scripts and macros.
//!
//! Rules kept here: commands carry their MAGIC names and argument order; one
//! `Engine` and the compiled macro ASTs are built once per session and reused;
//! MAGIC variables are global: every script and macro runs in the session's
//! one shared `Scope`, so what `expt` sets, `accs` reads. A macro call
//! `accs(freq)` is custom syntax that binds the parameters as variables for
//! the macro's run and removes them after; variables the macro creates stay.

mod args;
mod calc;
pub mod catalog;
mod error;
pub mod macros;
pub mod paths;
pub mod plotting;
pub mod scan;
mod sigproc;
pub mod trial;

pub use error::{Location, ScriptError};
pub use macros::MacroDef;
pub use paths::Sandbox;

use crate::frames::Workspace;
use rhai::{Dynamic, Engine, EvalAltResult, EvalContext, Expression, Position, Scope, AST};
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

/// The memo's value of g, m/s² (macro `accs`: `g = 9.8062`), for scripts.
pub const G: f64 = crate::memo::GRAVITY_M_S2;

/// The highest call-depth limit a session accepts. Each level of a Rhai
/// call costs several kilobytes of native stack (about 5 KB at the dev
/// profile: 800 levels fit the main thread's 8 MiB, 1600 overflow it); a
/// deeper limit would let a runaway recursion abort the process with a stack
/// overflow before the limit could stop it cleanly.
pub const MAX_CALL_DEPTH: usize = 256;

/// Resource limits for one session; each has a CLI override.
#[derive(Debug, Clone)]
pub struct Limits {
    /// Rhai operations per script or macro run (`--max-operations`).
    pub max_operations: u64,
    /// Depth of nested function and macro calls together
    /// (`--max-call-depth`), at most [`MAX_CALL_DEPTH`].
    pub max_call_levels: usize,
    /// Depth of nested macro calls.
    pub max_macro_depth: usize,
    /// Longest string, longest array (`--max-string`, `--max-array`).
    pub max_string_size: usize,
    pub max_array_size: usize,
    /// Total values held in all frames (`--max-frame-values`).
    pub max_frame_values: usize,
    /// Wall-clock time for one run (`--timeout`), native commands included.
    pub timeout: Duration,
    /// Bytes one command may allocate for its work (`--max-memory`).
    pub max_memory: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_operations: 50_000_000,
            max_call_levels: 64,
            max_macro_depth: 32,
            max_string_size: 1 << 20,
            max_array_size: 1 << 22,
            max_frame_values: 64 * 1024 * 1024,
            timeout: Duration::from_secs(60),
            max_memory: crate::budget::DEFAULT_MAX_MEMORY,
        }
    }
}

/// How a session is set up.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    pub data_dir: PathBuf,
    pub out_dir: PathBuf,
    /// User macro folders, searched before the built-ins, in order.
    pub macro_dirs: Vec<PathBuf>,
    pub allow_any_path: bool,
    pub limits: Limits,
}

impl Default for SessionOptions {
    fn default() -> Self {
        SessionOptions {
            data_dir: PathBuf::from("."),
            out_dir: PathBuf::from("out"),
            macro_dirs: Vec::new(),
            allow_any_path: false,
            limits: Limits::default(),
        }
    }
}

/// State the registered commands share with the session.
pub struct Shared {
    pub(crate) ws: RefCell<Workspace>,
    pub(crate) sandbox: RefCell<Sandbox>,
    macros: RefCell<HashMap<String, Rc<AST>>>,
    macro_depth: Cell<usize>,
    /// Rhai call levels of the macro calls now running, outermost first
    /// summed: each macro runs its own evaluation, whose levels start again
    /// at 0, so this carries the depth of the callers into it.
    outer_call_levels: Cell<usize>,
    run_started: Cell<Instant>,
    /// `--timeout` and `--max-memory`, for the budget of native commands.
    timeout: Duration,
    max_memory: u64,
    /// Bytes `print` and `debug` wrote in this run.
    printed: Cell<u64>,
    /// The `trial` map of the data folder (name and trial.toml).
    pub(crate) trial: RefCell<rhai::Map>,
    /// Put before every `print` line (a batch sets `[trial] `, so the
    /// lines of parallel trials can be told apart).
    print_prefix: RefCell<String>,
}

/// Most bytes `print` and `debug` may write in one run: past this a
/// runaway loop of prints is stopped, as an endless loop is.
pub const MAX_PRINT_BYTES: u64 = 64 << 20;

impl Shared {
    /// What a native command may still spend in this run.
    pub(crate) fn budget(&self) -> crate::budget::Budget {
        crate::budget::Budget::new(self.run_started.get(), self.timeout, self.max_memory)
    }
}

/// A macro's failure, wrapped so the error report can show the call chain.
#[derive(Clone)]
pub(crate) struct MacroFailure {
    pub name: String,
    pub origin: String,
    pub inner: Rc<EvalAltResult>,
}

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
    /// Builds the engine, registers the commands, loads and compiles macros.
    pub fn new(options: SessionOptions) -> Result<Session, ScriptError> {
        if options.limits.max_call_levels > MAX_CALL_DEPTH {
            return Err(ScriptError::plain(format!(
                "the call-depth limit (--max-call-depth) is {}, more than the {MAX_CALL_DEPTH} the native stack safely allows",
                options.limits.max_call_levels
            )));
        }
        let mut macro_dirs = options.macro_dirs.clone();
        macro_dirs.extend(macros::env_dirs());
        let macro_defs = macros::load(&macro_dirs).map_err(ScriptError::plain)?;

        let mut ws = Workspace::new();
        ws.set_max_values(options.limits.max_frame_values);
        let shared = Rc::new(Shared {
            ws: RefCell::new(ws),
            sandbox: RefCell::new(Sandbox::new(
                options.data_dir.clone(),
                options.out_dir.clone(),
                &macro_dirs,
                options.allow_any_path,
            )),
            macros: RefCell::new(HashMap::new()),
            macro_depth: Cell::new(0),
            outer_call_levels: Cell::new(0),
            run_started: Cell::new(Instant::now()),
            timeout: options.limits.timeout,
            max_memory: options.limits.max_memory,
            printed: Cell::new(0),
            trial: RefCell::new(trial::metadata(&options.data_dir)),
            print_prefix: RefCell::new(String::new()),
        });

        let mut engine = Engine::new();
        apply_limits(&mut engine, &options.limits, &shared);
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
        let mut ast = self.engine.compile(text).map_err(|e| {
            ScriptError::from_parse(&macro_arity(e, &self.macro_defs), label, &self.sources)
        })?;
        ast.set_source(label);
        Ok(ast)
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

    /// Compiles and runs a script file.
    pub fn run_file(&mut self, path: &Path) -> Result<Dynamic, ScriptError> {
        let ast = self.compile_file(path)?;
        self.run_ast(&ast)
    }
}

/// A macro call with the wrong number of arguments fails in Rhai's parser
/// as "Expecting ',' for 'expt' expression": say what the macro takes.
fn macro_arity(err: rhai::ParseError, macros: &[MacroDef]) -> rhai::ParseError {
    let text = err.0.to_string();
    let called = ["Expecting ',' for '", "Expecting ')' for '"]
        .iter()
        .find_map(|p| text.strip_prefix(p))
        .and_then(|rest| rest.strip_suffix("' expression"));
    match called.and_then(|name| macros.iter().find(|m| m.name == name)) {
        Some(m) => {
            let params = m.params.join(", ");
            let message = format!(
                "macro `{}` takes {} argument{} ({params}): call it as `{}({params})`",
                m.name,
                m.params.len(),
                if m.params.len() == 1 { "" } else { "s" },
                m.name
            );
            rhai::ParseError(
                Box::new(rhai::ParseErrorType::BadInput(
                    rhai::LexError::ImproperSymbol(String::new(), message),
                )),
                err.1,
            )
        }
        None => err,
    }
}

/// The names every script sees as constants.
pub const CONSTANTS: [&str; 2] = ["pie", "g"];

/// `NAME=VALUE`: VALUE as an integer, a float, `true`/`false`, else a string.
pub fn parse_assignment(text: &str) -> Result<(&str, Dynamic), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("error: --set expects NAME=VALUE, found '{text}'"))?;
    let name = name.trim();
    if name.is_empty()
        || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        || name.starts_with(|c: char| c.is_ascii_digit())
    {
        return Err(format!(
            "error: --set: '{name}' is not a valid variable name"
        ));
    }
    if CONSTANTS.contains(&name) {
        return Err(format!(
            "error: --set {name}: `{name}` is one of the memo's constants (pie = π, g = {G} m/s²) and cannot be changed"
        ));
    }
    let value = value.trim();
    let dynamic = if let Ok(i) = value.parse::<i64>() {
        Dynamic::from_int(i)
    } else if let Ok(x) = value.parse::<f64>() {
        if !x.is_finite() {
            return Err(format!("error: --set {name}: {x} is not a finite number"));
        }
        Dynamic::from_float(x)
    } else if let Ok(b) = value.parse::<bool>() {
        Dynamic::from_bool(b)
    } else {
        // `--set 'name="a b"'`: the quotes are the shell user's, not the value's.
        let unquoted = ['"', '\'']
            .iter()
            .find_map(|&q| value.strip_prefix(q).and_then(|v| v.strip_suffix(q)))
            .unwrap_or(value);
        Dynamic::from(unquoted.to_string())
    };
    Ok((name, dynamic))
}

/// Rhai 1.27's parser panics (`unreachable!`: "invalid dot expression") on
/// a macro call written after a `.` and followed by another `.` or `[`, as
/// in `x.accs(1).y` (found by fuzzing). No such script is valid anyway, so
/// refuse any `.` before a macro name with a clear error before Rhai parses.
fn refuse_dotted_macro(
    label: &str,
    text: &str,
    macros: &[MacroDef],
    sources: &HashMap<String, String>,
) -> Result<(), ScriptError> {
    match scan::find_dotted_macro(text, |name| macros.iter().any(|m| m.name == name)) {
        None => Ok(()),
        Some((line, column, name)) => Err(ScriptError::syntax_at(
            format!(
                "macro `{name}` cannot follow a `.`: a macro call is a statement of its own, `{name}(…);`"
            ),
            label,
            line,
            column,
            sources,
        )),
    }
}

fn apply_limits(engine: &mut Engine, limits: &Limits, shared: &Rc<Shared>) {
    engine.set_max_operations(limits.max_operations);
    engine.set_max_call_levels(limits.max_call_levels);
    engine.set_max_expr_depths(128, 64);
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

/// Makes `name(a, b)` call the macro: custom syntax, so that the macro's body
/// runs in the caller's scope (MAGIC's global variables).
fn register_macro_call(
    engine: &mut Engine,
    shared: &Rc<Shared>,
    def: &MacroDef,
    limits: &Limits,
) -> Result<(), String> {
    let depths = Depths {
        macros: limits.max_macro_depth,
        calls: limits.max_call_levels,
    };
    let mut symbols: Vec<String> = vec![def.name.clone()];
    if def.params.is_empty() {
        // `watson()` parses as the macro name followed by the unit value `()`.
        symbols.push("$expr$".into());
    } else {
        symbols.push("(".into());
        for (i, _) in def.params.iter().enumerate() {
            if i > 0 {
                symbols.push(",".into());
            }
            symbols.push("$expr$".into());
        }
        symbols.push(")".into());
    }
    let shared = shared.clone();
    let site = MacroSite {
        name: def.name.clone(),
        origin: def.origin.clone(),
        params: def.params.clone(),
        depths,
        text: def.text.clone(),
    };
    engine
        .register_custom_syntax(
            symbols,
            true,
            move |context: &mut EvalContext, inputs: &[Expression]| {
                let position = inputs.first().map_or(Position::NONE, |e| e.position());
                let mut values = Vec::with_capacity(inputs.len());
                for input in inputs {
                    values.push(context.eval_expression_tree(input)?);
                }
                if site.params.is_empty() {
                    if !values[0].is_unit() {
                        let name = &site.name;
                        return Err(Box::new(EvalAltResult::ErrorRuntime(
                            format!("macro {name} takes no arguments: call it as `{name}()`")
                                .into(),
                            position,
                        )));
                    }
                    values.clear();
                }
                run_macro(context, &shared, &site, values, position)
            },
        )
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// How deep macro calls may nest, and macro and function calls together.
#[derive(Clone, Copy)]
struct Depths {
    macros: usize,
    calls: usize,
}

/// What a macro's call syntax knows of the macro it calls.
struct MacroSite {
    name: String,
    /// The file it came from, for errors.
    origin: String,
    params: Vec<String>,
    depths: Depths,
    /// Its source, for a built-in macro compiled at its first call.
    text: String,
}

/// Runs the macro of `site` in the caller's scope: binds the parameters,
/// evaluates its AST, keeps what it defined and drops the parameters.
fn run_macro(
    context: &mut EvalContext,
    shared: &Rc<Shared>,
    site: &MacroSite,
    values: Vec<Dynamic>,
    position: Position,
) -> Result<Dynamic, Box<EvalAltResult>> {
    let MacroSite {
        name,
        origin,
        params,
        depths,
        ..
    } = site;
    let compiled = shared.macros.borrow().get(name.as_str()).cloned();
    let ast = match compiled {
        Some(ast) => ast,
        None => {
            // A built-in macro's first call: compile it with the session's
            // engine (every macro's call syntax is registered by now).
            let mut ast = context.engine().compile(&site.text).map_err(|e| {
                Box::new(EvalAltResult::ErrorRuntime(
                    format!("macro {name} ({origin}) does not compile: {e}").into(),
                    position,
                ))
            })?;
            ast.set_source(origin.as_str());
            let ast = Rc::new(ast);
            shared.macros.borrow_mut().insert(name.clone(), ast.clone());
            ast
        }
    };
    let depth = shared.macro_depth.get();
    if depth >= depths.macros {
        return Err(Box::new(EvalAltResult::ErrorRuntime(
            format!(
                "macro {name}: macros nested more than {} deep (runaway recursion?)",
                depths.macros
            )
            .into(),
            position,
        )));
    }
    // A function calling a macro calling the function: each evaluation
    // counts its own levels from 0, so add the callers' levels here, else the
    // two limits multiply and the native stack overflows first.
    let outer = shared.outer_call_levels.get();
    let levels = outer + context.call_level();
    if levels >= depths.calls {
        return Err(Box::new(EvalAltResult::ErrorRuntime(
            format!(
                "macro {name}: macro and function calls nested more than {} deep (--max-call-depth): unbounded recursion?",
                depths.calls
            )
            .into(),
            position,
        )));
    }
    shared.macro_depth.set(depth + 1);
    shared.outer_call_levels.set(levels + 1);
    let engine = context.engine();
    let scope = context.scope_mut();
    let base = scope.len();
    for (param, value) in params.iter().zip(values) {
        scope.push_dynamic(param.as_str(), value);
    }
    let result = engine.eval_ast_with_scope::<Dynamic>(scope, &ast);
    shared.macro_depth.set(depth);
    shared.outer_call_levels.set(outer);

    // Keep what the macro defined (MAGIC globals); drop its parameters.
    let created: Vec<(String, bool, Dynamic)> = scope
        .iter()
        .skip(base + params.len())
        .map(|(n, constant, v)| (n.to_string(), constant, v))
        .collect();
    scope.rewind(base);
    for (var, constant, value) in created {
        match scope.is_constant(&var) {
            Some(true) => {}
            Some(false) => {
                scope.set_value(var, value);
            }
            None if constant => {
                scope.push_constant_dynamic(var, value);
            }
            None => {
                scope.push_dynamic(var, value);
            }
        }
    }
    result.map_err(|inner| {
        Box::new(EvalAltResult::ErrorRuntime(
            Dynamic::from(MacroFailure {
                name: name.to_string(),
                origin: origin.to_string(),
                inner: Rc::new(*inner),
            }),
            position,
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn a_macro_after_a_dot_is_found_outside_strings_and_comments() {
        let is_macro = |name: &str| name == "accs" || name == "expt";
        for (text, at) in [
            ("x.accs(1).y;", (1, 2)),
            ("1.accs(1)[0];", (1, 2)),
            ("let x = 1;\nx?.accs(1).y;", (2, 3)),
            ("x . /* c */ accs(1).y;", (1, 3)),
            ("m(1,n.expt(0,r).l", (1, 6)), // the fuzzer's input, minimised
            ("x.\n  expt(0, 1)[0];", (1, 2)),
        ] {
            let found = scan::find_dotted_macro(text, is_macro);
            assert_eq!(found.map(|(l, c, _)| (l, c)), Some(at), "{text}");
        }
        for text in [
            "1..accs(1);",
            "1..=accs(1);",
            "\"x.accs(1).y\";",
            "`x.accs`;",
            "// x.accs(1).y",
            "/* x. /* accs */ accs(1).y */",
            "x.accsy(1);",
            "let v = 1.5; a.b.c;",
            "accs(1); expt(0, 1);",
        ] {
            assert_eq!(scan::find_dotted_macro(text, is_macro), None, "{text}");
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
        // sandbox-ok: a unit test writing its own fixture.
        std::fs::write(
            dir.join("pingpong.rhai"),
            "// macro pingpong n\n// recursion through a function\n\
             fn bounce(k, m) { if k > 0 { bounce(k - 1, m) } else { pingpong(m + 1) } }\n\
             bounce(20, n);\n",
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
}
