//! A plain value for a script variable set from outside (`--set NAME=VALUE`,
//! a batch's variables): unlike Rhai's `Dynamic` it is `Send`, so a batch can
//! hand the same values to every worker thread.

use rhai::Dynamic;
use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub enum ScriptValue {
    Int(i64),
    Float(f64),
    Bool(bool),
    Text(String),
}

impl ScriptValue {
    pub fn to_dynamic(&self) -> Dynamic {
        match self {
            ScriptValue::Int(i) => Dynamic::from_int(*i),
            ScriptValue::Float(x) => Dynamic::from_float(*x),
            ScriptValue::Bool(b) => Dynamic::from_bool(*b),
            ScriptValue::Text(t) => Dynamic::from(t.clone()),
        }
    }
}

impl fmt::Display for ScriptValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ScriptValue::Int(i) => write!(f, "{i}"),
            ScriptValue::Float(x) => write!(f, "{x}"),
            ScriptValue::Bool(b) => write!(f, "{b}"),
            ScriptValue::Text(t) => write!(f, "{t:?}"),
        }
    }
}
