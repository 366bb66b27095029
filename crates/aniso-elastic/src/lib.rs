//! # aniso-elastic
//!
//! Elasticity of anisotropic crystals for contact mechanics, after Mowlavi & Kamrin (2021),
//! *Contact model for elastically anisotropic bodies and efficient implementation into the discrete
//! element method*, §3.2, §4 and Appendices A, B and D:
//!
//! - [`stiffness`]: the stiffness tensor ℂ (Voigt form, compliance, rotation, Born stability);
//! - [`symmetry`]: constructors for every crystal class;
//! - [`material`]: named materials, the TOML material format and the built-in crystals;
//! - [`green`]: the Barnett–Lothe surface Green's function h(θ) of a half-space (eqs 22–25);
//! - [`fourier`]: its Fourier coefficients a_m, b_m (eqs 26–27);
//! - [`modulus`]: the truncated (eqs 36–37) and ad hoc (eqs 43–48) contact moduli and eq 40;
//! - [`tangential`]: the stick compliance of a circular contact (normal, tangential, coupled), the
//!   tensor whose nn component is 1/Ẽ* (eqs 22–25, 37, 40; `docs/tangential.md`).
//!
//! Units are SI throughout: pascals, and 1/Pa for h, a_m, b_m.
//!
//! ```
//! use aniso_elastic::{material::Material, modulus::Body, green::Quadrature};
//! use glam::DVec3;
//! let iron = Material::builtin("iron").unwrap();
//! let body = Body::new(&iron.stiffness);
//! let e100 = body.truncated_modulus(DVec3::X, Quadrature::DEFAULT).unwrap();
//! let e111 = body.truncated_modulus(DVec3::ONE, Quadrature::DEFAULT).unwrap();
//! assert!(e100 < e111); // iron is stiffest along [111]
//! ```

pub mod error;
pub mod fourier;
pub mod green;
pub mod material;
pub mod modulus;
pub mod stiffness;
pub mod symmetry;
pub mod tangential;

pub use error::ElasticError;
pub use green::{ContactBasis, HalfSpace, Quadrature};
pub use material::Material;
pub use modulus::{AdHoc, Body};
pub use stiffness::Stiffness;
pub use tangential::{ContactCompliance, StickModuli};
