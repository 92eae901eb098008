//! The command line's errors as the package's Python exceptions
//! (`elastica_scale.errors`): the exit code chooses the class, the message
//! is the command line's, word for word.

use clap::ValueEnum;
use elastica_host::error::{CliError, EXIT_DEVICE, EXIT_INVALID, EXIT_RANGE};
use pyo3::prelude::*;

/// The Python exception for `e`; `index` is the flat index of the array
/// element that failed, when an array was given.
pub fn to_py(py: Python<'_>, e: &CliError, index: Option<usize>) -> PyErr {
    match raise(py, e, index) {
        Ok(err) | Err(err) => err,
    }
}

fn raise(py: Python<'_>, e: &CliError, index: Option<usize>) -> PyResult<PyErr> {
    let module = py.import("elastica_scale.errors")?;
    let class = match e.code {
        EXIT_INVALID => "InvalidInput",
        EXIT_RANGE => "OutOfRange",
        EXIT_DEVICE => "DeviceError",
        _ => "ElasticaError",
    };
    let value = module
        .getattr(class)?
        .call1((e.message.as_str(), e.kind, e.code, index))?;
    Ok(PyErr::from_value(value))
}

/// One of a command-line choice's values (`--mode`, `--unit`), as clap
/// reads it (case-insensitive); else invalid input naming them all.
pub fn choice<E: ValueEnum>(what: &str, name: &str) -> Result<E, CliError> {
    E::from_str(name, true).map_err(|_| {
        let names: Vec<String> = E::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value().map(|p| p.get_name().to_string()))
            .collect();
        CliError::invalid(format!(
            "unknown {what} {name:?}: one of {}",
            names.join(", ")
        ))
    })
}
