//! The DEM world (§6.1, Appendices G–H): particles, materials, walls, gravity, the contact
//! forces (eqs 56–59 with the table-based normal law of eq 58) and the semi-implicit Euler step.
//!
//! [`World`] owns its state: it is read through accessors and changed only through setters that
//! check the new value and record what it makes stale, which the next force computation handles
//! first (a changed wall needs a new near-wall list; a changed orientation its rotation matrix,
//! at once, and fresh moduli for the reuse's entries and the walls). No cache can go stale behind
//! the world's back. The modules, each owning one part:
//!
//! - `params`: [`Params`] and their checks;
//! - `material`: [`MaterialModel`], a body's modulus along a normal (and its gradient);
//! - `wall`: [`Wall`] and its [`WallMotion`] (walls move as functions of the world's time), the
//!   near-wall list and a particle's modulus against a wall;
//! - `force`: the force kernel and its determinism invariant (pass 1 by segments, batched or
//!   pair by pair; pass 2 per particle);
//! - `step`: the time step, its stability check, runs, and the diagnosis of a failed step;
//! - `friction`: tangential friction with history, Coulomb's cap, torques and spins
//!   ([`Friction`]);
//! - `fallback`: when the modulus reuse steps aside for lookups at every step ([`ReuseFallback`]);
//! - `rebuild`: Verlet-list rebuilds, which carry the modulus reuse's entries to the new pairs;
//! - `energy`: kinetic, elastic and gravitational energies, momentum, the largest overlap;
//! - `checkpoint`: [`Checkpoint`], its byte format, and restarts.

mod checkpoint;
mod energy;
mod fallback;
mod force;
mod friction;
mod material;
mod params;
mod rebuild;
mod step;
mod wall;

use glam::{DMat3, DQuat, DVec3};

pub use self::checkpoint::{Checkpoint, SavedCrystalModulus, SavedModulus};
pub use self::fallback::{ReuseFallback, LOOKUP_SPELL};
pub use self::force::PairContactForce;
pub use self::friction::{Friction, SavedTangential, SavedWallTangential, Tangential};
pub use self::material::MaterialModel;
pub use self::params::{Params, DEFAULT_REFRESH_ANGLE, TENSOR_REFRESH_ANGLE};
pub use self::wall::{Wall, WallMotion};

use self::force::{Batch, Segments, Sum4};
use self::wall::MAX_WALLS;
use crate::error::DemError;
use crate::neighbours::{NeighbourList, SimBox};
use crate::particles::Particles;
use crate::reuse::{CrystalModulusCache, ModulusCache, StickCache};

