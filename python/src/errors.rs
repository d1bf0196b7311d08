//! Errors of the core crates as Python exceptions, with the message the command line prints
//! (the error and its causes on one line).
//!
//! - a missing file: `FileNotFoundError`; another file error: `OSError`;
//! - a wheel that cannot carry its load: `rover_mdo.BuriedError` (a `ValueError`);
//! - a solver that did not converge: `rover_mdo.ConvergenceError` (a `RuntimeError`);
//! - every other invalid input: `ValueError`.

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rover_design::DesignError;
use rover_io::IoError;
use rover_physics::PhysicsError;

pyo3::create_exception!(
    _core,
    BuriedError,
    PyValueError,
    "The wheel cannot carry the load: the equilibrium sinkage would exceed its outer radius."
);
pyo3::create_exception!(
    _core,
    ConvergenceError,
    PyRuntimeError,
    "An iterative solver stopped before converging."
);

/// An error and its sources on one line, `error: cause: cause`, a cause already at the end of
/// the line not repeated (as the command line prints it).
pub fn one_line(e: &(dyn std::error::Error + 'static)) -> String {
    let mut line = e.to_string();
    let mut src = e.source();
    while let Some(c) = src {
        let s = c.to_string();
        if !line.ends_with(&s) {
            line = format!("{line}: {s}");
        }
        src = c.source();
    }
    rover_io::error::sanitize_line(&line)
}

fn physics_kind(e: &PhysicsError, msg: String) -> PyErr {
    match e {
        PhysicsError::Buried { .. } => BuriedError::new_err(msg),
        PhysicsError::NoConvergence { .. } | PhysicsError::NonFinite { .. } => ConvergenceError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// A physics error, prefixed with `context: ` when given.
pub fn physics(e: PhysicsError, context: &str) -> PyErr {
    let msg = if context.is_empty() {
        e.to_string()
    } else {
        format!("{context}: {e}")
    };
    physics_kind(&e, msg)
}

/// A design error.
pub fn design(e: DesignError) -> PyErr {
    let msg = one_line(&e);
    match &e {
        DesignError::Physics(p) => physics_kind(p, msg),
        DesignError::NoConvergence { .. } => ConvergenceError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// A file error.
pub fn io(e: IoError) -> PyErr {
    let msg = one_line(&e);
    match &e {
        IoError::File { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        IoError::File { .. } => PyOSError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// An error of a study run: its files' as [`io`], its stages' as [`design`].
pub fn study(e: rover_io::study::StudyError) -> PyErr {
    match e {
        rover_io::study::StudyError::Io(e) => io(e),
        rover_io::study::StudyError::Design(e) => design(e),
        e @ rover_io::study::StudyError::Resume(_) => PyValueError::new_err(one_line(&e)),
    }
}

/// `ValueError(msg)`.
pub fn value(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

/// Check that a dict given for a file (a study) holds only what the file could: string
/// keys, and strings, booleans, integers, finite floats, lists and dicts of them. The error
/// names the key path (`optimization.pop_size`, `states[1].slope_deg`): a `ValueError` for a
/// NaN or an infinity, a `TypeError` for another type.
pub fn check_plain_data(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<()> {
    use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
    let at = |p: &str| {
        if p.is_empty() {
            "the dict".to_string()
        } else {
            p.to_string()
        }
    };
    if let Ok(d) = obj.cast::<PyDict>() {
        for (k, v) in d.iter() {
            let key = k.extract::<String>().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!(
                    "{}: a key must be a string, not {}",
                    at(path),
                    type_name(&k)
                ))
            })?;
            let sub = if path.is_empty() { key } else { format!("{path}.{key}") };
            check_plain_data(&v, &sub)?;
        }
        return Ok(());
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        for (i, v) in obj.try_iter()?.enumerate() {
            check_plain_data(&v?, &format!("{path}[{i}]"))?;
        }
        return Ok(());
    }
    if obj.is_instance_of::<PyFloat>() {
        let v: f64 = obj.extract()?;
        if !v.is_finite() {
            return Err(value(format!("{}: {v} is not a finite number", at(path))));
        }
        return Ok(());
    }
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyInt>() || obj.is_instance_of::<PyString>() {
        return Ok(());
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "{}: a {} cannot be written in a study file; give a string, a number, a boolean, a list or a dict",
        at(path),
        type_name(obj)
    )))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "value".into())
}
