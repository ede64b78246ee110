//! The one error shape every text parser returns: which line, and what was expected there.

use thiserror::Error;

/// A bad input file: the 1-based line number and what the parser expected to find.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("line {line}: {message}")]
pub struct LineError {
    pub line: usize,
    pub message: String,
}

impl LineError {
    pub fn new(line: usize, message: impl Into<String>) -> Self {
        Self {
            line,
            message: message.into(),
        }
    }
}

/// Parses one number, naming the line and the field when it is not one.
pub(crate) fn parse_f64(text: &str, line: usize, what: &str) -> Result<f64, LineError> {
    let t = text.trim();
    t.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| LineError::new(line, format!("expected {what} as a number, found {t:?}")))
}
