//! # contact-table
//!
//! Precomputed tables of the per-body contact modulus Ẽ*_B(n) (Mowlavi & Kamrin 2021, §4.1.2,
//! Appendices D–E) and the fast contact law a DEM calls:
//!
//! - [`grid`]: direction grids and their interpolation (the paper's (α, β) bilinear grid, and a
//!   pole-free cube map with cubic interpolation, the default);
//! - [`table`]: generation (rayon) and lookup of one material's table;
//! - [`format`]: the binary file format (magic, version, checksum, material stamp);
//! - [`law`]: composite modulus (eq 40, Algorithm 3), spherical and elliptic forces (eqs 39, 41);
//! - [`batch`]: the composite modulus of many contacts at once (eq 40 in blocks, single-precision
//!   lookups).
//!
//! - [`cpu`]: the one switch between the SIMD and the portable kernels;
//! - [`random`]: deterministic streams and orientations for tests, benches and scenes.
//!
//! Lookups never call the Green's function.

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
pub use table::{Law, ModulusTable, TableData, DEFAULT_GRID, GRADIENT_STEP};