/// The world.
pub struct World {
    particles: Particles,
    /// Rᵀ of each particle's orientation (global → crystal), derived from it: set with it
    /// ([`World::set_orientation`], integrated rotations, restores) and never otherwise.
    crystal_from_global: Vec<DMat3>,
    materials: Vec<MaterialModel>,
    walls: Vec<Wall>,
    bx: SimBox,
    params: Params,
    time: f64,
    step: u64,
    /// Net force on each particle at the last force computation (N), including gravity.
    force: Vec<DVec3>,
    /// Force each wall received at the last force computation (N), particle-summed.
    wall_force: Vec<DVec3>,
    /// Σ_j |F_ij| over each particle's contacts (pairs and walls) at the last force computation.
    contact_force_sum: Vec<f64>,
    /// What was set since the last force computation, which that computation handles first.
    changes: Changes,
    list: NeighbourList,
    /// Each wall's crystal-from-global rotation ([`Wall`]'s orientation; identity if rigid).
    wall_rt: Vec<DMat3>,
    /// Pass 1's split of the particles and the list (`force::Segments`), its sums per particle
    /// and its spills.
    segments: Segments,
    own_buf: Vec<Sum4>,
    spill_buf: Vec<Sum4>,
    /// Pass 1's scratch, one per segment (kept, not zeroed, from step to step).
    batches: Vec<Box<Batch>>,
    /// Pairs with a positive force at the last force computation.
    positive_pairs: usize,
    /// The modulus reuse's entries by pair index: keyed by the global normal while the bodies do
    /// not turn, by both crystal-frame normals while they do ([`Params::turning`]); the other is
    /// empty.
    cache_buf: Vec<ModulusCache>,
    crystal_cache_buf: Vec<CrystalModulusCache>,
    /// Beside `crystal_cache_buf` with a crystal's tangential tensor: each pair's reused stick
    /// compliances (empty otherwise).
    stick_buf: Vec<StickCache>,
    /// Whether the next force computation uses the reuse's entries ([`ReuseFallback`]); empty
    /// `cache_buf` while it does not.
    fallback: ReuseFallback,
    /// The friction pass's pair and wall histories ([`Params::friction`]; empty without it).
    friction_histories: self::friction::Histories,
    /// Each particle's torque at the last force computation (N m; empty without friction), and
    /// pass 1's torque sums and spills (the layout of `own_buf` and `spill_buf`).
    torque: Vec<DVec3>,
    torque_own_buf: Vec<Sum4>,
    torque_spill_buf: Vec<Sum4>,
    /// Per chunk of `PAIR_CHUNK` pairs, which of them had a set cache entry (touched) at the
    /// last force computation (bit l for pair k0 + l); with one material and the cache only.
    touch_buf: Vec<u64>,
    wall_buf: Vec<DVec3>,
    /// The particles that may touch a wall before the next list build (`wall::near_walls`), by
    /// increasing index.
    near_wall: Vec<u32>,
    /// Each wall's point and velocity at the world's time, as the last force computation (or
    /// near-wall refresh) found them (m, m/s).
    wall_point: Vec<DVec3>,
    wall_velocity: Vec<DVec3>,
    /// Each wall's point when the near-wall list was last found (m): the list is found anew once
    /// a wall has moved more than skin/2 along its normal from there.
    near_wall_point: Vec<DVec3>,
    /// The composite modulus of each near particle and wall (Pa; `stride` per particle), NaN
    /// until a contact needs it, forgotten when the near-wall list is found anew and whenever
    /// orientations are set (every step when they are integrated): a frictionless sphere does
    /// not turn.
    near_wall_e: Vec<f64>,
    near_wall_e_valid: bool,
    /// Some pair or wall contact overlapped beyond `max_overlap_fraction` of a radius at the last
    /// force computation (`diagnose` then finds and names the particle).
    overlap_excess: bool,
}

/// What the setters (and integrated rotations) changed since the last force computation.
#[derive(Clone, Copy, Debug, Default)]
struct Changes {
    /// Walls set: the near-wall list is found anew (and with it the walls' moduli).
    walls: bool,
    /// Orientations set: the modulus reuse's entries and the walls' moduli were found with the
    /// old ones.
    orientations: bool,
}

