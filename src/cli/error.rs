//! What a subcommand fails with. The CLI alone puts `error: ` before a
//! message; the library's errors are typed and carry no prefix.

use crate::script::ScriptError;
use std::fmt;

#[derive(Debug)]
pub enum CliError {
    /// A script's diagnostic, already headed (`error:` or `syntax error:`)
    /// with its place, source line and caret: printed as it is.
    Diagnostic(String),
    /// Anything else: printed as `error: …`.
    Message(String),
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Diagnostic(text) => f.write_str(text),
            CliError::Message(text) => write!(f, "error: {text}"),
        }
    }
}

impl std::error::Error for CliError {}

impl From<ScriptError> for CliError {
    fn from(e: ScriptError) -> Self {
        CliError::Diagnostic(e.to_string())
    }
}

impl From<String> for CliError {
    fn from(message: String) -> Self {
        CliError::Message(message)
    }
}

impl From<&str> for CliError {
    fn from(message: &str) -> Self {
        CliError::Message(message.to_string())
    }
}

/// The library's typed errors, as messages.
macro_rules! message_from {
    ($($t:ty),* $(,)?) => {
        $(impl From<$t> for CliError {
            fn from(e: $t) -> Self {
                CliError::Message(e.to_string())
            }
        })*
    };
}

message_from!(
    crate::script::paths::OutputPathError,
    crate::script::macros::MacroError,
    crate::budget::BudgetError,
    crate::rig::RigError,
    crate::rig::sensor_file::SensorFileError,
    crate::armfit::ArmfitError,
    crate::io::IoError,
    crate::plot::PlotError,
    crate::paper::PaperError,
);

pub type CliResult<T = ()> = Result<T, CliError>;

impl From<crate::batch::BatchError> for CliError {
    fn from(e: crate::batch::BatchError) -> Self {
        match e {
            crate::batch::BatchError::Script(script) => script.into(),
            other => CliError::Message(other.to_string()),
        }
    }
}

impl From<crate::sweep::SweepError> for CliError {
    fn from(e: crate::sweep::SweepError) -> Self {
        match e {
            crate::sweep::SweepError::OutFolder(batch) => batch.into(),
            other => CliError::Message(other.to_string()),
        }
    }
}
