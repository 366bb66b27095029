//! The materials' contact moduli: how a body answers "what is your equivalent plane strain
//! modulus Ẽ*_B along the contact normal n" (eq 37; the two bodies' compliances add by eq 40 into
//! eq 58's composite modulus where a pair or a wall contact combines them), from an isotropic
//! constant or from a precomputed table over the crystal frame (Appendices D–E), with the
//! gradient on the sphere that the first-order modulus reuse expands about.

use std::sync::Arc;

use contact_table::ModulusTable;
use glam::{DMat3, DVec3};

/// How a material answers "what is your contact modulus along n".
#[derive(Clone, Debug)]
pub enum MaterialModel {
    /// Isotropic: Ẽ* = E/(1 − ν²) of one body (Pa).
    Isotropic { e_star: f64 },
    /// Anisotropic: a table of Ẽ*_B(n) over the crystal frame (truncated or ad hoc).
    Table(Arc<ModulusTable>),
}

impl MaterialModel {
    /// Largest per-body modulus over all directions (Pa).
    pub fn max_modulus(&self) -> f64 {
        match self {
            MaterialModel::Isotropic { e_star } => *e_star,
            MaterialModel::Table(t) => t.max_value(),
        }
    }

    /// The modulus along n and its gradient on the sphere in the global frame (Pa, Pa/rad).
    pub(super) fn modulus_and_gradient(
        &self,
        crystal_from_global: &DMat3,
        n: DVec3,
    ) -> (f64, DVec3) {
        match self {
            MaterialModel::Isotropic { e_star } => (*e_star, DVec3::ZERO),
            MaterialModel::Table(t) => table_modulus_and_gradient(t, crystal_from_global, n),
        }
    }

    /// The modulus along the crystal-frame normal m and its gradient on the sphere with respect
    /// to m (Pa, Pa/rad); an isotropic body's does not depend on m.
    pub(super) fn crystal_modulus_and_gradient(&self, m: DVec3) -> (f64, DVec3) {
        match self {
            MaterialModel::Isotropic { e_star } => (*e_star, DVec3::ZERO),
            MaterialModel::Table(t) => t.lookup_with_gradient(m),
        }
    }

    /// The modulus along n (Pa): the table's value at the crystal-frame normal R n.
    #[inline(always)]
    pub(super) fn modulus(&self, crystal_from_global: &DMat3, n: DVec3) -> f64 {
        match self {
            MaterialModel::Isotropic { e_star } => *e_star,
            MaterialModel::Table(t) => t.lookup(*crystal_from_global * n),
        }
    }
}

/// A body's modulus along the global normal n from its table, and its gradient on the sphere in
/// the global frame: e(n) = T(R n), so ∇e = Rᵀ ∇T (Pa, Pa/rad).
pub(super) fn table_modulus_and_gradient(
    t: &ModulusTable,
    crystal_from_global: &DMat3,
    n: DVec3,
) -> (f64, DVec3) {
    let (e, g) = t.lookup_with_gradient(*crystal_from_global * n);
    (e, crystal_from_global.transpose() * g)
}
