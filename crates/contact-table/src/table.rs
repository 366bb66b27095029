//! A look-up table of the per-body contact modulus Ẽ*_B(n) over all contact directions (§4.1.2,
//! Algorithm 2 of Appendix D), for the truncated law (eq 37) or the ad hoc law (eq 43).

#[cfg(feature = "generate")]
use aniso_elastic::Body;
use aniso_elastic::{Material, Quadrature};
use glam::DVec3;
#[cfg(feature = "generate")]
use rayon::prelude::*;

use crate::error::TableError;
use crate::grid::{CubicCells, Grid, Interp};

/// Which modulus a table holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Law {
    /// Ẽ* = 1/(π a₀(n)), eq 37.
    Truncated,
    /// Ẽ* = E_n/(1 − ν_n²), eq 43.
    AdHoc,
}

impl Law {
    pub fn name(self) -> &'static str {
        match self {
            Law::Truncated => "truncated",
            Law::AdHoc => "adhoc",
        }
    }

    /// The default grid of this law's tables, and the one name of each default (the committed
    /// tables use it, [`crate::TableStore`] generates on it). Both are the cubic cube map
    /// ([`Grid::CubeMap`] with [`Interp::Cubic`]), chosen from the measured interpolation errors
    /// for iron, quartz and zirconia (docs/tables.md):
    ///
    /// - truncated law (eq 37, the default law): 48 cells per side, largest relative error
    ///   1.7e-6, 432 KiB of cell polynomials. 64 cells would reach 5.0e-7, but the lookups compete
    ///   for the caches with the DEM's own data: at 10⁵ spheres the anisotropic DEM ran 25–35%
    ///   faster with 48 cells than with 64;
    /// - ad hoc law (eq 43): 64 cells, 4.4e-6 (its modulus varies more sharply; 48 cells would
    ///   leave 1.5e-5, above the 1e-5 target).
    pub fn default_grid(self) -> Grid {
        let cells = match self {
            Law::Truncated => 48,
            Law::AdHoc => 64,
        };
        Grid::CubeMap {
            cells,
            interp: Interp::Cubic,
        }
    }
}

/// The material a table was computed for: enough to check it against the material that uses it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MaterialStamp {
    pub name: String,
    /// Voigt stiffness (Pa).
    pub voigt_pa: [[f64; 6]; 6],
}

impl MaterialStamp {
    pub fn of(m: &Material) -> Self {
        Self {
            name: m.name.clone(),
            voigt_pa: *m.stiffness.voigt(),
        }
    }
}

/// The stored content of a modulus table (Pa) over directions in the crystal frame of one
/// material: what the file format serialises. A [`ModulusTable`] is made from it once validated.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TableData {
    pub law: Law,
    pub material: MaterialStamp,
    pub quadrature: Quadrature,
    pub grid: Grid,
    /// Ẽ*_B at the nodes of `grid`, in [`Grid::nodes`] order (Pa).
    pub values: Vec<f64>,
}

/// The finite-difference step of [`ModulusTable::lookup_with_gradient`] (rad).
pub const GRADIENT_STEP: f64 = 1e-3;

/// A validated modulus table, ready for lookups: the [`TableData`] and, for the cubic cube map,
/// its per-cell polynomial form ([`CubicCells`]), built once here so that the two can never
/// disagree (the fields are private; a table is only made by [`ModulusTable::generate`] or
/// [`ModulusTable::from_data`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ModulusTable {
    data: TableData,
    cubic: Option<CubicCells>,
}