impl World {
    /// A world; checks the particles, materials, walls, box, parameters ([`Params::check`]) and
    /// time step ([`World::check_time_step`]), and computes the forces at the initial state.
    pub fn new(
        particles: Particles,
        materials: Vec<MaterialModel>,
        walls: Vec<Wall>,
        bx: SimBox,
        params: Params,
    ) -> Result<Self, DemError> {
        check_particles(&particles, materials.len())?;
        if walls.len() > MAX_WALLS {
            return Err(DemError::Config(format!(
                "{} walls given; at most {MAX_WALLS} are supported",
                walls.len()
            )));
        }
        for w in &walls {
            w.check(materials.len())?;
        }
        params.check()?;
        if let Some(f) = &params.friction {
            f.check(materials.len())?;
        }
        check_box(&bx, &particles, params.skin)?;
        let n = particles.len();
        let wall_rt = walls.iter().map(Wall::crystal_from_global).collect();
        let list = NeighbourList::build(&bx, &particles.position, &particles.radius, params.skin);
        let mut w = World {
            crystal_from_global: rotations_of(&particles.orientation),
            force: vec![DVec3::ZERO; n],
            contact_force_sum: vec![0.0; n],
            wall_force: vec![DVec3::ZERO; walls.len()],
            changes: Changes {
                walls: true,
                orientations: true,
            },
            segments: Segments::default(),
            own_buf: vec![],
            spill_buf: vec![],
            batches: vec![],
            positive_pairs: 0,
            cache_buf: vec![],
            crystal_cache_buf: vec![],
            stick_buf: vec![],
            fallback: ReuseFallback::default(),
            friction_histories: Default::default(),
            torque: vec![],
            torque_own_buf: vec![],
            torque_spill_buf: vec![],
            touch_buf: vec![],
            wall_buf: vec![],
            near_wall: vec![],
            wall_point: vec![],
            wall_velocity: vec![],
            near_wall_point: vec![],
            near_wall_e: vec![],
            near_wall_e_valid: false,
            overlap_excess: false,
            particles,
            materials,
            walls,
            bx,
            params,
            time: 0.0,
            step: 0,
            list,
            wall_rt,
        };
        w.check_initial_overlaps()?;
        if !w.params.allow_unstable_dt {
            w.check_time_step()?;
        }
        w.compute_forces();
        Ok(w)
    }

    /// The particles' state.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The walls, in the order given.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The run parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps taken.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Net force on each particle at the last force computation (N), including gravity.
    pub fn force(&self) -> &[DVec3] {
        &self.force
    }

    /// Torque on each particle at the last force computation (N m), from friction; empty
    /// without it ([`Params::friction`]).
    pub fn torque(&self) -> &[DVec3] {
        &self.torque
    }

    /// Force each wall received at the last force computation (N), summed over the particles.
    pub fn wall_force(&self) -> &[DVec3] {
        &self.wall_force
    }

    /// Σ_j |F_ij| over each particle's contacts (pairs and walls) at the last force computation
    /// (N).
    pub fn contact_force_sum(&self) -> &[f64] {
        &self.contact_force_sum
    }

    /// Number of pairs in contact at the last force computation (walls excluded).
    pub fn contact_pairs(&self) -> usize {
        self.positive_pairs
    }

    /// Number of Verlet-list builds so far.
    pub fn list_builds(&self) -> usize {
        self.list.builds
    }

    /// Replaces the parameters after checking them as [`World::new`] does (the parameters
    /// themselves, the periodic box against the interaction range, and the time step unless
    /// `allow_unstable_dt`); on an error the world keeps its old parameters. A new skin rebuilds
    /// the Verlet list at once (carrying the modulus reuse's entries over). The forces are those
    /// of the last computation until the next one (the end of the next step, or
    /// [`World::compute_forces`]).
    pub fn set_params(&mut self, params: Params) -> Result<(), DemError> {
        params.check()?;
        if let Some(f) = &params.friction {
            f.check(self.materials.len())?;
        }
        check_box(&self.bx, &self.particles, params.skin)?;
        let old = std::mem::replace(&mut self.params, params);
        if !self.params.allow_unstable_dt {
            if let Err(e) = self.check_time_step() {
                self.params = old;
                return Err(e);
            }
        }
        let laws = |p: &Params| p.friction.as_ref().map(|f| f.tangential.clone());
        if laws(&self.params) != laws(&old) {
            // The reuse's entries may hold compliances of the old laws (or lack the new ones').
            self.cache_buf.clear();
            self.crystal_cache_buf.clear();
            self.stick_buf.clear();
            self.touch_buf.clear();
        }
        if self.params.skin != old.skin {
            self.rebuild_list();
        }
        if !self.params.modulus_reuse_fallback {
            // The reuse from the next step on, whatever the fallback had chosen.
            self.fallback.lookups_until = None;
        }
        Ok(())
    }

