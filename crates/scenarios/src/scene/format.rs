//! The scene file's format: the TOML tables and keys a scene may hold, as serde structs. Every
//! table refuses keys it does not know (`deny_unknown_fields`), so a misspelt key is an error
//! that names it (with the file's line and column, from the TOML parser) instead of being
//! silently ignored. Units are SI throughout: metres, seconds, kilograms, newtons.
//!
//! The reference of every key is `docs/scenes.md`; the checks of values against each other and
//! against the particles are [`super::build`]'s.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

/// A whole scene file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub particles: ParticlesSpec,
    /// The simulation box; with a data file its bounds come from the file and only `periodic`
    /// may be given here.
    #[serde(default, rename = "box")]
    pub sim_box: BoxSpec,
    /// One entry per atom type.
    #[serde(rename = "material")]
    pub materials: Vec<MaterialSpec>,
    #[serde(default)]
    pub contact: ContactSpec,
    #[serde(default, rename = "wall")]
    pub walls: Vec<WallSpec>,
    pub run: RunSpec,
    #[serde(default)]
    pub output: OutputSpec,
}

/// `[particles]`: a LAMMPS data file, or a generator.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParticlesSpec {
    /// LAMMPS data file (`atom_style sphere`), relative to the scene file.
    pub data: Option<PathBuf>,
    /// `"lattice"` or `"random"`: generate the particles instead of reading them.
    pub generate: Option<Generator>,
    /// Where generated particles go (default: the box).
    pub region: Option<Region>,
    /// Seed of the generator's draws (positions, sizes, type order) and of `velocity_jitter`.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Lattice spacing over the largest diameter (≥ 1; default 1.05).
    pub spacing: Option<f64>,
    /// Added to every particle's initial velocity (the data file's, or zero) (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Random velocity components, uniform in ±this (m/s), added to `velocity`.
    #[serde(default)]
    pub velocity_jitter: f64,
    /// Sort the particles spatially (faster); `false` keeps the input's order (the data file's,
    /// or the generator's).
    #[serde(default = "yes")]
    pub sort: bool,
    /// The generated particles of each atom type.
    #[serde(default, rename = "type")]
    pub types: Vec<TypeSpec>,
}

fn default_seed() -> u64 {
    1
}

/// The generators.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Generator {
    /// A simple cubic lattice filling the region from its low corner, x fastest.
    Lattice,
    /// Random insertion without overlaps (largest spheres first).
    Random,
}

/// An axis-aligned region (m).
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

/// `[[particles.type]]`: how many generated particles of an atom type, their size and density.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TypeSpec {
    #[serde(rename = "type")]
    pub atom_type: u32,
    pub count: usize,
    pub diameter: Diameter,
    /// kg/m³; default: the material's density.
    pub density: Option<f64>,
}

/// A diameter (m): one value, or uniform between two.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Diameter {
    Fixed(f64),
    Uniform { min: f64, max: f64 },
}

impl Diameter {
    /// The largest diameter this can give.
    pub fn max(&self) -> f64 {
        match *self {
            Diameter::Fixed(d) => d,
            Diameter::Uniform { max, .. } => max,
        }
    }
}

/// `[box]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub lo: Option<[f64; 3]>,
    pub hi: Option<[f64; 3]>,
    /// Periodic axes (x, y, z); default none. The box must be at least twice the interaction
    /// range along each.
    #[serde(default)]
    pub periodic: [bool; 3],
}

/// `[[material]]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// The LAMMPS atom type it applies to.
    #[serde(rename = "type")]
    pub atom_type: u32,
    /// A built-in material name or a material TOML path (relative to the scene file).
    pub name: String,
    #[serde(default)]
    pub orientations: Orientations,
    /// Seed of the `"random"` orientations.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

/// Crystal orientations of a type's particles: `"random"` (uniform on SO(3)), `"identity"`, one
/// quaternion `[w, x, y, z]` for all, or a file (`id w x y z` lines).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum Orientations {
    Quaternion([f64; 4]),
    Word(String),
}

impl Default for Orientations {
    fn default() -> Self {
        Orientations::Word("identity".into())
    }
}

