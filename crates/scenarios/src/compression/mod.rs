//! Uniaxial compression of a randomly oriented quartz assembly (the paper's second avenue, §7,
//! after Hurley et al. 2016's in-situ force measurements in compressed quartz): a few thousand
//! frictional, slightly polydisperse quartz spheres in random crystal orientations (uniform on
//! SO(3)), in a cell periodic in x and y between a fixed floor and a moving top wall, compressed
//! quasi-statically through several wall stresses. The same assembly runs with two contact
//! models ([`Model`]):
//!
//! - [`Model::Anisotropic`]: the crystal's normal law (the truncated law's table of Ẽ*(n), eq 37
//!   with eq 40) and its anisotropic tangential stiffness (docs/tangential.md);
//! - [`Model::Vrh`]: isotropic quartz with the Voigt–Reuss–Hill shear modulus G and Poisson's
//!   ratio ν (Hill 1952): Ẽ* = E/(1 − ν²) per body, E = 2G(1 + ν), and Mindlin's tangential
//!   compliance (2 − ν)/G.
//!
//! The protocol of one run ([`run`]), without gravity (its hydrostatic stress over the cell,
//! ρ g H ≈ 0.4 kPa, is below a thousandth of the lowest level):
//!
//! 1. random insertion without overlaps at packing fraction φ₀ (`scene::generate`);
//! 2. compaction: the top wall moves down fast (`approach_rate` times the initial height) until
//!    the packing fraction by the wall's height reaches `switch_packing_fraction`;
//! 3. jamming: the wall moves at `jamming_rate` times the height until its stress reaches
//!    `jam_stress`, where the height is the strain's reference H_ref;
//! 4. loading: the wall moves at the constant speed γ̇ H_ref (`strain_rate` γ̇); each time the
//!    wall stress passes a level the wall stops for at least `hold_steps` steps and until the
//!    kinetic energy is below `hold_kinetic` times the elastic energy (at most `max_hold_steps`),
//!    the state is recorded ([`contacts::Snapshot`]), and loading resumes.

pub mod contacts;
pub mod figures;
pub mod stats;

use std::sync::Arc;

use aniso_elastic::Material;
use anyhow::{bail, Context, Result};
use dem_core::{
    Friction, MaterialModel, Params, Particles, SimBox, Sphere, Tangential, Wall, WallMotion, World,
};
use glam::DVec3;
use serde::Serialize;

use crate::scene::build::{tangential_law, vrh_constants};
use crate::scene::format::{Diameter, Generator};
use crate::scene::generate::{self, TypeDraw};

pub use contacts::Snapshot;

/// The contact model of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The crystal's anisotropic normal and tangential laws.
    Anisotropic,
    /// Isotropic Voigt–Reuss–Hill quartz (Hertz and Mindlin).
    Vrh,
}

impl Model {
    pub fn key(self) -> &'static str {
        match self {
            Model::Anisotropic => "anisotropic",
            Model::Vrh => "vrh",
        }
    }
}

/// The two models' laws for one material, built once per study and shared by its runs.
#[derive(Clone, Debug)]
pub struct Laws {
    pub material: Material,
    /// The crystal's normal and tangential laws ([`Model::Anisotropic`]); for an isotropic
    /// material the same as `vrh` (its VRH constants are its own).
    pub anisotropic: (MaterialModel, Tangential),
    /// Isotropic Voigt–Reuss–Hill ([`Model::Vrh`]).
    pub vrh: (MaterialModel, Tangential),
    /// VRH shear modulus (Pa), Poisson's ratio and Ẽ* = E/(1 − ν²) of one body (Pa).
    pub vrh_shear: f64,
    pub vrh_poisson: f64,
    pub vrh_e_star: f64,
}

impl Laws {
    /// The laws of `m`: its truncated-law table (`crate::truncated_table`) and stick-compliance
    /// table for the anisotropic model; the VRH constants for the other. An isotropic material
    /// gets the VRH laws in both (which is what makes the two runs of a control identical).
    pub fn new(m: &Material) -> Result<Self> {
        use aniso_elastic::symmetry::Symmetry;
        let (shear, nu) = vrh_constants(m);
        let young = 2.0 * shear * (1.0 + nu);
        let e_star = young / (1.0 - nu * nu);
        let vrh = (
            MaterialModel::Isotropic { e_star },
            tangential_law(m, false)?,
        );
        let anisotropic = if m.symmetry == Symmetry::Isotropic {
            vrh.clone()
        } else {
            (
                MaterialModel::Table(crate::truncated_table(m)?),
                tangential_law(m, true)?,
            )
        };
        Ok(Self {
            material: m.clone(),
            anisotropic,
            vrh,
            vrh_shear: shear,
            vrh_poisson: nu,
            vrh_e_star: e_star,
        })
    }

