//! A look-up table of the per-body contact modulus Ẽ*_B(n) over all contact directions (§4.1.2,
//! Algorithm 2 of Appendix D), for the truncated law (eq 37) or the ad hoc law (eq 43).

use aniso_elastic::{Body, Material, Quadrature};
use glam::DVec3;
use rayon::prelude::*;

use crate::error::TableError;
use crate::grid::{Grid, Interp};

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

/// The default grid, chosen from the measured interpolation errors (docs/tables.md): cubic
/// Lagrange on a 3-face cube map with 64 cells per side — 14 283 values, 112 KiB (fits an L2
/// cache), largest relative error 5.0e-7 (truncated) and 4.4e-6 (ad hoc, whose modulus varies more
/// sharply) for iron, quartz and zirconia; 48 cells would leave the ad hoc law at 1.05e-5.
pub const DEFAULT_GRID: Grid = Grid::CubeMap {
    cells: 64,
    interp: Interp::Cubic,
};

/// A modulus table (Pa) over directions in the crystal frame of one material.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ModulusTable {
    pub law: Law,
    pub material: MaterialStamp,
    pub quadrature: Quadrature,
    pub grid: Grid,
    pub values: Vec<f64>,
}

impl ModulusTable {
    /// Computes the table in parallel (rayon). `progress(done, total)` is called as nodes finish
    /// (from worker threads, possibly out of order).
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
                if d % 256 == 0 || d == total {
                    progress(d, total);
                }
                v
            })
            .collect::<Result<Vec<f64>, _>>()?;
        Ok(Self {
            law,
            material: MaterialStamp::of(material),
            quadrature,
            grid,
            values,
        })
    }

    /// Ẽ*_B at the direction `n` of the crystal frame (unit length; not checked here — the hot path
    /// receives normals it built itself).
    #[inline]
    pub fn lookup(&self, n: DVec3) -> f64 {
        self.grid.interpolate(&self.values, n)
    }

    /// Checks the table against the material and law that want to use it.
    pub fn check(&self, material: &Material, law: Law) -> Result<(), TableError> {
        if self.law != law {
            return Err(TableError::LawMismatch {
                expected: law.name(),
                found: self.law.name(),
            });
        }
        let want = material.stiffness.voigt();
        let mut worst = (0.0_f64, String::new());
        let scale = want.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        for a in 0..6 {
            for b in 0..6 {
                let d = (self.material.voigt_pa[a][b] - want[a][b]).abs();
                if d > worst.0 {
                    worst = (d, format!("{}{}", a + 1, b + 1));
                }
            }
        }
        if worst.0 > 1e-12 * scale {
            return Err(TableError::MaterialMismatch {
                table_material: self.material.name.clone(),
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
        let nodes = self.grid.nodes();
        let row = match self.grid {
            crate::grid::Grid::LatLong { n_alpha, .. } => n_alpha + 1,
            crate::grid::Grid::CubeMap { cells, .. } => cells + 1 + 2 * crate::grid::GHOST,
        };
        let mut g = 0.0_f64;
        for k in 0..nodes.len() {
            for other in [k + 1, k + row] {
                if other < nodes.len() && (other != k + 1 || (k + 1) % row != 0) {
                    let ang = nodes[k].angle_between(nodes[other]);
                    if ang > 1e-9 && ang < 0.2 {
                        g = g.max((self.values[other] / self.values[k]).ln().abs() / ang);
                    }
                }
            }
        }
        g
    }

    /// Memory held by the values (bytes).
    pub fn memory_bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f64>()
    }

    /// Validates internal consistency after decoding.
    pub(crate) fn validate(&self) -> Result<(), TableError> {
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
