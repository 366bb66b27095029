//! `aniso_dem.Table`: a precomputed table of one material's Ẽ*_B(n) (contact-table), its lookups
//! along many crystal-frame directions ([`ModulusTable::lookup_many`]), and the composite modulus
//! of many contacts between two bodies from their orientations (eq 40 with eqs 60a and 62,
//! [`contact_table::batch::composite_moduli`]; against a rigid body
//! [`contact_table::law::composite_modulus`]), as contact-ffi gives them to C: the same checks,
//! the same bits.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use contact_table::law::{composite_modulus, crystal_from_global};
use contact_table::{ModulusTable, TableError};
use glam::{DMat3, DQuat, DVec3};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::convert::{array1, as_dvec3, rows, ArrayArg};
use crate::detached;

/// How far from 1 the length of a normal may be (the Rust API's tolerance for quaternions).
const UNIT_TOLERANCE: f64 = 1e-9;

/// Directions checked, then looked up, per block: the block stays in cache between the two.
const BLOCK: usize = 1024;

/// A modulus table (truncated or ad hoc law) of one material.
#[pyclass(frozen, module = "aniso_dem")]
pub struct Table {
    pub(crate) inner: Arc<ModulusTable>,
    /// The file it was read from (`None`: generated).
    pub(crate) path: Option<String>,
}

/// `Err` naming `normals[k]` unless `n` is finite and of unit length to [`UNIT_TOLERANCE`]
/// (|n|² within twice that of 1).
fn check_unit(n: DVec3, name: &str, k: usize) -> PyResult<()> {
    let l2 = n.length_squared();
    if (l2 - 1.0).abs() <= 2.0 * UNIT_TOLERANCE {
        return Ok(());
    }
    let v = n.to_array();
    Err(PyValueError::new_err(
        if !l2.is_finite() || !n.is_finite() {
            format!("{name}[{k}]: the normal (x, y, z) = {v:?} is not finite")
        } else {
            format!(
                "{name}[{k}]: the normal (x, y, z) = {v:?} has length {}, not 1 (to \
             {UNIT_TOLERANCE:e}); normalise it first",
                l2.sqrt()
            )
        },
    ))
}

/// Rᵀ (crystal from global, eq 62) of each (w, x, y, z) row, naming the first bad one.
fn orientations(q: &[[f64; 4]], name: &str) -> PyResult<Vec<DMat3>> {
    q.iter()
        .enumerate()
        .map(|(k, q)| {
            crystal_from_global(DQuat::from_xyzw(q[1], q[2], q[3], q[0]))
                .map_err(|e| PyValueError::new_err(format!("{name}[{k}]: {e}")))
        })
        .collect()
}

/// `lookup_many` of the unit normals `n` into `out`, checking each block before looking it up
/// (a branch-free pass the compiler vectorises; the first bad row is found only on failure).
fn checked_lookup(t: &ModulusTable, n: &[DVec3], out: &mut [f64]) -> PyResult<()> {
    for (b, (nb, ob)) in n.chunks(BLOCK).zip(out.chunks_mut(BLOCK)).enumerate() {
        let unit = nb.iter().fold(true, |all, v| {
            all & ((v.length_squared() - 1.0).abs() <= 2.0 * UNIT_TOLERANCE)
        });
        if !unit {
            for (k, &v) in nb.iter().enumerate() {
                check_unit(v, "normals", b * BLOCK + k)?;
            }
        }
        t.lookup_many(nb, ob);
    }
    Ok(())
}