    fn of(&self, model: Model) -> &(MaterialModel, Tangential) {
        match model {
            Model::Anisotropic => &self.anisotropic,
            Model::Vrh => &self.vrh,
        }
    }
}

/// One run's parameters (SI units).
#[derive(Clone, Debug, Serialize)]
pub struct CompressionConfig {
    /// Number of spheres.
    pub particles: usize,
    /// Mean diameter (m); diameters are uniform in d (1 ± `polydispersity`).
    pub diameter: f64,
    pub polydispersity: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// The cell's side along x and y (periodic), in mean diameters.
    pub width_in_diameters: f64,
    /// Packing fraction of the random insertion.
    pub initial_packing_fraction: f64,
    /// Coulomb's μ, normal and tangential damping (N s/m).
    pub mu: f64,
    pub gamma_n: f64,
    pub gamma_t: f64,
    /// Strain rate of the compaction, the top wall's speed over the initial height (1/s).
    pub approach_rate: f64,
    /// Packing fraction (by the wall's height) at which the approach gives way to the loading.
    pub switch_packing_fraction: f64,
    /// Wall stress during the loading that marks the reference height of the strain (Pa).
    pub jam_stress: f64,
    /// Strain rate of the loading, γ̇ = v/H (1/s), from the jam stress on; before it (from the
    /// switch fraction to the jam stress) the wall moves `jamming_rate` (1/s) times H.
    pub strain_rate: f64,
    pub jamming_rate: f64,
    /// Wall stresses at which the state is recorded (Pa), increasing.
    pub levels: Vec<f64>,
    /// Steps the wall is held still at each level before the record: at least `hold_steps`,
    /// then until the kinetic energy is below `hold_kinetic` times the elastic energy, at most
    /// `max_hold_steps`.
    pub hold_steps: u64,
    pub hold_kinetic: f64,
    pub max_hold_steps: u64,
    /// Largest number of loading steps (the run fails if a level is not reached).
    pub max_steps: u64,
    /// The time step as a fraction of the engine's stability estimate, which is checked again
    /// as the contacts stiffen under load (the step is lowered when it no longer holds).
    pub dt_safety: f64,
    /// Seed of the insertion (positions, diameters) and of the orientations.
    pub seed: u64,
}

impl Default for CompressionConfig {
    fn default() -> Self {
        Self {
            particles: 2000,
            diameter: 1e-3,
            polydispersity: 0.1,
            density: 2650.0,
            width_in_diameters: 12.0,
            initial_packing_fraction: 0.3,
            mu: 0.5,
            gamma_n: 0.5,
            gamma_t: 0.5,
            approach_rate: 80.0,
            switch_packing_fraction: 0.5,
            jam_stress: 1e5,
            strain_rate: 10.0,
            jamming_rate: 50.0,
            levels: vec![1e6, 3e6, 1e7, 3e7],
            hold_steps: 2000,
            hold_kinetic: 1e-3,
            max_hold_steps: 10_000,
            max_steps: 400_000,
            dt_safety: 0.8,
            seed: 1,
        }
    }
}