    /// Replaces wall `k` after checking it as [`World::new`] does; it takes effect at the next
    /// force computation (the end of the next step, or [`World::compute_forces`]), which finds
    /// the particles near the walls anew. A moving wall's point is point₀ plus its motion at the
    /// world's time ([`WallMotion`]): a wall set during a run is where its motion puts it now,
    /// not at point₀.
    pub fn set_wall(&mut self, k: usize, wall: Wall) -> Result<(), DemError> {
        if k >= self.walls.len() {
            return Err(DemError::Config(format!(
                "wall {k} does not exist (the world has {} walls)",
                self.walls.len()
            )));
        }
        wall.check(self.materials.len())?;
        self.wall_rt[k] = wall.crystal_from_global();
        self.walls[k] = wall;
        self.changes.walls = true;
        Ok(())
    }

    /// Sets particle `i`'s orientation to `q` normalised (it maps crystal-frame components to
    /// global ones) and its rotation matrix with it; the next force computation looks up its
    /// moduli afresh (the modulus reuse's entries and the walls' moduli were found with the old
    /// orientation). Errors if there is no particle `i` or `q` is not finite and non-zero.
    pub fn set_orientation(&mut self, i: usize, q: DQuat) -> Result<(), DemError> {
        let n = self.particles.len();
        if i >= n {
            return Err(DemError::Config(format!(
                "particle {i} does not exist (the world has {n})"
            )));
        }
        if !(q.is_finite() && q.length() > 0.0) {
            return Err(DemError::Config(format!(
                "orientation {q:?} of particle {i} is not a finite, non-zero quaternion"
            )));
        }
        let q = q.normalize();
        self.particles.orientation[i] = q;
        self.crystal_from_global[i] = DMat3::from_quat(q).transpose();
        self.changes.orientations = true;
        Ok(())
    }

    /// Each wall's point and velocity at the world's time (no allocation once sized).
    fn move_walls(&mut self) {
        let nw = self.walls.len();
        self.wall_point.resize(nw, DVec3::ZERO);
        self.wall_velocity.resize(nw, DVec3::ZERO);
        for (k, w) in self.walls.iter().enumerate() {
            self.wall_point[k] = w.point_at(self.time);
            self.wall_velocity[k] = w.velocity_at(self.time);
        }
    }

    /// Whether some wall has moved more than skin/2 along its normal since the near-wall list
    /// was found (so that the list may miss a particle it now reaches).
    fn walls_moved_too_far(&self) -> bool {
        let margin = 0.5 * self.list.skin;
        let moved = |((w, now), then): ((&Wall, &DVec3), &DVec3)| (*now - *then).dot(w.normal);
        let walls = self.walls.iter().zip(&self.wall_point);
        walls
            .zip(&self.near_wall_point)
            .any(|k| moved(k).abs() > margin)
    }
}

/// Rᵀ of each orientation (global → crystal).
fn rotations_of(orientation: &[DQuat]) -> Vec<DMat3> {
    orientation
        .iter()
        .map(|q| DMat3::from_quat(*q).transpose())
        .collect()
}

