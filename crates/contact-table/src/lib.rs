//! # contact-table
//!
//! Precomputed tables of the per-body contact modulus Ẽ*_B(n) (Mowlavi & Kamrin 2021, §4.1.2,
//! Appendices D–E) and the fast contact law a DEM calls. A contact force from a material's
//! committed table and two bodies' orientations:
//!
//! ```
//! use contact_table::law::{composite_modulus_of_orientations, sphere_force};
//! use contact_table::{Law, TableStore};
//! use glam::{DQuat, DVec3};
//!
//! let zirconia = aniso_elastic::Material::builtin("zirconia").unwrap();
//! // tables/zirconia-truncated.bin (or $ANISO_DEM_TABLES), checked against the material.
//! let table = TableStore::new().load(&zirconia, Law::Truncated)?;
//! // Unit quaternions mapping each body's crystal axes to the global ones, and the normal.
//! let (q1, q2) = (DQuat::IDENTITY, DQuat::from_rotation_y(0.7));
//! let n = DVec3::new(0.3, -0.5, 0.8).normalize();
//! // Eq 40 with the rotations of eq 62.
//! let e_star = composite_modulus_of_orientations(&table, q1, Some((&table, q2)), n)?;
//! // Eq 41: composite radius 2.5 mm, overlap 1 µm.
//! let (force, stiffness) = sphere_force(e_star, 2.5e-3, 1e-6);
//! assert!(force > 0.0 && stiffness > 0.0);
//! # Ok::<(), contact_table::TableError>(())
//! ```
//!
//! The modules:
//!
//! - [`grid`]: direction grids and their interpolation (the paper's (α, β) bilinear grid, and a
//!   pole-free cube map with cubic interpolation, the default);
//! - [`table`]: lookup of one material's table, and its generation (feature `generate`);
//! - [`mod@format`]: the binary file format (magic, version, checksum, material stamp);
//! - [`store`]: where tables are found ([`TableStore`]: given directories, `ANISO_DEM_TABLES`,
//!   the committed `tables/`), checked, and generated if missing;
//! - [`law`]: composite modulus (eq 40, Algorithm 3), spherical and elliptic forces (eqs 39, 41);
//! - [`stick`]: a table of the stick compliance C(n) (normal, tangential and coupled; the tangential
//!   stiffness of docs/tangential.md), looked up and rotated into a contact frame;
//! - [`batch`]: the composite modulus of many contacts at once (eq 40 in blocks, single-precision
//!   lookups).
//!
//! - [`cpu`]: the one switch between the SIMD and the portable kernels;
//! - [`random`]: deterministic streams and orientations for tests, benches and scenes.
//!
//! Lookups never call the Green's function.
//!
//! ## Features
//!
//! - `generate` (default): computing tables ([`ModulusTable::generate`], in parallel with rayon),
//!   and the elliptic law's eccentricity table (`law::EccentricityTable`, built from
//!   contact-exact's Newton solve). Without it (`default-features = false`) the crate is the
//!   runtime a DEM needs — load a table, look up, composite modulus, force — and depends on
//!   neither contact-exact nor argmin nor rayon.

pub mod batch;
pub mod cpu;
pub mod error;
pub mod format;
pub mod grid;
pub mod law;
pub mod random;
pub mod stick;
pub mod store;
pub mod table;

pub use aniso_elastic::Material;
pub use error::TableError;
pub use grid::{Grid, Interp};
pub use store::{Origin, TableStore, TABLES_ENV};
pub use table::{Law, ModulusTable, TableData, GRADIENT_STEP};

/// The README's code blocks, run as doctests (its "use the law in your own code" example).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