impl CompressionConfig {
    /// Errors, naming the parameter and its value, unless the run can be done.
    pub fn check(&self) -> Result<()> {
        let positive = |name: &str, v: f64| -> Result<()> {
            if !(v.is_finite() && v > 0.0) {
                bail!("{name} = {v} must be positive and finite");
            }
            Ok(())
        };
        if self.particles < 50 {
            bail!(
                "particles = {} is too few for a packing (at least 50)",
                self.particles
            );
        }
        positive("diameter (m)", self.diameter)?;
        positive("density (kg/m³)", self.density)?;
        positive("approach strain rate (1/s)", self.approach_rate)?;
        positive("jam stress (Pa)", self.jam_stress)?;
        positive("strain rate (1/s)", self.strain_rate)?;
        positive("jamming strain rate (1/s)", self.jamming_rate)?;
        positive("hold kinetic energy ratio", self.hold_kinetic)?;
        if self.max_hold_steps < self.hold_steps {
            bail!(
                "max hold steps = {} must be at least the hold steps {}",
                self.max_hold_steps,
                self.hold_steps
            );
        }
        if !(0.0..0.5).contains(&self.polydispersity) {
            bail!(
                "polydispersity = {} must be in [0, 0.5)",
                self.polydispersity
            );
        }
        if !(self.width_in_diameters.is_finite() && self.width_in_diameters >= 4.0) {
            bail!(
                "cell width = {} diameters must be at least 4 (a periodic axis needs two \
                 interaction ranges)",
                self.width_in_diameters
            );
        }
        let phi = self.initial_packing_fraction;
        if !(phi > 0.0 && phi <= 0.4) {
            bail!("initial packing fraction = {phi} must be in (0, 0.4] (random insertion)");
        }
        let switch = self.switch_packing_fraction;
        if !(switch >= phi && switch < 0.64) {
            bail!(
                "switch packing fraction = {switch} must be between the initial packing fraction \
                 {phi} and random close packing (0.64)"
            );
        }
        for (name, v) in [
            ("mu", self.mu),
            ("gamma_n (N s/m)", self.gamma_n),
            ("gamma_t (N s/m)", self.gamma_t),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                bail!("{name} = {v} must be finite and non-negative");
            }
        }
        if !(self.dt_safety > 0.0 && self.dt_safety <= 1.0) {
            bail!("dt safety = {} must be in (0, 1]", self.dt_safety);
        }
        if self.levels.is_empty() {
            bail!("no stress level given");
        }
        for w in self.levels.windows(2) {
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                bail!(
                    "stress levels {:?} Pa must increase",
                    self.levels.iter().collect::<Vec<_>>()
                );
            }
        }
        positive("lowest stress level (Pa)", self.levels[0])?;
        if self.levels[0] <= self.jam_stress {
            bail!(
                "the lowest stress level {} Pa must exceed the jam stress {} Pa",
                self.levels[0],
                self.jam_stress
            );
        }
        Ok(())
    }

    /// The cell's side along x and y (m).
    pub fn width(&self) -> f64 {
        self.width_in_diameters * self.diameter
    }

    /// The initial height between the walls (m): the spheres' volume over φ₀ and the cell's
    /// cross-section.
    pub fn initial_height(&self) -> f64 {
        let p = self.polydispersity;
        // ⟨d³⟩ of d uniform in d(1 ± p): d³ (1 + p²).
        let volume = self.particles as f64 * std::f64::consts::PI / 6.0
            * self.diameter.powi(3)
            * (1.0 + p * p);
        volume / (self.initial_packing_fraction * self.width().powi(2))
    }
}

/// The particles of one seed: random insertion (largest first) in the cell between the walls,
/// and orientations uniform on SO(3) drawn in insertion order from the seed.
pub fn assembly(cfg: &CompressionConfig) -> Result<Particles> {
    let (w, h) = (cfg.width(), cfg.initial_height());
    let d = cfg.diameter;
    let p = cfg.polydispersity;
    let draw = TypeDraw {
        atom_type: 1,
        count: cfg.particles,
        diameter: if p > 0.0 {
            Diameter::Uniform {
                min: d * (1.0 - p),
                max: d * (1.0 + p),
            }
        } else {
            Diameter::Fixed(d)
        },
        density: cfg.density,
    };
    let g = generate::generate(
        Generator::Random,
        &[draw],
        DVec3::ZERO,
        DVec3::new(w, w, h),
        1.0,
        cfg.seed,
    )
    .context("the random assembly")?;
    let mut rng = generate::rng(cfg.seed.wrapping_add(0x0ae1_47a7));
    let orientation: Vec<_> = (0..g.position.len())
        .map(|_| rng.uniform_quaternion())
        .collect();
    // Spatial order (cells of the largest diameter, z slowest), so that contact partners are
    // near in memory; the draws above are in insertion order, so the order changes no value.
    let cell = d * (1.0 + p);
    let key = |k: usize| {
        let c = (g.position[k] / cell).floor();
        (c.z as i64, c.y as i64, c.x as i64)
    };
    let mut order: Vec<usize> = (0..g.position.len()).collect();
    order.sort_by_key(|&k| key(k));
    let mut out = Particles::default();
    for k in order {
        let mut s = Sphere::new(g.position[k], g.diameter[k], g.density[k]);
        s.orientation = orientation[k];
        out.push(s);
    }
    Ok(out)
}

/// A point of the loading curve.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct CurvePoint {
    /// Axial strain (H_ref − H)/H_ref from the reference height (the jam stress).
    pub strain: f64,
    /// Stress on the top and the bottom wall (Pa, compression positive).
    pub stress_top_pa: f64,
    pub stress_bottom_pa: f64,
}

