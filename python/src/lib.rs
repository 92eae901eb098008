//! `elastica_scale._elastica`: the Python extension of the elastica arm
//! scale. It calls the host's commands (`elastica_host::commands`), the
//! same functions the `elastica` command line runs, so that every domain
//! check and every message is the command line's; the Python package
//! (`elastica_scale`) broadcasts the arrays and shapes the results.

mod errors;
mod instrument;
mod physics;
mod table;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _elastica(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(physics::table, m)?)?;
    m.add_function(wrap_pyfunction!(physics::shape, m)?)?;
    m.add_function(wrap_pyfunction!(physics::design, m)?)?;
    m.add_class::<instrument::Instrument>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
