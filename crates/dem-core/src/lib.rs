//! # dem-core
//!
//! A discrete-element engine for frictionless elastically anisotropic spheres (Mowlavi & Kamrin
//! 2021, §6.1 and Appendices G–H):
//!
//! - [`particles`]: spheres with orientations (unit quaternions);
//! - [`neighbours`]: cell grid and Verlet list with a skin, periodic in x and y;
//! - [`world`]: the contact loop (eqs 56–59 with the table-based law of eq 58), walls, gravity,
//!   energies, the time-step check, checkpoints;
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
    /// A deterministic uniform generator on [0, 1) (xorshift64, the top 53 bits).
    pub fn uniform(seed: u64) -> impl FnMut() -> f64 {
        let mut s = seed;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }
}