/// What one run records.
#[derive(Clone, Debug, Serialize)]
pub struct RunOutput {
    pub model: Model,
    pub seed: u64,
    /// The time step at the end (s; lowered as contacts stiffen) and the steps taken.
    pub dt_s: f64,
    pub steps: u64,
    /// Height and packing fraction where the wall stress first reached the jam stress (the
    /// strain's reference), and that stress (Pa).
    pub reference_height_m: f64,
    pub reference_packing_fraction: f64,
    pub reference_stress_pa: f64,
    pub curve: Vec<CurvePoint>,
    /// One record per level, in order.
    pub levels: Vec<Snapshot>,
}

/// The stage of a run, for progress reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    Compaction,
    /// Loading towards level k (0-based).
    Loading(usize),
}

/// The fraction of a level the held stress must keep for the record.
const RECROSS: f64 = 0.8;

/// Steps between checks of the wall stress (and of the time step's stability).
const CHUNK: u64 = 20;

/// The stress each wall carries (Pa, compression positive): floor, top.
pub fn wall_stresses(world: &World, area: f64) -> (f64, f64) {
    let f = world.wall_force();
    (-f[0].z / area, f[1].z / area)
}

/// The world of one run: the seed's assembly, the model's laws, the floor at z = 0 and the top
/// wall at the initial height moving down at the approach speed.
pub fn build_world(cfg: &CompressionConfig, laws: &Laws, model: Model) -> Result<World> {
    cfg.check()?;
    let particles = assembly(cfg)?;
    let (w, h) = (cfg.width(), cfg.initial_height());
    let (normal, tangential) = laws.of(model).clone();
    let walls = vec![
        Wall::floor(0.0),
        Wall::plane(DVec3::new(0.0, 0.0, h), -DVec3::Z)
            .with_motion(WallMotion::Velocity(-DVec3::Z * (cfg.approach_rate * h))),
    ];
    let bx = SimBox {
        lo: DVec3::ZERO,
        hi: DVec3::new(w, w, h + cfg.diameter),
        periodic: [true, true, false],
    };
    let d_min = cfg.diameter * (1.0 - cfg.polydispersity);
    let params = Params {
        dt: 1e-300,
        gravity: DVec3::ZERO,
        gamma_n: cfg.gamma_n,
        skin: 0.1 * d_min,
        allow_unstable_dt: true,
        friction: Some(Friction {
            mu: cfg.mu,
            gamma_t: cfg.gamma_t,
            tangential: vec![tangential],
            rolling: None,
        }),
        ..Params::default()
    };
    let mut world = World::new(particles, vec![normal], walls, bx, params.clone())?;
    let dt = cfg.dt_safety * world.stable_time_step();
    world.set_params(Params {
        dt,
        allow_unstable_dt: false,
        ..params
    })?;
    Ok(world)
}

/// Lowers the time step to `dt_safety` times the stability estimate if the contacts have
/// stiffened past it.
fn keep_stable(world: &mut World, safety: f64) -> Result<()> {
    let limit = world.stable_time_step();
    if world.params().dt > limit {
        let params = Params {
            dt: safety * limit,
            ..world.params().clone()
        };
        world.set_params(params)?;
    }
    Ok(())
}

/// The top wall held still where it is now, or moving down at `speed` from there.
fn set_top(world: &mut World, speed: f64) -> Result<()> {
    let t = world.time();
    let z = world.walls()[1].point_at(t).z;
    let wall = if speed == 0.0 {
        Wall::plane(DVec3::new(0.0, 0.0, z), -DVec3::Z)
    } else {
        Wall::plane(DVec3::new(0.0, 0.0, z + speed * t), -DVec3::Z)
            .with_motion(WallMotion::Velocity(-DVec3::Z * speed))
    };
    world.set_wall(1, wall)?;
    Ok(())
}

/// The top wall's height above the floor now (m).
pub fn height(world: &World) -> f64 {
    world.walls()[1].point_at(world.time()).z
}

