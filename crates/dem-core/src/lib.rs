//! # dem-core
//!
//! A discrete-element engine for frictionless elastically anisotropic spheres (Mowlavi & Kamrin
//! 2021, §6.1 and Appendices G–H):
//!
//! - [`particles`]: spheres with orientations (unit quaternions);
//! - [`neighbours`]: cell grid and Verlet list with a skin, periodic along any of x, y and z;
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
//!
//! Two steel spheres (d = 10 mm) meet head on at ±0.1 m/s without damping: momentum is kept and
//! they leave with the speed they came in (an elastic Hertz impact).
//!
//! ```
//! use dem_core::{MaterialModel, Params, Particles, SimBox, Sphere, World};
//! use glam::DVec3;
//!
//! let (d, v) = (0.01, 0.1);
//! let mut p = Particles::default();
//! for (x, vx) in [(0.0, v), (1.001 * d, -v)] {
//!     let mut s = Sphere::new(DVec3::new(x, 0.0, 0.0), d, 7850.0);
//!     s.velocity = DVec3::new(vx, 0.0, 0.0);
//!     p.push(s);
//! }
//! let steel = MaterialModel::Isotropic { e_star: 200e9 / (1.0 - 0.09) }; // E/(1 − ν²), per body
//! let bx = SimBox { lo: DVec3::splat(-0.1), hi: DVec3::splat(0.1), periodic: [false; 3] };
//! let params = Params { dt: 1e-7, gravity: DVec3::ZERO, ..Params::default() };
//! let mut world = World::new(p, vec![steel], vec![], bx, params)?;
//! world.run(2_000)?; // 0.2 ms: they touch after 50 µs, for about 60 µs
//! assert!(world.momentum().length() < 1e-15);
//! let after = world.particles().velocity[1].x;
//! assert!((after - v).abs() < 1e-3 * v, "rebounds at {after} m/s");
//! # Ok::<(), dem_core::DemError>(())
//! ```

pub mod error;
pub mod integrator;
pub mod lammps;
pub mod neighbours;
pub mod observe;
pub mod particles;
mod prefetch;
mod reuse;
mod team;
pub mod world;

pub use error::DemError;
pub use neighbours::SimBox;
pub use particles::{Particles, Sphere};
pub use world::{
    Checkpoint, Friction, MaterialModel, PairContactForce, Params, ReuseFallback,
    SavedCrystalModulus, SavedModulus, SavedTangential, SavedWallTangential, Tangential, Wall,
    WallMotion, World, DEFAULT_REFRESH_ANGLE, LOOKUP_SPELL, TENSOR_REFRESH_ANGLE,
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
