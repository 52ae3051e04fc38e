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
mod command;
mod correlation;
mod error;
mod figure_builder;
mod filter_args;
mod filters;
mod fits;
mod interpolation;
pub mod linemap;
mod macro_call;
pub mod macros;
mod option_keys;
mod options;
pub mod paths;
pub mod plotting;
mod rates;
pub mod scan;
mod session;
mod shared;
mod sigproc;
mod smoothing;
mod spectra;
pub mod trial;
mod value;

pub use error::{Location, ScriptError};
pub(crate) use macro_call::MacroFailure;
pub use macros::MacroDef;
pub use options::{Limits, SessionOptions, MAX_CALL_DEPTH};
pub use paths::Sandbox;
pub use session::{Session, MAX_EXPR_DEPTH, MAX_FUNCTION_EXPR_DEPTH, MAX_PRINT_BYTES};
pub(crate) use shared::Shared;
pub use value::ScriptValue;

/// The memo's value of g, m/s² (macro `accs`: `g = 9.8062`), for scripts.
pub const G: f64 = crate::memo::GRAVITY_M_S2;

/// The names every script sees as constants.
pub const CONSTANTS: [&str; 2] = ["pie", "g"];
