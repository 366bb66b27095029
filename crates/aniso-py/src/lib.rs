//! # aniso-py
//!
//! The Python extension module `aniso_dem._aniso_dem`, re-exported by the package `aniso_dem`
//! (`python/aniso_dem/`, with its type stubs): the contact law between elastically anisotropic
//! spheres of Mowlavi & Kamrin (2021) from numpy arrays. It wraps the Rust crates and computes
//! nothing of its own:
//!
//! - [`material`]: `Material` (built-in or TOML), its 6 × 6 stiffness, the truncated (eq 37) and
//!   ad hoc (eq 43) moduli along many directions (aniso-elastic);
//! - [`table`]: `Table` (contact-table's files and [`contact_table::TableStore`]), lookups and the
//!   composite modulus of two bodies from quaternions (eqs 40, 60a, 62);
//! - [`calc`]: `contact(**query)`, the JSON calculator's answer ([`contact_calc`]);
//! - [`world`]: `World`, dem-core's engine built from arrays, stepped, read back; scene files of
//!   the scene runner (scenarios);
//! - [`convert`]: numpy arrays in and out (without copies where the layout allows), JSON values.
//!
//! Errors are Python exceptions with the Rust error's message: `ValueError` for bad input,
//! `aniso_dem.SimulationError` for a run that fails, `RuntimeError` for a Rust panic (caught at
//! the boundary, never unwinding into Python). Long computations release the GIL. SI units.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

pub mod calc;
pub mod convert;
pub mod material;
pub mod table;
pub mod world;

pyo3::create_exception!(
    aniso_dem,
    SimulationError,
    pyo3::exceptions::PyRuntimeError,
    "A DEM run or step that failed (a diverged state, an excessive overlap)."
);

/// A `ValueError` with an error's message and its causes (`outer: cause`), as the calculator
/// prints them.
pub(crate) fn value_error(e: impl Into<anyhow::Error>) -> PyErr {
    PyValueError::new_err(format!("{:#}", e.into()))
}

/// Runs `f` without the GIL, turning a panic into a `RuntimeError` naming it.
pub(crate) fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> PyResult<T> + Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .unwrap_or_else(|payload| Err(panic_error(payload)))
}

/// The Python exception of a caught panic.
pub(crate) fn panic_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string());
    PyRuntimeError::new_err(format!("internal error in aniso_dem: {what}"))
}

/// For the tests: panics with `message` where the package's computations run (without the
/// GIL, in [`detached`]), to show that a panic becomes a `RuntimeError`.
#[pyfunction]
#[pyo3(name = "_panic")]
fn panic_for_tests(py: Python<'_>, message: String) -> PyResult<()> {
    detached(py, || -> PyResult<()> { panic!("{message}") })
}

/// The module `aniso_dem._aniso_dem`.
#[pymodule]
fn _aniso_dem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<material::Material>()?;
    m.add_class::<table::Table>()?;
    m.add_class::<world::World>()?;
    m.add_function(wrap_pyfunction!(table::composite_moduli, m)?)?;
    m.add_function(wrap_pyfunction!(table::bench_rust_lookup, m)?)?;
    m.add_function(wrap_pyfunction!(calc::contact, m)?)?;
    m.add_function(wrap_pyfunction!(world::run_scene, m)?)?;
    m.add_function(wrap_pyfunction!(material::builtin_materials, m)?)?;
    m.add_function(wrap_pyfunction!(panic_for_tests, m)?)?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    Ok(())
}
