//! User scenes: a TOML file describing a simulation (particles from a LAMMPS data file or a
//! generator, materials and crystal orientations per atom type, contact damping, walls, the run
//! and its outputs), built into a [`dem_core::World`] and run by the `dem` binary with ParaView
//! output, checkpoints, restarts and clean stops on signals. SI units throughout. The reference
//! of the format is `docs/scenes.md`.
//!
//! - [`format`](mod@format): the file's tables and keys (serde, unknown keys refused);
//! - [`build`]: a parsed scene into a world, with every check before the first step;
//! - [`generate`]: lattice and random-insertion packings;
//! - [`output`]: `final.data`, `final_orientations.txt`, `thermo.csv` rows;
//! - [`vtu`]: VTK XML writers (`.vtu` particles and contact network, `.pvd` series);
//! - [`run`]: the step loop, its outputs, restarts, signals and failed steps.

pub mod build;
pub mod format;
pub mod generate;
pub mod output;
pub mod run;
pub mod vtu;