/// One run (module documentation): the seed's assembly compacted, jammed and loaded through
/// the levels with `model`'s laws; `progress(stage, steps)` is called after every few steps.
pub fn run(
    cfg: &CompressionConfig,
    laws: &Laws,
    model: Model,
    progress: &dyn Fn(Stage, u64),
) -> Result<RunOutput> {
    let mut world = build_world(cfg, laws, model)?;
    let area = cfg.width().powi(2);
    let volume_solid: f64 = world
        .particles()
        .radius
        .iter()
        .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
        .sum();
    let fail = |what: &str, world: &World| {
        anyhow::anyhow!(
            "{} seed {}: {what} within the step limit (at step {}, wall stresses {:?} Pa)",
            model.key(),
            cfg.seed,
            world.step(),
            wall_stresses(world, area)
        )
    };
    // 2. Compaction at the approach speed, to the switch packing fraction.
    let fraction = |world: &World| volume_solid / (area * height(world));
    while fraction(&world) < cfg.switch_packing_fraction {
        if world.step() > cfg.max_steps {
            return Err(fail(
                "the compaction did not reach the switch fraction",
                &world,
            ));
        }
        world.run(CHUNK)?;
        keep_stable(&mut world, cfg.dt_safety)?;
        progress(Stage::Compaction, world.step());
    }
    // 3. Jamming at the jamming rate, then loading at the constant speed γ̇ H (H at the
    // reference, where the wall stress first reaches the jam stress).
    let jamming_speed = cfg.jamming_rate * height(&world);
    set_top(&mut world, jamming_speed)?;
    let mut speed = 0.0;
    keep_stable(&mut world, cfg.dt_safety)?;
    let mut reference: Option<(f64, f64)> = None;
    let mut curve = vec![];
    let mut levels = vec![];
    let start = world.step();
    let mut last_curve = 0;
    for (k, &level) in cfg.levels.iter().enumerate() {
        // A level is recorded once the held stress stays above `RECROSS` of it; a crossing that
        // the hold relaxes further (a transient of the jamming) resumes the loading.
        loop {
            loop {
                let (bottom, top) = wall_stresses(&world, area);
                if reference.is_none() && top >= cfg.jam_stress {
                    reference = Some((height(&world), top));
                    speed = cfg.strain_rate * height(&world);
                    set_top(&mut world, speed)?;
                }
                if let Some((h_ref, _)) = reference {
                    if world.step() >= last_curve + 10 * CHUNK {
                        last_curve = world.step();
                        curve.push(CurvePoint {
                            strain: 1.0 - height(&world) / h_ref,
                            stress_top_pa: top,
                            stress_bottom_pa: bottom,
                        });
                    }
                }
                if top >= level {
                    break;
                }
                if world.step() - start > cfg.max_steps {
                    return Err(fail(
                        &format!("the level {level:e} Pa was not reached"),
                        &world,
                    ));
                }
                world.run(CHUNK)?;
                keep_stable(&mut world, cfg.dt_safety)?;
                progress(Stage::Loading(k), world.step());
            }
            set_top(&mut world, 0.0)?;
            let mut held = 0;
            while held < cfg.max_hold_steps
                && (held < cfg.hold_steps
                    || world.kinetic_energy() >= cfg.hold_kinetic * world.elastic_energy())
            {
                world.run(CHUNK)?;
                held += CHUNK;
                progress(Stage::Loading(k), world.step());
            }
            if wall_stresses(&world, area).1 >= RECROSS * level {
                break;
            }
            // The reference is set: the level is above the jam stress.
            set_top(&mut world, speed)?;
        }
        let h = height(&world);
        let h_ref = reference.map_or(h, |r| r.0);
        levels.push(contacts::snapshot(
            &world,
            &contacts::Cell {
                area,
                height: h,
                strain: 1.0 - h / h_ref,
                packing_fraction: volume_solid / (area * h),
                strain_rate: cfg.strain_rate,
                diameter: cfg.diameter,
                density: cfg.density,
                level,
            },
        )?);
        if let Some(&next) = cfg.levels.get(k + 1) {
            let now = wall_stresses(&world, area).1;
            if now >= next {
                bail!(
                    "{} seed {}: the wall stress jumped past the level {next:e} Pa to {now:e} Pa \
                     while loading to {level:e} Pa (lower the jamming or the loading strain rate)",
                    model.key(),
                    cfg.seed
                );
            }
            set_top(&mut world, speed)?;
        }
    }
    let (h_ref, reference_stress) = reference.unwrap_or((f64::NAN, f64::NAN));
    Ok(RunOutput {
        model,
        seed: cfg.seed,
        dt_s: world.params().dt,
        steps: world.step(),
        reference_height_m: h_ref,
        reference_packing_fraction: volume_solid / (area * h_ref),
        reference_stress_pa: reference_stress,
        curve,
        levels,
    })
}

/// The tangential law of the world's material (the friction's only one).
pub(crate) fn friction_law(world: &World) -> Option<(&Friction, &Tangential)> {
    let f = world.params().friction.as_ref()?;
    Some((f, f.tangential.first()?))
}

/// Shared laws for a study, behind an `Arc` so that runs on other threads can hold them.
pub type SharedLaws = Arc<Laws>;