#[pymethods]
impl Table {
    /// Reads a table file (made by `cargo xtask gen-tables`, such as
    /// `tables/zirconia-truncated.bin`), checking its magic bytes, version and checksum.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        let table = contact_table::format::read(&path).map_err(|e| {
            PyValueError::new_err(match e {
                // An I/O error names the file already.
                e @ TableError::Io { .. } => format!("table {e}"),
                e => format!("table {}: {e}", path.display()),
            })
        })?;
        Ok(Self {
            inner: Arc::new(table),
            path: Some(path.display().to_string()),
        })
    }

    /// "truncated" or "adhoc".
    #[getter]
    fn law(&self) -> &'static str {
        self.inner.law().name()
    }

    /// The name of the material whose constants the table was computed from.
    #[getter]
    fn material_name(&self) -> &str {
        &self.inner.data().material.name
    }

    /// The file the table was read from (`None` if it was generated).
    #[getter]
    fn path(&self) -> Option<&str> {
        self.path.as_deref()
    }

    /// Largest node value (Pa): the stiffest direction.
    #[getter]
    fn max_value(&self) -> f64 {
        self.inner.max_value()
    }

    /// Ẽ*_B (Pa) at each row of the (N, 3) array of unit crystal-frame directions `normals`
    /// (each checked to be of unit length to 1e-9), in a new array or written into `out`, a
    /// C-contiguous float64 array of N entries (then returned).
    #[pyo3(signature = (normals, out = None))]
    fn lookup<'py>(
        &self,
        py: Python<'py>,
        normals: ArrayArg<'py>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let rows = rows::<3>(&normals, "normals")?;
        let t = &self.inner;
        let n = as_dvec3(&rows);
        let Some(out) = out else {
            let values = detached(py, || {
                let mut values = vec![0.0; n.len()];
                checked_lookup(t, n, &mut values)?;
                Ok(values)
            })?;
            return Ok(array1(py, values));
        };
        {
            let mut guard = out
                .try_readwrite()
                .map_err(|e| PyValueError::new_err(format!("out: cannot write into it ({e})")))?;
            let slice = guard
                .as_slice_mut()
                .ok()
                .filter(|s| s.len() == n.len())
                .ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "out: expected a contiguous float64 array of {} entries",
                        n.len()
                    ))
                })?;
            detached(py, || checked_lookup(t, n, slice))?;
        }
        Ok(out)
    }

    /// Checks the table against `material` and `law`; `ValueError` if it was computed for other
    /// constants or another law.
    #[pyo3(signature = (material, law = "truncated"))]
    fn check(&self, material: &crate::material::Material, law: &str) -> PyResult<()> {
        let law = crate::material::parse_law(law)?;
        self.inner
            .check(&material.inner, law)
            .map_err(crate::value_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "Table(material={:?}, law={:?}, path={})",
            self.inner.data().material.name,
            self.inner.law().name(),
            self.path
                .as_ref()
                .map_or("None".to_string(), |p| format!("{p:?}"))
        )
    }
}

/// The composite moduli Ẽ* (Pa, eq 40) of N contacts between a body of `table1` with
/// orientation `q1[k]` and a body of `table2` with orientation `q2[k]`, along the global unit
/// normal `normals[k]`. Quaternions are (w, x, y, z), crystal axes to global, unit to 1e-9.
/// `table2 = None` makes body 2 rigid. Every input is checked before anything is computed.
#[pyfunction]
#[pyo3(signature = (table1, q1, normals, table2 = None, q2 = None))]
pub fn composite_moduli<'py>(
    py: Python<'py>,
    table1: &Table,
    q1: ArrayArg<'py>,
    normals: ArrayArg<'py>,
    table2: Option<&Table>,
    q2: Option<ArrayArg<'py>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let q1 = rows::<4>(&q1, "q1")?;
    let normals = rows::<3>(&normals, "normals")?;
    let q2 = match (table2, &q2) {
        (Some(_), Some(q2)) => Some(rows::<4>(q2, "q2")?),
        (Some(_), None) => return Err(PyValueError::new_err("q2: table2 needs q2")),
        (None, Some(_)) => {
            return Err(PyValueError::new_err(
                "q2: given without table2 (body 2 is rigid without a table)",
            ))
        }
        (None, None) => None,
    };
    let n = normals.len();
    if q1.len() != n || q2.as_ref().is_some_and(|q| q.len() != n) {
        return Err(PyValueError::new_err(format!(
            "q1, q2 and normals must have one row per contact: {} q1, {} q2, {n} normals",
            q1.len(),
            q2.as_ref().map_or(0, |q| q.len())
        )));
    }
    let (t1, t2) = (&table1.inner, table2.map(|t| &t.inner));
    let out = detached(py, || {
        let r1 = orientations(&q1, "q1")?;
        let ns = as_dvec3(&normals);
        for (k, &v) in ns.iter().enumerate() {
            check_unit(v, "normals", k)?;
        }
        let mut out = vec![0.0; n];
        match (t2, &q2) {
            (Some(t2), Some(q2)) => {
                let r2 = orientations(q2, "q2")?;
                contact_table::batch::composite_moduli(
                    t1,
                    t2,
                    |k| (&r1[k], &r2[k], ns[k]),
                    &mut out,
                );
            }
            _ => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = composite_modulus(t1, &r1[k], None, ns[k]);
                }
            }
        }
        Ok(out)
    })?;
    Ok(array1(py, out))
}

/// For the benchmark (`crates/aniso-py/examples/bench_lookup.py`): the seconds each of
/// `repeats` calls of the Rust batch [`ModulusTable::lookup_many`] takes on the unit normals
/// `normals` into a preallocated output, timed in Rust with the GIL released.
#[pyfunction]
#[pyo3(name = "_bench_rust_lookup")]
pub fn bench_rust_lookup<'py>(
    py: Python<'py>,
    table: &Table,
    normals: ArrayArg<'py>,
    repeats: usize,
) -> PyResult<Vec<f64>> {
    let rows = rows::<3>(&normals, "normals")?;
    let t = &table.inner;
    detached(py, || {
        let n = as_dvec3(&rows);
        let mut out = vec![0.0; n.len()];
        Ok((0..repeats)
            .map(|_| {
                let start = Instant::now();
                t.lookup_many(std::hint::black_box(n), &mut out);
                std::hint::black_box(&out);
                start.elapsed().as_secs_f64()
            })
            .collect())
    })
}
