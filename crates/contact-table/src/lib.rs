//! # contact-table
//!
//! Precomputed tables of the per-body contact modulus Ẽ*_B(n) (Mowlavi & Kamrin 2021, §4.1.2,
//! Appendices D–E) and the fast contact law a DEM calls:
//!
//! - [`grid`]: direction grids and their interpolation (the paper's (α, β) bilinear grid, and a
//!   pole-free cube map with cubic interpolation, the default);
//! - [`table`]: lookup of one material's table, and its generation (feature `generate`);
//! - [`format`]: the binary file format (magic, version, checksum, material stamp);
//! - [`law`]: composite modulus (eq 40, Algorithm 3), spherical and elliptic forces (eqs 39, 41);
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
pub mod table;

pub use error::TableError;
pub use grid::{Grid, Interp};
pub use table::{Law, ModulusTable, TableData, GRADIENT_STEP};
