//! `aniso_dem.Material`: a material of aniso-elastic (built-in or a TOML file of the material
//! format), its stiffness as a 6 × 6 numpy array (Voigt, Pa), and its per-body contact modulus
//! Ẽ*_B along many crystal-frame directions, computed directly: the truncated law (eq 37,
//! Barnett–Lothe quadrature) or the ad hoc law (eq 43). Each direction is normalised as the
//! calculator normalises `normal` ([`contact_calc::direction`]), so the moduli equal its
//! `e_star_body1_pa` to the bit.

use std::path::PathBuf;
use std::sync::Arc;

use aniso_elastic::{Body, Quadrature};
use contact_table::{Law, TableStore};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

use crate::convert::{array1, array2, rows, ArrayArg};
use crate::table::Table;
use crate::{detached, value_error};

/// A material: a named stiffness tensor with an optional density.
#[pyclass(frozen, module = "aniso_dem")]
pub struct Material {
    pub(crate) inner: aniso_elastic::Material,
}

/// The law named `law` (`"truncated"` or `"adhoc"`), or the calculator's error.
pub(crate) fn parse_law(law: &str) -> PyResult<Law> {
    match law {
        "truncated" => Ok(Law::Truncated),
        "adhoc" => Ok(Law::AdHoc),
        other => Err(PyValueError::new_err(format!(
            "unknown law {other:?} (expected \"truncated\" or \"adhoc\")"
        ))),
    }
}

#[pymethods]
impl Material {
    /// A built-in material by name (case-insensitive), or else a path to a material TOML file.
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        aniso_elastic::Material::resolve(name)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// A material TOML file.
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        aniso_elastic::Material::from_file(&path)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The crystal class: "isotropic", "cubic", "hexagonal", "trigonal", … .
    #[getter]
    fn symmetry(&self) -> &'static str {
        self.inner.symmetry.name()
    }

    /// Mass density (kg/m³), if the material gives one.
    #[getter]
    fn density(&self) -> Option<f64> {
        self.inner.density_kg_m3
    }

    /// The 6 × 6 stiffness matrix in Voigt notation (Pa), a new array.
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2::<6>(py, self.inner.stiffness.voigt().to_vec())
    }

    /// Ẽ*_B (Pa) along each row of the (N, 3) array `normals` (crystal frame; normalised here),
    /// by `law` ("truncated": eq 37; "adhoc": eq 43), computed directly in parallel.
    #[pyo3(signature = (normals, law = "truncated"))]
    fn e_star<'py>(
        &self,
        py: Python<'py>,
        normals: ArrayArg<'py>,
        law: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let law = parse_law(law)?;
        let rows = rows::<3>(&normals, "normals")?;
        let stiffness = &self.inner.stiffness;
        let out = detached(py, || {
            let body = Body::new(stiffness);
            rows.par_iter()
                .enumerate()
                .map(|(k, &n)| {
                    let n = contact_calc::direction(Some(n), None, None)
                        .and_then(|n| {
                            Ok(match law {
                                Law::Truncated => body.truncated_modulus(n, Quadrature::DEFAULT)?,
                                Law::AdHoc => body.adhoc(n)?.e_star,
                            })
                        })
                        .map_err(|e| PyValueError::new_err(format!("normals[{k}]: {e:#}")))?;
                    Ok(n)
                })
                .collect::<PyResult<Vec<f64>>>()
        })?;
        Ok(array1(py, out))
    }

    /// This material's table for `law`, found as [`TableStore::new`] finds it (the directories
    /// of `$ANISO_DEM_TABLES`, then the committed `tables/`) and checked against the material;
    /// generated on the law's default grid if no file is found (about 0.1 s), never if a file is
    /// damaged or does not match.
    #[pyo3(signature = (law = "truncated"))]
    fn table(&self, py: Python<'_>, law: &str) -> PyResult<Table> {
        let law = parse_law(law)?;
        let m = &self.inner;
        let (table, origin) = detached(py, || {
            TableStore::new()
                .load_with_origin(m, law)
                .map_err(value_error)
        })?;
        let path = match origin {
            contact_table::Origin::File(p) => Some(p.display().to_string()),
            contact_table::Origin::Generated { .. } => None,
        };
        Ok(Table {
            inner: Arc::new(table),
            path,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Material({:?}, symmetry={:?})",
            self.inner.name,
            self.inner.symmetry.name()
        )
    }
}

/// The names of the built-in materials.
#[pyfunction]
pub fn builtin_materials() -> Vec<&'static str> {
    aniso_elastic::Material::builtin_names()
}
