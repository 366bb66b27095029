//! # dem-core
//!
//! A discrete-element engine for frictionless elastically anisotropic spheres (Mowlavi & Kamrin
//! 2021, §6.1 and Appendices G–H):
//!
//! - [`particles`]: spheres with orientations (unit quaternions);
//! - [`neighbours`]: cell grid and Verlet list with a skin, periodic in x and y;
//! - [`world`]: the [`World`] and its parts: parameters, materials, walls, the force kernel
//!   (eqs 56–59 with the table-based law of eq 58), stepping and the time-step check, energies,
//!   checkpoints;
//! - [`integrator`]: semi-implicit Euler and the quaternion update of eqs 52–53;
//! - `team`: how a step's phases are shared between threads (a spinning team inside
//!   [`World::run`]);
//! - [`lammps`]: LAMMPS `atom_style sphere` data files;
//! - [`observe`]: CSV time series, VTK snapshots, contact lists.
//!
//! dem-core never calls the exact solver nor the Green's function: it reads moduli from tables.

pub mod error;
pub mod integrator;
pub mod lammps;
pub mod neighbours;
pub mod observe;
pub mod particles;
mod reuse;
mod team;
pub mod world;

pub use error::DemError;
pub use neighbours::SimBox;
pub use particles::{Particles, Sphere};
pub use world::{
    Checkpoint, MaterialModel, Params, SavedModulus, Wall, World, DEFAULT_REFRESH_ANGLE,
};

/// Test helpers shared by the crate's unit tests.
#[cfg(test)]
pub(crate) mod test_support {
    use contact_table::random::XorShift64;

    /// A deterministic uniform generator on [0, 1) (xorshift64, the top 53 bits).
    pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut rng = XorShift64::new(seed);
        move || rng.uniform()
    }
}