/// Errors unless every per-particle array has one entry per particle, every material index is
/// defined, and the state is finite with positive radii and masses and unit orientations.
fn check_particles(p: &Particles, materials: usize) -> Result<(), DemError> {
    let n = p.len();
    let lengths = [
        p.velocity.len(),
        p.radius.len(),
        p.mass.len(),
        p.material.len(),
        p.orientation.len(),
        p.angular_velocity.len(),
        p.fixed.len(),
    ];
    if lengths.iter().any(|&l| l != n) {
        return Err(DemError::Config(format!(
            "the particles' arrays have different lengths: {n} positions; velocity, radius, \
             mass, material, orientation, angular velocity, fixed: {lengths:?}"
        )));
    }
    for (i, &m) in p.material.iter().enumerate() {
        if m as usize >= materials {
            return Err(DemError::Config(format!(
                "particle {i} has material {m}, but only {materials} materials are defined"
            )));
        }
    }
    for i in 0..n {
        let bad = |what: String| Err(DemError::Config(format!("particle {i} has {what}")));
        if !p.position[i].is_finite() {
            return bad(format!("position {:?} m, not finite", p.position[i]));
        }
        if !p.velocity[i].is_finite() {
            return bad(format!("velocity {:?} m/s, not finite", p.velocity[i]));
        }
        if !(p.radius[i].is_finite() && p.radius[i] > 0.0) {
            return bad(format!("radius {} m, not finite and positive", p.radius[i]));
        }
        if !(p.mass[i].is_finite() && p.mass[i] > 0.0) {
            return bad(format!("mass {} kg, not finite and positive", p.mass[i]));
        }
        let q = p.orientation[i];
        if !(q.is_finite() && (q.length() - 1.0).abs() <= 1e-6) {
            return Err(DemError::Config(format!(
                "particle {i} has orientation {q:?}, not a unit quaternion"
            )));
        }
        if !p.angular_velocity[i].is_finite() {
            return Err(DemError::Config(format!(
                "particle {i} has angular velocity {:?} rad/s, not finite",
                p.angular_velocity[i]
            )));
        }
    }
    Ok(())
}

impl World {
    /// Errors ([`DemError::InitialOverlap`]) if some pair or wall contact of the initial state is
    /// deeper than `max_overlap_fraction` of the smaller radius (the limit a step stops at),
    /// naming the worst. Checked before the time step, whose estimate grows with the overlaps:
    /// otherwise a packing with overlapping spheres would be reported as a time-step problem.
    fn check_initial_overlaps(&self) -> Result<(), DemError> {
        let p = &self.particles;
        let limit = self.params.max_overlap_fraction;
        // (fraction, a, b, wall) of the worst, and the number beyond the limit.
        let mut worst: (f64, usize, Option<usize>, Option<usize>) = (0.0, 0, None, None);
        let mut count = 0;
        for i in 0..p.len() {
            for k in self.list.offsets[i]..self.list.offsets[i + 1] {
                let j = self.list.partner[k as usize] as usize;
                let d = p.radius[i] + p.radius[j]
                    - self.bx.delta(p.position[i], p.position[j]).length();
                let f = d / p.radius[i].min(p.radius[j]);
                if f > limit {
                    count += 1;
                    if f > worst.0 {
                        worst = (f, i, Some(j), None);
                    }
                }
            }
            for (k, w) in self.walls.iter().enumerate() {
                let f = (p.radius[i] - (p.position[i] - w.point).dot(w.normal)) / p.radius[i];
                if f > limit {
                    count += 1;
                    if f > worst.0 {
                        worst = (f, i, None, Some(k));
                    }
                }
            }
        }
        if count == 0 {
            return Ok(());
        }
        let (fraction, a, b, wall) = worst;
        Err(DemError::InitialOverlap {
            a,
            b,
            wall,
            fraction,
            limit,
            count,
        })
    }
}

/// Errors if the box is narrower than twice the interaction range (the largest pair reach plus
/// the skin) along a periodic axis, where the minimum image would miss pairs, or its bounds there
/// are not finite.
fn check_box(bx: &SimBox, p: &Particles, skin: f64) -> Result<(), DemError> {
    let r_max = p.radius.iter().cloned().fold(0.0, f64::max);
    let l = bx.hi - bx.lo;
    let range = 2.0 * r_max + skin;
    for (a, axis) in ["x", "y", "z"].into_iter().enumerate() {
        if bx.periodic[a] && !(l[a].is_finite() && l[a] >= 2.0 * range) {
            return Err(DemError::Config(format!(
                "periodic box {l:?} m is smaller along {axis} ({} m) than twice the interaction \
                 range {range} m",
                l[a]
            )));
        }
    }
    Ok(())
}
