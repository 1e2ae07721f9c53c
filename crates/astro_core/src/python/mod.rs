//! Thin pyo3 binding layer: each domain registers its own classes and functions.

use pyo3::prelude::*;

mod args;
mod controller;
mod plant;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    controller::register(m)?;
    plant::register(m)?;
    Ok(())
}
