//! `aniso_dem.contact(**query)`: one query of the JSON contact calculator (`cargo xtask
//! contact`), answered by the same code ([`contact_calc::answer_value`]): the keyword arguments
//! are the query's fields, the returned dict holds the calculator's output fields, and a bad
//! query raises `ValueError` with the calculator's message. Tables named by a query are read
//! for that call.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{Map, Value};

use crate::convert::{to_json, to_python};
use crate::{detached, value_error};

/// The calculator's answer to the query whose fields are the keyword arguments.
#[pyfunction]
#[pyo3(signature = (**query))]
pub fn contact<'py>(
    py: Python<'py>,
    query: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut fields = Map::new();
    if let Some(query) = query {
        for (k, v) in query.iter() {
            let key: String = k.extract()?;
            let value = to_json(&key, &v)?;
            fields.insert(key, value);
        }
    }
    let answer = detached(py, || {
        let mut tables = contact_calc::Tables::new();
        contact_calc::answer_value(Value::Object(fields), &mut tables).map_err(value_error)
    })?;
    to_python(py, &answer)
}
