//! The one exception type, and how library errors become it.
//!
//! Every error of the library crates is input the caller must fix (a NaN, a negative length, a
//! configuration outside the limits, a malformed description): it becomes a
//! `cc_toolkit.Error`, a subclass of `ValueError`, with the library's message, which names the
//! field, the value and the rule. Arguments of the wrong Python type (a string where an array
//! belongs) are `TypeError`s. Algorithmic outcomes (an unreachable target, an iteration limit)
//! are not errors: they are the `status` of a result object.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use std::fmt::Display;

create_exception!(
    cc_toolkit,
    Error,
    PyValueError,
    "Invalid input to cc_toolkit: the message names the field, the value and the rule it broke."
);

/// A `cc_toolkit.Error` with `e`'s message and the messages of its sources.
pub(crate) fn error(e: impl std::error::Error) -> PyErr {
    Error::new_err(message(&e))
}

/// `e`'s message followed by those of its sources that it does not already contain.
pub(crate) fn message(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let more = s.to_string();
        if !text.contains(&more) {
            text.push_str(": ");
            text.push_str(&more);
        }
        source = s.source();
    }
    text
}

/// A `cc_toolkit.Error` with a message written here.
pub(crate) fn invalid(message: impl Display) -> PyErr {
    Error::new_err(message.to_string())
}

/// `context: e` as a `cc_toolkit.Error` (e.g. `configs[17]: section 2: length ...`).
pub(crate) fn at(context: impl Display, e: impl std::error::Error) -> PyErr {
    Error::new_err(format!("{context}: {}", message(&e)))
}

/// A `TypeError` with a message written here.
pub(crate) fn wrong_type(message: impl Display) -> PyErr {
    PyTypeError::new_err(message.to_string())
}
