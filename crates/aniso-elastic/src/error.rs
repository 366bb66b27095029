//! Error values of the crate: every failure names the condition that failed.

/// What can go wrong building a stiffness tensor, reading a material or evaluating a modulus.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ElasticError {
    #[error("elastic constant {entry} is not finite ({value})")]
    NonFinite { entry: String, value: f64 },
    #[error("stiffness matrix is not symmetric: C{i}{j} = {cij:e} Pa but C{j}{i} = {cji:e} Pa")]
    Asymmetric {
        i: usize,
        j: usize,
        cij: f64,
        cji: f64,
    },
    #[error(
        "stiffness matrix is not positive definite (Born stability fails): smallest eigenvalue \
         {min_eigenvalue:.6e} Pa, largest {max_eigenvalue:.6e} Pa"
    )]
    NotPositiveDefinite {
        min_eigenvalue: f64,
        max_eigenvalue: f64,
    },
    #[error("invalid isotropic constants E = {e:e} Pa, nu = {nu} (need E > 0 and -1 < nu < 0.5)")]
    InvalidIsotropic { e: f64, nu: f64 },
    #[error("{symmetry} symmetry needs the constant {name}, which is missing")]
    MissingConstant {
        symmetry: &'static str,
        name: String,
    },
    #[error(
        "constant {name} = {given} GPa contradicts {symmetry} symmetry, which requires \
         {name} = {expected} GPa"
    )]
    Contradiction {
        symmetry: &'static str,
        name: String,
        given: f64,
        expected: f64,
    },
    #[error("unknown elastic constant {0:?} (expected C11 … C66 with i <= j)")]
    UnknownConstant(String),
    #[error("unknown crystal symmetry {0:?} (expected isotropic, cubic, hexagonal, trigonal, tetragonal, orthorhombic, monoclinic or triclinic)")]
    UnknownSymmetry(String),
    #[error("invalid rotation: {0}")]
    InvalidRotation(String),
    #[error("invalid direction {0:?}: {1}")]
    InvalidDirection([f64; 3], &'static str),
    #[error("invalid quadrature: {0}")]
    InvalidQuadrature(String),
    #[error("material {source_name}: {message}")]
    Material {
        source_name: String,
        message: String,
    },
    #[error(
        "unknown material {name:?}: not a built-in ({builtins}) and not a readable file ({io})"
    )]
    UnknownMaterial {
        name: String,
        builtins: String,
        io: String,
    },
}
