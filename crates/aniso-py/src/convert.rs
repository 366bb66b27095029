//! Conversions at the boundary: (N, k) numpy arrays of f64 read as slices of `[f64; k]` rows
//! (borrowed without a copy when the array is C-contiguous, copied row by row otherwise),
//! arrays out, and JSON values to and from Python objects (for the calculator's queries and
//! answers and the scene runner's summary).

use std::borrow::Cow;

use glam::DVec3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayLike2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

/// An (N, k) array argument of f64: a numpy array of float64 is taken as it is (no copy), other
/// array-likes (lists, integer arrays) are converted by numpy first.
pub type ArrayArg<'py> = PyArrayLike2<'py, f64, numpy::AllowTypeChange>;

/// The rows of an (N, `K`) array `a` (the argument `name`): borrowed when `a` is C-contiguous,
/// else copied.
pub fn rows<'a, const K: usize>(a: &'a ArrayArg<'_>, name: &str) -> PyResult<Cow<'a, [[f64; K]]>> {
    let shape = a.shape();
    if shape[1] != K {
        return Err(PyValueError::new_err(format!(
            "{name}: expected an array of shape (N, {K}), got shape {shape:?}"
        )));
    }
    // `as_slice` also accepts Fortran order, whose memory holds columns: C order only.
    if a.is_c_contiguous() {
        if let Ok(flat) = a.as_slice() {
            return Ok(Cow::Borrowed(flat.as_chunks::<K>().0));
        }
    }
    let view = a.as_array();
    Ok(Cow::Owned(
        view.rows()
            .into_iter()
            .map(|r| std::array::from_fn(|k| r[k]))
            .collect(),
    ))
}

/// Rows of three as `DVec3`s, without a copy.
pub fn as_dvec3(rows: &[[f64; 3]]) -> &[DVec3] {
    const _: () = assert!(std::mem::size_of::<DVec3>() == std::mem::size_of::<[f64; 3]>());
    const _: () = assert!(std::mem::align_of::<DVec3>() == std::mem::align_of::<[f64; 3]>());
    // SAFETY: `DVec3` is `repr(C)` with three f64 fields: the same size and alignment as
    // `[f64; 3]` (checked above), and every bit pattern is valid for both.
    unsafe { std::slice::from_raw_parts(rows.as_ptr().cast::<DVec3>(), rows.len()) }
}

/// An (N,) array.
pub fn array1(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    v.into_pyarray(py)
}

/// An (N, `K`) array from rows.
pub fn array2<const K: usize>(py: Python<'_>, rows: Vec<[f64; K]>) -> Bound<'_, PyArray2<f64>> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    Array2::from_shape_vec((n, K), flat)
        .expect("n rows of K values")
        .into_pyarray(py)
}

/// The Python object of a JSON value (dict, list, str, float or int, bool, None).
pub fn to_python<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, to_python(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// The JSON value of a Python object given as the field `field`: dicts with string keys, lists,
/// tuples and numpy arrays (by `tolist()`), str, bool, int, float, numpy scalars, None. A float
/// that is not finite, which JSON cannot hold, becomes the string `"nan"`, `"inf"` or `"-inf"`,
/// which the calculator refuses as it refuses those strings in a JSON query (naming the field).
pub fn to_json(field: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Ok(float_json(obj.extract::<f64>()?));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(float_json(f.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!("{field}: keys must be strings, got {k}"))
            })?;
            let item = to_json(&format!("{field}.{key}"), &v)?;
            map.insert(key, item);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .map(|item| to_json(field, &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    if obj.hasattr("tolist")? {
        // numpy arrays and numpy scalars.
        return to_json(field, &obj.call_method0("tolist")?);
    }
    Err(PyTypeError::new_err(format!(
        "{field}: a {} cannot be given as a query value (give numbers, strings, lists, dicts)",
        obj.get_type().name()?
    )))
}

fn float_json(x: f64) -> Value {
    match Number::from_f64(x) {
        Some(n) => Value::Number(n),
        None if x.is_nan() => Value::String("nan".into()),
        None if x > 0.0 => Value::String("inf".into()),
        None => Value::String("-inf".into()),
    }
}