impl ModulusTable {
    /// Computes the table in parallel (rayon). `progress(done, total)` is called as nodes finish
    /// (from worker threads, possibly out of order). Needs the `generate` feature.
    #[cfg(feature = "generate")]
    pub fn generate(
        material: &Material,
        law: Law,
        grid: Grid,
        quadrature: Quadrature,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Self, TableError> {
        grid.validate().map_err(TableError::Inconsistent)?;
        let body = Body::new(&material.stiffness);
        let nodes = grid.nodes();
        let total = nodes.len();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let values = nodes
            .par_iter()
            .with_min_len(64)
            .map(|&n| {
                let v = match law {
                    Law::Truncated => body.truncated_modulus(n, quadrature),
                    Law::AdHoc => body.adhoc(n).map(|a| a.e_star),
                };
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                if d.is_multiple_of(256) || d == total {
                    progress(d, total);
                }
                v
            })
            .collect::<Result<Vec<f64>, _>>()?;
        Self::from_data(TableData {
            law,
            material: MaterialStamp::of(material),
            quadrature,
            grid,
            values,
        })
    }

    /// Validates stored data (grid, value count, positive finite values, a valid stiffness) and
    /// prepares it for lookups.
    pub fn from_data(data: TableData) -> Result<Self, TableError> {
        data.validate()?;
        let cubic = match data.grid {
            Grid::CubeMap {
                cells,
                interp: Interp::Cubic,
            } => Some(CubicCells::new(&data.values, cells)),
            _ => None,
        };
        Ok(Self { data, cubic })
    }

    /// The stored content.
    pub fn data(&self) -> &TableData {
        &self.data
    }

    pub fn law(&self) -> Law {
        self.data.law
    }

    pub fn grid(&self) -> Grid {
        self.data.grid
    }

    /// Largest node value (Pa): the stiffest direction, for time-step estimates.
    pub fn max_value(&self) -> f64 {
        self.data.values.iter().cloned().fold(0.0, f64::max)
    }

    /// The per-cell polynomials of a cubic cube-map table.
    pub(crate) fn cubic_cells(&self) -> Option<&crate::grid::CubicCells> {
        self.cubic.as_ref()
    }

    /// Ẽ*_B at the direction `n` of the crystal frame (unit length; not checked here — the hot path
    /// receives normals it built itself).
    #[inline]
    pub fn lookup(&self, n: DVec3) -> f64 {
        match &self.cubic {
            Some(c) => c.eval(n),
            None => self.data.grid.interpolate(&self.data.values, n),
        }
    }

    /// [`ModulusTable::lookup`] at the unit direction `n` and the gradient of the interpolant on
    /// the sphere there (Pa per radian; tangent to the sphere, as Ẽ* depends on direction only).
    /// For the cubic cube map the cell polynomial's exact derivative
    /// ([`CubicCells::eval_with_gradient`]; one cell read); for the other grids central
    /// differences along two orthonormal tangents with a step of [`GRADIENT_STEP`] rad, whose
    /// truncation error is O(step²) (about 1e-6 of the third derivative) and which across a cell
    /// edge also see the cells differ by their interpolation error. It serves the DEM's
    /// first-order modulus reuse, which multiplies it by angles of a few 1e-4 rad.
    pub fn lookup_with_gradient(&self, n: DVec3) -> (f64, DVec3) {
        if let Some(c) = &self.cubic {
            return c.eval_with_gradient(n);
        }
        let (a, b) = n.any_orthonormal_pair();
        let h = GRADIENT_STEP;
        let at = |d: DVec3| self.lookup((n + h * d).normalize());
        let back = |d: DVec3| self.lookup((n - h * d).normalize());
        // n ± h d normalised lies at angle atan(h) from n.
        let step = 2.0 * h.atan();
        let g = a * ((at(a) - back(a)) / step) + b * ((at(b) - back(b)) / step);
        (self.lookup(n), g)
    }

    /// [`ModulusTable::lookup_with_gradient`] for many directions at once (`out[k]`, `grad[k]` at
    /// `n[k]`; equal lengths), the same bits; for the cubic cube map four directions per AVX2
    /// register ([`CubicCells::eval_many_with_gradient`]).
    pub fn lookup_many_with_gradient(&self, n: &[DVec3], out: &mut [f64], grad: &mut [DVec3]) {
        match &self.cubic {
            Some(c) => c.eval_many_with_gradient(n, out, grad),
            None => {
                assert!(
                    n.len() == out.len() && n.len() == grad.len(),
                    "one output per direction"
                );
                for ((o, g), &d) in out.iter_mut().zip(grad.iter_mut()).zip(n) {
                    (*o, *g) = self.lookup_with_gradient(d);
                }
            }
        }
    }

    /// [`ModulusTable::lookup`] for many directions at once (`out[k]` at `n[k]`; equal lengths),
    /// identical results; for the cubic cube map several times faster per direction (see
    /// [`CubicCells::eval_many`]).
    pub fn lookup_many(&self, n: &[DVec3], out: &mut [f64]) {
        match &self.cubic {
            Some(c) => c.eval_many(n, out),
            None => {
                assert_eq!(n.len(), out.len(), "one output per direction");
                for (o, &nk) in out.iter_mut().zip(n) {
                    *o = self.data.grid.interpolate(&self.data.values, nk);
                }
            }
        }
    }

    /// [`ModulusTable::lookup_many`] in single precision, for directions given as [x, y, z, _]
    /// (unit length; the fourth component is ignored): for the cubic cube map
    /// [`CubicCells::eval_many_f32`](crate::grid::CubicCells::eval_many_f32), about twice as fast
    /// and within 3e-7 relative of the f64 lookup; for other grids the f64 lookup, rounded.
    pub fn lookup_many_f32(&self, n: &[[f32; 4]], out: &mut [f32]) {
        match &self.cubic {
            Some(c) => c.eval_many_f32(n, out),
            None => {
                assert_eq!(n.len(), out.len(), "one output per direction");
                for (o, &[x, y, z, _]) in out.iter_mut().zip(n) {
                    let d = DVec3::new(x.into(), y.into(), z.into()).normalize();
                    *o = self.data.grid.interpolate(&self.data.values, d) as f32;
                }
            }
        }
    }

    /// Checks the table against the material and law that want to use it.
    pub fn check(&self, material: &Material, law: Law) -> Result<(), TableError> {
        if self.data.law != law {
            return Err(TableError::LawMismatch {
                expected: law.name(),
                found: self.data.law.name(),
            });
        }
        let want = material.stiffness.voigt();
        let mut worst = (0.0_f64, String::new());
        let scale = want.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        for a in 0..6 {
            for b in 0..6 {
                let d = (self.data.material.voigt_pa[a][b] - want[a][b]).abs();
                if d > worst.0 {
                    worst = (d, format!("{}{}", a + 1, b + 1));
                }
            }
        }
        if worst.0 > 1e-12 * scale {
            return Err(TableError::MaterialMismatch {
                table_material: self.data.material.name.clone(),
                material: material.name.clone(),
                max_diff_pa: worst.0,
                entry: worst.1,
            });
        }
        Ok(())
    }

    /// An estimate of max |∇ ln Ẽ*| over the sphere (per radian): the largest relative change
    /// between neighbouring nodes divided by the angle between them.
    pub fn max_log_gradient(&self) -> f64 {
        let nodes = self.data.grid.nodes();
        let row = match self.data.grid {
            crate::grid::Grid::LatLong { n_alpha, .. } => n_alpha + 1,
            crate::grid::Grid::CubeMap { cells, .. } => cells + 1 + 2 * crate::grid::GHOST,
        };
        let mut g = 0.0_f64;
        for k in 0..nodes.len() {
            for other in [k + 1, k + row] {
                if other < nodes.len() && (other != k + 1 || !(k + 1).is_multiple_of(row)) {
                    let ang = nodes[k].angle_between(nodes[other]);
                    if ang > 1e-9 && ang < 0.2 {
                        g = g.max((self.data.values[other] / self.data.values[k]).ln().abs() / ang);
                    }
                }
            }
        }
        g
    }

    /// Memory of the stored node values (bytes): the file's payload.
    pub fn memory_bytes(&self) -> usize {
        self.data.values.len() * std::mem::size_of::<f64>()
    }

    /// Memory a lookup touches (bytes): the node values, or for the cubic cube map the per-cell
    /// polynomials that replace them in the hot path.
    pub fn lookup_memory_bytes(&self) -> usize {
        self.cubic
            .as_ref()
            .map_or(self.memory_bytes(), CubicCells::memory_bytes)
    }
}

impl TableData {
    /// Internal consistency: grid, value count, positive finite values, a valid stiffness.
    fn validate(&self) -> Result<(), TableError> {
        self.grid.validate().map_err(TableError::Inconsistent)?;
        if self.values.len() != self.grid.len() {
            return Err(TableError::Inconsistent(format!(
                "{} values for a grid of {} nodes",
                self.values.len(),
                self.grid.len()
            )));
        }
        if let Some((i, v)) = self
            .values
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            return Err(TableError::Inconsistent(format!(
                "value {i} is {v}, not a positive modulus"
            )));
        }
        aniso_elastic::Stiffness::from_voigt(self.material.voigt_pa)?;
        Ok(())
    }
}