/// `[contact]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Normal damping γ_n (N s/m), eq 59.
    #[serde(default)]
    pub gamma_n: f64,
    /// Verlet skin (m); default a tenth of the smallest diameter.
    pub skin: Option<f64>,
    /// The largest overlap, as a fraction of the smaller radius, before the run stops.
    #[serde(default = "default_overlap")]
    pub max_overlap_fraction: f64,
    /// The first-order modulus reuse's refresh angle (rad; 0 looks up every step).
    #[serde(default = "default_refresh")]
    pub modulus_refresh_angle: f64,
    /// Coulomb's friction coefficient μ; absent: frictionless spheres.
    pub friction: Option<f64>,
    /// Tangential viscous damping γ_t (N s/m), with friction.
    #[serde(default)]
    pub gamma_t: f64,
    /// The no-slip tangential stiffness, with friction (default: the crystal's tensor).
    pub tangential: Option<TangentialSpec>,
    /// Rolling resistance μ_r (the constant directional torque model), with friction; absent:
    /// none.
    pub rolling: Option<f64>,
}

/// `[contact] tangential`: how the no-slip tangential stiffness follows from the materials.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TangentialSpec {
    /// The crystal's tangential modulus tensor E_t (docs/tangential.md): K_t = 2a E_t.
    #[default]
    Anisotropic,
    /// Mindlin's isotropic K_t = 8 G* a with the Voigt–Reuss–Hill G and ν of each material.
    Mindlin,
}

impl std::str::FromStr for TangentialSpec {
    type Err = String;

    /// `"anisotropic"` or `"mindlin"`, as in a scene file.
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "anisotropic" => Ok(Self::Anisotropic),
            "mindlin" => Ok(Self::Mindlin),
            other => Err(format!(
                "{other:?} is not a tangential law: expected \"anisotropic\" or \"mindlin\""
            )),
        }
    }
}

fn default_overlap() -> f64 {
    dem_core::Params::default().max_overlap_fraction
}

fn default_refresh() -> f64 {
    dem_core::DEFAULT_REFRESH_ANGLE
}

impl Default for ContactSpec {
    fn default() -> Self {
        Self {
            gamma_n: 0.0,
            skin: None,
            max_overlap_fraction: default_overlap(),
            modulus_refresh_angle: default_refresh(),
            friction: None,
            gamma_t: 0.0,
            tangential: None,
            rolling: None,
        }
    }
}

/// `[[wall]]`: a plane {x : (x − point)·normal ≥ 0} is inside.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    pub point: [f64; 3],
    /// Into the domain; normalised.
    pub normal: [f64; 3],
    /// `"rigid"` or a material (built-in name or path): eq 40 with the wall as body 2.
    #[serde(default = "rigid")]
    pub material: String,
    /// The wall's crystal orientation [w, x, y, z] (default identity).
    pub orientation: Option<[f64; 4]>,
    /// A prescribed velocity (m/s): point(t) = point + velocity t.
    pub velocity: Option<[f64; 3]>,
    /// A sinusoidal oscillation: point(t) = point + amplitude sin(2π frequency t).
    pub oscillate: Option<Oscillation>,
}

/// `oscillate = { amplitude = [..], frequency = .. }` of a wall.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Oscillation {
    /// m.
    pub amplitude: [f64; 3],
    /// Hz.
    pub frequency: f64,
}

fn rigid() -> String {
    "rigid".into()
}

/// `[run]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    pub dt: TimeStep,
    /// With `dt = "auto"`: the step is this times the engine's stable estimate.
    #[serde(default = "default_safety")]
    pub dt_safety: f64,
    pub steps: u64,
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Threads (default: all cores).
    pub threads: Option<usize>,
}

fn default_safety() -> f64 {
    0.5
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

/// A time step (s) or `"auto"`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum TimeStep {
    Seconds(f64),
    Word(String),
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Thermo line and VTK snapshot interval (steps; 0: only the first and last states).
    #[serde(default)]
    pub every: u64,
    /// Checkpoint interval (steps; 0: none but the final state's and an interrupted run's).
    #[serde(default)]
    pub checkpoint_every: u64,
    /// Write VTK snapshots.
    #[serde(default = "yes")]
    pub vtk: bool,
}

fn yes() -> bool {
    true
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            every: 0,
            checkpoint_every: 0,
            vtk: true,
        }
    }
}
