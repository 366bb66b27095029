//! A table of the stick compliance C(n) of `aniso_elastic::tangential` (docs/tangential.md, eq T5:
//! C = (1/(2π)) ∫₀^π L⁻¹(t(θ)) dθ, whose nn component is 1/Ẽ* of eq 37) over contact directions.
//!
//! The six components of C are stored in the **crystal frame**, not in a tangent basis of the
//! sphere: C depends on n only and C(n) = C(−n), so each component is a smooth even function on
//! the sphere and the modulus tables' cube-map grid ([`Grid`]) interpolates it as it interpolates
//! Ẽ* (no tangent basis field is continuous over the whole sphere, so storing E_t in one would put
//! seams in the table). A lookup rotates the tensor with the body's orientation and projects it on
//! the contact frame (x = gap_x, y = x × n, n), where [`StickModuli`] gives E_t, E_n and the
//! coupling; two bodies add compliances. In memory only: there is no file format for it yet.

#[cfg(feature = "generate")]
use aniso_elastic::stiffness::VOIGT_PAIRS;
use aniso_elastic::{ContactBasis, ContactCompliance, Quadrature, StickModuli};
#[cfg(feature = "generate")]
use aniso_elastic::{HalfSpace, Material};
use glam::{DMat3, DQuat, DVec3};
#[cfg(feature = "generate")]
use rayon::prelude::*;

use crate::grid::{CubicCells, Grid};
use crate::law::crystal_from_global;
use crate::table::MaterialStamp;
use crate::TableError;

/// C(n) of one material at the nodes of a grid, the six components of each node together (Voigt
/// order 11, 22, 33, 23, 13, 12; 1/Pa), so that a lookup reads one stencil. On the cubic cube
/// map (the default grid) each component is looked up through its per-cell polynomials
/// ([`CubicCells`], as the modulus tables are), built once here from the node values.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplianceTable {
    material: MaterialStamp,
    quadrature: Quadrature,
    grid: Grid,
    values: Vec<[f64; 6]>,
    cubic: Option<Box<[CubicCells; 6]>>,
}

/// The per-cell polynomials of each component, on the cubic cube map.
#[cfg(feature = "generate")]
fn cubic_cells(grid: Grid, values: &[[f64; 6]]) -> Option<Box<[CubicCells; 6]>> {
    match grid {
        Grid::CubeMap {
            cells,
            interp: crate::grid::Interp::Cubic,
        } => Some(Box::new(std::array::from_fn(|k| {
            let column: Vec<f64> = values.iter().map(|v| v[k]).collect();
            CubicCells::new(&column, cells)
        }))),
        _ => None,
    }
}

impl ComplianceTable {
    /// Computes the table in parallel (rayon). Needs the `generate` feature.
    #[cfg(feature = "generate")]
    pub fn generate(
        material: &Material,
        grid: Grid,
        quadrature: Quadrature,
    ) -> Result<Self, TableError> {
        grid.validate().map_err(TableError::Inconsistent)?;
        let half_space = HalfSpace::new(&material.stiffness);
        let tensors = grid
            .nodes()
            .par_iter()
            .with_min_len(64)
            .map(|&n| half_space.contact_compliance(n, quadrature))
            .collect::<Result<Vec<ContactCompliance>, _>>()?;
        let values: Vec<[f64; 6]> = tensors
            .iter()
            .map(|c| {
                std::array::from_fn(|k| {
                    let (i, j) = VOIGT_PAIRS[k];
                    c.crystal.col(j)[i]
                })
            })
            .collect();
        Ok(Self {
            material: MaterialStamp::of(material),
            quadrature,
            grid,
            cubic: cubic_cells(grid, &values),
            values,
        })
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn quadrature(&self) -> Quadrature {
        self.quadrature
    }

    /// The material the table was computed for.
    pub fn material(&self) -> &MaterialStamp {
        &self.material
    }

    /// C at the unit direction `n` of the crystal frame (crystal components, 1/Pa).
    pub fn lookup(&self, n: DVec3) -> ContactCompliance {
        ContactCompliance {
            crystal: from_voigt(self.lookup_voigt(n)),
            normal: n,
        }
    }

    /// C's six components at the unit direction `n` of the crystal frame (Voigt order 11, 22, 33,
    /// 23, 13, 12; 1/Pa), what [`ComplianceTable::lookup`] holds.
    #[inline]
    pub fn lookup_voigt(&self, n: DVec3) -> [f64; 6] {
        match &self.cubic {
            Some(cells) => {
                // The direction located once for the six components.
                let mut out = [[0.0; 6]];
                CubicCells::eval_many_fields(cells, &[n], &mut out);
                out[0]
            }
            None => self.grid.interpolate_fields(&self.values, n),
        }
    }

    /// [`ComplianceTable::lookup_voigt`] for many directions (`out[k]` at `n[k]`; equal
    /// lengths), with the same results to the bit: on the cubic cube map each direction located
    /// once for the six components ([`CubicCells::eval_many_fields`]), four per register.
    pub fn lookup_many_voigt(&self, n: &[DVec3], out: &mut [[f64; 6]]) {
        assert_eq!(n.len(), out.len(), "one output per direction");
        match &self.cubic {
            Some(cells) => CubicCells::eval_many_fields(cells, n, out),
            None => {
                for (o, &d) in out.iter_mut().zip(n) {
                    *o = self.grid.interpolate_fields(&self.values, d);
                }
            }
        }
    }

    /// The stick moduli of a body with orientation `q` (unit quaternion, crystal → global as in
    /// [`crystal_from_global`]) in the global contact frame of normal `n_global` (from body 1 to
    /// body 2) and first tangent axis `x_global` (the gap's x; projected on the tangent plane).
    pub fn stick_moduli(
        &self,
        q: DQuat,
        n_global: DVec3,
        x_global: DVec3,
    ) -> Result<StickModuli, TableError> {
        let rt = crystal_from_global(q)?;
        let basis = ContactBasis::new(rt * n_global, rt * x_global)?;
        Ok(self.lookup(basis.n).in_basis(&basis))
    }

    /// Memory of the stored node values and cell polynomials (bytes).
    pub fn memory_bytes(&self) -> usize {
        let cells = self
            .cubic
            .as_ref()
            .map_or(0, |c| c.iter().map(|c| c.memory_bytes()).sum());
        6 * self.grid.len() * std::mem::size_of::<f64>() + cells
    }
}

/// The symmetric tensor of Voigt components (11, 22, 33, 23, 13, 12).
#[inline]
pub fn from_voigt(v: [f64; 6]) -> DMat3 {
    let [c11, c22, c33, c23, c13, c12] = v;
    DMat3::from_cols_array(&[c11, c12, c13, c12, c22, c23, c13, c23, c33])
}
